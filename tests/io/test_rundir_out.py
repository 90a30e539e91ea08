"""``--out`` rules (shipman.io.rundir.check_out_dir, docs/outputs.md): never inside a
finished run directory (but a run's own ``report/``), never below a file, never over
a result."""

import json

import pytest

from shipman.errors import InputError
from shipman.io.rundir import RunDir, check_out_dir, check_out_place, enclosing_run_dir, script_out_dir


@pytest.fixture
def run(tmp_path):
    """A finished run directory."""
    with RunDir(tmp_path / "run", command="simulate", argv=["shipman"]) as rd:
        rd.write_json("summary.json", {"ok": True})
    return tmp_path / "run"


@pytest.mark.parametrize("sub", ["sub", "a/b/c", "ship.yaml"])
def test_an_out_inside_a_run_directory_is_refused(run, sub):
    with pytest.raises(InputError, match=r"inside the run directory .*run; choose a path outside it"):
        check_out_dir(run / sub)
    with pytest.raises(InputError, match="inside the run directory"):
        check_out_dir(run / sub, file=True)
    with pytest.raises(InputError, match="inside the run directory"):
        with RunDir(run / sub, command="identify"):
            pass
    assert sorted(p.name for p in run.iterdir()) == ["manifest.json", "summary.json"]


def test_the_run_s_report_folder_is_the_one_exception(run):
    assert enclosing_run_dir(run / "report") == run
    with RunDir(run / "report", command="report", argv=["shipman"]) as rd:
        rd.write_text("report.md", "# r")
    assert (run / "report" / "report.md").is_file()
    # but only for a report, only there and not deeper
    with pytest.raises(InputError, match="inside the run directory"):
        check_out_dir(run / "report2", command="report")
    with pytest.raises(InputError, match="inside the run directory"):
        check_out_dir(run / "report", command="simulate")
    with pytest.raises(InputError, match="inside the run directory"):
        check_out_dir(run / "report" / "x", command="report")


def test_a_relative_out_names_the_run_as_given(run, monkeypatch):
    monkeypatch.chdir(run.parent)
    with pytest.raises(InputError) as e:
        check_out_dir("run/sub")
    assert str(e.value) == "--out run/sub is inside the run directory run; choose a path outside it"


def test_a_directory_without_manifest_or_a_study_work_area_is_no_run(tmp_path):
    (tmp_path / "plain").mkdir()
    assert check_out_dir(tmp_path / "plain" / "x") == tmp_path / "plain" / "x"
    # a study's jobs are written inside its hidden work area, manifest or not
    work = tmp_path / ".s.study"
    (work / "jobs").mkdir(parents=True)
    (work / "manifest.json").write_text(json.dumps({"shipman_version": "0"}))
    assert enclosing_run_dir(work / "jobs" / "j1") is None
    check_out_dir(work / "jobs" / "j1")


def test_an_out_below_a_file_names_the_file(tmp_path):
    f = tmp_path / "afile.txt"
    f.write_text("x")
    with pytest.raises(InputError) as e:
        check_out_place(f / "sub")
    assert str(e.value) == f"--out {f / 'sub'}: {f} is a file, not a directory; choose another path"
    assert f.read_text() == "x"


def test_an_existing_out_is_never_overwritten(tmp_path):
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "a").write_text("x")
    with pytest.raises(InputError, match="not empty"):
        check_out_dir(tmp_path / "full")
    (tmp_path / "ship.yaml").write_text("x")
    with pytest.raises(InputError, match="exists; it is never overwritten"):
        check_out_dir(tmp_path / "ship.yaml", file=True)
    (tmp_path / "empty").mkdir()
    check_out_dir(tmp_path / "empty")


def test_a_study_scripts_output_is_new_each_run_and_never_an_existing_result(tmp_path, capsys):
    a = script_out_dir(None, "study", tmp_path)
    assert a.parent == tmp_path and a.name.startswith("study-") and not a.exists()
    a.mkdir()
    (a / "summary.md").write_text("done")
    assert script_out_dir(None, "study", tmp_path) != a
    with pytest.raises(SystemExit) as e:
        script_out_dir(a, "study", tmp_path)
    err = capsys.readouterr().err
    assert e.value.code == 2 and len(err.splitlines()) == 1 and "not empty" in err
    (tmp_path / "b-wind").mkdir()
    (tmp_path / "b-wind" / "x").write_text("")
    with pytest.raises(SystemExit):          # a directory written beside it is checked too
        script_out_dir(tmp_path / "b", "study", tmp_path, "-wind")


def test_another_tools_manifest_does_not_make_a_run_directory(tmp_path):
    """A web project's or a browser extension's manifest.json at the top of a repository
    must not stop every --out below it."""
    (tmp_path / "manifest.json").write_text('{"name": "my-extension", "version": "1.0"}')
    assert check_out_dir(tmp_path / "results" / "run1") == tmp_path / "results" / "run1"
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / "manifest.json").write_text('{"command": "simulate", "shipman_version": "0"}')
    with pytest.raises(InputError, match="inside the run directory"):
        check_out_dir(tmp_path / "run" / "sub")
