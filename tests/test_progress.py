"""Progress lines: the stage, the iteration out of its limit, and the time it may still take."""

from __future__ import annotations

from shipman.progress import Progress


def test_iteration_lines_bound_the_time_left_at_the_pace_so_far(monkeypatch):
    lines, clock = [], iter([0.0, 2.0, 4.0, 6.0])
    p = Progress(lines.append)
    monkeypatch.setattr(p, "elapsed", lambda: next(clock))
    with p.stage("refinement"):
        p.iteration(1, 10, 100.0)       # the first line: no pace yet
        p.iteration(2, 10, 90.0)        # 2 s per iteration, 8 to go
        p.iteration(3, 10, 80.0)
        p.iteration(10, 10, 70.0)       # at its limit: nothing left to bound
    it = [ln for ln in lines if "iteration" in ln]
    assert "at most" not in it[0] and "iteration 1/10" in it[0]
    assert it[1].endswith("objective 90 (at most ~16 s more at this pace)")
    assert it[2].endswith("(at most ~14 s more at this pace)")
    assert "at most" not in it[3]
    assert all("refinement" in ln for ln in it)


def test_a_new_fit_under_the_same_label_starts_its_own_pace(monkeypatch):
    lines, clock = [], iter([0.0, 10.0, 20.0, 20.5])
    p = Progress(lines.append)
    monkeypatch.setattr(p, "elapsed", lambda: next(clock))
    p.iteration(1, 5, 1.0, "fit")
    p.iteration(2, 5, 1.0, "fit")       # 10 s per iteration
    p.iteration(1, 5, 1.0, "fit")       # a new fit restarts the count
    p.iteration(2, 5, 1.0, "fit")       # 0.5 s per iteration now
    assert lines[1].endswith("(at most ~30 s more at this pace)")
    assert lines[3].endswith("(at most ~2 s more at this pace)")
