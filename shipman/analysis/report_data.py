"""What a job records in ``summary.json`` so that its report only has to read.

``shipman report`` draws and tabulates; it does not estimate.  Whatever a
report needs beyond a run's tables is computed here, by the job, when it runs,
with the same analysis code the job itself uses:

``ship``           ``Lpp_m`` and ``B_m`` [m] (hull outlines, measures in ship lengths)
``marks``          simulate runs: where the figures mark the manoeuvre
                   (:func:`simulate_marks`)
``noise_sigma``    replay runs (``trial.noise_sigma``): the log's noise estimated as
                   identify weights it (:func:`log_noise`); identify runs already
                   record the sigmas they used (``fit.noise_sigma``)
``position_jumps`` / ``heading_jumps``
                   the trial reader's GNSS and heading glitches
                   (:mod:`shipman.io.trial.checks`), with their times
``manoeuvre``      identify runs, per trial: the recognised manoeuvre and its
                   execute (:func:`shipman.analysis.recognise.recognise`)
``turn``           identify runs, per trial that turns far enough: the successive
                   turn centres, the MSC/Circ.1053 §3.4.2.5 current estimate from
                   the turn and, when the diagnosis found a current, the centres of
                   the track with that current's drift removed (:func:`turn_record`)

The ``add_*_record`` functions add these blocks to a summary dict where the
job assembles it (one call each).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from ..io.jsonfile import jsonable
from ..replay import measured_speed
from .current_estimate import drift_removed, estimate_current_from_turn, turn_centres
from ..initial_state import SIGMA_FLOOR
from ..io.trial.checks import noise_sigma
from .recognise import recognise

__all__ = ["ship_record", "log_noise", "glitches", "turn_record", "simulate_marks",
           "current_effect", "add_simulate_record", "add_replay_record", "add_identify_record"]


def ship_record(ship) -> dict:
    """``{"Lpp_m", "B_m"}`` [m] of a :class:`~shipman.io.ship.Ship`."""
    return {"Lpp_m": float(ship.L), "B_m": float(ship.particulars["B_m"])}


def log_noise(trial) -> dict:
    """Noise sigmas of a log as identify's weighting estimates them
    (:func:`shipman.analysis.problem.noise_sigma` of the second differences,
    floored by :data:`shipman.analysis.problem.SIGMA_FLOOR`): ``position_m``
    [m], ``heading_deg`` [deg] and, when speed is logged, ``speed_mps`` [m/s]."""
    pos = float(np.nanmedian([noise_sigma(trial.x), noise_sigma(trial.y)]))
    out = {"position_m": max(pos, SIGMA_FLOOR["position"]),
           "heading_deg": math.degrees(max(noise_sigma(trial.psi), SIGMA_FLOOR["heading"]))}
    if "sog" in trial.channels or ("u" in trial.channels and "v" in trial.channels):
        out["speed_mps"] = max(noise_sigma(measured_speed(trial)), SIGMA_FLOOR["speed"])
    return jsonable(out)


def glitches(trial) -> dict:
    """The reader's position jumps (``t_s``, ``row``, ``x_m``, ``y_m`` of the fix
    after the jump, ``step_m``, ``implied_speed_mps``) and heading jumps (``t_s``,
    ``row``, ``step_deg``) of a trial log."""
    t = np.asarray(trial.time, float)
    jumps = []
    for j in trial.meta.get("position_jumps") or []:
        k = int(np.clip(np.searchsorted(t, j["t_s"]), 0, t.size - 1))
        jumps.append({**j, "x_m": float(trial.x[k]), "y_m": float(trial.y[k])})
    return jsonable({"position_jumps": jumps,
                     "heading_jumps": list(trial.meta.get("heading_jumps") or [])})


def current_effect(diagnosis: dict | None) -> dict | None:
    """``{"speed_mps", "set_deg"}`` of the current a diagnosis block modelled, or None."""
    for eff in (diagnosis or {}).get("effects") or []:
        p = eff.get("parameters") or {}
        if eff.get("name") == "current" and p.get("speed_mps") is not None \
                and p.get("set_deg") is not None:
            return {"speed_mps": float(p["speed_mps"]), "set_deg": float(p["set_deg"])}
    return None


def turn_record(t, x, y, psi, t_execute: float | None = None, current: dict | None = None):
    """Successive turn centres of a track, or None if it turns too little for two.

    ``t`` [s], ``x``, ``y`` [m], ``psi`` [rad]; ``current`` ``{"speed_mps",
    "set_deg"}`` (set = towards) adds the centres of the track through the
    water.  Returns ``{"t_execute_s", "centres", "msc_estimate",
    "through_water_centres"}``: ``centres`` from :func:`turn_centres`,
    ``msc_estimate`` the :class:`~shipman.analysis.current_estimate.CurrentEstimate`
    (as a dict) of a turn of at least 540 deg, else ``{"unavailable": reason}``.
    """
    centres = turn_centres(t, x, y, psi, t_execute=t_execute)
    if len(centres) < 2:
        return None
    try:
        msc = estimate_current_from_turn(t, x, y, psi, t_execute=t_execute).to_dict()
    except InputError as err:
        msc = {"unavailable": str(err)}
    out = {"t_execute_s": t_execute, "centres": centres, "msc_estimate": msc}
    if current is not None:
        t_ = np.asarray(t, float)
        xw, yw = drift_removed(t_, x, y, current["speed_mps"], current["set_deg"])
        out["current"] = dict(current)
        out["through_water_centres"] = turn_centres(t_, xw, yw, psi, t_execute=t_execute)
    return jsonable(out)


# ----------------------------------------------------------------------------- simulate marks

def _first_time_at(t, d, level):
    """Time [s] at which ``d`` first reaches ``level`` (linear between samples), or None."""
    reached = np.maximum.accumulate(d) >= level
    if not reached.any():
        return None
    i = int(np.argmax(reached))
    if i == 0:
        return float(t[0])
    return float(np.interp(level, [d[i - 1], d[i]], [t[i - 1], t[i]]))


def _point(t, x, y, tq) -> dict:
    return {"t_s": float(tq), "x_m": float(np.interp(tq, t, x)), "y_m": float(np.interp(tq, t, y))}


def _turn_marks(t, x, y, psi, t_execute, measures, kind) -> dict:
    """Execute, the first 90 and 180 deg of heading change (turning) or the stop
    (stopping: dead in water, else the end of the record)."""
    p = np.unwrap(psi)
    psi0 = float(np.interp(t_execute, t, p))
    out = {"execute": {**_point(t, x, y, t_execute), "heading_deg": math.degrees(psi0)}}
    after = t >= t_execute
    dpsi = np.degrees(p[after] - psi0)
    if kind == "turning" and dpsi.size:
        sign = 1.0 if dpsi[np.argmax(np.abs(dpsi))] >= 0 else -1.0
        out["turn_sign"] = sign
        for level in (90, 180):
            tc = _first_time_at(t[after], sign * dpsi, level)
            out[f"heading_change_{level}"] = None if tc is None else _point(t, x, y, tc)
    if kind == "stopping":
        t_dead = measures.get("time_to_dead_in_water_s")
        ok = t_dead is not None and math.isfinite(t_dead)
        tend = t_execute + t_dead if ok else float(t[-1])
        out["stop"] = {**_point(t, x, y, tend), "dead_in_water": bool(ok)}
    return out


def zigzag_reversals(t, delta_deg, a_deg: float | None = None):
    """Rudder reversal times [s] (the rudder's zero crossing between two plateaus
    of opposite side, plateau = beyond half the rudder angle) and the side (+1
    starboard, -1 port) of the rudder before each."""
    d = np.asarray(delta_deg, dtype=float)
    a = a_deg if a_deg else float(np.nanmax(np.abs(d)))
    state = np.where(d >= 0.5 * a, 1, np.where(d <= -0.5 * a, -1, 0))
    nz = np.flatnonzero(state)
    times, sides = [], []
    for i, j in zip(nz[:-1], nz[1:]):
        if state[i] == state[j]:
            continue
        seg = np.arange(i, j + 1)
        zc = seg[np.flatnonzero(np.sign(d[seg]) != np.sign(d[i]))]
        k = int(zc[0]) if zc.size else j
        f = d[k - 1] / (d[k - 1] - d[k]) if d[k - 1] != d[k] else 0.0
        times.append(float(t[k - 1] + f * (t[k] - t[k - 1])))
        sides.append(int(state[i]))
    return times, sides


def _zigzag_marks(t, psi, delta, t_execute, measures) -> dict:
    """Rudder reversals and, after each, the heading extreme (the overshoot)."""
    h = np.degrees(np.unwrap(psi))
    dev = h - float(np.interp(t_execute, t, h))
    times, sides = zigzag_reversals(t, np.degrees(delta), measures.get("rudder_angle_deg"))
    b = measures.get("switching_heading_deg")
    names = ("first", "second", "third")
    overshoots = []
    for k, (tr, sg) in enumerate(zip(times, sides)):
        hi = times[k + 1] if k + 1 < len(times) else t[-1]
        sel = (t >= tr) & (t <= hi)
        if sel.sum() < 3:
            continue
        tt, hh = t[sel], sg * dev[sel]
        j = int(np.argmax(hh))
        if j == len(hh) - 1:
            continue                      # still turning when the window ends
        base = float(b) if b else float(np.interp(tr, t, sg * dev))
        ov = measures.get(f"{names[k]}_overshoot_deg") if k < 3 else None
        overshoots.append({"index": k + 1, "t_s": float(tt[j]), "heading_change_deg": float(sg * hh[j]),
                           "from_deg": sg * base,
                           "overshoot_deg": float(hh[j] - base) if ov is None else float(ov)})
    return {"execute": {"t_s": float(t_execute)},
            "rudder_reversals": [{"t_s": a, "side_before": s} for a, s in zip(times, sides)],
            "overshoots": overshoots}


def simulate_marks(kind: str, t, x, y, psi, delta, measures: dict | None = None,
                   t_execute: float = 0.0) -> dict:
    """Where a simulate report marks the manoeuvre (``summary.json['marks']``).

    ``t`` [s], ``x``, ``y`` [m], ``psi``, ``delta`` [rad].  Turning: ``execute``
    (``t_s``, ``x_m``, ``y_m``, ``heading_deg``), ``turn_sign`` (+1 starboard),
    ``heading_change_90`` and ``heading_change_180`` (``t_s``, ``x_m``, ``y_m``,
    None if not reached); stopping: ``execute`` and ``stop`` (dead in water, else
    the end of the record); zigzag: ``rudder_reversals`` (``t_s``,
    ``side_before``) and ``overshoots`` (``index``, ``t_s``,
    ``heading_change_deg`` from the execute heading, ``from_deg`` the switching
    heading it overshoots, ``overshoot_deg``); other kinds: ``execute``.
    """
    t, x, y, psi, delta = (np.asarray(a, dtype=float) for a in (t, x, y, psi, delta))
    ok = np.isfinite(t) & np.isfinite(x) & np.isfinite(y) & np.isfinite(psi)
    t, x, y, psi, delta = t[ok], x[ok], y[ok], psi[ok], delta[ok]
    measures = dict(measures or {})
    if t.size < 3:
        return {}
    if kind in ("turning", "stopping"):
        return jsonable(_turn_marks(t, x, y, psi, t_execute, measures, kind))
    if kind == "zigzag":
        return jsonable(_zigzag_marks(t, psi, delta, t_execute, measures))
    return jsonable({"execute": _point(t, x, y, t_execute)})


# ----------------------------------------------------------------------------- the jobs' calls

def add_simulate_record(summary: dict, ship, run) -> None:
    """A simulate job's summary: ``ship.B_m`` and ``marks``."""
    ch = run.result.member(0)
    summary["ship"].update(ship_record(ship))
    summary["marks"] = simulate_marks(run.manoeuvre.kind, ch["time"], ch["x"], ch["y"], ch["psi"],
                                      ch["delta"], summary.get("measures"),
                                      t_execute=float(run.result.t_execute))


def add_replay_record(summary: dict, ship, trial) -> None:
    """A replay's summary: ``ship.B_m``, ``trial.noise_sigma`` and the log's glitches."""
    summary["ship"].update(ship_record(ship))
    summary["trial"]["noise_sigma"] = log_noise(trial)
    summary["trial"].update(glitches(trial))


def add_identify_record(summary: dict, ship, trials) -> None:
    """An identify job's summary: ``ship`` dimensions and, per trial, its
    ``manoeuvre``, glitches and ``turn`` (with the current the diagnosis found)."""
    summary["ship"].update(ship_record(ship))
    current = current_effect(summary.get("diagnosis"))
    by_name = {tr.name: tr for tr in trials}
    for row in summary.get("trials") or []:
        tr = by_name.get(row.get("name"))
        if tr is None:
            continue
        rec = jsonable(recognise(tr))
        row["manoeuvre"] = rec
        row.update(glitches(tr))
        turn = turn_record(tr.time, tr.x, tr.y, tr.psi, t_execute=rec.get("t_execute_s"),
                           current=current)
        if turn is not None:
            row["turn"] = turn
