"""Coefficients from principal particulars, checked against measured coefficient sets,
free-running model data (FRT-DS-ESSO) and the full-scale Esso Osaka trial.

Summary of what particulars-only estimation achieves here:

- KVLCC2 (CB 0.81): added masses within 1 % (Zhou); 35-deg turn advance 2.84 L, tactical
  diameter 2.65 L against 3.08 / 3.12 L with the measured coefficients (-8 %, -15 %).
- Esso Osaka 3 m model at 10 rps: steady speed 0.36 m/s (logs: 0.22-0.40 m/s before the
  rudder is put over); from rest it accelerates smoothly.  35-deg turn, times to
  90/180/270/360 deg 5-25 % longer than in the free-running runs.
- Esso Osaka full scale, 35-deg port turn from 7.7 kn: times 70-85 % longer than the
  trial (Mikelis & Taylor Fig. 7: 262/512/820/1150 s; simulated 437/903/1473/2089 s).
  The full-scale estimate has a light propeller loading (R'_0 = 0.0069 from ITTC-57
  friction at Re = 2.6e9 against 0.020 at model scale) and loses too much speed in the
  turn (steady speed 0.19 of the approach speed).  A 20 % agreement is *not* reached;
  that test is an expected failure (strict) so that an improvement shows up.  R'_0 at
  the approach speed with the ITTC-78 roughness allowance (0.0082 instead of 0.0069)
  leaves +62/+72/+74/+75 %, and scaling the 3 m particulars-only model with all ITTC-78
  corrections +55/+66/+69/+70 % (studies/esso_osaka_full_scale.py).
"""

from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.optimize import brentq

from shipman.analysis.measures import turning_measures
from shipman.engine import Actuators, simulate
from shipman.io.ship import load_ship, ship_from_dict
from shipman.models import get_model
from shipman.models.base import IN, IU, N_STATES
from shipman.models.mmg import COEFFICIENTS
from shipman.physics import estimation as est
from shipman.programs import Constant

ROOT = Path(__file__).resolve().parents[2]
SHIPS = ROOT / "ships"
FRT = ROOT.parent / "shared" / "data" / "frt-ds-esso" / "data" / "turning"
KV = yaml.safe_load((SHIPS / "kvlcc2_l7.yaml").read_text())


def _particulars_only(path):
    data = yaml.safe_load(Path(path).read_text())
    data.pop("coefficients", None)
    return ship_from_dict(data)


def _turn(ship, delta_deg, u0, n, duration, dt):
    m = get_model(ship.model)
    x0 = np.zeros(N_STATES)
    x0[IU], x0[IN] = u0, n
    res = simulate(m, m.parameters(ship), x0, Constant(np.radians(delta_deg), n), duration, dt,
                   Actuators.from_ship(ship))
    d = res.member(0)
    return turning_measures(d["time"], d["x"], d["y"], d["psi"], d["u"], d["v"], d["r"]), d


def test_added_masses_zhou_kvlcc2():
    p = KV["particulars"]
    a = est.added_masses(p["Lpp_m"], p["B_m"], p["T_m"], p["CB"], 1000.0 * p["displacement_m3"],
                         1000.0)
    assert a["my"] == pytest.approx(0.223, rel=0.01)
    assert a["Jz"] == pytest.approx(0.011, rel=0.02)     # radius proportional to L
    assert a["mx"] == pytest.approx(0.0145, rel=0.01)    # 0.05 m (measured 0.022)


def test_linear_derivatives_kvlcc2():
    p, c = KV["particulars"], KV["coefficients"]
    h = est.hull_derivatives(p["Lpp_m"], p["B_m"], p["T_m"], p["CB"], mx=c["mx"], my=c["my"])
    assert h["Yv"] == pytest.approx(c["Yv"], rel=0.35)
    assert h["Yr"] == pytest.approx(c["Yr"], rel=0.20)
    assert h["Nv"] == pytest.approx(c["Nv"], rel=0.10)
    assert h["Nr"] == pytest.approx(c["Nr"], rel=0.15)
    for k in ("Yvvv", "Yvrr", "Nvvr", "Nrrr"):            # signs of the main cubic terms
        assert np.sign(h[k]) == np.sign(c[k]), k


def test_interaction_kvlcc2():
    p, c = KV["particulars"], KV["coefficients"]
    i = est.interaction(p["Lpp_m"], p["B_m"], p["CB"], c["wP0"])
    assert i["epsilon"] == pytest.approx(c["epsilon"], rel=0.1)
    assert i["kappa"] == pytest.approx(c["kappa"], rel=0.1)
    assert i["tR"] == pytest.approx(c["tR"], rel=0.05)


def test_loader_marks_estimates_and_keeps_given_values():
    ship = load_ship(SHIPS / "esso_osaka_model.yaml")
    assert set(ship.estimated) == set(COEFFICIENTS)
    data = yaml.safe_load((SHIPS / "esso_osaka_model.yaml").read_text())
    data["coefficients"] = {"wP0": 0.60, "Nr": -0.05}
    partial = ship_from_dict(data)
    assert partial.coefficients["Nr"] == -0.05 and "Nr" not in partial.estimated
    assert partial.coefficients["wP0"] == 0.60
    assert partial.coefficients["epsilon"] == pytest.approx(2.26 - 1.82 * 0.40)  # uses given wP0


def test_a_ship_file_that_cannot_be_estimated_yet_says_why_in_one_line():
    """A missing rudder block stops the estimate: the user reads what to fix, not
    39 lines of 'coefficients.X: missing and cannot be estimated'."""
    from shipman.errors import InputError
    data = yaml.safe_load((SHIPS / "esso_osaka_model.yaml").read_text())
    del data["rudder"]
    with pytest.raises(InputError) as err:
        ship_from_dict(data)
    problems = err.value.problems
    assert any(p.startswith("rudder.max_deg: missing") for p in problems)
    est_lines = [p for p in problems if p.startswith("coefficients")]
    assert len(est_lines) == 1 and "once the problems above are fixed" in est_lines[0]
    assert len(problems) == 3


def test_particulars_whose_estimates_are_beyond_any_ship_are_refused():
    """A draught of 1e-128 m (a unit slip taken to the extreme) estimates coefficients of
    1e125: refused at load, as the same values given in the file are, with the
    particulars named, instead of a ship whose written file would not read back."""
    from shipman.errors import InputError
    data = yaml.safe_load((SHIPS / "esso_osaka_model.yaml").read_text())
    # the hull, its mass, propeller and rudder shrunk alike in depth: proportions a ship
    # has (a propeller twice the draught, say, is refused before any estimate)
    f = 1.8632141068234728e-128 / data["particulars"]["T_m"]
    for k in ("T_m", "mass_kg", "D_P_m", "H_R_m", "A_R_m2"):
        data["particulars"][k] *= f
    with pytest.raises(InputError) as err:
        ship_from_dict(data)
    assert any(p.startswith("particulars: estimating") and "beyond any ship" in p
               for p in err.value.problems), err.value.problems


def test_kvlcc2_from_particulars_turning():
    ship = _particulars_only(SHIPS / "kvlcc2_l7.yaml")
    m, _ = _turn(ship, 35.0, 1.179, 11.85, 150.0, 0.1)
    # measured coefficients: 3.08 L / 3.12 L (test_mmg); estimate 2.84 / 2.65 L
    assert m["advance_m"] / 7.0 == pytest.approx(3.08, rel=0.12)
    assert m["tactical_diameter_m"] / 7.0 == pytest.approx(3.12, rel=0.20)


def test_esso_osaka_model_from_rest():
    ship = load_ship(SHIPS / "esso_osaka_model.yaml")
    m = get_model("mmg")
    P = m.parameters(ship)
    x0 = np.zeros(N_STATES)
    x0[IN] = 10.0
    res = simulate(m, P, x0, Constant(0.0, 10.0), 500.0, 0.2, Actuators.from_ship(ship))
    assert res.status[0].ok
    u = res.member(0)["u"]
    assert np.all(np.isfinite(u)) and u[0] == 0.0
    assert np.all(np.diff(u) > -1e-12)                         # smooth, monotone
    assert 0.30 < u[-1] < 0.55
    assert u[-1] == pytest.approx(m.surge_equilibrium(10.0, P), rel=1e-3)
    assert np.all(np.isfinite(m.accelerations(np.zeros((1, N_STATES)), np.zeros(1),
                                              np.full(1, 10.0), P)))


FRT_RUNS = {  # run: (rudder [deg], times to 90/180/270/360 deg in the log [s])
    "turn_14-Sep-2020_13_39_32.csv": (35.0, (32.5, 66.0, 98.6, 131.7)),
    "turn_14-Sep-2020_14_16_04.csv": (-35.0, (27.9, 57.3, 89.7, 125.0)),
}


@pytest.mark.skipif(not FRT.exists(), reason="FRT-DS-ESSO data not available")
@pytest.mark.parametrize("run", sorted(FRT_RUNS))
def test_esso_osaka_model_turning_vs_free_running_data(run):
    """35-deg turns at 10 rps of the 3 m model (outdoor pond, 1-2 m/s wind)."""
    import pandas as pd

    log = pd.read_csv(FRT / run).dropna()
    delta, times = FRT_RUNS[run]
    d = np.degrees(log["delta_rudder [rad]"].to_numpy())
    k = np.argmax(np.abs(d) > 15.0)
    k = k - np.argmax(np.abs(d[k::-1]) < 2.0)                # execute
    u0 = float(log["u_velo [m/s]"].to_numpy()[k])
    ship = load_ship(SHIPS / "esso_osaka_model.yaml")
    m, _ = _turn(ship, delta, u0, 10.0, 220.0, 0.05)
    sim = np.array([m["time_to_90_s"], m["time_to_180_s"], m["time_to_270_s"], m["time_to_360_s"]])
    rel = sim / np.array(times) - 1.0
    assert np.all(rel > -0.15) and np.all(rel < 0.35), rel


TRIAL = np.array([262.0, 512.0, 820.0, 1150.0])        # Mikelis & Taylor Fig. 7, trial
MIKELIS_SIM = np.array([258.0, 515.0, 829.0, 1155.0])  # their (tuned) simulation


@pytest.fixture(scope="module")
def esso_full_scale_turn():
    ship = load_ship(SHIPS / "esso_osaka.yaml")
    assert len(ship.estimated) == len(COEFFICIENTS)
    m = get_model("mmg")
    P = m.parameters(ship)
    u0 = 7.7 * 1852.0 / 3600.0
    rpm = brentq(lambda x: m.surge_equilibrium(x / 60.0, P, u_guess=u0) - u0, 10.0, 90.0)
    assert rpm == pytest.approx(ship.particulars["nominal_rpm"], rel=0.01)
    meas, _ = _turn(ship, -35.0, u0, rpm / 60.0, 2400.0, 2.0)
    assert meas["side"] == "port"
    return np.array([meas["time_to_90_s"], meas["time_to_180_s"], meas["time_to_270_s"],
                     meas["time_to_360_s"]])


def test_esso_osaka_full_scale_times_honest_bound(esso_full_scale_turn):
    """Particulars-only estimate: 437/903/1473/2089 s against the trial's 262/512/820/1150 s
    (+67/+76/+80/+82 %).  Checked: slower than the trial by 40-100 %, increments growing
    (speed loss), order of magnitude right."""
    rel = esso_full_scale_turn / TRIAL - 1.0
    assert np.all(rel > 0.4) and np.all(rel < 1.0), rel
    assert np.all(np.diff(esso_full_scale_turn) > 0)


@pytest.mark.xfail(strict=True, reason="particulars-only full-scale estimate turns 70-85 % "
                   "slower than the Esso Osaka trial (see module docstring)")
def test_esso_osaka_full_scale_times_within_20_percent(esso_full_scale_turn):
    assert esso_full_scale_turn == pytest.approx(TRIAL, rel=0.20)
