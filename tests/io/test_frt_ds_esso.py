"""FRT-DS-ESSO: every run loads through trials/frt-ds-esso/columns.yaml, and the channel
conventions of that map are the data's own (evidence asserted run by run).

The dataset (Osaka University, 3 m Esso Osaka model, 10 Hz, 41 runs) sits beside the
repository in ``shared/data/frt-ds-esso``.  Everything is checked on the *loaded* trials,
i.e. after the column map, in shipman's conventions (NED, heading clockwise from x,
v and r positive to starboard, rudder positive = starboard turn, wind 'from').

Method (windows avoid differentiating 10-Hz noise; a window of h samples compares the
change of one signal with the trapezoidal integral of the other over the same samples):

* heading: over 5-s windows, (psi[k+h] - psi[k]) / (t[k+h] - t[k]) against the window
  mean of r.  Measured over the 41 runs: correlation 0.976..0.999 over all windows; with
  the windows that span a heading jump flagged by the reader left out (0..18 % of them;
  psi_hat has step glitches of up to ~9 deg in one sample) correlation 0.974..0.999 and
  slope 0.955..1.018 (0.929..1.028 with the glitches in).  So r = d psi/dt: positive
  yaw rate is bow to starboard, in the same sense as the heading.
* frame: over 2-s windows, the track velocity (dx/dt, dy/dt) against the window mean
  of the NED rotation x' = u cos psi - v sin psi, y' = u sin psi + v cos psi.  RMS
  error 0.006..0.036 m/s, i.e. 0.037..0.107 of the RMS track speed (0.07..0.40 m/s).
  The alternatives are far worse in every run: v sign flipped 2.3..16 x, x/y swapped
  11..39 x, y mirrored 5.4..30 x the NED error.  So x0, y0 (with z down) is
  right-handed like NED, psi is measured from x0 towards y0, v is positive to
  starboard: the map needs no swap and no sign.  Track sway in the body frame against
  v: correlation 0.962..0.996, slope 0.755..0.995 (the track sway is somewhat smaller
  than vm, most in the fast zigzags).
* rudder: in the 15 turning runs, the mean rudder while |delta| > 5 deg has the sign of
  the mean yaw rate over the same samples (+12.7..+34.4 deg -> +0.022..+0.045 rad/s,
  -16.6..-33.5 deg -> -0.025..-0.047 rad/s): positive delta turns to starboard as
  logged.  In every run the correlation of delta with r 0..15 s later peaks positive:
  0.67..0.98 in the turning runs, 0.78..0.93 in the zigzags, 0.21..0.77 in the random
  and berthing runs.
* wind: the apparent wind rebuilt from the true wind (from, clockwise from x), the
  heading and (u, v) matches the logged relative wind (from, 0 on the bow, positive to
  starboard): angle RMS 0.0001..0.0063 rad, speed RMS 0.000..0.005 m/s.  True wind taken
  as 'to': speed off by 0.10..0.48 m/s (angle by 2.5..3.1 rad); relative angle positive
  to port: angle off by 1.17..2.29 rad.

Run this file as a script to print the per-run numbers.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pytest

from shipman.io.trial import read_trial

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT.parent / "shared" / "data" / "frt-ds-esso"
MAP = ROOT / "trials" / "frt-ds-esso" / "columns.yaml"
FILES = sorted(DATA.glob("data/*/*.csv"))

if not FILES and __name__ != "__main__":
    pytest.skip(f"FRT-DS-ESSO data not found at {DATA} (the shared data folder beside the "
                f"repository); these checks need the real dataset", allow_module_level=True)

TURNING = [f for f in FILES if f.parent.name == "turning"]
ZIGZAG = [f for f in FILES if f.parent.name == "zigzag"]


@functools.lru_cache(maxsize=None)
def load(path: Path):
    return read_trial(path, columns=MAP)


def _cum(f, t):
    return np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(t))])


def _win_rate(a, t, h):
    return (a[h:] - a[:-h]) / (t[h:] - t[:-h])


def _win_mean(f, t, h):
    return _win_rate(_cum(f, t), t, h)


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


@functools.lru_cache(maxsize=None)
def evidence(path: Path) -> dict:
    tr = load(path)
    t, x, y, psi, delta = tr.time, tr.x, tr.y, tr.psi, tr.delta
    u, v, r = tr.channels["u"], tr.channels["v"], tr.channels["r"]
    ev: dict = {}

    # heading vs yaw rate, 5-s windows; windows spanning a heading jump the reader
    # flagged (psi_hat step glitches) are left out and counted
    h = 50
    psid, rbar = _win_rate(psi, t, h), _win_mean(r, t, h)
    ok = np.ones(len(psid), bool)
    for jump in tr.meta["heading_jumps"]:
        k = int(np.searchsorted(t, jump["t_s"]))      # the step is k-1 -> k
        ok[max(0, k - h):k] = False
    ev["psi_r_windows_excluded"] = float(1 - ok.mean())
    ev["psi_r_corr_all"] = float(np.corrcoef(psid, rbar)[0, 1])
    psid, rbar = psid[ok], rbar[ok]
    ev["psi_r_corr"] = float(np.corrcoef(psid, rbar)[0, 1])
    ev["psi_r_slope"] = float(np.sum(psid * rbar) / np.sum(rbar * rbar))

    # track derivative vs rotated body velocities, 2-s windows
    h = 20
    dx, dy = _win_rate(x, t, h), _win_rate(y, t, h)
    c, s = np.cos(psi), np.sin(psi)
    hyp = {
        "ned": (u * c - v * s, u * s + v * c),
        "v_flipped": (u * c + v * s, u * s - v * c),
        "xy_swapped": (u * s + v * c, u * c - v * s),
        "y_mirrored": (u * c - v * s, -(u * s + v * c)),
    }
    for name, (ex, ey) in hyp.items():
        exb, eyb = _win_mean(ex, t, h), _win_mean(ey, t, h)
        ev[f"track_rms_{name}"] = float(np.sqrt(np.mean((dx - exb) ** 2 + (dy - eyb) ** 2)))
    ev["track_speed_rms"] = float(np.sqrt(np.mean(dx * dx + dy * dy)))
    pm = 0.5 * (psi[h:] + psi[:-h])
    v_track = -dx * np.sin(pm) + dy * np.cos(pm)
    vb = _win_mean(v, t, h)
    ev["sway_corr"] = float(np.corrcoef(v_track, vb)[0, 1])
    ev["sway_slope"] = float(np.sum(v_track * vb) / np.sum(vb * vb))

    # rudder sign
    turn = np.abs(delta) > np.radians(5)
    ev["turn_delta_deg"] = float(np.degrees(delta[turn].mean())) if turn.any() else 0.0
    ev["turn_r"] = float(r[turn].mean()) if turn.any() else 0.0
    lags = range(0, 151, 5)                       # 0..15 s
    cc = [np.corrcoef(delta[:len(delta) - k] if k else delta, r[k:])[0, 1] for k in lags]
    ev["delta_r_lagcorr_max"] = float(np.max(cc))
    ev["delta_r_lagcorr_min"] = float(np.min(cc))

    # wind
    ut, gt = tr.channels["wind_speed"], tr.channels["wind_from"]
    ua, ga = tr.channels["wind_rel_speed"], tr.channels["wind_rel_angle"]
    for name, true_sign, side in (("from", -1, 1), ("true_to", 1, 1), ("port_positive", -1, -1)):
        wx, wy = true_sign * ut * np.cos(gt), true_sign * ut * np.sin(gt)   # air velocity
        wbx = wx * c + wy * s
        wby = -wx * s + wy * c
        ax, ay = wbx - u, wby - v                 # apparent air velocity, body frame
        ang = np.arctan2(-side * ay, -ax)          # direction it comes from
        ev[f"wind_angle_rms_{name}"] = float(np.sqrt(np.mean(_wrap(ang - ga) ** 2)))
        ev[f"wind_speed_rms_{name}"] = float(np.sqrt(np.mean((np.hypot(ax, ay) - ua) ** 2)))
    return ev


ids = [f.stem for f in FILES]


def test_all_41_runs_present():
    assert len(FILES) == 41
    assert len(TURNING) == 15 and len(ZIGZAG) == 9


@pytest.mark.parametrize("path", FILES, ids=ids)
def test_run_loads_through_the_map(path):
    tr = load(path)
    assert tr.meta["sample_rate_hz"] == pytest.approx(10.0)
    assert tr.meta["gaps"] == []
    assert tr.meta["declared"]["ship"].startswith("Esso Osaka 3 m model")
    assert set(tr.channels) == {"u", "v", "r", "wind_speed", "wind_from", "wind_rel_speed",
                                "wind_rel_angle"}
    expected_empty = 327 if path.stem == "zigzag_31-Jul-2020_13_50_28" else 0
    assert tr.meta["empty_rows_dropped"] == expected_empty
    assert tr.meta["ignored_columns"] == []
    # none of the reader's unit / sign / frame suspicions fire on the mapped channels
    suspicious = [w for w in tr.meta["warnings"]
                  if any(k in w for k in ("looks like", "track direction", "sign", "unit"))]
    assert suspicious == []
    assert np.abs(tr.delta).max() < np.radians(41)
    assert np.abs(tr.n).max() <= 20.0 + 1e-9         # rev/s (rpm would be 60 x)



@pytest.mark.parametrize("path", FILES, ids=ids)
def test_run_is_far_from_a_ship_at_rest(path):
    """Every run starts from rest, and every one moves: the slowest (a berthing, 0.13
    m/s at most) reaches 7.4 m from its median position, 15 x the reader's rest limit
    (positions tracked to about 2 mm)."""
    from shipman.io.trial.read import (REST_DISTANCE_M, REST_NOISE_FACTOR, REST_SPEED_MPS,
                                       position_noise)
    tr = load(path)
    reach = np.max(np.hypot(tr.x - np.median(tr.x), tr.y - np.median(tr.y)))
    assert reach > 14 * max(REST_DISTANCE_M, REST_NOISE_FACTOR * position_noise(tr.x, tr.y))
    assert np.nanmax(np.hypot(tr.channels["u"], tr.channels["v"])) > 2.5 * REST_SPEED_MPS

def test_trailing_empty_rows_are_the_last_327_lines():
    path = DATA / "data" / "zigzag" / "zigzag_31-Jul-2020_13_50_28.csv"
    tr = load(path)
    assert tr.meta["empty_rows"] == [[1703, 2029]]
    assert tr.meta["n_samples"] == 1701


@pytest.mark.parametrize("path", FILES, ids=ids)
def test_heading_rate_matches_yaw_rate(path):
    ev = evidence(path)
    assert ev["psi_r_corr_all"] > 0.95               # even with the glitches
    assert ev["psi_r_corr"] > 0.97
    assert 0.93 < ev["psi_r_slope"] < 1.07
    assert ev["psi_r_windows_excluded"] < 0.2


@pytest.mark.parametrize("path", FILES, ids=ids)
def test_position_frame_is_ned(path):
    ev = evidence(path)
    ned = ev["track_rms_ned"]
    assert ned < 0.15 * ev["track_speed_rms"]
    for alt in ("v_flipped", "xy_swapped", "y_mirrored"):
        assert ev[f"track_rms_{alt}"] > 2.0 * ned, alt
    assert ev["sway_corr"] > 0.9
    assert 0.6 < ev["sway_slope"] < 1.1


@pytest.mark.parametrize("path", TURNING, ids=[f.stem for f in TURNING])
def test_positive_rudder_turns_to_starboard(path):
    ev = evidence(path)
    assert abs(ev["turn_delta_deg"]) > 10
    assert np.sign(ev["turn_delta_deg"]) == np.sign(ev["turn_r"])
    assert abs(ev["turn_r"]) > 0.015                   # rad/s, a real turn


@pytest.mark.parametrize("path", FILES, ids=ids)
def test_rudder_leads_yaw_rate_with_positive_correlation(path):
    ev = evidence(path)
    floor = 0.5 if path in ZIGZAG or path in TURNING else 0.15
    assert ev["delta_r_lagcorr_max"] > floor
    assert ev["delta_r_lagcorr_max"] > -ev["delta_r_lagcorr_min"]


@pytest.mark.parametrize("path", FILES, ids=ids)
def test_wind_conventions(path):
    ev = evidence(path)
    assert ev["wind_angle_rms_from"] < 0.02            # rad
    assert ev["wind_speed_rms_from"] < 0.02            # m/s
    assert ev["wind_speed_rms_true_to"] > 0.05
    assert ev["wind_angle_rms_port_positive"] > 0.5


if __name__ == "__main__":                              # print the evidence table
    import pandas as pd
    pd.set_option("display.width", 250)
    pd.set_option("display.max_columns", 40)
    pd.set_option("display.max_rows", 100)
    rows = {f.stem[:30]: evidence(f) for f in FILES}
    table = pd.DataFrame(rows).T
    table["ned_over_speed"] = table.track_rms_ned / table.track_speed_rms
    for alt in ("v_flipped", "xy_swapped", "y_mirrored"):
        table[f"{alt}_over_ned"] = table[f"track_rms_{alt}"] / table.track_rms_ned
    print(table.round(4).to_string())
    print(table.agg(["min", "max"]).T.round(4).to_string())
