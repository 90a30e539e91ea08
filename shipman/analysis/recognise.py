"""Recognising the manoeuvre in a trial log from its rudder and rpm records.

Classification rules (documented so that a trial engineer can predict them):

- ``stopping``: the propeller goes from ahead to astern (rpm changes sign and
  stays astern for the rest of the log, at least 20 % of it);
- ``zigzag``: the large rudder (>= 60 % of the largest) alternates sides at
  least twice, between at least three plateaus of one magnitude (within 10 %:
  random steering is ``other``);
- ``pullout``: the rudder is held at a plateau, then returned to near zero and
  held there for at least a quarter of the log;
- ``turning``: the log's final rudder (away from zero) is held for at least
  30 % of the log and the heading changes by at least 90 degrees from the
  start of that plateau;
- otherwise ``other``.

The *execute* is the start of the first rudder movement away from its initial
value (the last sample still within tolerance of it), or the start of the
astern order for a stopping test.
"""

from __future__ import annotations

import math

import numpy as np

from . import measures as M


def _tolerance(delta):
    head = delta[: max(5, delta.size // 50)]
    noise = float(np.std(np.diff(head))) / math.sqrt(2) if head.size > 2 else 0.0
    return max(math.radians(1.0), 5 * noise)


def _noise(a):
    head = a[: max(5, a.size // 50)]
    return float(np.std(np.diff(head))) / math.sqrt(2) if head.size > 2 else 0.0


def execute_index(delta, tol=None) -> int | None:
    """Index of the last sample before the rudder leaves its initial value."""
    tol = _tolerance(delta) if tol is None else tol
    ref = float(np.median(delta[: max(3, min(10, delta.size // 20))]))
    moved = np.flatnonzero(np.abs(delta - ref) > tol)
    if not moved.size:
        return None
    return max(int(moved[0]) - 1, 0)


def recognise(trial) -> dict:
    """Kind of manoeuvre, execute time and its main parameters."""
    t, d, n, psi = trial.time, trial.delta, trial.n, trial.psi
    N = t.size
    out = {"kind": "other", "t_execute_s": float(t[0])}
    # stopping: ahead -> astern
    nmax = float(np.nanmax(np.abs(n))) if N else 0.0
    if nmax > 0 and n[0] > 0.05 * nmax:
        astern = n < -0.05 * nmax
        if astern.any():
            k = int(np.flatnonzero(astern)[0])
            if astern[k:].mean() > 0.9 and (N - k) > 0.2 * N:
                # execute: the last sample still at the approach propeller speed
                dropped = np.flatnonzero(n[:k] < n[0] - max(0.02 * abs(n[0]), 3 * _noise(n)))
                k0 = max(int(dropped[0]) - 1, 0) if dropped.size else 0
                out.update(kind="stopping", t_execute_s=float(t[k0]),
                           astern_rpm=float(np.median(n[k:][-max(1, (N - k) // 3):]) * 60))
                return out
    k = execute_index(d)
    if k is None:
        return out
    tol = _tolerance(d)
    dmax = float(np.nanmax(np.abs(d)))
    # zigzag: large rudder (>= 60 % of the largest) alternating sides at least twice
    big = np.abs(d) > max(tol, 0.6 * dmax)
    signs = np.sign(d[big])
    reversals = int(np.sum(signs[1:] != signs[:-1])) if signs.size else 0
    # plateaus of a zigzag have one magnitude; random steering does not
    runs = [(a, b) for side in (d > 0, d < 0) for a, b in _runs(big & side) if b - a >= 3]
    levels = np.array([np.median(np.abs(d[a:b])) for a, b in runs]) if runs else np.zeros(0)
    regular = levels.size >= 3 and float(np.std(levels)) <= 0.1 * float(np.mean(levels))
    if reversals >= 2 and regular:
        first_big = int(np.flatnonzero(big)[0])
        k = _movement_start(d, first_big, tol)
        te = float(t[k])
        z = M.zigzag_measures(t, psi, d, t_execute=te)
        amp = float(np.degrees(np.nanmedian(np.abs(d[big]))))
        out.update(kind="zigzag", t_execute_s=te, rudder_deg=round(amp, 1) * float(signs[0]),
                   zigzag_deg=z.get("switching_heading_deg"))
        return out
    # turning: the log ends on a rudder plateau away from zero, held >= 30 % of the log
    final = float(np.median(d[-max(3, N // 10):]))
    on = np.abs(d - final) <= max(tol, 0.05 * abs(final))
    plateau = max(_runs(on), key=lambda ab: ab[1] - ab[0], default=None)
    if abs(final) > math.radians(5) and plateau is not None:
        j, jend = plateau
        if (t[jend - 1] - t[j]) >= 0.3 * (t[-1] - t[0]):
            k = _movement_start(d, j, tol)
            if abs(float(psi[-1] - psi[k])) >= math.radians(90):
                out.update(kind="turning", t_execute_s=float(t[k]),
                           rudder_deg=float(np.degrees(final)))
                return out
    # pull-out: a plateau, then back to near zero for at least a quarter of the log
    held = np.abs(d) > max(tol, 0.6 * dmax)
    tail = d[-max(3, N // 4):]
    if held.any() and np.all(np.abs(tail) < max(tol, 0.15 * dmax)):
        first = int(np.flatnonzero(held)[0])
        rel = int(np.flatnonzero(held)[-1]) + 1
        k = _movement_start(d, first, tol)
        out.update(kind="pullout", t_execute_s=float(t[k]),
                   rudder_deg=float(np.degrees(np.median(d[held]))),
                   t_release_s=float(t[min(rel, N - 1)]))
        return out
    out["t_execute_s"] = float(t[k])
    return out


def _runs(mask):
    idx = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(int), [0]])))
    return list(zip(idx[::2], idx[1::2]))


def _movement_start(d, j, tol):
    """Walk back from index ``j`` to where the rudder began moving towards it."""
    k = j
    target = d[j]
    direction = np.sign(target - d[max(j - 1, 0)]) or np.sign(target)
    while k > 0 and np.sign(d[k] - d[k - 1]) in (direction, 0) and abs(d[k - 1] - target) > tol \
            and abs(d[k] - d[k - 1]) > 0:
        k -= 1
    return k


def from_execute(trial):
    """The log from a few seconds before its manoeuvre's execute (at least 2 s, or
    5 sampling intervals), the approach dropped: runs that start from rest reach
    the execute still accelerating, and an open-loop replay of a course-unstable
    ship's approach diverges for reasons unrelated to the manoeuvre."""
    te = recognise(trial)["t_execute_s"]
    lead = max(5 * float(np.median(np.diff(trial.time))), 2.0)
    return trial.slice(max(trial.time[0], te - lead), None)


def measured_measures(trial, recognised: dict | None = None) -> dict:
    """Measures of the manoeuvre computed from the recording itself."""
    rec = recognised or recognise(trial)
    t, x, y, psi = trial.time, trial.x, trial.y, trial.psi
    te = rec["t_execute_s"]
    ch = trial.channels
    u, v, r = ch.get("u"), ch.get("v"), ch.get("r")
    kind = rec["kind"]
    if kind == "turning":
        return M.turning_measures(t, x, y, psi, u=u, v=v, r=r, t_execute=te)
    if kind == "zigzag":
        return M.zigzag_measures(t, psi, trial.delta, t_execute=te)
    if kind == "pullout":
        rr = r if r is not None else np.gradient(psi, t)
        return M.pullout_measures(t, psi, rr, t_release=rec["t_release_s"])
    if kind == "stopping":
        uu = u if u is not None else None
        if uu is None:
            return {}
        return M.stopping_measures(t, x, y, psi, uu, v=v, t_execute=te, dead_speed_mps=0.05)
    return {}
