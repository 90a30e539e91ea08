"""Straight running (a drift test), the defaults of the standard manoeuvres and the
hold / interpolate modes of the schedule programme."""

import math
from pathlib import Path

import numpy as np
import pytest

from shipman.environment import environment_from_flags
from shipman.errors import InputError
from shipman.io.ship import load_ship
from shipman.manoeuvres import ASTERN_FRACTION, Manoeuvre, run_manoeuvre
from shipman.models import IDELTA
from shipman.io.programme import ProgrammeTable

SHIPS = Path(__file__).resolve().parents[1] / "ships"


@pytest.fixture(scope="module")
def kvlcc2():
    """A symmetric, course-stable ship: straight running stays on its course line."""
    return load_ship(SHIPS / "kvlcc2.yaml")


def _straight(ship, current=None, heading=0.0, duration=300.0, **kw):
    env = None if current is None else environment_from_flags(current=current).bind(ship)
    return run_manoeuvre(ship, Manoeuvre("straight", duration_s=duration, heading_deg=heading, **kw),
                         environment=env)


def test_straight_defaults_to_rudder_amidships(kvlcc2):
    m = Manoeuvre("straight")
    assert m.rudder_deg == 0.0
    run = _straight(kvlcc2)
    assert np.all(run.result.states[0, :, IDELTA] == 0.0)


def test_straight_without_current_keeps_the_course_line(kvlcc2):
    meas = _straight(kvlcc2).measures
    assert abs(meas["lateral_deviation_m"]) < 1e-6
    assert abs(meas["heading_change_deg"]) < 1e-9
    assert meas["final_speed_mps"] == pytest.approx(meas["approach_speed_mps"], rel=1e-9)
    t_end = 300.0
    assert meas["distance_along_course_m"] == pytest.approx(meas["approach_speed_mps"] * t_end,
                                                            rel=0.01)


@pytest.mark.parametrize("heading,current,sign", [
    (0.0, "0.5@090", +1),      # heading north, current setting east: to starboard
    (0.0, "0.5@270", -1),      # setting west: to port
    (90.0, "0.5@180", +1),     # heading east, setting south: to starboard
])
def test_straight_in_a_current_drifts_with_the_current(kvlcc2, heading, current, sign):
    run = _straight(kvlcc2, current=current, heading=heading)
    t_end = float(run.result.member(0)["time"][-1])
    meas = run.measures
    assert meas["lateral_deviation_m"] == pytest.approx(sign * 0.5 * t_end, rel=0.02)
    assert math.copysign(1.0, meas["track_angle_deg"]) == sign
    # the current moves the ship over the ground, not through the water
    assert abs(meas["drift_angle_deg"]) < 1e-6
    assert meas["final_sog_mps"] == pytest.approx(math.hypot(meas["final_speed_mps"], 0.5), rel=1e-6)


def test_straight_measures_have_units_in_their_names(kvlcc2):
    meas = _straight(kvlcc2, duration=60.0).measures
    for key in ("final_speed_mps", "drift_angle_deg", "lateral_deviation_m", "heading_change_deg"):
        assert key in meas and meas[key] is not None


def test_turning_with_zero_rudder_is_still_refused(kvlcc2):
    with pytest.raises(InputError, match="--rudder: a turning needs a non-zero rudder angle"):
        Manoeuvre("turning", rudder_deg=0).validate(kvlcc2)


def test_zigzag_defaults_to_the_rudder_angle():
    assert Manoeuvre("zigzag", rudder_deg=20).zigzag_deg == 20.0
    assert Manoeuvre("zigzag", rudder_deg=-10).zigzag_deg == 10.0
    assert Manoeuvre("zigzag").zigzag_deg == 35.0
    assert Manoeuvre("zigzag", rudder_deg=20, zigzag_deg=10).zigzag_deg == 10.0


def test_stopping_defaults_to_a_fraction_of_the_approach_rpm(kvlcc2):
    run = run_manoeuvre(kvlcc2, Manoeuvre("stopping", rpm=90, duration_s=60))
    assert run.manoeuvre.astern_rpm == pytest.approx(-ASTERN_FRACTION * 90)
    assert run.result.member(0)["n"][-1] < 0                  # the propeller goes astern
    assert ASTERN_FRACTION == 0.8                             # as the --astern-rpm help says


def test_programme_hold_and_interpolate(kvlcc2):
    t = np.array([0.0, 50.0, 100.0])
    d = np.radians([0.0, 10.0, 10.0])
    runs = {}
    for mode in ("hold", "interpolate"):
        prog = ProgrammeTable("test", t, d, mode=mode)
        runs[mode] = run_manoeuvre(kvlcc2, Manoeuvre(program=prog))
    ch = {k: r.result.member(0) for k, r in runs.items()}
    for r in runs.values():
        assert r.manoeuvre.kind == "program"
        assert r.manoeuvre.duration_s == 100.0                      # default: the last time
    tt = ch["hold"]["time"]
    mid = np.argmin(np.abs(tt - 30.0))
    assert np.degrees(ch["hold"]["delta"][mid]) == pytest.approx(0.0, abs=1e-9)
    assert np.degrees(ch["interpolate"]["delta"][mid]) == pytest.approx(30.0 / 50.0 * 10.0, abs=0.5)
    late = np.argmin(np.abs(tt - 90.0))
    for c in ch.values():
        assert np.degrees(c["delta"][late]) == pytest.approx(10.0, abs=0.05)
