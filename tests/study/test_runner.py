"""Running studies: one sub-result per job, summaries, failures recorded, resume, determinism."""

import filecmp
import json
import os

import pytest

import shipman.study.runner as runner
from _study_util import FIT, MODEL, TANKER, read_json, run_cli, write_study
from shipman.errors import InputError
from shipman.study.config import study_from_dict
from shipman.study.runner import job_complete, run_study

RESULT_FILES = ("coefficients.csv", "fit.csv", "ship.identified.yaml")


def _identify_study(ws, group="each", trials=("trials/",), **extra):
    return study_from_dict({"ships": ["ships/tanker.yaml"], "trials": list(trials),
                            "group": group, "options": FIT, **extra},
                           base=ws, command="identify", name="t")


def _strip_wall(obj):
    if isinstance(obj, dict):
        return {k: _strip_wall(v) for k, v in obj.items() if k != "wall_s"}
    if isinstance(obj, list):
        return [_strip_wall(v) for v in obj]
    return obj


def assert_same_results(a, b, ids):
    """Two study directories hold identical results (manifest/state times aside)."""
    assert (a / "summary.json").read_bytes() == (b / "summary.json").read_bytes()
    assert (a / "summary.md").read_bytes() == (b / "summary.md").read_bytes()
    for i in ids:
        for f in RESULT_FILES:
            if (a / "jobs" / i / f).exists():
                assert filecmp.cmp(a / "jobs" / i / f, b / "jobs" / i / f, shallow=False), (i, f)
        sa = _strip_wall(read_json(a / "jobs" / i / "summary.json"))
        sb = _strip_wall(read_json(b / "jobs" / i / "summary.json"))
        sa.pop("run_dir"), sb.pop("run_dir")
        assert sa == sb


@pytest.fixture
def reference(workspace):
    st = _identify_study(workspace)
    summary, path, code = run_study(st, out=workspace / "ref", workers=1)
    return st, summary, path, code


def test_one_sub_result_per_job_and_a_summary(reference, workspace):
    st, summary, path, code = reference
    assert code == 0 and path == workspace / "ref"
    assert sorted(p.name for p in path.iterdir()) == ["jobs", "manifest.json", "state.json",
                                                       "summary.json", "summary.md"]
    assert sorted(p.name for p in (path / "jobs").iterdir()) == sorted(j.id for j in st.jobs)
    assert summary == read_json(path / "summary.json")
    assert [r["id"] for r in summary["jobs"]] == [j.id for j in st.jobs]
    for row, job in zip(summary["jobs"], st.jobs):
        d = path / row["result"]
        assert job_complete(d)
        sub = read_json(d / "summary.json")
        assert sub["run_dir"] == str(workspace / "ref" / "jobs" / job.id)
        assert row["metrics"]["coefficients"]["Yuv"] == sub["fit"]["coefficients"]["Yuv"]
        man = read_json(d / "manifest.json")
        assert man["status"] == "complete" and str(TANKER.name) not in man["inputs"]
        assert set(man["inputs"]) == {job.ship, *job.trials}
    man = read_json(path / "manifest.json")
    assert man["command"] == "study" and man["jobs_run"] == 4 and man["jobs_reused"] == 0
    state = read_json(path / "state.json")
    assert state["complete"] and all(r["status"] == "done" for r in state["jobs"].values())
    assert "| job | ship | trials | status | result |" in (path / "summary.md").read_text()
    assert not list(workspace.glob(".*"))           # no work area or temporary left


def test_two_workers_give_identical_results(reference, workspace):
    st, summary, ref, _ = reference
    s2, p2, code = run_study(st, out=workspace / "w2", workers=2)
    assert code == 0
    assert_same_results(ref, p2, [j.id for j in st.jobs])
    # the job directories differ only in where they are
    assert s2 == summary


def test_rerun_of_a_complete_study_does_nothing(reference, workspace, monkeypatch):
    st, summary, ref, _ = reference
    monkeypatch.setattr(runner, "execute_job", lambda *a: pytest.fail("re-ran a job"))
    s, p, code = run_study(st, out=ref, workers=1)
    assert s == summary and p == ref and code == 0
    # the same study with other file contents is refused, not overwritten
    f = workspace / "trials" / "turn0.csv"
    f.write_text(f.read_text().replace("\n1", "\n2", 1))
    with pytest.raises(InputError, match="never overwritten"):
        run_study(_identify_study(workspace), out=ref, workers=1)


def test_default_run_directory_is_stable(workspace, monkeypatch):
    monkeypatch.chdir(workspace)
    st = study_from_dict({"ships": ["ships/tanker.yaml"], "trials": ["trials/turn0.csv"],
                          "options": FIT}, base=".", command="identify", name="fleet")
    s, p, code = run_study(st, workers=1)
    assert p.parent.name == "runs" and p.name.startswith("study-fleet-")
    s2, p2, _ = run_study(st, workers=1)
    assert p2 == p and s2 == s


def test_a_failing_job_is_recorded_and_the_study_goes_on(workspace):
    bad = workspace / "trials" / "turn9.csv"
    bad.write_text("time_s,x_m,y_m,heading_deg,rudder_deg,rpm\n0,0,0,0,0,80\n1,8,zero,0,0,80\n")
    (workspace / "ships" / "broken.yaml").write_text("name: broken\nmodel: nosuch\n")
    st = study_from_dict({"ships": ["ships/tanker.yaml", "ships/broken.yaml"],
                          "trials": ["trials/turn0.csv", "trials/turn9.csv"], "group": "each",
                          "options": FIT}, base=workspace, command="identify")
    summary, path, code = run_study(st, out=workspace / "run", workers=2)
    assert code == 1 and summary["status"] == "problems"
    by = {(r["ship"], r["trials"][0]): r for r in summary["jobs"]}
    ok = by[("ships/tanker.yaml", "trials/turn0.csv")]
    assert ok["status"] == "ok" and (path / ok["result"] / "ship.identified.yaml").is_file()
    badrow = by[("ships/tanker.yaml", "trials/turn9.csv")]
    assert badrow["status"] == "failed" and badrow["kind"] == "input"
    assert "turn9.csv" in badrow["reason"] and "row 3" in badrow["reason"]
    assert badrow["result"] is None and not (path / "jobs" / badrow["id"]).exists()
    for trial in ("trials/turn0.csv", "trials/turn9.csv"):
        r = by[("ships/broken.yaml", trial)]
        assert r["status"] == "failed" and "model" in r["reason"]
    assert summary["counts"] == {"failed": 3, "ok": 1}
    md = (path / "summary.md").read_text()
    assert "row 3" in md and "Jobs that failed" in md


def test_diverging_simulation_is_recorded(tmp_path):
    st = study_from_dict({"ships": [str(MODEL)],
                          "manoeuvres": [{"kind": "turning", "duration_s": 100},
                                         {"kind": "turning", "duration_s": 100, "dt_s": 10}]},
                         base=tmp_path, command="simulate")
    summary, path, code = run_study(st, out=tmp_path / "sim", workers=1)
    assert code == 1
    ok, bad = summary["jobs"]
    assert ok["status"] == "ok" and ok["metrics"]["measures"]["tactical_diameter_m"] > 0
    assert bad["status"] == "diverged" and "diverged at t =" in bad["reason"]
    assert (path / bad["result"] / "timeseries.csv").is_file()


class Boom(BaseException):
    """Stands for a SIGKILL: nothing after it runs (not even except Exception)."""


def test_interrupted_study_resumes_without_repeating_finished_jobs(reference, workspace,
                                                                  monkeypatch):
    st, summary, ref, _ = reference
    out = workspace / "run"
    real = runner._run_command
    calls = []

    def dying(job, o):
        calls.append(job.id)
        if len(calls) == 3:
            raise Boom()
        return real(job, o)

    monkeypatch.setattr(runner, "_run_command", dying)
    with pytest.raises(Boom):
        run_study(st, out=out, workers=1)
    assert not out.exists()
    work = runner.work_path(out)
    state = read_json(work / "state.json")
    done = [i for i, r in state["jobs"].items() if r["status"] == "done"]
    assert sorted(done) == sorted(calls[:2])
    # a changed input re-runs exactly the job that reads it
    f = workspace / "trials" / "turn1.csv"
    changed = next(j.id for j in st.jobs if j.trials[0] == str(f))
    assert changed in done
    text = f.read_text()
    f.write_text(text + "\n")                   # same data, other bytes
    calls.clear()
    monkeypatch.setattr(runner, "_run_command", lambda job, o: calls.append(job.id) or real(job, o))
    s, p, code = run_study(st, out=out, workers=1)
    assert code == 0 and p == out and not work.exists()
    assert sorted(calls) == sorted([changed] + [j.id for j in st.jobs if j.id not in done])
    man = read_json(out / "manifest.json")
    assert man["jobs_reused"] == 1 and man["jobs_run"] == 3
    assert_same_results(ref, out, [j.id for j in st.jobs])


def test_a_crash_at_any_write_leaves_state_readable_and_resumes(tmp_path, monkeypatch):
    """Fault injection at each atomic write: every state is readable, and the run finishes."""
    st = study_from_dict({"ships": [str(TANKER)],
                          "manoeuvres": [{"kind": "turning", "rudder_deg": r, "duration_s": 120,
                                          "dt_s": 2.0} for r in (10, 20, 30)]},
                         base=tmp_path, command="simulate")
    ref, _, _ = run_study(st, out=tmp_path / "ref", workers=1)
    out = tmp_path / "run"
    work = runner.work_path(out)
    real = runner.atomic_write_text
    for k in range(1, 30):
        n = [0]

        def flaky(path, text):
            n[0] += 1
            if n[0] == k:
                raise Boom()
            return real(path, text)

        monkeypatch.setattr(runner, "atomic_write_text", flaky)
        try:
            s, p, code = run_study(st, out=out, workers=1)
            break
        except Boom:
            assert not out.exists() or (out / "summary.json").is_file()
            state = runner.read_json(work / "state.json")     # None: not written yet
            assert state is None or state["format"] == runner.STATE_FORMAT
            for i, r in (state or {}).get("jobs", {}).items():
                if r["status"] == "done":
                    assert job_complete(work / "jobs" / i)
    else:
        pytest.fail("never finished")
    monkeypatch.setattr(runner, "atomic_write_text", real)
    assert s == ref and (out / "summary.json").read_bytes() == (tmp_path / "ref" / "summary.json").read_bytes()


def test_cli_study_json_equals_summary_and_exit_codes(workspace):
    f = write_study(workspace / "s.yaml", ships=["ships/tanker.yaml"],
                    trials=["trials/turn0.csv", "trials/turn1.csv"], group="each", options=FIT)
    out = workspace / "cli"
    p = run_cli("identify", "--config", f, "--workers", "1", "--out", out, "--json",
                "--max-iterations", "20")
    assert p.returncode == 0, p.stderr
    assert p.stderr.strip().splitlines()[-1] == str(out)
    assert json.loads(p.stdout) == read_json(out / "summary.json")
    job = read_json(out / "state.json")["job_specs"]
    assert all(j["options"]["max_iterations"] == 20 for j in job.values())   # flag overrides
    assert "[2/2]" in p.stderr
    # a failing job: exit 1, the rest done
    (workspace / "trials" / "turn1.csv").write_text("time_s\n")
    f = write_study(workspace / "sens.yaml", ships=["ships/tanker.yaml"],
                    trials=["trials/turn0.csv", "trials/turn1.csv"], group="each")
    p = run_cli("sensitivity", "--config", f, "--workers", "1", "--out", workspace / "sens")
    assert p.returncode == 1, p.stderr
    assert "failed" in p.stdout and "turn1.csv" in p.stdout


def test_simulate_study_through_the_cli(tmp_path):
    f = write_study(tmp_path / "s.yaml", ships=[str(TANKER)], options={"duration_s": 100.0},
                    manoeuvres=[{"kind": "turning", "rudder_deg": 20},
                                {"kind": "zigzag", "rudder_deg": 10, "zigzag_deg": 10}])
    p = run_cli("simulate", "--config", f, "--workers", "2", "--out", tmp_path / "o", "--dt", "2")
    assert p.returncode == 0, p.stderr
    s = read_json(tmp_path / "o" / "summary.json")
    assert [r["manoeuvre"]["kind"] for r in s["jobs"]] == ["turning", "zigzag"]
    sub = read_json(tmp_path / "o" / s["jobs"][1]["result"] / "summary.json")
    assert sub["manoeuvre"]["dt_s"] == 2.0 and sub["manoeuvre"]["duration_s"] == 100.0


def test_dask_missing_is_a_clear_input_error(workspace, monkeypatch):
    import sys
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(InputError, match=r"pip install 'shipman\[dask\]'"):
        runner.connect_scheduler("tcp://127.0.0.1:8786")
    with pytest.raises(InputError, match="tcp://HOST:PORT"):
        runner.connect_scheduler("127.0.0.1:8786")
    st = _identify_study(workspace)
    with pytest.raises(InputError, match="give one of them"):
        run_study(st, out=workspace / "x", workers=2, scheduler="tcp://127.0.0.1:8786")
    assert not os.path.exists(workspace / "x")


def test_a_job_that_now_fails_leaves_no_stale_result(workspace, monkeypatch):
    st = _identify_study(workspace, trials=("trials/turn0.csv", "trials/turn1.csv"))
    out = workspace / "run"
    monkeypatch.setattr(runner, "_finalise", lambda *a: (_ for _ in ()).throw(Boom()))
    with pytest.raises(Boom):
        run_study(st, out=out, workers=1)
    monkeypatch.undo()
    work = runner.work_path(out)
    assert len([d for d in (work / "jobs").iterdir() if not d.name.startswith(".")]) == 2
    (workspace / "trials" / "turn1.csv").write_text("time_s,x_m\n")
    summary, path, code = run_study(st, out=out, workers=1)
    assert code == 1 and summary["counts"] == {"failed": 1, "ok": 1}
    assert sorted(p.name for p in (path / "jobs").iterdir()) == [summary["jobs"][0]["id"]]


def test_seeded_noise_exports_are_deterministic_per_job(tmp_path):
    data = {"ships": [str(TANKER)], "seed": 3,
            "options": {"duration_s": 60.0, "dt_s": 2.0, "as_trial": True, "noise": "gps=1.0"},
            "manoeuvres": [{"kind": "turning", "rudder_deg": 10}, {"kind": "turning", "rudder_deg": 20}]}
    st = study_from_dict(data, base=tmp_path, command="simulate")
    a, pa, _ = run_study(st, out=tmp_path / "a", workers=2)
    b, pb, _ = run_study(study_from_dict(data, base=tmp_path, command="simulate"),
                         out=tmp_path / "b", workers=1)
    assert a == b
    ta = [(pa / r["result"] / "trial.csv").read_bytes() for r in a["jobs"]]
    tb = [(pb / r["result"] / "trial.csv").read_bytes() for r in b["jobs"]]
    assert ta == tb
    seeds = [read_json(pa / r["result"] / "summary.json")["trial_export"]["seed"] for r in a["jobs"]]
    assert len(set(seeds)) == 2
    c = study_from_dict({**data, "seed": 4}, base=tmp_path, command="simulate")
    assert [j.seed for j in c.jobs] != [j.seed for j in st.jobs]
