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
                        "--max-iterations", "2", "--out", str(run), "--quiet"],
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
