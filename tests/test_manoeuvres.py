"""Standard manoeuvres of the tanker: mirror symmetry, published-scale measures."""

import numpy as np
import pytest

from shipman.manoeuvres import Manoeuvre, run_manoeuvre
from shipman.models import IPSI, IR, IV, IX, IY


def _pair(ship, kind, symmetric, **kw):
    a = run_manoeuvre(ship, Manoeuvre(kind, rudder_deg=kw.pop("rudder"), **kw), symmetric=symmetric)
    b = run_manoeuvre(ship, Manoeuvre(kind, rudder_deg=-a.manoeuvre.rudder_deg,
                                      **{k: v for k, v in kw.items()}), symmetric=symmetric)
    return a, b


@pytest.mark.parametrize("kind,kw", [
    ("turning", dict(rudder=35, rpm=57, duration_s=1500)),
    ("zigzag", dict(rudder=20, zigzag_deg=20, rpm=80, duration_s=1200)),
])
def test_mirror_images_without_the_propeller_asymmetry(tanker, kind, kw):
    a, b = _pair(tanker, kind, True, **kw)
    A, B = a.result.states[0], b.result.states[0]
    np.testing.assert_allclose(A[:, IX], B[:, IX], atol=1e-9)
    np.testing.assert_allclose(A[:, IY], -B[:, IY], atol=1e-9)
    np.testing.assert_allclose(A[:, IPSI], -B[:, IPSI], atol=1e-12)
    np.testing.assert_allclose(A[:, IV], -B[:, IV], atol=1e-12)
    np.testing.assert_allclose(A[:, IR], -B[:, IR], atol=1e-12)


def test_propeller_asymmetry_makes_port_and_starboard_differ(tanker):
    a, b = _pair(tanker, "turning", False, rudder=35, rpm=57, duration_s=1500)
    # measured with this implementation (MSS tanker.m coefficients, ships/esso_190k.yaml):
    # starboard advance about 970 m, port about 954 m
    assert a.measures["side"] == "starboard" and b.measures["side"] == "port"
    assert a.measures["advance_m"] == pytest.approx(970, abs=5)
    assert b.measures["advance_m"] == pytest.approx(954, abs=5)


def test_tanker_measures_are_consistent(tanker):
    turn = run_manoeuvre(tanker, Manoeuvre("turning", rudder_deg=35, rpm=80, duration_s=2500)).measures
    L = tanker.L
    assert 2.5 * L < turn["advance_m"] < 4.5 * L
    assert turn["tactical_diameter_m"] > turn["steady_turning_diameter_m"] > 0
    assert turn["time_to_90_s"] < turn["time_to_180_s"] < turn["time_to_270_s"] < turn["time_to_360_s"]
    assert 0 < turn["steady_drift_angle_deg"] < 30
    assert 40 < turn["speed_loss_pct"] < 80
    zz = run_manoeuvre(tanker, Manoeuvre("zigzag", rudder_deg=10, zigzag_deg=10, rpm=80,
                                         duration_s=1500)).measures
    assert 0 < zz["first_overshoot_deg"] < zz["second_overshoot_deg"]
    assert zz["switching_heading_deg"] == pytest.approx(10, abs=0.1)
    stop = run_manoeuvre(tanker, Manoeuvre("stopping", rpm=80, astern_rpm=-60)).measures
    assert 5 * L < stop["track_reach_m"] < 20 * L
    assert stop["head_reach_m"] <= stop["track_reach_m"]
    init = run_manoeuvre(tanker, Manoeuvre("initial_turning", rudder_deg=10, rpm=80)).measures
    assert 0.5 * L < init["distance_run_m"] < 2.5 * L


def test_spiral_of_the_course_unstable_tanker_has_a_loop(tanker):
    """The Esso 190k tanker is directionally unstable: a direct spiral shows hysteresis."""
    m = run_manoeuvre(tanker, Manoeuvre("spiral", rudder_deg=15, rpm=80, hold_s=900)).measures
    assert m["loop_width_deg"] > 0.5
    assert m["course_stable"] is False
