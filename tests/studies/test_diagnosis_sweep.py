"""The diagnosis on drawn cases (studies/diagnosis_sweep.py): the ones the screening's
probes were added for."""

import importlib
import sys

import numpy as np
import pytest

from _paths import ROOT


@pytest.fixture(scope="module")
def study():
    # imported by name: the sweep's worker processes are spawned and import it again
    sys.path.insert(0, str(ROOT / "studies"))
    return importlib.import_module("diagnosis_sweep")


def test_the_draw_is_seeded_and_varies_what_matters(study):
    specs = [study.draw(i) for i in range(40)]
    assert [s["trials"]["trial"] for s in specs[:3]] == [study.draw(i)["trials"]["trial"] for i in range(3)]
    assert {s["ship"] for s in specs} == set(study.SHIPS)
    assert {next(iter(s["effect"]), "none") for s in specs} == set(study.EFFECTS)
    assert all(s["trials"]["trial"].kind == "zigzag" for s in specs if "rudder_bias" in s["effect"])
    for s in specs:                      # the truth is never the file the fit starts from
        (name, value), = s["coefficients"].items()
        assert value != pytest.approx(study.load_ship_coefficient(s["ship"], name), rel=1e-9)


def test_the_wide_draw_reaches_beyond_the_tuned_cases(study):
    """--wide: RTK to DGPS noise, three sample intervals, two coefficients changed."""
    specs = [study.draw(i, 5, wide=True) for i in range(60)]
    gps = [s["noise"]["gps"] * s["scale"] for s in specs]      # full scale
    assert min(gps) >= 0.05 and max(gps) <= 3.0 and min(gps) < 0.2 and max(gps) > 1.5
    assert {round(s["trials"]["trial"].dt_s * s["scale"] ** 0.5, 6) for s in specs} == {0.5, 1.0, 2.0}
    for s in specs:
        assert len(s["coefficients"]) == 2
        for name, value in s["coefficients"].items():
            file_value = study.load_ship_coefficient(s["ship"], name)
            assert value != pytest.approx(file_value, rel=1e-9)
            assert abs(value / file_value - 1.0) <= 0.25


def test_the_draw_with_more_effects_adds_waves_a_gyro_offset_and_a_turning_stream(study):
    """--more: every effect of MORE_EFFECTS is drawn, within the ranges the docstring says."""
    from shipman.io.ship import load_ship
    specs = [study.draw(i, 3, more=True) for i in range(80)]
    assert {next(iter(s["effect"]), "none") for s in specs} == set(study.MORE_EFFECTS)
    for s in specs:
        (kind, p), = s["effect"].items() or [("none", {})]
        L = load_ship(ROOT / "ships" / s["ship"]).L
        if kind == "waves":
            assert 1.5 <= p["height_m"] * s["scale"] <= 4.0
            assert 0.6 <= p["wavelength_m"] / L <= 1.4
        elif kind == "heading_bias":
            assert 1.0 <= abs(p["offset_deg"]) <= 3.0
        elif kind == "tidal_current":
            turn = abs((p["set_end_deg"] - p["set_start_deg"] + 180.0) % 360.0 - 180.0)
            assert 30.0 <= turn <= 90.0 and p["speed_end_mps"] > p["speed_start_mps"]


def test_a_gyro_offset_is_in_the_logged_heading_only(tmp_path):
    """trials/generate_concealed.py: a heading_bias effect adds its offset to the logged
    heading and leaves the track alone.  Made in a fresh interpreter: the generator
    registers its own ship model (rudder stall), which the suite's other tests must not
    see."""
    import subprocess
    import pandas as pd
    code = f"""
import sys
sys.path.insert(0, {str(ROOT / "trials")!r})
from pathlib import Path
import generate_concealed as G
from shipman.manoeuvres import Manoeuvre
m = Manoeuvre("turning", rudder_deg=20.0, speed_kn=12.0, heading_deg=359.0, duration_s=200.0,
              dt_s=2.0)
noise = dict(gps=0.0, heading=0.0, rudder=0.0, rpm=0.0, speed=0.0, yaw_rate=0.0)
for label, effect in (("plain", {{}}), ("biased", {{"heading_bias": {{"offset_deg": 2.5}}}})):
    out = Path({str(tmp_path)!r}) / label
    (out / "truth").mkdir(parents=True)
    G.make_multi("c", dict(ship="s175.yaml", coefficients={{}}, trials={{"t": m}}, effect=effect,
                           noise=noise, seed=7, params="auto"), out)
"""
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True, timeout=120)
    a, b = (pd.read_csv(tmp_path / label / "c.csv") for label in ("plain", "biased"))
    assert np.allclose((b["heading_deg"] - a["heading_deg"] + 180.0) % 360.0 - 180.0, 2.5)
    assert np.allclose(b["x_m"], a["x_m"]) and np.allclose(b["y_m"], a["y_m"])


@pytest.mark.slow
def test_waves_from_where_the_score_cannot_see_are_found_from_a_probe(study):
    """--more seed 20, case 2: an S-175 35-deg turn at 6.8 kn in 2.1 m waves 0.77 L long
    from 237 deg, Y_v changed.  Started from no waves alone the fit was stopped at 1.3 m
    from 304 deg and nothing was named (178 m left); from the best probe it reaches the
    truth at the GNSS noise."""
    (r,) = study.sweep([2], seed=20, workers=1, more=True)
    assert r["verdict"] == "waves" and r["value_ok"], r
    assert r["rmsd"][1] < 1.5 * 2 ** 0.5 * r["gps"]


@pytest.mark.slow
def test_winds_and_shallow_water_the_screening_once_missed_are_named(study):
    """Cases of seed 0 that were named wrongly before the probes: an unlogged wind on an
    S-175 zigzag 10/10 (named none), shallow water on the 7-m KVLCC2's zigzag and on the
    particulars-only Esso Osaka's turn (a position offset named instead).  One worker: the
    suite's own workers take the cores."""
    rows = study.sweep([2, 7, 8], workers=1)
    for r in rows:
        assert r["verdict"] == r["truth"] and r["value_ok"], r


@pytest.mark.slow
def test_the_best_fitting_candidate_wins_not_the_fastest(study):
    """Cases of seed 1 that a race stopped after 8 iterations got wrong: a rudder bias on
    the Esso 190k's zigzag 10/10 (wind+current named), an unlogged wind on the particulars-
    only Esso Osaka's 20-deg turn (waves+current).  Each was behind after 8 iterations and
    ahead once converged."""
    rows = study.sweep([22, 34], seed=1, workers=1)
    for r in rows:
        assert r["verdict"] == r["truth"] and r["value_ok"], r


@pytest.mark.slow
def test_an_effect_that_takes_a_fit_near_the_noise_to_it_is_claimed_unless_a_coefficient_can(study):
    """Seed 2, case 4: shallow water at h/T 1.5 under an S-175 turn whose coefficients-only
    fit was already near the GNSS noise (3.02 m against 2.9 m): the RMSD fell 6 % only, so
    it went unclaimed.  Seed 0, case 37: no effect, the S-175's Y_v changed and not fitted;
    shallow water at h/T 3.4 explains three quarters of the excess too, but Y_v as well."""
    rows = study.sweep([4], seed=2, workers=1) + study.sweep([37], seed=0, workers=1)
    for r in rows:
        assert r["verdict"] == r["truth"] and r["value_ok"], r


@pytest.mark.slow
def test_a_coefficient_the_data_still_ask_for_joins_the_final_fit(study):
    """Seed 3, case 13: an S-175 zigzag in a 0.52 m/s current with Y_v changed; --params
    auto chose epsilon, k0 and N_r and the current came out 0.06 m/s off, eight of its
    standard errors.  Seed 1, case 0: a rudder bias with the 7-m KVLCC2's N_r changed and
    not fitted, 0.26 deg off.  With the effect in the model the data ask for the changed
    coefficient, and the final fit holds it."""
    rows = study.sweep([13], seed=3, workers=1) + study.sweep([0], seed=1, workers=1)
    for r in rows:
        assert r["verdict"] == r["truth"] and r["value_ok"], r


@pytest.mark.slow
def test_an_unlogged_wind_away_from_the_best_probe_is_found(study):
    """Seed 3, case 1: an S-175 zigzag with a 13.4 m/s wind from 154 deg, whose best probe
    came from ahead (its fit stopped at 19 m/s from 345, and waves were named); seed 2,
    case 26: a KVLCC2 zigzag with 14.9 m/s from 207 deg, between the probes of 1.5 and 3
    design speeds (left at 0.4 m/s, waves named)."""
    rows = study.sweep([1], seed=3, workers=1) + study.sweep([26], seed=2, workers=1)
    for r in rows:
        assert r["verdict"] == r["truth"] and r["value_ok"], r


@pytest.mark.slow
def test_an_effect_the_unfitted_coefficients_could_be_is_not_claimed(study):
    """Claimed before the test against the coefficients not fitted: a 0.5 m/s wind on the
    7-m KVLCC2 zigzag where there was none (seed 0, case 24), a 0.004 m/s current beside
    a 2.7 m/s wind there (seed 3, case 22), shallow water at h/T 4.6 beside a current on
    an S-175 turn (seed 3, case 35); each with the drawn coefficient not fitted."""
    rows = study.sweep([24], seed=0, workers=1) + study.sweep([22, 35], seed=3, workers=1)
    for r in rows:
        assert r["verdict"] == r["truth"] and r["value_ok"], r


@pytest.mark.slow
def test_shallow_water_the_coefficients_absorbed_to_the_noise_is_named(study):
    """Shallow water under a zigzag whose coefficients-only fit reached the GNSS noise by
    taking a hull coefficient far from its file value: seed 4, case 29 (S-175 at h/T
    1.51, Y_v at 2.2 times its file value; seed 2 cases 16 and 32 were alike).  Named
    none while the depth had to lower the RMSD by 15 % or explain half of an excess the
    noise hid; the coefficients back near their prior (prior penalty 15.6 lower) now
    count as the evidence."""
    rows = study.sweep([29], seed=4, workers=1)
    for r in rows:
        assert r["verdict"] == r["truth"] and r["value_ok"], r


@pytest.mark.slow
def test_a_steady_current_is_not_named_a_tidal_stream_once_the_coefficients_join(study):
    """--wide seed 10, case 36: a steady current at 0.23 m GNSS noise under a KVLCC2 turn
    with N_r and N_v changed (case 39, an S-175 zigzag, was alike), named a tidal stream
    whose start and end agreed within their errors once the final fit held the
    coefficients the data asked for: the nesting is tested again there."""
    rows = study.sweep([36], seed=10, workers=1, wide=True)
    for r in rows:
        assert r["verdict"] == r["truth"] and r["value_ok"], r


@pytest.mark.slow
def test_a_current_is_kept_when_it_stands_out_beside_the_coefficients_the_data_ask_for(study):
    """--wide seed 11, case 34: a 0.32 m/s current under an Esso 190k zigzag at 0.07 m GNSS
    noise, with N_ccd and Y_uv changed and not among the sensitivities' picks, was removed
    by elimination (robust Wald 4.3 against 13.8, the unfitted coefficients' misfit
    correlated along the run) and the verdict was none at 8.4 m; with the coefficients the
    data ask for beside it, the current stands out and is named."""
    (r,) = study.sweep([34], seed=11, workers=1, wide=True)
    assert r["verdict"] == r["truth"] == "current" and r["value_ok"], r


@pytest.mark.slow
def test_a_rudder_bias_far_from_the_file_values_is_probed_and_not_taken_for_wind(study):
    """--wide seed 10, case 8: a 2.41 deg rudder bias on an S-175 zigzag with Y_v and N_v
    7 and 21 % off, 2.8 km from the file's values: the score at zero bias predicted a
    chi-square drop of 41, the bias was not fitted in the first round and a 17 m/s wind
    took its place (wind+current).  With the probes the bias is found; the 0.12 m/s
    current then added along the course is model error (Y_r with N_v explain it, the best
    pair, where the best two one by one did not)."""
    (r,) = study.sweep([8], seed=10, workers=1, wide=True)
    assert r["verdict"] == r["truth"] == "rudder_bias" and r["value_ok"], r


@pytest.mark.slow
def test_a_current_the_chosen_coefficients_hid_is_found_on_a_second_pass(study):
    """--wide seed 12, case 10: an S-175 turn in a 0.65 m/s current with Y_v and N_r
    changed; epsilon and k0 fitted left 19 m at 0.07 m GNSS noise and the current was not
    even fitted (none).  The second pass, with the coefficients the data ask for, names
    it."""
    (r,) = study.sweep([10], seed=12, workers=1, wide=True)
    assert r["verdict"] == r["truth"] == "current" and r["value_ok"], r


@pytest.mark.slow
def test_a_wind_and_waves_that_fit_alike_are_told_apart_beside_the_coefficients(study):
    """--wide seed 13, case 32: a KVLCC2 zigzag at 7.9 kn in an 11.1 m/s wind from 010
    deg, N_r and N_v changed and not fitted.  The race ended with regular waves 1.2 % below
    the wind (chi-square 5922 against 5992) and named them; beside the coefficients the
    data ask for (N_r beside the wind, kappa beside the waves) the wind fits better."""
    (r,) = study.sweep([32], seed=13, workers=1, wide=True)
    assert r["verdict"] == r["truth"] == "wind" and r["value_ok"], r
