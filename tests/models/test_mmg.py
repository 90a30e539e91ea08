"""MMG standard method (3 DOF): KVLCC2 against published results, conventions, low speed.

Published KVLCC2 L7 35-degree turning (Yasukawa & Yoshimura 2015, J. Mar. Sci. Technol.
20:37-52, Table 4; side not stated): MMG
simulation advance 3.31 L, tactical diameter 3.36 L; free-running test 3.25 L / 3.34 L;
an independent re-simulation of the same coefficient set at 1.179 m/s and 11.85 rps:
3.08/3.09 L and 3.12/3.10 L (starboard/port), about 7 % below the paper's values (which
depend on R'_0, n_P, x'_P and the rudder rate).  This implementation reproduces the
re-simulation to 1 %, and is checked against the paper's values with a 10 % tolerance.
``test_mmg_kvlcc2_loading.py`` shows that the gap is the propeller loading (model vs ship
self-propulsion point).
"""

import numpy as np
import pytest

from shipman.analysis.measures import turning_measures, zigzag_measures
from shipman.engine import Actuators, simulate
from shipman.errors import InputError
from shipman.io.ship import load_ship, ship_from_dict
from shipman.models import get_model
from shipman.models.base import IN, IR, IU, IV, N_STATES
from shipman.programs import Constant, Zigzag

from pathlib import Path

SHIPS = Path(__file__).resolve().parents[2] / "ships"

U0, N0 = 1.179, 11.85


@pytest.fixture(scope="module")
def kvlcc2():
    return load_ship(SHIPS / "kvlcc2_l7.yaml")


@pytest.fixture(scope="module")
def model():
    return get_model("mmg")


def _x0(batch, u=U0, n=N0):
    x0 = np.zeros((batch, N_STATES))
    x0[:, IU] = u
    x0[:, IN] = n
    return x0


def _turn(model, ship, P, deltas_deg, duration, dt, u=U0, n=N0):
    B = len(deltas_deg)
    res = simulate(model, P, _x0(B, u, n), Constant(np.radians(deltas_deg), n), duration, dt,
                   Actuators.from_ship(ship))
    assert all(s.ok for s in res.status)
    return [turning_measures(**{k: d[k] for k in ("x", "y", "psi", "u", "v", "r")},
                             t=d["time"]) for d in (res.member(i) for i in range(B))]


@pytest.fixture(scope="module")
def kvlcc2_turns(kvlcc2, model):
    return _turn(model, kvlcc2, model.parameters(kvlcc2), [35.0, -35.0], 200.0, 0.1)


def test_registered_and_loaded(kvlcc2, model):
    assert "mmg" in __import__("shipman.models", fromlist=["model_names"]).model_names()
    assert kvlcc2.estimated == ()
    P = model.parameters(kvlcc2)
    assert P["DP"] == 0.216 and P["AR"] == 0.0539          # the 2015 paper's values
    assert load_ship(SHIPS / "kvlcc2.yaml").estimated == ()


def test_self_propulsion_point(kvlcc2, model):
    u = model.surge_equilibrium(N0, model.parameters(kvlcc2))
    assert u == pytest.approx(U0, rel=2e-3)


def test_turning_matches_resimulation_and_paper(kvlcc2_turns):
    stbd, port = kvlcc2_turns
    assert stbd["side"] == "starboard" and port["side"] == "port"
    L = 7.0
    got = [stbd["advance_m"] / L, stbd["tactical_diameter_m"] / L,
           port["advance_m"] / L, port["tactical_diameter_m"] / L]
    # independent re-simulation of the same coefficient set (1 %)
    assert got == pytest.approx([3.08, 3.12, 3.09, 3.10], rel=0.01)
    # Yasukawa & Yoshimura (2015): MMG simulation 3.31/3.36, free running 3.25/3.34 (10 %)
    for adv, td in ((got[0], got[1]), (got[2], got[3])):
        assert adv == pytest.approx(3.31, rel=0.10) and td == pytest.approx(3.36, rel=0.10)
        assert adv == pytest.approx(3.25, rel=0.10) and td == pytest.approx(3.34, rel=0.10)
        assert adv < 4.5 and td < 5.0                      # IMO MSC.137(76)


def test_zigzag_overshoots(kvlcc2, model):
    """10/10 and 20/20 zigzags, both sides first.

    No published values are cited here; approximate ranges for the KVLCC2 model (SIMMAN
    free-running tests and MMG simulations, quoted from memory, hence wide): 10/10 first
    overshoot 4-9 deg, second 8-22 deg; 20/20 first 9-16 deg.  The starboard/port
    difference comes from gamma_R (0.640 / 0.395)."""
    P = model.parameters(kvlcc2)
    a = np.radians([10.0, 10.0, 20.0, 20.0])
    res = simulate(model, P, _x0(4), Zigzag(a, a, N0, first_side=np.array([1, -1, 1, -1])),
                   120.0, 0.1, Actuators.from_ship(kvlcc2))
    z = [zigzag_measures(d["time"], d["psi"], d["delta"]) for d in map(res.member, range(4))]
    for zz in z[:2]:
        assert 4.0 < zz["first_overshoot_deg"] < 9.0
        assert 8.0 < zz["second_overshoot_deg"] < 22.0
        assert zz["first_overshoot_deg"] < 10.0            # IMO limit for L/V < 10 s
    for zz in z[2:]:
        assert 9.0 < zz["first_overshoot_deg"] < 16.0 < 25.0


def test_full_scale_is_froude_similar(kvlcc2_turns, model):
    ship = load_ship(SHIPS / "kvlcc2.yaml")
    lam = 320.0 / 7.0
    u, n = U0 * np.sqrt(lam), N0 / np.sqrt(lam)
    stbd = _turn(model, ship, model.parameters(ship), [35.0], 1300.0, 0.5, u, n)[0]
    assert stbd["advance_m"] / 320.0 == pytest.approx(kvlcc2_turns[0]["advance_m"] / 7.0, rel=0.02)
    assert (stbd["tactical_diameter_m"] / 320.0
            == pytest.approx(kvlcc2_turns[0]["tactical_diameter_m"] / 7.0, rel=0.02))


def test_positive_rudder_turns_to_starboard(kvlcc2, model):
    P = model.parameters(kvlcc2)
    X = _x0(2)
    acc = model.accelerations(X, np.radians([10.0, -10.0]), X[:, IN], P)
    assert acc[0, 2] > 0 > acc[1, 2]       # yaw acceleration: bow to starboard for delta > 0
    assert acc[0, 1] < 0 < acc[1, 1]       # rudder force pushes the stern to port


def test_straight_course_with_zero_rudder(kvlcc2, model):
    P = model.symmetric_parameters(model.parameters(kvlcc2))
    res = simulate(model, P, _x0(1), Constant(0.0, N0), 60.0, 0.2, Actuators.from_ship(kvlcc2))
    d = res.member(0)
    assert np.max(np.abs(d["v"])) < 1e-12 and np.max(np.abs(d["psi"])) < 1e-12
    assert d["u"][-1] == pytest.approx(U0, rel=3e-3)


def test_mirror_symmetry_with_asymmetries_off(kvlcc2, model):
    P = model.symmetric_parameters(model.parameters(kvlcc2))
    assert P["side_asymmetry"] == 0.0
    res = simulate(model, P, _x0(2), Constant(np.radians([25.0, -25.0]), N0), 60.0, 0.1,
                   Actuators.from_ship(kvlcc2))
    a, b = res.member(0), res.member(1)
    assert np.allclose(a["u"], b["u"], atol=1e-12)
    for k in ("v", "r", "y", "psi", "delta"):
        assert np.allclose(a[k], -b[k], atol=1e-10), k
    # ... and the published model is deliberately asymmetric (gamma_R, C_2 differ by side)
    res = simulate(model, model.parameters(kvlcc2), _x0(2), Constant(np.radians([25.0, -25.0]), N0),
                   60.0, 0.1, Actuators.from_ship(kvlcc2))
    assert abs(res.member(0)["psi"][-1] + res.member(1)["psi"][-1]) > 0.05


def test_batched_parameters_match_single_runs(kvlcc2, model):
    P = model.parameters(kvlcc2)
    Nr = np.array([-0.049, -0.060, -0.040])
    Pb = dict(P)
    Pb["Nr"] = Nr
    Pb["depth"] = np.array([np.inf, 2.0 * P["T"], np.inf])
    res = simulate(model, Pb, _x0(3), Constant(np.radians(20.0), N0), 30.0, 0.1,
                   Actuators.from_ship(kvlcc2))
    for i in range(3):
        Pi = dict(P)
        Pi["Nr"] = Nr[i]
        Pi["depth"] = Pb["depth"][i]
        one = simulate(model, Pi, _x0(1), Constant(np.radians(20.0), N0), 30.0, 0.1,
                       Actuators.from_ship(kvlcc2))
        assert np.allclose(res.states[i], one.states[0], rtol=1e-12, atol=1e-12)


def test_defined_at_zero_speed_and_astern(kvlcc2, model):
    P = model.parameters(kvlcc2)
    X = np.zeros((6, N_STATES))
    X[1, IR] = 0.05                                   # rotating at rest
    X[2, IU], X[2, IV] = -0.05, 0.02                  # slowly astern
    X[3, IV] = 0.1                                    # pure sway
    X[4, IU] = -0.3                                   # astern
    X[5, IU] = 1e-9
    for n in (0.0, N0, -5.0):
        for d in (0.0, 0.6):
            acc = model.accelerations(X, np.full(6, d), np.full(6, n), P)
            assert np.all(np.isfinite(acc))
    acc = model.accelerations(X, np.zeros(6), np.zeros(6), P)
    assert np.all(acc[0] == 0.0)                     # at rest, nothing moves
    assert acc[4, 0] > 0                             # astern: resistance decelerates
    assert acc[3, 1] < 0                             # sway is damped


def test_from_rest_accelerates_to_self_propulsion(kvlcc2, model):
    P = model.parameters(kvlcc2)
    res = simulate(model, P, _x0(1, u=0.0), Constant(0.0, N0), 400.0, 0.2,
                   Actuators.from_ship(kvlcc2))
    u = res.member(0)["u"]
    assert np.all(np.isfinite(u)) and np.all(np.diff(u) >= -1e-12)
    assert u[-1] == pytest.approx(U0, rel=0.005)


def test_shallow_water_trend(kvlcc2, model):
    """Tactical diameter at h/T = 1.2, 1.5, 2, 3, 4 and deep (same rps, each depth's own
    steady approach speed).

    Literature (full-form ships, e.g. the Esso Osaka trials of Crane 1979 and the
    PIANC/MASHCON KVLCC2 studies): the turning circle grows slowly down to h/T ~ 2 and
    steeply below 1.5, to 1.5-3 times the deep-water diameter at h/T = 1.2.  Measured
    here: 2.44, 1.42, 1.18, 1.09, 1.06 times the deep value (3.12 L)."""
    P = model.parameters(kvlcc2)
    hT = np.array([1.2, 1.5, 2.0, 3.0, 4.0, np.inf])
    Pb = dict(P)
    Pb["depth"] = hT * P["T"]
    x0 = _x0(len(hT))
    x0[:, IU] = [model.surge_equilibrium(N0, P, depth_m=h * P["T"]) for h in hT]
    res = simulate(model, Pb, x0, Constant(np.radians(35.0), N0), 500.0, 0.1,
                   Actuators.from_ship(kvlcc2))
    td = np.array([turning_measures(d["time"], d["x"], d["y"], d["psi"])["tactical_diameter_m"]
                   for d in map(res.member, range(len(hT)))])
    ratio = td / td[-1]
    assert np.all(np.diff(ratio) < 0)                  # grows monotonically as h/T falls
    assert 1.5 < ratio[0] < 3.0
    assert 1.1 < ratio[1] < 1.8
    assert 1.02 < ratio[2] < 1.4
    assert ratio[4] < 1.1


def test_grounded_is_invalid(kvlcc2, model):
    P = model.parameters(kvlcc2)
    P["depth"] = 0.9 * P["T"]
    inv, why = model.invalid(_x0(1), P)
    assert inv[0] and "draught" in why


def test_missing_particular_is_rejected():
    data = {"name": "x", "model": "mmg", "rudder": {"max_deg": 35, "rate_degps": 2.3},
            "particulars": {"Lpp_m": 100.0, "B_m": 16.0, "T_m": 6.0, "displacement_m3": 7000.0,
                            "A_R_m2": 12.0, "H_R_m": 5.0}}
    with pytest.raises(InputError, match="D_P_m"):
        ship_from_dict(data)
