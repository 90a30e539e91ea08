"""The initial state of a trial log: surge, sway and yaw rate at its first sample.

A replay or a fit starts from the state the ship was in when the log begins,
which no log records directly: it is estimated from the first part of the log
(the straight approach, where there is one) by least-squares fits of the logged
track and heading, or of logged velocities where the log has them.  This is
analysis of a log, not reading one, so it lives outside :mod:`shipman.io`.

Fitting over tens of seconds rather than differencing a few samples matters:
velocities from a short difference of noisy GNSS fixes are far off, and the
error grows into tens of metres over a replayed turn.
"""

from __future__ import annotations

import math

import numpy as np

from .errors import InputError
from .io.trial import Trial

__all__ = ["estimate_initial_state"]


def _polyfit(t: np.ndarray, y: np.ndarray, deg: int):
    """Least squares polynomial in t; returns (coef low->high, covariance)."""
    a = np.vander(t, deg + 1, increasing=True)
    coef, *_ = np.linalg.lstsq(a, y, rcond=None)
    res = y - a @ coef
    dof = max(len(t) - (deg + 1), 1)
    s2 = float(res @ res) / dof
    cov = s2 * np.linalg.pinv(a.T @ a)
    return coef, cov


def _select_fit(t, y, min_deg: int, max_deg: int = 2, z: float = 3.0):
    """Raise the degree while the new top coefficient is significant (> z sigma)."""
    coef, cov = _polyfit(t, y, min_deg)
    deg = min_deg
    scale = float(np.sum(y * y)) + 1e-300
    while deg < max_deg and len(t) > deg + 3:
        res = y - np.vander(t, deg + 1, increasing=True) @ coef
        if float(res @ res) <= 1e-24 * scale:        # already exact: nothing to add
            break
        c2, v2 = _polyfit(t, y, deg + 1)
        sd = math.sqrt(max(v2[-1, -1], 0.0))
        if abs(c2[-1]) <= z * sd:
            break
        coef, cov, deg = c2, v2, deg + 1
    return coef, cov, deg


def _cumtrapz(f: np.ndarray, t: np.ndarray) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(t))])


def _kinematic_fit(t, x, y, psi, z: float = 3.0):
    """Fit x(t), y(t) with body velocities rotated by the logged heading.

    Model: dx/dt = u cos psi - v sin psi, dy/dt = u sin psi + v cos psi with
    u = u0 (+ u1 t), v = v0 (+ v1 t); integrated along the logged heading, this is
    linear in (x0, y0, u0, v0[, u1, v1]) and solved by least squares on x and y
    together (same noise on both axes).  On a straight track it is exactly the linear
    polynomial fit of x and y rotated into the body frame at the heading; on a curved
    track it stays unbiased where a polynomial in x, y is not.  The linear terms are
    kept only if one of them is significant (> z sigma).

    Returns ((u0, v0, u0_std, v0_std, dx0, dy0, dx0_std, dy0_std), degree), dx0, dy0 the
    fitted start position relative to the first sample.
    """
    c, s = np.cos(psi), np.sin(psi)
    cols_x = [np.ones_like(t), np.zeros_like(t), _cumtrapz(c, t), -_cumtrapz(s, t)]
    cols_y = [np.zeros_like(t), np.ones_like(t), _cumtrapz(s, t), _cumtrapz(c, t)]
    lin_x = [_cumtrapz(t * c, t), -_cumtrapz(t * s, t)]
    lin_y = [_cumtrapz(t * s, t), _cumtrapz(t * c, t)]
    obs = np.concatenate([x - x[0], y - y[0]])

    def solve(cx, cy):
        a = np.vstack([np.column_stack(cx), np.column_stack(cy)])
        coef, *_ = np.linalg.lstsq(a, obs, rcond=None)
        res = obs - a @ coef
        dof = max(len(obs) - a.shape[1], 1)
        cov = float(res @ res) / dof * np.linalg.pinv(a.T @ a)
        return coef, cov

    coef, cov = solve(cols_x, cols_y)
    deg = 0
    if len(t) >= 6 and cov[2, 2] + cov[3, 3] > 1e-24 * (coef[2] ** 2 + coef[3] ** 2 + 1e-300):
        c2, v2 = solve(cols_x + lin_x, cols_y + lin_y)
        sd = np.sqrt(np.maximum(np.diag(v2)[4:], 0.0))
        top = np.abs(c2[4:])
        if np.any(top > z * sd) and np.any(top > 0):
            coef, cov, deg = c2, v2, 1
    return (float(coef[2]), float(coef[3]), math.sqrt(max(cov[2, 2], 0.0)),
            math.sqrt(max(cov[3, 3], 0.0)), float(coef[0]), float(coef[1]),
            math.sqrt(max(cov[0, 0], 0.0)), math.sqrt(max(cov[1, 1], 0.0))), deg


def estimate_initial_state(trial: Trial, window_s: float | None = None, *,
                           min_samples: int = 5, max_window_s: float = 60.0,
                           rudder_threshold_deg: float = 1.0) -> dict:
    """Surge, sway and yaw rate at the first sample, with 1-sigma uncertainties.

    Parameters
    ----------
    trial : Trial
    window_s : float, optional
        Length of the initial window [s].  Default: the straight approach before
        the rudder first moves by more than ``rudder_threshold_deg`` from its
        starting value, capped at ``max_window_s`` (60 s), at least
        ``min_samples`` samples.

    Returns
    -------
    dict
        ``u, v`` [m/s], ``r`` [rad/s], ``u_std, v_std, r_std`` (1 sigma, from the
        fit residuals), ``psi0``, ``psi0_std`` [rad] (the fitted heading at the first
        sample), ``x0, y0, x0_std, y0_std`` [m] (the fitted position there),
        ``t0`` [s], ``window_s``, ``n_samples``, ``method`` (text).

    Notes
    -----
    If the log has ``u``/``v`` (and ``r``), their early values are used: the mean
    over the window, or a linear/quadratic fit evaluated at the first sample when
    the trend is significant (> 3 sigma).  Otherwise x(t), y(t) are fitted by least
    squares with constant body velocities (u, v) rotated by the logged heading
    (linearly varying u, v where that term is significant, > 3 sigma): on a straight
    approach this *is* the linear polynomial fit of x and y with the earth-frame
    velocity rotated into the body frame at the first heading, and where the heading
    changes it stays unbiased (a quadratic in x, y over a 60-deg arc is 0.5 m/s
    off).  r and the first heading come from a linear fit of the unwrapped heading
    (quadratic if significant or if the heading changes by more than 2 deg).  A 5-s
    difference is far worse: on synthetic tanker logs (1 Hz, GPS noise 1 m per
    axis) a 5-s GPS difference was 0.3 m/s off, a 60-s linear fit 0.002 m/s.
    """
    m = len(trial.time)
    if m < max(3, min_samples):
        raise InputError(f"the log has {m} samples; the initial state needs at least "
                         f"{max(3, min_samples)}", source=trial.path)
    t = trial.time - trial.time[0]
    if window_s is None:
        ref = float(np.median(trial.delta[:min(5, m)]))
        moved = np.flatnonzero(np.abs(trial.delta - ref) > math.radians(rudder_threshold_deg))
        t_end = t[moved[0]] if moved.size else np.inf
        sel = (t < t_end) & (t <= max_window_s)
        how = ("straight approach before the rudder moved" if moved.size and t_end <= max_window_s
               else f"first {max_window_s:g} s" if t[-1] > max_window_s else "whole log")
    else:
        if not (isinstance(window_s, (int, float)) and window_s > 0):
            raise InputError(f"window_s must be > 0 s, got {window_s!r}", source=trial.path)
        sel = t <= float(window_s)
        how = f"first {float(window_s):g} s"
    if sel.sum() < min_samples:
        sel = np.zeros(m, bool)
        sel[:min_samples] = True
        how += f" (extended to {min_samples} samples)"
    tw = t[sel]
    window = float(tw[-1])

    # heading
    psi_w = trial.psi[sel]
    pc, pcov, pdeg = _select_fit(tw, psi_w, 1)
    psi0 = float(pc[0])
    psi0_std = math.sqrt(max(pcov[0, 0], 0.0))
    turning = abs(float(np.polyval(pc[::-1], tw[-1]) - pc[0])) > math.radians(2.0)
    if turning and pdeg < 2 and len(tw) > 4:
        pc, pcov = _polyfit(tw, psi_w, 2)
        pdeg = 2
        psi0 = float(pc[0])
        psi0_std = math.sqrt(max(pcov[0, 0], 0.0))
    parts = []

    def logged(key):
        if key not in trial.channels:
            return None
        v = trial.channels[key][sel]
        ok = ~np.isnan(v)
        if ok.sum() < min_samples:
            return None
        c, cov, d = _select_fit(tw[ok], v[ok], 0)
        return float(c[0]), math.sqrt(max(cov[0, 0], 0.0)), d

    lu, lv = logged("u"), logged("v")
    (ku, kv, ku_std, kv_std, dx0, dy0, x0_std, y0_std), kdeg = _kinematic_fit(
        tw, trial.x[sel], trial.y[sel], psi_w)
    if lu is not None and lv is not None:
        u, u_std, du = lu
        v, v_std, dv = lv
        names = {0: "mean", 1: "linear fit", 2: "quadratic fit"}
        parts.append(f"logged u ({names[du]}), v ({names[dv]})")
    else:
        u, v = ku, kv
        # a heading error rotates the body velocity: du = v dpsi, dv = -u dpsi
        u_std = math.sqrt(ku_std ** 2 + (v * psi0_std) ** 2)
        v_std = math.sqrt(kv_std ** 2 + (u * psi0_std) ** 2)
        parts.append(f"{'constant' if kdeg == 0 else 'linearly varying'} body velocity fit "
                     f"of x, y")
    lr = logged("r")
    if lr is not None:
        r, r_std, dr = lr
        parts.append("logged r")
    else:
        r = float(pc[1])
        r_std = math.sqrt(max(pcov[1, 1], 0.0))
        parts.append(f"{'linear' if pdeg == 1 else 'quadratic'} fit of heading")
    method = (f"{', '.join(parts)} over {how}: {trial.time[0]:g} to "
              f"{trial.time[0] + window:g} s ({int(sel.sum())} samples)")
    return {"u": float(u), "v": float(v), "r": float(r), "u_std": float(u_std),
            "v_std": float(v_std), "r_std": float(r_std), "psi0": psi0,
            "psi0_std": float(psi0_std), "x0": float(trial.x[0] + dx0),
            "y0": float(trial.y[0] + dy0), "x0_std": float(x0_std), "y0_std": float(y0_std),
            "t0": float(trial.time[0]), "window_s": window, "n_samples": int(sel.sum()),
            "method": method}


#: below these a log is noise-free as far as shipman is concerned (fit sigma floors)
SIGMA_FLOOR = {"position": 0.01, "heading": math.radians(0.01), "speed": 0.002,
               "yaw_rate": math.radians(0.001)}
