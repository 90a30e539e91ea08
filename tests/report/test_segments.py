"""A segmented identification is one trial in windows, in the report too."""

from __future__ import annotations

from pathlib import Path

import pytest

from shipman.identification import identify_to_run
from shipman.report.load import fit_frames, load_run, trial_records, window_logs
from shipman.report.sections.diagnosis import mismatch_spans

ROOT = Path(__file__).resolve().parents[2]
TANKER = ROOT / "ships" / "esso_190k.yaml"
LOG = ROOT / "trials" / "concealed" / "current_turning.csv"


@pytest.fixture(scope="module")
def segmented(tmp_path_factory):
    out = tmp_path_factory.mktemp("seg") / "run"
    summary, path = identify_to_run(ROOT / "ships" / "kvlcc2.yaml", [LOG], params="Nr",
                                    max_iterations=2, out=out, per_trial=False,
                                    segment_s=400.0)
    return summary, load_run(path)


def test_windows_of_one_log_are_one_frame_in_log_time(segmented):
    summary, run = segmented
    windows = window_logs(run)
    assert len(windows) == summary["segments"]["windows"] >= 3
    assert set(windows.values()) == {"current_turning"}
    frames = fit_frames(run)
    assert list(frames) == ["current_turning"]
    fr = frames["current_turning"]
    t = fr["time_s"].dropna().to_numpy()
    assert (t[1:] >= t[:-1]).all() and t[0] == 0.0 and t[-1] > 1000  # log time (windows share an edge)
    assert fr["time_s"].isna().sum() == len(windows) - 1  # a break between windows
    assert list(trial_records(run)) == ["current_turning"]


def test_mismatch_windows_are_in_log_time_on_the_log(segmented):
    summary, run = segmented
    mism = summary["diagnosis"]["mismatch"] + summary["diagnosis"]["remaining"]
    assert mism, "the coefficients alone leave the current unexplained"
    starts = {w["trial"]: float(w["trial"].rsplit("@", 1)[1][:-1]) for w in mism}
    for w in mism:      # inside its own window of the log, not at 0-400 s of every window
        assert starts[w["trial"]] <= w["start_s"] <= w["end_s"] <= starts[w["trial"]] + 400.0 + 1
    spans = mismatch_spans(summary["diagnosis"], window_logs(run))
    assert list(spans) == ["current_turning"]
