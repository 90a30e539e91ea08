"""Current from a turning circle: IMO MSC/Circ.1053, §3.4.2.5.

Method
------
Run a turning circle of at least 720 deg of heading change.  Once the turn is
steady (after the first 180 deg), the ship's motion *through the water* repeats
every 360 deg of heading: two positions 360 deg of heading apart differ only by
the current's drift over the time between them.  So each pair gives the local
current ``Vc = (P(h + 360) - P(h)) / (t(h + 360) - t(h))``.

Implementation: the heading change ``h(t)`` (unwrapped, counted from the first
sample or from ``t_execute``, in the turn's sense) is smoothed (Savitzky-Golay,
quadratic, over about 3 deg of heading) and made non-decreasing; the times at
which it crosses a grid of headings every ``step_deg`` from ``skip_deg`` to
``h_max - 360`` are interpolated, positions at those times are interpolated
from the raw track, and every grid heading gives one pair.  The estimate is the
mean of the pair vectors; speed and set follow from it (set = direction
towards, clockwise from north).

Spread and uncertainty
----------------------
``spread_*``: standard deviation of the pair estimates (speed, and the
circular standard deviation of the sets).  Pairs started a few degrees apart
share most of their error, so the **uncertainty** of the mean is taken as the
scatter of the pair vectors divided by ``sqrt(n_eff)`` with one independent
estimate per full turn of start heading (``n_eff = 1 + span / 360``), split into
the components along the current (speed) and across it (set).  An unsteady
turn (speed still falling after 180 deg) shows as a large spread.

Works on noisy measured tracks: position noise enters each pair divided by
the ~one-turn time between the positions and averages over the pairs; heading
noise is smoothed before the crossing times are found.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from ..errors import InputError

RECOMMENDED_DEG = 720.0


@dataclass
class CurrentEstimate:
    """Result of :func:`estimate_current_from_turn` (SI; angles in degrees)."""

    speed_mps: float
    set_deg: float                      # direction the current flows towards
    vx_mps: float                       # north component
    vy_mps: float                       # east component
    spread_speed_mps: float
    spread_set_deg: float
    uncertainty_speed_mps: float
    uncertainty_set_deg: float
    n_pairs: int
    heading_change_deg: float           # total heading change of the record
    skip_deg: float
    pairs: dict = field(default_factory=dict)   # per-pair: start heading, t0, t1, vx, vy
    warnings: list = field(default_factory=list)

    def to_dict(self, with_pairs: bool = False) -> dict:
        d = asdict(self)
        if with_pairs:
            d["pairs"] = {k: np.asarray(v).tolist() for k, v in self.pairs.items()}
        else:
            d.pop("pairs")
        return d


def _smooth_heading(t, h, window_deg=3.0):
    n = h.size
    dur = t[-1] - t[0]
    rate = abs(h[-1] - h[0]) / dur if dur > 0 else 0.0
    if rate <= 0 or n < 7:
        return h
    dt = dur / (n - 1)
    w = int(round(window_deg / rate / dt))
    w = max(5, w + (w + 1) % 2)             # odd, >= 5
    if w >= n:
        return h
    return savgol_quadratic(h, w)


def savgol_quadratic(h, w: int) -> np.ndarray:
    """Savitzky-Golay smoothing of ``h`` by quadratics over ``w`` samples (odd, ``w <=
    h.size``): each interior sample the value at its centre of the least-squares
    quadratic through the ``w`` around it, the first and last ``w // 2`` from the
    quadratic through the first and last ``w`` (Savitzky & Golay 1964, Anal. Chem.
    36:1627; the result of ``scipy.signal.savgol_filter(h, w, 2, mode="interp")``,
    without importing scipy.signal, which costs a second of every run)."""
    h = np.asarray(h, dtype=float)
    half = w // 2
    z = np.arange(-half, half + 1, dtype=float)
    weights = np.linalg.pinv(np.vander(z, 3, increasing=True))[0]   # value at the centre
    out = np.empty_like(h)
    out[half:h.size - half] = np.convolve(h, weights[::-1], mode="valid")
    out[:half] = np.polyval(np.polyfit(z, h[:w], 2), z)[:half]
    out[h.size - half:] = np.polyval(np.polyfit(z, h[-w:], 2), z)[w - half:]
    return out


def estimate_current_from_turn(t, x, y, psi, t_execute: float | None = None,
                               skip_deg: float = 180.0, step_deg: float = 5.0,
                               smooth: bool = True) -> CurrentEstimate:
    """Estimate a uniform current from a turning circle (MSC/Circ.1053 §3.4.2.5).

    Parameters
    ----------
    t : array_like
        Time [s], strictly increasing.
    x, y : array_like
        Position north, east [m] (midship or any fixed point of the ship).
    psi : array_like
        Heading [rad] (wrapped or unwrapped).
    t_execute : float, optional
        Time of the rudder execute; heading change is counted from the heading
        there (default: the first sample).
    skip_deg : float
        Heading change skipped before the first pair (MSC: 180 deg).
    step_deg : float
        Spacing of the pair start headings [deg].
    smooth : bool
        Smooth the heading before finding the crossings (for measured logs).

    Returns
    -------
    CurrentEstimate

    Raises
    ------
    InputError
        If the record has fewer than ``skip_deg + 360`` degrees of heading
        change (one pair), or inconsistent arrays.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    psi = np.asarray(psi, dtype=float)
    if not (t.shape == x.shape == y.shape == psi.shape and t.ndim == 1):
        raise InputError("current estimate: t, x, y, psi must be 1-D arrays of equal length")
    ok = np.isfinite(t) & np.isfinite(x) & np.isfinite(y) & np.isfinite(psi)
    t, x, y, psi = t[ok], x[ok], y[ok], psi[ok]
    if t.size < 10:
        raise InputError("current estimate: fewer than 10 valid samples")
    if np.any(np.diff(t) <= 0):
        raise InputError("current estimate: time must be strictly increasing")
    warnings: list[str] = []
    if t_execute is not None:
        sel = t >= t_execute
        if sel.sum() < 10:
            raise InputError(f"current estimate: fewer than 10 samples after t_execute = {t_execute:g} s")
        t, x, y, psi = t[sel], x[sel], y[sel], psi[sel]
    ps = np.unwrap(psi)
    sense = 1.0 if ps[-1] >= ps[0] else -1.0
    h = np.degrees(sense * (ps - ps[0]))
    hs = _smooth_heading(t, h) if smooth else h
    mono = np.maximum.accumulate(hs)
    total = float(mono[-1])
    need = skip_deg + 360.0
    if total < need:
        raise InputError(f"current estimate: the record turns {total:.0f} deg; MSC/Circ.1053 "
                         f"§3.4.2.5 needs at least {need:.0f} deg (skip {skip_deg:.0f} deg, then "
                         f"pairs 360 deg apart; {RECOMMENDED_DEG:.0f} deg recommended)")
    if total < RECOMMENDED_DEG - 1e-6:
        warnings.append(f"turn of {total:.0f} deg is shorter than the {RECOMMENDED_DEG:.0f} deg "
                        "MSC/Circ.1053 asks for; few pairs")
    starts = np.arange(skip_deg, total - 360.0 + 1e-9, step_deg)

    def crossing_time(hq):
        i = np.searchsorted(mono, hq, side="left")
        i = np.clip(i, 1, mono.size - 1)
        h0, h1 = mono[i - 1], mono[i]
        f = np.where(h1 > h0, (hq - h0) / np.where(h1 > h0, h1 - h0, 1.0), 1.0)
        return t[i - 1] + np.clip(f, 0.0, 1.0) * (t[i] - t[i - 1])

    t0 = crossing_time(starts)
    t1 = crossing_time(starts + 360.0)
    dt = t1 - t0
    good = dt > 0
    t0, t1, dt, starts = t0[good], t1[good], dt[good], starts[good]
    vx = (np.interp(t1, t, x) - np.interp(t0, t, x)) / dt
    vy = (np.interp(t1, t, y) - np.interp(t0, t, y)) / dt
    n = vx.size
    if n == 0:
        raise InputError("current estimate: no usable heading pairs")
    mx, my = float(vx.mean()), float(vy.mean())
    speed = math.hypot(mx, my)
    set_deg = math.degrees(math.atan2(my, mx)) % 360.0
    sp = np.hypot(vx, vy)
    ang = np.arctan2(vy, vx)
    R = float(np.hypot(np.mean(np.cos(ang)), np.mean(np.sin(ang))))
    circ_std = math.degrees(math.sqrt(max(-2.0 * math.log(max(R, 1e-12)), 0.0)))
    span = float(starts[-1] - starts[0]) if n > 1 else 0.0
    n_eff = 1.0 + span / 360.0
    if speed > 0:
        ex, ey = mx / speed, my / speed
        along = vx * ex + vy * ey
        across = -vx * ey + vy * ex
        s_along = float(np.std(along, ddof=1)) if n > 1 else 0.0
        s_across = float(np.std(across, ddof=1)) if n > 1 else 0.0
        u_speed = s_along / math.sqrt(n_eff)
        u_set = math.degrees(math.atan2(s_across / math.sqrt(n_eff), speed))
    else:
        u_speed = float(np.std(sp, ddof=1)) / math.sqrt(n_eff) if n > 1 else 0.0
        u_set = 180.0
    if n > 1 and float(np.std(sp, ddof=1)) > 0.25 * max(speed, 1e-9) and speed > 0:
        warnings.append("the pair estimates scatter by more than 25 % of the mean speed: the turn "
                        "may not be steady, or the current not uniform")
    return CurrentEstimate(speed_mps=speed, set_deg=set_deg, vx_mps=mx, vy_mps=my,
                           spread_speed_mps=float(np.std(sp, ddof=1)) if n > 1 else 0.0,
                           spread_set_deg=circ_std, uncertainty_speed_mps=u_speed,
                           uncertainty_set_deg=u_set, n_pairs=int(n), heading_change_deg=total,
                           skip_deg=float(skip_deg),
                           pairs={"start_heading_change_deg": starts, "t0_s": t0, "t1_s": t1,
                                  "vx_mps": vx, "vy_mps": vy},
                           warnings=warnings)


def estimate_current_from_trial(trial, t_execute: float | None = None, **kw) -> CurrentEstimate:
    """:func:`estimate_current_from_turn` on a :class:`~shipman.io.trial.Trial`."""
    return estimate_current_from_turn(trial.time, trial.x, trial.y, trial.psi,
                                      t_execute=t_execute, **kw)


def turn_centres(t, x, y, psi, *, t_execute: float | None = None, skip_deg: float | None = None,
                 step_deg: float = 90.0) -> list[dict]:
    """Centre of each full turn of a turning track: the mean position over 360 deg.

    Over one full turn at a steady yaw rate the circular part of the motion
    averages out, so the mean position of the samples of each 360-deg window of
    heading change is the centre of that turn at the window's mid-time, even
    when a current distorts the ground track into a trochoid -- where circle fits
    to the arcs (:func:`shipman.analysis.measures.circle_fit`, also returned as
    ``radius_m``) are biased by the drift during the arc.  Successive centres
    move with the current: the same principle as the pairs of positions 360 deg
    apart of :func:`estimate_current_from_turn` (MSC/Circ.1053 §3.4.2.5), drawn
    as points a reader can see.

    Parameters
    ----------
    t, x, y : array_like
        Time [s], position north and east [m].
    psi : array_like
        Heading [rad] (wrapped or unwrapped).
    t_execute : float, optional
        Heading change is counted from here (default: the first sample).
    skip_deg : float, optional
        Heading change before the first window [deg]; default 180 (the
        transient while the radius shrinks to the steady one), 90 if the record
        is too short for two windows otherwise.
    step_deg : float
        Step between the windows' starts [deg].

    Returns
    -------
    list of dict
        ``{t_s, x_m, y_m, radius_m, window_deg, start_deg}`` per window (empty if
        the record turns less than ``skip_deg + 360`` deg).
    """
    from .measures import circle_fit

    t, x, y, p = (np.asarray(a, dtype=float) for a in (t, x, y, psi))
    ok = np.isfinite(t) & np.isfinite(x) & np.isfinite(y) & np.isfinite(p)
    if t_execute is not None:
        ok &= t >= t_execute
    t, x, y, p = t[ok], x[ok], y[ok], p[ok]
    if t.size < 10:
        return []
    p = np.unwrap(p)
    h = np.degrees(p - p[0])
    h = h * (1.0 if h[np.argmax(np.abs(h))] >= 0 else -1.0)
    hmax = float(np.max(h))
    if skip_deg is None:
        skip_deg = 180.0 if hmax - 180.0 >= 360.0 + step_deg else 90.0
    out = []
    s = float(skip_deg)
    while s + 360.0 <= hmax + 1e-9:
        sel = (h >= s) & (h < s + 360.0)
        if sel.sum() >= 8:
            try:
                radius = float(circle_fit(x[sel], y[sel])[2])
            except InputError:
                radius = math.nan
            out.append({"t_s": float(np.mean(t[sel])), "x_m": float(np.mean(x[sel])),
                        "y_m": float(np.mean(y[sel])), "radius_m": radius, "window_deg": 360.0,
                        "start_deg": s})
        s += step_deg
    return out


def current_velocity(speed_mps: float, set_deg: float) -> tuple[float, float]:
    """North and east components [m/s] of a current of ``speed_mps`` setting
    towards ``set_deg`` (clockwise from north)."""
    a = math.radians(set_deg)
    return speed_mps * math.cos(a), speed_mps * math.sin(a)


def drift_removed(t, x, y, speed_mps: float, set_deg: float):
    """The track through the water: the ground track minus the drift a uniform
    current (``speed_mps`` towards ``set_deg``) causes since the first sample.

    Returns ``(x, y)`` [m] arrays."""
    t, x, y = (np.asarray(a, dtype=float) for a in (t, x, y))
    vx, vy = current_velocity(speed_mps, set_deg)
    dt = t - t[0] if t.size else t
    return x - vx * dt, y - vy * dt
