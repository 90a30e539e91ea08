"""Where a long run spends its time, and telling the user it is alive.

A :class:`Progress` is handed down through an identification or diagnosis.
It records, per named stage, wall and CPU seconds and how many batched
simulations (and member simulations) the engine ran, attributing time to the
innermost open stage (a fit's uncertainty step inside a candidate fit counts
as ``uncertainty``).  It optionally emits one line per event to a callback
(the command line prints them on stderr unless ``--quiet``).

The engine counts its simulations in :data:`COUNTER`; nothing else here
changes what a computation does.
"""

from __future__ import annotations

import time
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Callable


@dataclass
class SimulationCounter:
    """Simulations run by :func:`shipman.engine.simulate` in this process."""

    batched: int = 0        # calls (one batch advanced in lock-step)
    members: int = 0        # ship simulations inside them

    def add(self, batch: int) -> None:
        self.batched += 1
        self.members += int(batch)


#: the process-wide counter the engine increments
COUNTER = SimulationCounter()

#: the stages of an identification, in the order a run passes them
STAGES = ("trial preparation", "sensitivity", "coefficients-only fit", "per-trial fits",
          "screening", "candidate fits", "refinement", "uncertainty", "writing outputs")


def _now():
    return time.perf_counter(), time.process_time(), COUNTER.batched, COUNTER.members


class Progress:
    """Stage timings and progress lines (module docstring).

    Parameters
    ----------
    emit : callable, optional
        ``emit(line)`` for each progress line; ``None`` records silently.
    """

    def __init__(self, emit: Callable[[str], None] | None = None):
        from .io.rundir import utc_now
        self.emit = emit
        self.started_utc = utc_now()
        self.totals: dict[str, list[float]] = {}
        self._stack: list[str] = []
        self._mark = _now()
        self._t0 = self._mark[0]
        self._cpu0 = self._mark[1]
        self._paces: dict[str, tuple[int, float]] = {}     # label -> (iteration, elapsed)

    # --- recording -------------------------------------------------------------------
    def _charge(self) -> None:
        now = _now()
        if self._stack:
            row = self.totals.setdefault(self._stack[-1], [0.0, 0.0, 0, 0])
            for i in range(4):
                row[i] += now[i] - self._mark[i]
        self._mark = now

    @contextmanager
    def stage(self, name: str, detail: str = ""):
        """Attribute what runs inside to stage ``name`` (innermost wins)."""
        self._charge()
        self._stack.append(name)
        if detail:
            self.say(f"{name}: {detail}")
        try:
            yield self
        finally:
            self._charge()
            self._stack.pop()

    @property
    def current(self) -> str:
        return self._stack[-1] if self._stack else ""

    # --- lines for the user ------------------------------------------------------------
    def elapsed(self) -> float:
        return time.perf_counter() - self._t0

    def say(self, text: str, at: float | None = None) -> None:
        """A line stamped with the time elapsed (``at``, or now)."""
        if self.emit is not None:
            self.emit(f"[{self.elapsed() if at is None else at:6.1f} s] {text}")

    def iteration(self, i: int, limit: int | None, cost: float, what: str = "") -> None:
        """One optimiser step: ``i`` of at most ``limit``, objective ``cost``."""
        if self.emit is None:
            return
        of = f"/{limit}" if limit else ""
        label = what or self.current or "fit"
        now = self.elapsed()
        first = self._paces.get(label)
        if first is None or i <= first[0]:
            self._paces[label] = first = (i, now)
        left = ""
        if limit and i > first[0] and limit > i:
            # at the pace so far: a bound, since a fit usually converges before its limit
            pace = (now - first[1]) / (i - first[0])
            left = f" (at most ~{pace * (limit - i):.0f} s more at this pace)"
        self.say(f"{label}: iteration {i}{of}, objective {cost:.6g}{left}", at=now)

    # --- the account -------------------------------------------------------------------
    def records(self) -> list[dict]:
        """Per stage, in :data:`STAGES` order then first use: wall, CPU, simulations."""
        self._charge()
        names = [s for s in STAGES if s in self.totals] + \
                [s for s in self.totals if s not in STAGES]
        return [{"stage": s, "wall_s": self.totals[s][0], "cpu_s": self.totals[s][1],
                 "simulations": int(self.totals[s][2]),
                 "member_simulations": int(self.totals[s][3])} for s in names]

    def summary(self) -> dict:
        """JSON-ready: the whole run's wall and CPU time so far and the stages."""
        now = _now()
        return {"wall_s": now[0] - self._t0, "cpu_s": now[1] - self._cpu0,
                "stages": self.records()}


def as_progress(progress) -> Progress:
    """Accept a :class:`Progress`, ``None`` (silent) or a legacy ``f(i, cost)``."""
    if isinstance(progress, Progress):
        return progress
    if progress is None:
        return Progress()
    p = Progress()
    legacy = progress
    p.iteration = lambda i, limit, cost, what="": legacy(i, cost)   # type: ignore[method-assign]
    return p
