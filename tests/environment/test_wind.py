"""Wind: relative wind from the ground velocity, coefficient symmetries, a drifting
stopped ship, windage from the ship file, and replay of logged wind."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from shipman.engine import Actuators, simulate
from shipman.environment import Environment
from shipman.environment.current import Current
from shipman.environment.wind import (BLENDERMANN, RelativeWindSeries, Wind, WindSeries,
                                      blendermann_coefficients, isherwood_coefficients,
                                      relative_wind, wind_from_trial, wind_loads,
                                      windage_from_ship, wrap_pi)
from shipman.errors import InputError
from shipman.io.ship import load_ship
from shipman.models import IN, IPSI, IU, IV, N_STATES, get_model
from shipman.programs import Constant

from _paths import SHARED, SHIPS

GAMMAS = np.radians(np.arange(-180.0, 181.0, 7.5))


def _ship_or_skip(name):
    path = SHIPS / name
    if not path.exists():
        pytest.skip(f"{name} not available yet")
    try:
        return load_ship(path)
    except Exception as err:
        pytest.skip(f"{name}: {err}")


def test_relative_wind_geometry():
    # ship at 5 m/s heading north in still air: 5 m/s on the bow
    Vr, g = relative_wind(5.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert Vr == pytest.approx(5.0) and g == pytest.approx(0.0)
    # stopped ship heading north, wind from the east: from the starboard beam (+90)
    Vr, g = relative_wind(0.0, 0.0, 0.0, 0.0, 0.0, 10.0, math.radians(90))
    assert Vr == pytest.approx(10.0) and math.degrees(g) == pytest.approx(90.0)
    # heading east, wind from the north: from the port beam (-90)
    Vr, g = relative_wind(0.0, 0.0, math.radians(90), 0.0, 0.0, 10.0, 0.0)
    assert math.degrees(g) == pytest.approx(-90.0)
    # the ground velocity counts, not the velocity through the water: a ship stopped in
    # the water but set east by a 1 m/s current feels 1 m/s of wind from the east
    Vr, g = relative_wind(0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0)
    assert Vr == pytest.approx(1.0) and math.degrees(g) == pytest.approx(90.0)


@pytest.mark.parametrize("coef", ["blendermann", "isherwood"])
def test_zero_relative_wind_gives_zero_force(tanker, coef):
    env = Environment.for_ship(tanker, [Wind(0.0, 0.0, windage_options={"coefficients": coef})])
    w = env["wind"]
    X = np.zeros((4, N_STATES))
    X[:, IU] = [0.0, 3.0, 5.0, 7.0]
    X[:, IPSI] = np.radians([10.0, 45.0, 180.0, 300.0])
    # wind blowing with the ship at its own speed and course: no relative wind
    speed = X[:, IU]
    frm = np.mod(np.degrees(X[:, IPSI]) + 180.0, 360.0)
    tau = w.with_params(speed_mps=speed, from_deg=frm).forces(0.0, X, (0.0, 0.0))
    np.testing.assert_allclose(tau, 0.0, atol=1e-9)
    # a ship stopped in the water in a current, in a wind equal to the current
    X[:, IU] = 0.0
    cur = Current(0.8, 135.0)
    env2 = Environment.for_ship(tanker, [cur, Wind(0.8, 315.0, windage_options={"coefficients": coef})])
    np.testing.assert_allclose(env2.forces(0.0, X), 0.0, atol=1e-9)
    # ... which the same wind without the current does not give
    assert np.abs(w.with_params(speed_mps=0.8, from_deg=315.0).forces(0.0, X, (0.0, 0.0))).max() > 1e3


def test_blendermann_symmetry_and_published_values():
    CDt, bow, stern, delta, kappa, _ = BLENDERMANN["tanker_loaded"]
    args = dict(AF=1200.0, AL=4500.0, Loa=320.0, sL=-20.0, sH=12.0, CDt=CDt, CDl_AF_bow=bow,
                CDl_AF_stern=stern, delta=delta, kappa=kappa)
    CX, CY, CK, CN = blendermann_coefficients(GAMMAS, **args)
    CXm, CYm, CKm, CNm = blendermann_coefficients(-GAMMAS, **args)
    np.testing.assert_allclose(CXm, CX, atol=1e-14)      # CX even
    for a, b in ((CYm, CY), (CKm, CK), (CNm, CN)):      # CY, CK, CN odd
        np.testing.assert_allclose(a, -b, atol=1e-14)
    c = dict(zip(np.round(np.degrees(GAMMAS), 1), zip(CX, CY, CK, CN)))
    assert c[0.0][0] == pytest.approx(-bow)               # head wind pushes astern, CDlAF(0)
    assert c[180.0][0] == pytest.approx(stern)            # stern wind pushes ahead
    assert c[90.0][1] == pytest.approx(-CDt)              # wind from starboard pushes to port
    assert c[0.0][1] == pytest.approx(0.0, abs=1e-15)
    # aft superstructure (sL < 0): in a beam wind the bow turns into the wind
    assert c[90.0][3] > 0                                 # wind from starboard: bow to starboard
    # the centre of effort moves forward for bow winds, aft for stern winds
    lever = CN / np.where(CY == 0, np.nan, CY)
    i30, i150 = np.argmin(abs(GAMMAS - math.radians(30))), np.argmin(abs(GAMMAS - math.radians(150)))
    assert lever[i30] > -20.0 / 320.0 > lever[i150]
    # wind from starboard heels to port
    assert c[90.0][2] < 0


def test_isherwood_symmetry_and_table_value():
    geom = dict(Loa=320.0, B=58.0, AL=4500.0, AF=1200.0, A_SS=900.0, S=420.0, C=180.0, M=1.0)
    CX, CY, CN = isherwood_coefficients(GAMMAS, **geom)
    CXm, CYm, CNm = isherwood_coefficients(-GAMMAS, **geom)
    np.testing.assert_allclose(CXm, CX, atol=1e-14)
    np.testing.assert_allclose(CYm, -CY, atol=1e-14)
    np.testing.assert_allclose(CNm, -CN, atol=1e-14)
    # hand evaluation of Isherwood's regression at 90 deg (row 90 of his table)
    L, B, AF, S, C = 320.0, 58.0, 1200.0, 420.0, 180.0      # A_L has no term in this row
    cx90 = -(0.355 - 0.247 * S / L + 0.018 * 1.0)
    cy90 = 0.889 + 0.138 * 2 * AF / B ** 2 - 0.66 * C / L
    cn90 = 0.2627 - 0.508 * C / L
    x, y, n = isherwood_coefficients(np.radians(90.0), **geom)
    assert x == pytest.approx(cx90)
    assert y == pytest.approx(-cy90)                    # from starboard: to port
    assert n == pytest.approx(-cn90)
    # head wind: drag astern
    assert isherwood_coefficients(0.0, **geom)[0] < 0


def test_wind_loads_scale_with_speed_squared_and_scale(tanker):
    w = windage_from_ship(tanker)
    g = np.radians([20.0, 90.0, 160.0])
    F1 = wind_loads(np.full(3, 10.0), g, w)
    F2 = wind_loads(np.full(3, 20.0), g, w, scale=0.5)
    np.testing.assert_allclose(F2, 2.0 * F1)
    q = 0.5 * 1.224 * 100.0
    assert F1[1, 1] == pytest.approx(-q * 0.70 * w.AL_m2)        # CY(90) = -CDt


def test_windage_from_ship_file_and_estimates(tanker):
    w = windage_from_ship(tanker)
    assert w.ship_type == "tanker_loaded"                    # guessed from CB 0.83
    assert set(w.estimated) >= {"ship_type", "AF_m2", "AL_m2", "sL_m", "sH_m", "Loa_m"}
    # Esso Osaka proportions: AL = 0.354 Lpp B, AF = 0.565 B^2
    assert w.AL_m2 == pytest.approx(0.354 * 304.8 * 47.17)
    assert w.AF_m2 == pytest.approx(0.565 * 47.17 ** 2)
    given = dataclasses.replace(tanker, windage={"ship_type": "tanker", "AF_m2": 1000.0,
                                                 "AL_m2": 3500.0, "sL_m": -30.0, "sH_m": 10.0,
                                                 "Loa_m": 320.0, "coefficients": "isherwood"})
    w2 = windage_from_ship(given)
    assert (w2.AF_m2, w2.AL_m2, w2.sL_m, w2.Loa_m, w2.coefficients) == (1000.0, 3500.0, -30.0,
                                                                        320.0, "isherwood")
    assert "AF_m2" not in w2.estimated and "A_SS_m2" in w2.estimated
    bad = dataclasses.replace(tanker, windage={"AF": 1.0, "AL_m2": -5.0, "ship_type": "dhow"})
    with pytest.raises(InputError) as err:
        windage_from_ship(bad)
    msg = str(err.value)
    assert "windage.AF: unknown key" in msg and "windage.AL_m2: must be >= 0" in msg
    assert "windage.ship_type" in msg


@pytest.mark.parametrize("ship_file, wind, duration, dt", [("s175.yaml", 20.0, 600.0, 1.0),
                                                           ("kvlcc2_l7.yaml", 3.0, 90.0, 0.15)])
def test_stopped_ship_drifts_downwind(ship_file, wind, duration, dt):
    ship = _ship_or_skip(ship_file)
    model = get_model(ship.model)
    env = Environment.for_ship(ship, [Wind(wind, 270.0)])          # wind from the west
    res = simulate(model, model.parameters(ship), np.zeros(N_STATES), Constant(0.0, 0.0),
                   duration, dt, Actuators.from_ship(ship), environment=env)
    assert res.status[0].ok
    m = res.member(0)
    dx, dy = m["x"][-1], m["y"][-1]
    # drifts east (downwind): measured 26 deg (S-175) and 16 deg (KVLCC2) off downwind
    assert dy > 0
    assert abs(math.degrees(math.atan2(dx, dy))) < 35.0
    assert math.hypot(dx, dy) > 0.5 * ship.L


def test_logged_true_wind_replay_equals_steady_wind(tanker):
    env_w = Environment.for_ship(tanker, [Wind(12.0, 250.0)])
    t = np.arange(0.0, 1001.0, 10.0)
    series = WindSeries(t, np.full(t.size, 12.0), np.full(t.size, math.radians(250.0)))
    env_s = Environment.for_ship(tanker, [series])
    X = np.zeros((5, N_STATES))
    X[:, IU] = np.linspace(1, 8, 5)
    X[:, IV] = 0.3
    X[:, IPSI] = np.linspace(0, 6, 5)
    np.testing.assert_allclose(env_s.forces(123.4, X), env_w.forces(123.4, X), rtol=1e-12)
    # wind direction interpolated through north, not through south
    s2 = WindSeries([0.0, 10.0], [10.0, 10.0], np.radians([350.0, 10.0]))
    sp, frm = s2.true_wind(5.0)
    assert abs(float(wrap_pi(frm))) < 1e-9


def test_logged_relative_wind_replay_reproduces_the_run(tanker):
    """Record the apparent wind of a run in wind; replaying it gives the same track."""
    model = get_model(tanker.model)
    P = model.parameters(tanker)
    x0 = np.zeros(N_STATES)
    x0[IU] = 8.0
    x0[IN] = 80 / 60
    act = Actuators.from_ship(tanker)
    prog = Constant(math.radians(35.0), 80 / 60)
    env = Environment.for_ship(tanker, [Current(0.5, 30.0), Wind(25.0, 300.0)])
    ref = simulate(model, P, x0, prog, 800.0, 2.0, act, environment=env, record_half_steps=True)
    m = ref.member(0)
    Vr, g = relative_wind(m["u"], m["v"], m["psi"], *env.current_velocity(0.0), 25.0,
                          math.radians(300.0))
    rel = Environment.for_ship(tanker, [Current(0.5, 30.0), RelativeWindSeries(m["time"], Vr, g)])
    rep = simulate(model, P, x0, Constant(math.radians(35.0), 80 / 60), 800.0, 2.0, act,
                   environment=rel).member(0)
    calm = simulate(model, P, x0, Constant(math.radians(35.0), 80 / 60), 800.0, 2.0, act,
                    environment=Environment([Current(0.5, 30.0)])).member(0)
    k = np.searchsorted(m["time"], rep["time"])
    err = np.hypot(rep["x"] - m["x"][k], rep["y"] - m["y"][k]).max()
    effect = np.hypot(calm["x"] - m["x"][k], calm["y"] - m["y"][k]).max()
    assert effect > 100.0                 # the wind matters (measured 134 m)
    assert err < 1e-3 * effect            # measured 6e-7 m


def test_wind_from_trial_prefers_true_then_relative():
    from shipman.io.trial import Trial
    n = 5
    t = np.arange(n) + 100.0
    base = dict(name="x", path="x.csv", time=t, x=np.zeros(n), y=np.zeros(n), psi=np.zeros(n),
                delta=np.zeros(n), n=np.ones(n))
    tr = Trial(**base, channels={"wind_speed": np.full(n, 3.0), "wind_from": np.full(n, 1.0),
                                 "wind_rel_speed": np.full(n, 2.0), "wind_rel_angle": np.zeros(n)})
    e = wind_from_trial(tr)
    assert isinstance(e, WindSeries) and e.time_s[0] == 0.0      # replay time base
    assert isinstance(wind_from_trial(tr, prefer="relative"), RelativeWindSeries)
    only_rel = Trial(**base, channels={"wind_rel_speed": np.full(n, 2.0),
                                       "wind_rel_angle": np.zeros(n)})
    assert isinstance(wind_from_trial(only_rel), RelativeWindSeries)
    assert wind_from_trial(Trial(**base)) is None


FRT = SHARED / "data" / "frt-ds-esso" / "data" / "turning"
FRT_MAP = Path(__file__).resolve().parents[2] / "trials" / "frt-ds-esso" / "columns.yaml"


@pytest.mark.skipif(not FRT.exists(), reason="FRT-DS-ESSO data not available")
def test_relative_wind_convention_matches_a_real_anemometer():
    """FRT-DS-ESSO logs both true and relative wind: relative_wind() of the true wind and the
    GNSS track reproduces the logged relative wind (median difference ~0)."""
    from shipman.io.trial import read_trial
    files = sorted(FRT.glob("*.csv"))[:2]
    for f in files:
        tr = read_trial(f, columns=FRT_MAP)
        ch = tr.channels
        gx, gy = np.gradient(tr.x, tr.time), np.gradient(tr.y, tr.time)
        c, s = np.cos(tr.psi), np.sin(tr.psi)
        Vr, g = relative_wind(gx * c + gy * s, -gx * s + gy * c, tr.psi, 0.0, 0.0,
                              ch["wind_speed"], ch["wind_from"])
        ok = np.isfinite(ch["wind_rel_speed"]) & np.isfinite(Vr) & (ch["wind_rel_speed"] > 0.3)
        dv = Vr[ok] - ch["wind_rel_speed"][ok]
        dg = np.degrees(wrap_pi(g[ok] - ch["wind_rel_angle"][ok]))
        assert abs(np.median(dv)) < 0.02                 # measured 0.000-0.001 m/s
        assert abs(np.median(dg)) < 1.0                  # measured 0.0-0.1 deg
        assert np.percentile(np.abs(dg), 90) < 10.0      # measured 2-5 deg
