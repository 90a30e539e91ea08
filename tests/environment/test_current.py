"""Current: exact translation of the still-water track, per-member parameters,
time-varying tables and tidal streams."""

import math

import numpy as np
import pytest

from shipman.engine import Actuators, simulate
from shipman.environment import Environment
from shipman.environment.current import (Current, TableCurrent, TidalCurrent, table_state,
                                         unwrap_sets)
from shipman.io.ship import load_ship
from shipman.manoeuvres import Manoeuvre, run_manoeuvre
from shipman.models import IN, IU, N_STATES, get_model
from shipman.programs import Constant

from _paths import SHIPS


def _ship_or_skip(name):
    path = SHIPS / name
    if not path.exists():
        pytest.skip(f"{name} not available yet")
    try:
        return load_ship(path)
    except Exception as err:      # model not registered yet
        pytest.skip(f"{name}: {err}")


@pytest.mark.parametrize("ship_file, duration", [("esso_190k.yaml", 1500.0),
                                                 ("kvlcc2_l7.yaml", 150.0)])
def test_uniform_current_translates_still_water_track_exactly(ship_file, duration):
    ship = _ship_or_skip(ship_file)
    speed, sset = 0.6, 70.0
    if ship.L < 50:                                # model scale: Froude-scaled current
        speed /= math.sqrt(ship.particulars.get("scale", 1.0))
    m = Manoeuvre(kind="turning", rudder_deg=35.0, duration_s=duration)
    calm = run_manoeuvre(ship, m).result.member(0)
    env = Environment.for_ship(ship, [Current(speed, sset)])
    cur = run_manoeuvre(ship, Manoeuvre(kind="turning", rudder_deg=35.0, duration_s=duration),
                        environment=env).result.member(0)
    t = calm["time"]
    np.testing.assert_array_equal(cur["time"], t)
    vx, vy = speed * math.cos(math.radians(sset)), speed * math.sin(math.radians(sset))
    scale = max(np.ptp(calm["x"]), np.ptp(calm["y"]))
    err = max(np.abs(cur["x"] - calm["x"] - vx * t).max(), np.abs(cur["y"] - calm["y"] - vy * t).max())
    assert err / scale < 1e-9                      # measured ~1e-15 relative (brief: < 1e-6)
    for k in ("u", "v", "r", "psi"):
        np.testing.assert_allclose(cur[k], calm[k], rtol=0, atol=1e-12)


def test_per_member_current_parameters_equal_separate_runs(tanker):
    model = get_model(tanker.model)
    P = model.parameters(tanker)
    x0 = np.zeros(N_STATES)
    x0[IU] = 7.0
    x0[IN] = 70 / 60
    act = Actuators.from_ship(tanker)
    speeds = np.array([0.0, 0.4, 1.0])
    sets = np.array([0.0, 135.0, 300.0])
    env = Environment([Current(speeds, sets)])
    batch = simulate(model, P, np.tile(x0, (3, 1)), Constant(math.radians(20), 70 / 60), 300.0, 2.0,
                     act, environment=env)
    for i in range(3):
        one = simulate(model, P, x0, Constant(math.radians(20), 70 / 60), 300.0, 2.0, act,
                       environment=Environment([Current(speeds[i], sets[i])]))
        np.testing.assert_allclose(batch.states[i], one.states[0], rtol=0, atol=1e-9)
    # the parameters are named and replaceable
    env2 = env.with_parameters({"current": {"speed_mps": 0.5}})
    assert env2.parameters()["current"]["speed_mps"] == 0.5
    np.testing.assert_array_equal(env.parameters()["current"]["speed_mps"], speeds)


def test_current_components_and_set_convention():
    vx, vy = Current(1.0, 90.0).velocity(0.0, None)       # flowing towards east
    assert abs(vx) < 1e-15 and vy == pytest.approx(1.0)
    vx, vy = Current(2.0, 180.0).velocity(0.0, 4)          # towards south (shared: a scalar)
    np.testing.assert_allclose(vx, -2.0)
    vx, vy = Current(np.array([1.0, 2.0]), 180.0).velocity(0.0, 2)   # per member
    np.testing.assert_allclose(vx, [-1.0, -2.0])
    m = Current(0.5, 70.0).mirrored()
    assert m.params["set_deg"] == pytest.approx(290.0)
    assert not Environment([Current(1, 2)]).current_varies


def test_table_current_interpolates_speed_and_set_along_shorter_arc():
    tab = TableCurrent([0.0, 100.0, 200.0], [0.2, 0.6, 0.6], [350.0, 10.0, 90.0])
    # halfway between 350 and 010 deg the set is 000 (not 180)
    vx, vy = tab.velocity(50.0, None)
    assert math.hypot(vx, vy) == pytest.approx(0.4)
    assert math.degrees(math.atan2(vy, vx)) == pytest.approx(0.0, abs=1e-9)
    # ends held
    assert tab.velocity(-10.0, None) == pytest.approx(tab.velocity(0.0, None))
    assert tab.velocity(500.0, None) == pytest.approx(tab.velocity(200.0, None))
    assert tab.acceleration(500.0, None) == (0.0, 0.0)
    # acceleration is the derivative of the velocity inside a segment
    for t in (20.0, 130.0, 170.0):
        h = 1e-4
        v1, v0 = np.array(tab.velocity(t + h, None)), np.array(tab.velocity(t - h, None))
        np.testing.assert_allclose(np.array(tab.acceleration(t, None)), (v1 - v0) / (2 * h),
                                   rtol=1e-6, atol=1e-12)
    assert Environment([tab]).current_varies
    s, th, ds, dth = table_state(150.0, tab.time_s, tab.speed_mps, unwrap_sets(np.radians(tab.set_deg)))
    assert s == pytest.approx(0.6) and math.degrees(th) % 360 == pytest.approx(50.0)
    # mirror image: sets negated
    vx, vy = tab.mirrored().velocity(150.0, None)
    assert math.degrees(math.atan2(vy, vx)) == pytest.approx(-50.0)


def test_tidal_current_and_its_acceleration():
    tide = TidalCurrent(speed_mps=1.2, set_deg=45.0, period_s=3600.0, peak_s=600.0, mean_mps=0.1)
    vx, vy = tide.velocity(600.0, None)
    assert math.hypot(vx, vy) == pytest.approx(1.3)
    vx, vy = tide.velocity(600.0 + 1800.0, None)            # ebb: flows the other way
    assert math.degrees(math.atan2(vy, vx)) % 360 == pytest.approx(225.0)
    assert math.hypot(vx, vy) == pytest.approx(1.1)
    for t in (0.0, 1000.0, 2500.0):
        h = 1e-3
        v1, v0 = np.array(tide.velocity(t + h, None)), np.array(tide.velocity(t - h, None))
        np.testing.assert_allclose(tide.acceleration(t, None), (v1 - v0) / (2 * h), rtol=1e-6)


def test_time_varying_current_in_the_engine(tanker):
    """The engine adds the current to the kinematics and the acceleration term to u, v."""
    model = get_model(tanker.model)
    P = model.parameters(tanker)
    x0 = np.zeros(N_STATES)
    x0[IU] = 8.0
    x0[IN] = 80 / 60
    tide = TidalCurrent(speed_mps=1.0, set_deg=90.0, period_s=1200.0)
    env = Environment([tide])
    res = simulate(model, P, x0, Constant(0.0, 80 / 60), 600.0, 1.0, Actuators.from_ship(tanker),
                   environment=env)
    m = res.member(0)
    vx, vy = env.current_velocity_series(m["time"])
    # over-ground east velocity = through-water east velocity + current
    gy = np.gradient(m["y"], m["time"])
    through = m["u"] * np.sin(m["psi"]) + m["v"] * np.cos(m["psi"])
    np.testing.assert_allclose(gy[5:-5], (through + vy)[5:-5], atol=2e-3)
    assert np.ptp(vy) > 1.9


def test_current_velocity_series_per_member():
    env = Environment([Current(np.array([0.5, 1.0]), np.array([0.0, 90.0]))])
    vx, vy = env.current_velocity_series(np.arange(3.0), member=1)
    np.testing.assert_allclose(vy, 1.0)
    np.testing.assert_allclose(vx, 0.0, atol=1e-15)
