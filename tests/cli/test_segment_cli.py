"""``shipman identify --segment`` then ``shipman report``: one log, one trial."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_a_segmented_log_is_one_trial_on_the_terminal_and_in_the_report(tmp_path):
    run = tmp_path / "run"
    p = subprocess.run([sys.executable, "-m", "shipman", "identify", "ships/kvlcc2.yaml",
                        "trials/concealed/current_turning.csv", "--params", "Nr", "--segment", "400",
                        "--max-iterations", "2", "--no-diagnose", "--out", str(run), "--quiet"],
                       cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert p.returncode in (0, 1), p.stderr
    head = p.stdout.splitlines()[0]
    assert "from 1 log(s) in 4 windows of 400 s" in head, head
    s = json.loads((run / "summary.json").read_text())
    assert s["per_trial_fits"] == []                      # no fit of each window alone
    assert set(s["segments"]["window_of"].values()) == {"current_turning"}
    r = subprocess.run([sys.executable, "-m", "shipman", "report", str(run)], cwd=ROOT,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    figures = sorted(p.name for p in (run / "report" / "figures").iterdir())
    assert [f for f in figures if f.endswith("-fit.png")] == ["01-identify-current-turning-fit.png"]


def test_a_replay_in_windows_restarts_each_from_its_own_start(tmp_path):
    """``simulate --trial LOG --segment S``: the prediction error over an S-second
    horizon, each window from the state estimated at its start; one log in the report."""
    whole, seg = tmp_path / "whole", tmp_path / "seg"
    base = [sys.executable, "-m", "shipman", "simulate", "ships/kvlcc2.yaml", "--trial",
            "trials/concealed/current_turning.csv"]
    for out, extra in ((whole, ["--initial", "estimate"]), (seg, ["--segment", "300"])):
        p = subprocess.run(base + extra + ["--out", str(out)], cwd=ROOT, capture_output=True,
                           text=True, timeout=600)
        assert p.returncode in (0, 1), p.stderr
    assert "in 5 windows of 300 s" in p.stdout.splitlines()[0]
    s = json.loads((seg / "summary.json").read_text())
    w = json.loads((whole / "summary.json").read_text())
    assert s["segments"]["windows"] == len(s["segments"]["each"]) == 5
    # the unlogged current drifts the open-loop replay far; restarted windows stay closer
    assert s["rmsd"]["position_m"] < 0.5 * w["rmsd"]["position_m"]
    fit = (seg / "fit.csv").read_text().splitlines()
    assert fit[0].startswith("trial,time_s") and fit[1].startswith("current_turning@0s,")
    # the first window starts where the whole log does, from the same estimate
    assert s["segments"]["each"][0]["rmsd"]["position_m"] < w["rmsd"]["position_m"]
    r = subprocess.run([sys.executable, "-m", "shipman", "report", str(seg)], cwd=ROOT,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    figures = [p.name for p in (seg / "report" / "figures").iterdir() if p.name.endswith("-fit.png")]
    assert figures == ["01-replay-current-turning-fit.png"]


@pytest.mark.parametrize("command", ["identify", "simulate"])
def test_segment_zero_is_refused_on_the_command_line(tmp_path, command):
    """The flag keeps its own check (kind positive); the library refuses 0 by the same rule."""
    log = "trials/concealed/current_turning.csv"
    args = ["--trial", log] if command == "simulate" else [log]
    p = subprocess.run([sys.executable, "-m", "shipman", command, "ships/kvlcc2.yaml", *args,
                        "--segment", "0", "--out", str(tmp_path / "run")], cwd=ROOT,
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert p.stderr.strip() == "shipman: error: --segment: must be > 0, got 0.0"
    assert not (tmp_path / "run").exists()
