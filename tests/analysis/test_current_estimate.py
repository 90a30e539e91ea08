"""MSC/Circ.1053 §3.4.2.5: current from a 720-deg turning circle, clean and with GPS noise."""

import math

import numpy as np
import pytest

from shipman.analysis.current_estimate import (estimate_current_from_trial,
                                               estimate_current_from_turn)
from shipman.environment import Environment
from shipman.environment.current import Current
from shipman.errors import InputError
from shipman.io.ship import load_ship
from shipman.manoeuvres import Manoeuvre, run_manoeuvre

from _paths import SHIPS


def _turn_720(ship, speed, sset, rudder=35.0, duration=None):
    env = Environment.for_ship(ship, [Current(speed, sset)])
    tL = ship.L / (ship.design_speed_mps or 1.0)
    m = Manoeuvre(kind="turning", rudder_deg=rudder, duration_s=duration or 45 * tL)
    ch = run_manoeuvre(ship, m, environment=env).result.member(0)
    h = np.abs(np.degrees(ch["psi"] - ch["psi"][0]))
    assert h[-1] > 725.0
    keep = h <= 725.0                      # a 720-deg turn (plus the last sample's margin)
    return {k: v[keep] for k, v in ch.items()}


def _errors(est, speed, sset):
    return (est.speed_mps - speed) / speed, (est.set_deg - sset + 180.0) % 360.0 - 180.0


@pytest.fixture(scope="module")
def tanker_turn():
    ship = load_ship(SHIPS / "esso_190k.yaml")
    return _turn_720(ship, 0.5, 70.0, duration=1600.0)


def test_recovers_the_current_from_a_720_deg_tanker_turn(tanker_turn):
    ch = tanker_turn
    est = estimate_current_from_turn(ch["time"], ch["x"], ch["y"], ch["psi"])
    e_speed, e_set = _errors(est, 0.5, 70.0)
    assert abs(e_speed) < 0.05             # measured -4.4 %: the tanker is still slowing down
    assert abs(e_set) < 3.0                # measured -1.1 deg
    assert est.heading_change_deg == pytest.approx(725.0, abs=3.0)
    assert est.n_pairs >= 30
    # the stated uncertainty is of the size of the actual error (unsteady turn)
    assert abs(est.speed_mps - 0.5) < 2.0 * est.uncertainty_speed_mps
    assert est.to_dict()["set_deg"] == est.set_deg and "pairs" not in est.to_dict()


def test_recovers_the_current_with_1m_gps_noise(tanker_turn):
    ch = tanker_turn
    rng = np.random.default_rng(20240612)
    for _ in range(5):
        x = ch["x"] + rng.normal(0.0, 1.0, ch["x"].size)
        y = ch["y"] + rng.normal(0.0, 1.0, ch["y"].size)
        psi = np.mod(ch["psi"] + np.radians(rng.normal(0.0, 0.1, ch["psi"].size)), 2 * np.pi)
        est = estimate_current_from_turn(ch["time"], x, y, psi)      # wrapped, noisy heading
        e_speed, e_set = _errors(est, 0.5, 70.0)
        assert abs(e_speed) < 0.05 and abs(e_set) < 3.0              # measured -4.4 %, -1.1 deg


@pytest.mark.parametrize("sset, rudder", [(0.0, 35.0), (135.0, -35.0), (250.0, 35.0)])
def test_s175_turns_in_several_currents(sset, rudder):
    path = SHIPS / "s175.yaml"
    if not path.exists():
        pytest.skip("ships/s175.yaml not available yet")
    try:
        ship = load_ship(path)
    except InputError as err:
        pytest.skip(str(err))
    ch = _turn_720(ship, 0.5, sset, rudder=rudder, duration=1300.0)
    rng = np.random.default_rng(7)
    x = ch["x"] + rng.normal(0.0, 1.0, ch["x"].size)
    y = ch["y"] + rng.normal(0.0, 1.0, ch["y"].size)
    est = estimate_current_from_turn(ch["time"], x, y, ch["psi"])
    e_speed, e_set = _errors(est, 0.5, sset)
    assert abs(e_speed) < 0.05 and abs(e_set) < 3.0                  # measured < 1 %, < 0.5 deg


def test_too_short_a_turn_is_refused(tanker_turn):
    ch = tanker_turn
    h = np.degrees(ch["psi"] - ch["psi"][0])
    keep = h < 500.0
    with pytest.raises(InputError, match="needs at least 540 deg"):
        estimate_current_from_turn(ch["time"][keep], ch["x"][keep], ch["y"][keep], ch["psi"][keep])
    keep = h < 600.0
    est = estimate_current_from_turn(ch["time"][keep], ch["x"][keep], ch["y"][keep], ch["psi"][keep])
    assert any("shorter than the 720 deg" in w for w in est.warnings)


def test_still_water_circle_gives_no_current():
    """A steady circle (exact kinematics): no drift, in both senses of turning."""
    t = np.arange(0.0, 3000.0, 1.0)
    r = math.radians(0.5)
    for sense in (1.0, -1.0):
        psi = sense * r * t
        x = 300.0 * np.sin(r * t)
        y = sense * 300.0 * (1.0 - np.cos(r * t))
        est = estimate_current_from_turn(t, x, y, psi)
        assert est.speed_mps < 1e-3
        vc = np.array([0.3, -0.2])
        est = estimate_current_from_turn(t, x + vc[0] * t, y + vc[1] * t, psi)
        assert (est.vx_mps, est.vy_mps) == pytest.approx(tuple(vc), abs=1e-4)
        assert est.set_deg == pytest.approx(math.degrees(math.atan2(-0.2, 0.3)) % 360, abs=0.05)


def test_trial_wrapper_and_execute_time():
    from shipman.io.trial import Trial
    t = np.arange(0.0, 3100.0, 1.0)
    r = math.radians(0.5)
    tt = np.clip(t - 100.0, 0.0, None)
    psi = r * tt
    x = np.where(t < 100, 5.0 * (t - 100.0), 300.0 * np.sin(r * tt)) + 0.1 * t
    y = 300.0 * (1.0 - np.cos(r * tt))
    tr = Trial(name="c", path="c.csv", time=t, x=x, y=y, psi=psi, delta=np.zeros(t.size),
               n=np.ones(t.size))
    est = estimate_current_from_trial(tr, t_execute=100.0)
    assert est.vx_mps == pytest.approx(0.1, abs=1e-4) and abs(est.vy_mps) < 1e-4


@pytest.mark.parametrize("n, w", [(7, 7), (50, 5), (1000, 31), (200, 199), (3000, 401)])
def test_heading_smoothing_is_scipys_savitzky_golay(n, w):
    """The turn's heading smoothing against scipy.signal.savgol_filter (quadratics,
    mode interp), an independent implementation: the same to rounding, edges included."""
    from scipy.signal import savgol_filter
    from shipman.analysis.current_estimate import savgol_quadratic
    rng = np.random.default_rng(n)
    h = np.cumsum(rng.normal(size=n)) * 3.0 + np.linspace(0.0, 700.0, n)
    want = savgol_filter(h, w, 2, mode="interp")
    assert np.allclose(savgol_quadratic(h, w), want, rtol=0.0, atol=1e-10 * np.abs(want).max())
