"""Scheduled re-fits (--since): only new or changed trials, warm start, compare, exit 1 to alert."""

import json
import shutil

import pytest

from _study_util import FIT, TANKER, make_trial, read_json, run_cli, write_study
from shipman.errors import InputError
from shipman.study.config import load_study
from shipman.study.refit import compare_fits
from shipman.study.runner import run_study

LENIENT = {"rmsd_increase": 0.5, "coefficient_sigma": 20.0}


def _study(ws, trials, refit=None):
    f = write_study(ws / "fleet.yaml", ships=["ships/tanker.yaml"], trials=trials, options=FIT,
                    **({"refit": refit} if refit else {}))
    return load_study(f, command="identify")


@pytest.fixture
def first(workspace):
    st = _study(workspace, ["trials/turn0.csv", "trials/turn1.csv"], LENIENT)
    summary, path, code = run_study(st, out=workspace / "m1", workers=1)
    assert code == 0
    return summary, path


def test_nothing_new_carries_the_previous_fit_over(first, workspace):
    prev_summary, prev = first
    st = _study(workspace, ["trials/turn0.csv", "trials/turn1.csv"], LENIENT)
    summary, path, code = run_study(st, out=workspace / "m2", workers=1, since=prev)
    assert code == 0
    (row,) = summary["jobs"]
    assert row["status"] == "unchanged" and row["refit"]["mode"] == "unchanged"
    assert summary["refit"]["unchanged"] == [row["id"]] and summary["refit"]["alerts"] == []
    pid = prev_summary["jobs"][0]["id"]
    assert row["id"] == pid
    assert ((path / row["result"] / "ship.identified.yaml").read_bytes()
            == (prev / "jobs" / pid / "ship.identified.yaml").read_bytes())
    assert row["metrics"]["coefficients"] == prev_summary["jobs"][0]["metrics"]["coefficients"]
    # a renamed trial is the same trial (content hash)
    shutil.move(workspace / "trials" / "turn1.csv", workspace / "trials" / "renamed.csv")
    st = _study(workspace, ["trials/turn0.csv", "trials/renamed.csv"], LENIENT)
    summary, _, code = run_study(st, out=workspace / "m3", workers=1, since=path / "state.json")
    assert code == 0 and summary["jobs"][0]["status"] == "unchanged"


def test_new_trial_fits_only_it_from_the_previous_coefficients(first, workspace):
    prev_summary, prev = first
    st = _study(workspace, ["trials/"], LENIENT)        # turn0..3: two are new
    summary, path, code = run_study(st, out=workspace / "m2", workers=1, since=prev)
    (row,) = summary["jobs"]
    assert code == 0, summary["refit"]
    assert row["status"] == "ok" and row["trials"] == ["trials/turn2.csv", "trials/turn3.csv"]
    assert row["refit"]["new_trials"] == ["trials/turn2.csv", "trials/turn3.csv"]
    sub = read_json(path / row["result"] / "summary.json")
    assert [t["file"] for t in sub["trials"]] == [str(workspace / "trials" / "turn2.csv"),
                                                   str(workspace / "trials" / "turn3.csv")]
    prev_c = prev_summary["jobs"][0]["metrics"]["coefficients"]
    for n, c in sub["fit"]["coefficients"].items():
        assert c["initial"] == pytest.approx(prev_c[n]["identified"], rel=1e-12)
    cmp = row["refit"]
    assert set(cmp["coefficients"]) == {"Yuv", "Nuv"}
    for n, c in cmp["coefficients"].items():
        assert c["previous"] == prev_c[n]["identified"]
        assert c["shift_sigma"] is not None and not c["moved"]
    assert set(cmp["rmsd"]) == {"position_m", "heading_deg"}
    # an edited trial counts as new
    f = workspace / "trials" / "turn0.csv"
    lines = f.read_text().splitlines(keepends=True)
    f.write_text("".join(lines[:-5]))                      # the last 10 s cut off
    summary, _, _ = run_study(_study(workspace, ["trials/"], LENIENT), out=workspace / "m3",
                              workers=1, since=path)
    assert summary["jobs"][0]["trials"] == ["trials/turn0.csv"]


def test_changed_ship_alerts_with_exit_1(first, workspace):
    _, prev = first
    make_trial(workspace / "trials" / "fouled.csv", rudder=25, seed=9,
               changes={"Yuv": -1.205 * 1.2, "Nuv": -0.451 * 1.2})
    st = _study(workspace, ["trials/turn0.csv", "trials/turn1.csv", "trials/fouled.csv"],
                {"coefficient_sigma": 3.0})
    summary, path, code = run_study(st, out=workspace / "m2", workers=1, since=prev)
    assert code == 1 and summary["status"] == "alert"
    (alert,) = summary["refit"]["alerts"]
    assert any("moved" in r for r in alert["reasons"])
    row = summary["jobs"][0]
    assert row["trials"] == ["trials/fouled.csv"]
    assert row["refit"]["coefficients"]["Yuv"]["moved"]
    md = (path / "summary.md").read_text()
    assert "**Alerts:**" in md and "moved" in md


def test_cli_refit_from_a_plain_identify_run(workspace):
    t = workspace / "trials"
    r = run_cli("identify", TANKER, t / "turn0.csv", "--params", "Yuv,Nuv", "--no-diagnose",
                "--no-per-trial", "--out", workspace / "r1", "--quiet")
    assert r.returncode == 0, r.stderr
    make_trial(t / "fouled.csv", rudder=25, seed=9, changes={"Yuv": -1.205 * 1.2})
    p = run_cli("identify", TANKER, t / "turn0.csv", t / "fouled.csv", "--params", "Yuv,Nuv",
                "--no-diagnose", "--no-per-trial", "--since", workspace / "r1",
                "--out", workspace / "r2", "--json", "--quiet")
    assert p.returncode == 1, p.stderr
    s = json.loads(p.stdout)
    assert s["jobs"][0]["trials"] == [str(t / "fouled.csv")]
    assert s["refit"]["alerts"] and p.stderr.strip().splitlines()[-1] == str(workspace / "r2")
    # the re-fit study is itself a valid --since (no new trial: exit 0)
    p = run_cli("identify", TANKER, t / "turn0.csv", t / "fouled.csv", "--params", "Yuv,Nuv",
                "--no-diagnose", "--no-per-trial", "--since", workspace / "r2",
                "--out", workspace / "r3", "--quiet")
    assert p.returncode == 0, p.stderr
    assert "unchanged" in p.stdout


def test_refit_from_an_identify_run_of_another_ship_is_refused(workspace):
    """A plain identify run is matched by being the only one, not by path: the ship file
    may have moved (a copy is re-fitted), but another ship is not silently fitted from it."""
    t = workspace / "trials"
    r = run_cli("identify", TANKER, t / "turn0.csv", "--params", "Yuv,Nuv", "--no-diagnose",
                "--no-per-trial", "--out", workspace / "r1", "--quiet")
    assert r.returncode == 0, r.stderr
    moved = workspace / "ships" / "tanker.yaml"          # the same ship, another path
    p = run_cli("identify", moved, t / "turn0.csv", "--params", "Yuv,Nuv", "--no-diagnose",
                "--no-per-trial", "--since", workspace / "r1", "--out", workspace / "r2", "--quiet")
    assert p.returncode == 0, p.stderr
    assert "unchanged" in p.stdout
    other = TANKER.parent / "kvlcc2.yaml"         # (params: the previous fit's, as a re-fit's)
    p = run_cli("identify", other, t / "turn0.csv", "--no-diagnose",
                "--no-per-trial", "--since", workspace / "r1", "--out", workspace / "r3", "--quiet")
    assert p.returncode == 2, p.stderr
    assert "another ship" in p.stderr and "kvlcc2.yaml" in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and not (workspace / "r3").exists()


def test_bad_since_is_refused(workspace, first):
    _, prev = first
    for since, needle in ((workspace / "nowhere", "not found"),
                          (workspace / "trials", "neither a study"),
                          (workspace / "trials" / "turn0.csv", "not a study state file")):
        with pytest.raises(InputError, match=needle):
            run_study(_study(workspace, ["trials/"]), out=workspace / "x", since=since)
    each = write_study(workspace / "each.yaml", ships=["ships/tanker.yaml"], trials=["trials/"],
                       group="each", options=FIT)
    with pytest.raises(InputError, match="group: joint"):
        run_study(load_study(each, command="identify"), out=workspace / "x", since=prev)
    p = run_cli("sensitivity", "--config", each, "--since", prev)    # identify only
    assert p.returncode == 2 and "No such option" in p.stderr


def _fit(rp, rh, coefs):
    return {"rmsd": {"final": {"position_m": rp, "heading_deg": rh, "speed_mps": 0.01},
                     "initial": {"position_m": 9.0, "heading_deg": 9.0}},
            "fit": {"coefficients": {n: {"identified": v, "std": s} for n, (v, s) in coefs.items()}}}


def test_compare_thresholds():
    th = {"rmsd_increase": 0.2, "coefficient_sigma": 3.0, "channels": ["position_m", "heading_deg"]}
    prev = _fit(1.0, 0.1, {"a": (1.0, 0.03), "b": (2.0, 0.0)})
    ok = compare_fits(prev, _fit(1.19, 0.1, {"a": (1.1, 0.04), "b": (2.0, 0.0)}), th)
    assert not ok["alert"] and ok["coefficients"]["a"]["shift_sigma"] == pytest.approx(2.0)
    assert ok["rmsd"]["position_m"]["ratio"] == pytest.approx(1.19)
    bad = compare_fits(prev, _fit(1.21, 0.1, {"a": (1.16, 0.04), "b": (2.1, 0.0)}), th)
    assert bad["alert"] and bad["rmsd"]["position_m"]["worse"]
    assert bad["coefficients"]["a"]["moved"] and bad["coefficients"]["b"]["moved"]
    assert bad["coefficients"]["b"]["shift_sigma"] is None      # no standard errors at all
    assert len(bad["reasons"]) == 3
    loose = compare_fits(prev, _fit(1.21, 0.1, {"a": (1.16, 0.04)}),
                         {**th, "rmsd_increase": 0.5, "coefficient_sigma": 4.0})
    assert not loose["alert"]
