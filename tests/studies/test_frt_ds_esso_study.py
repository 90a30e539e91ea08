"""The real-data study (studies/frt_ds_esso.py): its split and what it measures about the pond.

The recorded turning circles of the Esso Osaka model drift downwind.  Measured on the three
runs below (centres 360 deg apart, MSC/Circ.1053): 2.9-3.5 cm/s, 2.1-2.5 % of the run's mean
true wind (1.4-1.7 m/s), 6-24 deg from the direction it blows towards.  The particulars-only
model does not drift without the wind (0.06-0.13 cm/s); with the logged wind through the
ship file's windage it drifts 1.8-2.6 cm/s (60-78 % of the recorded) in the wind's
direction.  A drift of 3 cm/s that a model leaves out grows to 1.8 m at the end of a 60-s
horizon.
"""

import importlib.util
import sys

import numpy as np
import pytest

from _paths import ROOT

DATA = ROOT.parent / "shared" / "data" / "frt-ds-esso" / "data"
pytestmark = pytest.mark.skipif(not DATA.exists(), reason="FRT-DS-ESSO data absent")


@pytest.fixture(scope="module")
def study():
    spec = importlib.util.spec_from_file_location("frt_ds_esso", ROOT / "studies" / "frt_ds_esso.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


def _angle(a, b):
    return abs((a - b + 180.0) % 360.0 - 180.0)


def test_held_out_runs_are_neither_trained_on_nor_the_same_recording(study):
    held = {f"{p.parent.name}/{p.name}" for p in study.held_out()}
    assert held and not held & set(study.TRAIN)
    for a, b in study.SAME_RECORDING.items():
        assert not ({a, b} <= held | set(study.TRAIN) and (a in held) != (b in held))
    assert all((DATA / p).exists() for p in study.TRAIN)


def test_approaches_end_before_the_speed_settles(study):
    """The approach of 14-Sep 14:16:04 (10 rps from rest, 120 s) ends at 0.345 m/s still
    rising; its exponential settles towards 0.41 m/s (measured 0.407, time constant 62 s).
    A zigzag without 60 s of constant rps before its execute gives no row."""
    from shipman.io.ship import load_ship
    ship = load_ship(study.SHIP)
    rows = study.approach_settling([DATA / "turning" / "turn_14-Sep-2020_14_16_04.csv",
                                    DATA / "zigzag" / "zigzag_31-Jul-2020_13_14_21.csv"],
                                   {"particulars only": ship})
    assert len(rows) == 1
    name, rps, approach, u_exec, settles, tau, settled = rows[0]
    assert rps == pytest.approx(10.0) and approach == pytest.approx(120.0, abs=2.0)
    assert u_exec == pytest.approx(0.345, abs=0.005)
    assert 0.39 < settles < 0.43 and 45.0 < tau < 80.0
    # the particulars' straight-running balance at the same rps (measured 0.364 m/s)
    assert settled["particulars only"] == pytest.approx(0.364, abs=0.005)


@pytest.mark.slow
def test_recorded_circles_drift_downwind_and_the_windless_model_does_not(study):
    from shipman.io.ship import load_ship
    runs = ["turn_14-Sep-2020_14_16_04.csv", "turn_14-Oct-2020_15_21_57.csv",
            "turn_14-Sep-2020_14_50_41.csv"]
    rows = study.circle_drift_table(load_ship(study.SHIP), [DATA / "turning" / r for r in runs])
    assert [r[0] for r in rows] == runs                  # each turns 540 deg or more
    for name, (rec, rec_to), (wind, wind_to), sims in rows:
        assert 0.02 < rec < 0.05, name                    # 2-5 cm/s
        assert 0.015 < rec / wind < 0.035, name           # 1.5-3.5 % of the true wind
        assert _angle(rec_to, wind_to) < 30.0, name       # downwind
        assert sims[None][0] < 0.003, name                # no wind, no drift
        with_wind, to = sims[1.0]
        assert 0.3 * rec < with_wind < 0.95 * rec, name   # the windage explains part of it
        assert _angle(to, wind_to) < 30.0, name


@pytest.mark.slow
def test_the_pond_identification_names_the_logged_wind_and_predicts_held_out_turns(study, tmp_path):
    """The study's identification (9 whole logs in 60-s windows): the claim tests are
    cluster-robust over the logs, and the wind the logs recorded is named (measured: windage
    scale 0.90 +- 0.08, position RMSD 1.10 -> 0.61 m); with it the identified model predicts
    held-out turns of another day better than the particulars-only model, open loop from
    the execute."""
    from shipman.io.ship import load_ship
    summary, path = study.identify(tmp_path / "fit")
    d = summary["diagnosis"]
    assert d["verdict"] == "wind"
    (wind,) = d["effects"]
    scale, std = wind["parameters"]["scale"], wind["std"]["scale"]
    assert 0.7 < scale < 1.3 and std < 0.2 * scale
    assert any("cluster-robust over the 9 logs" in w for w in summary["fit"]["warnings"])
    assert summary["rmsd"]["final"]["position_m"] < 0.8 * summary["rmsd"]["coefficients_only"]["position_m"]
    ident = load_ship(path / "ship.identified.yaml")
    env = study.replay_environment(ident, d)
    held = [DATA / "turning" / r for r in ("turn_14-Oct-2020_14_56_07.csv", "turn_14-Oct-2020_15_06_53.csv",
                                             "turn_14-Oct-2020_15_21_57.csv")]
    before = study.rmsd_table(load_ship(study.SHIP), held)
    after = study.rmsd_table(ident, held, env)
    # measured: 3.94 -> 1.51 m, 36.6 -> 5.4 deg; 5.48 -> 4.46 m, 55.7 -> 7.2 deg;
    # 4.92 -> 2.75 m, 95.7 -> 12.8 deg
    for b, a in zip(before, after):
        assert a[1] < b[1] and a[2] < 0.25 * b[2], (b, a)
    assert np.mean([a[1] / b[1] for b, a in zip(before, after)]) < 0.8


@pytest.mark.slow
def test_the_horizon_error_is_mostly_a_drift_that_does_not_follow_the_wind(study):
    """The 60-s horizon of the identified model (the committed fixture of the full-scale
    study) with the logged wind, on the held-out runs: each window's error taken as a drift
    b t leaves 0.35 m of the median 0.88 m; the model's speed starts right (0.2 cm/s) and
    is off by 2.2 cm/s at the window's end; the drift, 2.1 cm/s, is not a downwind push
    the windage misses (its downwind part -0.26 cm/s, correlation with the wind speed
    -0.16).  The heading is 8.3 deg off at the window's end, and the logged wind, yaw rate
    and rudder explain 5 % of the rate its error grows at."""
    from shipman.io.ship import load_ship
    ship = load_ship(ROOT / "tests" / "studies" / "data" / "esso_osaka_identified.yaml")
    env = study.replay_environment(ship, {"effects": [{"name": "wind",
                                                       "parameters": {"scale": 1.0}}]})
    held = study.held_out()
    shape = study.horizon_drift(ship, held, env)
    total, left = (np.array([r[i] for r in shape["runs"]]) for i in (1, 2))
    assert total == pytest.approx(study.horizon_table(ship, held, env))   # the table's RMSD
    assert np.all(left < 0.65 * total) and np.median(left) < 0.45 * np.median(total)
    assert np.median(np.abs(shape["speed_start"])) < 0.005 < np.median(np.abs(shape["speed_end"]))
    drift = np.hypot(shape["downwind"], shape["crosswind"])
    assert 0.01 < np.median(drift) < 0.04
    assert abs(np.median(shape["downwind"])) < 0.25 * np.median(drift)
    assert abs(shape["corr_downwind_wind"]) < 0.4
    assert 4.0 < np.median(np.abs(shape["heading_end"])) < 15.0
    assert shape["heading_rate_explained"] < 0.25


@pytest.mark.slow
def test_the_open_loop_error_is_mostly_one_drift_per_run(study):
    """Open loop from the execute, same fixture model and wind: one drift b t per run
    leaves 0.82 m of the median 2.58 m (a uniform current of |b| 1.9 cm/s, a different one
    in each run, would explain the rest); on the 14-Oct turns the log drifts further
    downwind than the model in 6 of 7 (-0.4 to -2.0 cm/s, about 0.6 % of the wind), on
    the zigzags of 31 Jul the sign is mixed."""
    from shipman.io.ship import load_ship
    ship = load_ship(ROOT / "tests" / "studies" / "data" / "esso_osaka_identified.yaml")
    env = study.replay_environment(ship, {"effects": [{"name": "wind",
                                                       "parameters": {"scale": 1.0}}]})
    held = study.held_out()
    whole = study.horizon_drift(ship, held, env, horizon_s=None)
    assert len(whole["downwind"]) == len(held)                     # one window per run
    total, left = (np.array([r[i] for r in whole["runs"]]) for i in (1, 2))
    assert np.median(left) < 0.4 * np.median(total)
    october = np.array(["14-Oct" in p.name for p in held])
    assert np.sum(whole["downwind"][october] < 0) >= october.sum() - 1
    assert np.any(whole["downwind"][~october] > 0) and np.any(whole["downwind"][~october] < 0)


@pytest.mark.slow
def test_a_current_fitted_to_the_approach_does_not_predict_the_manoeuvre(study):
    """The per-run drift cannot be known from the run's own approach: a current fitted to
    each held-out approach (fixture model, logged wind) takes up the model's error in
    accelerating from rest (approach RMSD median 1.92 -> 0.61 m) with currents far larger
    than the drift of the manoeuvre, and the open loop from the execute gets worse
    (median 2.41 -> 11.8 m)."""
    from shipman.io.ship import load_ship
    ship = load_ship(ROOT / "tests" / "studies" / "data" / "esso_osaka_identified.yaml")
    env = study.replay_environment(ship, {"effects": [{"name": "wind",
                                                       "parameters": {"scale": 1.0}}]})
    rows = study.approach_current(ship, study.held_out(), env)
    assert len(rows) >= 8 and all(r[1] >= 30.0 for r in rows)
    without, fitted = (np.array([r[i] for r in rows]) for i in (2, 3))
    assert np.all(fitted <= without + 1e-9) and np.median(fitted) < 0.5 * np.median(without)
    assert np.median([r[4] for r in rows]) > 0.03               # > the manoeuvre's 2 cm/s drift
    assert np.median([r[7] for r in rows]) > 2.0 * np.median([r[6] for r in rows])
