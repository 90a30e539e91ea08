"""Plausibility checks of a trial log: what looks wrong but may be right (warnings).

Errors stop the reader (:mod:`.read`); these only warn, in ``meta['warnings']``,
one line each, naming the column and what to change in the column map:

* time gaps: an interval longer than ``GAP_FACTOR`` (3) x the median;
* both ``rps`` and ``rpm`` given and disagreeing by more than 2 %;
* units: a median sampling interval of ``COARSE_DT_S`` (100 s) or more (time in
  milliseconds?), a rudder angle within ±0.7 "deg" or a heading within ±2π "deg"
  while varying (radians?), a heading beyond 2π "rad" (degrees?), a propeller speed
  beyond 100 rev/s or an rpm column below 5 rpm, speeds beyond 30 m/s;
* position jumps: an implied speed between consecutive *new* fixes above
  max(``JUMP_FACTOR`` (5) x median, ``JUMP_FLOOR_MPS`` (1 m/s)) (a GNSS
  glitch?); repeated stale fixes are counted, not flagged;
* heading jumps: an implied rate above max(``HEADING_JUMP_FACTOR`` (10) x
  median, ``HEADING_JUMP_FLOOR_DEGPS`` (10 deg/s));
* consistency between channels over ~5-s windows: the yaw rate against the
  heading rate (sign, unit), the track direction against the heading (frame or
  heading offset), ``sog``/``u`` against the track speed (knots?; beyond a factor
  ``SPEED_RATIO_LIMIT`` (3) either way: a track too slow, positions in km or time in ms?;
  too fast, positions in cm or ft or time in min or h?).

Time far from seconds (sub-millisecond intervals, a track faster than any ship, or 100-s
intervals with the track crawling along) is an error of the reader
(:func:`.read.time_unit_problem`); the interval warning is what is left: a coarse log
whose track speed is plausible.

The interval limit: manoeuvring logs are sampled every 0.01 to 10 s (the bundled logs
every 0.1 to 5 s, the FRT-DS-ESSO model tests at 10 Hz; docs/trial-logs.md,
"Checks"); a turning circle, a few minutes long, would have a handful of samples at
100 s, while a 10-Hz (or slower) log whose time is in milliseconds has intervals of
100 or more.
"""

from __future__ import annotations

import math

import numpy as np

from .contract import rows_text

__all__ = ["plausibility", "time_gaps", "unit_warnings", "position_jumps", "heading_jumps",
           "consistency_warnings"]

# thresholds (module docstring)
GAP_FACTOR = 3.0
JUMP_FACTOR = 5.0
JUMP_FLOOR_MPS = 1.0
HEADING_JUMP_FACTOR = 10.0
HEADING_JUMP_FLOOR_DEGPS = 10.0
SPEED_RATIO_LIMIT = 3.0
COARSE_DT_S = 100.0


def noise_sigma(values: np.ndarray) -> float:
    """Noise sigma of a sampled channel from the robust scatter of its second
    differences (white noise: var(d2) = 6 sigma^2; the signal's own curvature is
    negligible when sampled fast relative to the ship's motion)."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if v.size < 5:
        return math.nan
    d2 = v[2:] - 2 * v[1:-1] + v[:-2]
    mad = float(np.median(np.abs(d2 - np.median(d2))))
    return 1.4826 * mad / math.sqrt(6.0)


def plausibility(t, x, y, psi, conv: dict, values: dict, used: dict, channels: dict,
                 rownum) -> dict:
    """Every check of the module docstring, in that order.

    ``t`` [s], ``x``, ``y`` [m], ``psi`` [rad] as the reader made them; ``conv``
    and ``values`` the contract columns in contract and in source units; ``used``
    the column-map entries; ``channels`` the optional channels in SI; ``rownum``
    the spreadsheet row of each sample.  Returns ``warnings`` (one line each) and
    what they are about: ``gaps``, ``position_jumps``, ``repeated_position_samples``
    and ``heading_jumps`` (the ``Trial.meta`` entries).
    """
    warnings = []
    gaps = time_gaps(t, rownum)
    if gaps:
        med_dt = float(np.median(np.diff(t)))
        warnings.append(f"{len(gaps)} time gap(s) longer than {GAP_FACTOR:g} x the median "
                        f"interval {med_dt:g} s: before " + rows_text([g['row'] for g in gaps])
                        + f" (longest {max(g['dt_s'] for g in gaps):g} s)")
    if "rps" in used and "rpm" in used:
        n, other = conv["rps"], conv["rpm"] / 60.0
        ok = ~np.isnan(other)
        if ok.any() and np.max(np.abs(other[ok] - n[ok])) > 0.02 * max(np.max(np.abs(n)), 1e-9):
            warnings.append("both rps and rpm given and they disagree by more than 2 %: used rps")
    warnings += unit_warnings(used, values, conv, t)
    pos_jumps, repeated = position_jumps(t, x, y, rownum)
    if pos_jumps:
        warnings.append(f"{len(pos_jumps)} position jump(s) (GNSS glitch?) with implied speed > "
                        f"max({JUMP_FACTOR:g} x median, {JUMP_FLOOR_MPS:g} m/s): "
                        + rows_text([j['row'] for j in pos_jumps], limit=8)
                        + f" (largest {max(j['implied_speed_mps'] for j in pos_jumps):.3g} m/s)")
    hdg_jumps = heading_jumps(t, psi, rownum)
    if hdg_jumps:
        warnings.append(f"{len(hdg_jumps)} heading jump(s) with implied rate > max("
                        f"{HEADING_JUMP_FACTOR:g} x median, {HEADING_JUMP_FLOOR_DEGPS:g} deg/s): "
                        + rows_text([j['row'] for j in hdg_jumps], limit=8)
                        + f" (largest {max(abs(j['step_deg']) for j in hdg_jumps):.3g} deg)")
    warnings += consistency_warnings(t, x, y, psi, channels, used)
    return {"warnings": warnings, "gaps": gaps, "position_jumps": pos_jumps,
            "repeated_position_samples": repeated, "heading_jumps": hdg_jumps}


def time_gaps(t, rownum) -> list[dict]:
    """``[{'row', 't_s', 'dt_s'}]`` for every interval longer than ``GAP_FACTOR`` x
    the median (``row`` is the sample after the gap, ``t_s`` the one before)."""
    dt = np.diff(t)
    med_dt = float(np.median(dt))
    return [{"row": int(rownum[i + 1]), "t_s": float(t[i]), "dt_s": float(dt[i])}
            for i in np.flatnonzero(dt > GAP_FACTOR * med_dt)]


def _windowed_rate(a: np.ndarray, t: np.ndarray, h: int) -> np.ndarray:
    return (a[h:] - a[:-h]) / (t[h:] - t[:-h])


#: the window [s] over which :func:`_mirrored_track` compares the track's and the heading's
#: turning: over 5 s the course of a 1-Hz log with metres of GNSS noise turns by noise
#: (a 20/20 zigzag's course rate 0.8 deg/s of noise against 0.3 of turning)
TURNING_WINDOW_S = 20.0


def _mirrored_track(t, psi, dx, dy, h) -> list[str]:
    """The warning for a track that turns against the heading: a mirrored frame (x and y
    swapped, as latitude and longitude swapped, or one of them negated) reverses the
    track's sense of turning whatever the headings, where the track's direction against
    the heading only shows it on some (swapped on a course of 45 deg, none at all).
    Judged over :data:`TURNING_WINDOW_S` where the ship turns (the upper half of the
    heading rates) and makes way.  On the bundled and FRT-DS-ESSO logs the course turns a
    median 0.6-1.2 x the heading, against it in at most 32 % of those windows (a berthing
    at a crawl); swapped latitude and longitude make -0.66 x, against it in 81 %.
    ``dx``, ``dy``: the track's windowed velocities of :func:`consistency_warnings`."""
    tm = 0.5 * (t[h:] + t[:-h])
    H = int(max(h, round(TURNING_WINDOW_S / float(np.median(np.diff(t))))))
    if len(tm) <= H + 10:
        return []
    course = np.unwrap(np.arctan2(dy, dx))
    heading = 0.5 * (psi[h:] + psi[:-h])
    c_rate, h_rate = _windowed_rate(course, tm, H), _windowed_rate(heading, tm, H)
    spd = np.hypot(dx, dy)
    way = np.minimum(spd[H:], spd[:-H])
    turn = np.abs(h_rate)
    sel = (turn > max(float(np.median(turn)), math.radians(0.1))) & (way > 0.5 * np.median(spd))
    if sel.sum() < 10:
        return []
    ratio = c_rate[sel] / h_rate[sel]
    med = float(np.median(ratio))
    if not (med < -0.5 and np.mean(ratio < 0) > 0.7):
        return []
    return [f"the track turns against the heading (its course turns a median {med:.2f} x the "
            f"heading rate where the ship turns): the position frame looks mirrored (x and y, "
            f"or latitude and longitude, swapped, or one of them negated; x must be north, y "
            f"east); check the column map"]


def unit_warnings(used: dict, values: dict, conv: dict, t) -> list[str]:
    """The unit checks of the module docstring; ``t`` [s] the time as read (at least
    two samples)."""
    out = []

    def label(c):
        return f"{c} (column {used[c]['column']!r}, unit {used[c]['unit']})"

    med_dt = float(np.median(np.diff(t)))
    if med_dt >= COARSE_DT_S:
        unit = used["time_s"]["unit"]
        todo = ("it looks like milliseconds; set unit: ms in the column map" if unit == "s"
                else "check the timestamps" if unit == "datetime"
                else "check the unit in the column map")
        out.append(f"{label('time_s')}: the median interval between samples is {med_dt:.4g} s, "
                   f"not the 0.01 to 10 s of a manoeuvring log: {todo}")

    if "rudder_deg" in conv:
        d = conv["rudder_deg"]
        if used["rudder_deg"]["unit"] == "deg" and np.nanmax(np.abs(d)) <= 0.7 and np.nanstd(d) > 0:
            out.append(f"{label('rudder_deg')} never exceeds 0.7 in magnitude while varying: it "
                       f"looks like radians; set unit: rad in the column map")
    h = conv["heading_deg"]
    if used["heading_deg"]["unit"] == "deg":
        if np.nanmax(np.abs(h)) <= 2 * math.pi + 1e-6 and np.nanstd(h) > 0:
            out.append(f"{label('heading_deg')} stays within ±6.2832 while varying: it looks like "
                       f"radians; set unit: rad in the column map")
    elif np.nanmax(np.abs(values["heading_deg"])) > 2 * math.pi + 0.1:
        out.append(f"{label('heading_deg')} reaches {np.nanmax(np.abs(values['heading_deg'])):.4g}"
                   f" rad: it looks like degrees; set unit: deg in the column map")
    for c in ("rps", "rpm"):
        if c in conv:
            rps = conv[c] / (60.0 if c == "rpm" else 1.0)
            m = np.nanmax(np.abs(rps))
            if m > 100:
                out.append(f"{label(c)} reaches {m:.4g} rev/s ({m * 60:.4g} rpm): implausible; "
                           f"check the unit (rpm given as rps?)")
            elif c == "rpm" and 0 < m * 60 < 5 and used[c]["unit"] == "rpm":
                out.append(f"{label(c)} never exceeds {m * 60:.3g} rpm: it looks like rev/s; "
                           f"map it as rps (or set unit: rps)")
    for c in ("u_mps", "sog_mps", "stw_mps"):
        if c in conv and used[c]["unit"] == "m/s" and np.nanmax(np.abs(conv[c])) > 30:
            out.append(f"{label(c)} reaches {np.nanmax(np.abs(conv[c])):.4g} m/s: check the unit")
    return out


def position_jumps(t, x, y, rownum):
    """Jumps between consecutive *new* fixes (repeated stale fixes are collapsed)."""
    fresh = np.r_[True, (np.diff(x) != 0) | (np.diff(y) != 0)]
    idx = np.flatnonzero(fresh)
    repeated = int((~fresh).sum())
    if idx.size < 3:
        return [], repeated
    step = np.hypot(np.diff(x[idx]), np.diff(y[idx]))
    speed = step / np.diff(t[idx])
    thr = max(JUMP_FACTOR * float(np.median(speed)), JUMP_FLOOR_MPS)
    out = []
    for k in np.flatnonzero(speed > thr):
        i = idx[k + 1]
        out.append({"row": int(rownum[i]), "t_s": float(t[i]), "step_m": float(step[k]),
                    "implied_speed_mps": float(speed[k])})
    return out, repeated


def heading_jumps(t, psi, rownum):
    if len(t) < 3:
        return []
    rate = np.abs(np.diff(psi)) / np.diff(t)
    thr = max(HEADING_JUMP_FACTOR * float(np.median(rate)), math.radians(HEADING_JUMP_FLOOR_DEGPS))
    out = []
    for k in np.flatnonzero(rate > thr):
        out.append({"row": int(rownum[k + 1]), "t_s": float(t[k + 1]),
                    "step_deg": float(np.degrees(psi[k + 1] - psi[k]))})
    return out


def consistency_warnings(t, x, y, psi, channels, used) -> list[str]:
    """Cross-checks between channels over ~5-s windows (warnings only)."""
    out = []
    if len(t) < 10:
        return out
    dtm = float(np.median(np.diff(t)))
    h = int(max(1, min(round(5.0 / dtm), (len(t) - 1) // 4)))
    if h < 1 or len(t) <= h + 5:
        return out
    psid = _windowed_rate(psi, t, h)
    if "r" in channels:
        r = channels["r"]
        ok = ~np.isnan(r)
        if ok.all():
            rc = np.concatenate([[0.0], np.cumsum(0.5 * (r[1:] + r[:-1]) * np.diff(t))])
            rbar = _windowed_rate(rc, t, h)
            if np.sqrt(np.mean(psid * psid)) > math.radians(0.2) and np.sum(rbar * rbar) > 0:
                slope = float(np.sum(psid * rbar) / np.sum(rbar * rbar))
                col = used["r_degps"]["column"]
                if slope < -0.5:
                    out.append(f"r_degps (column {col!r}) runs against the heading rate "
                               f"(d heading/dt = {slope:.2f} x r): its sign looks inverted; "
                               f"set sign: -1 in the column map")
                elif slope > 0 and not 0.5 < slope < 2.0:
                    out.append(f"r_degps (column {col!r}) is {1 / slope:.3g} x the heading rate: "
                               f"check its unit (deg/s vs rad/s)")
    dx = _windowed_rate(x, t, h)
    dy = _windowed_rate(y, t, h)
    spd = np.hypot(dx, dy)
    moving = spd > max(0.5 * float(np.median(spd)), 1e-9)
    if moving.sum() >= 20 and np.median(spd[moving]) > 0:
        pm = 0.5 * (psi[h:] + psi[:-h])
        course = np.arctan2(dy, dx)
        diff = np.abs(np.angle(np.exp(1j * (course - pm))))[moving]
        med = float(np.degrees(np.median(diff)))
        # a ship going ahead tracks within a few tens of degrees of its heading; going
        # astern, within a few tens of degrees of heading + 180
        if 60.0 < med < 120.0:
            out.append(f"the track direction differs from the heading by a median {med:.0f} deg: "
                       f"the position frame may be swapped or mirrored (x must be north, y east) "
                       f"or the heading offset; check the column map")
        else:
            out += _mirrored_track(t, psi, dx, dy, h)
    for key, canon in (("sog", "sog_mps"), ("u", "u_mps")):
        if key in channels and moving.sum() >= 20:
            v = channels[key]
            vb = 0.5 * (v[h:] + v[:-h])
            ok = moving & ~np.isnan(vb)
            if ok.sum() >= 20 and np.median(np.abs(vb[ok])) > 0:
                ratio = float(np.median(np.abs(vb[ok])) / np.median(spd[ok]))
                col = used[canon]["column"]
                if 1.75 < ratio < 2.15:
                    out.append(f"{canon} (column {col!r}) is {ratio:.2f} x the track speed: it "
                               f"looks like knots; set unit: kn")
                elif 0.45 < ratio < 0.57 and used[canon]["unit"] == "kn":
                    out.append(f"{canon} (column {col!r}) is {ratio:.2f} x the track speed: it "
                               f"looks like m/s, not knots; set unit: m/s")
                elif not 1.0 / SPEED_RATIO_LIMIT < ratio < SPEED_RATIO_LIMIT:
                    # a track too slow for the logged speed: positions too small (km) or
                    # times too large (ms); too fast: the reverse (cm, ft; min, h)
                    guess = ("positions in km? time in ms?" if ratio > 1 else
                             "positions in cm or ft? time in min or h?")
                    out.append(f"{canon} (column {col!r}) is {ratio:.3g} x the track speed: "
                               f"the positions, the time or this speed are in another unit "
                               f"({guess}); set the unit in the column map")
    return out
