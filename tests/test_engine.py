"""Engine: the MSS reference trajectory, batches, actuators, divergence."""

import numpy as np
import pytest

from shipman.engine import MAX_DT_S, Actuators, default_dt, lag_path, rudder_path, servo_path, simulate
from shipman.models import IDELTA, IN, IPSI, IR, IU, IV, IX, IY, N_STATES, get_model
from shipman.programs import Constant, Schedule, TimeSeries, Zigzag


def _tanker_setup(tanker, rpm=57.0):
    model = get_model("vbg_tanker")
    P = model.parameters(tanker)
    n0 = rpm / 60.0
    x0 = np.zeros(N_STATES)
    x0[IU] = model.surge_equilibrium(n0, P)
    x0[IN] = n0
    return model, P, x0, n0


def test_mss_reference_trajectory(tanker):
    """Fossen's MSS toolbox ``tanker.m`` (Van Berlekom & Goddard 1972; Lauvdal 1994, rev. 2005)
    run in GNU Octave: classic RK4, dt 0.1 s, h = 1e6 m, state at 600 s."""
    model = get_model("vbg_tanker")
    P = model.parameters(tanker)
    P["depth"] = 1e6
    x0 = np.zeros(N_STATES)
    x0[IU] = 7.0
    x0[IN] = 70.0 / 60.0
    act = Actuators(np.radians(10.0), np.radians(2.33), 1.0, 80.0 / 60.0, 50.0)
    # +10 deg in the model's sign (port turn) is -10 deg in shipman's convention
    res = simulate(model, P, x0, Constant(np.radians(-10.0), 70.0 / 60.0), 600.0, 0.1, act)
    end = res.states[0, -1]
    assert res.time[-1] == pytest.approx(600.0)
    ref = {IU: 3.59939, IV: 0.944385, IR: -0.00627411, IX: 925.1645, IY: -1636.677,
           IPSI: -3.524525, IDELTA: -0.174533}
    for i, value in ref.items():
        # the reference is printed to 6-7 significant digits
        assert end[i] == pytest.approx(value, rel=1.5e-6), i
    assert end[IN] * 60 == pytest.approx(70.0)


def test_batch_equals_single_runs(tanker):
    model, P, x0, n0 = _tanker_setup(tanker)
    act = Actuators.from_ship(tanker)
    rng = np.random.default_rng(3)
    B = 5
    Pb = dict(P)
    for key in ("Yccd", "Nccd", "Nvr", "Yuv"):
        Pb[key] = P[key] * (1 + 0.2 * rng.standard_normal(B))
    rud = np.radians(rng.uniform(-35, 35, B))
    batch = simulate(model, Pb, np.repeat(x0[None], B, 0), Constant(rud, n0), 600, 2.0, act)
    for i in range(B):
        Pi = {k: (v[i] if isinstance(v, np.ndarray) else v) for k, v in Pb.items()}
        single = simulate(model, Pi, x0, Constant(rud[i], n0), 600, 2.0, act)
        np.testing.assert_allclose(batch.states[i], single.states[0], rtol=1e-12, atol=1e-9)


def test_zigzag_batch_members_switch_on_their_own_heading(tanker):
    model, P, x0, n0 = _tanker_setup(tanker, 80)
    act = Actuators.from_ship(tanker)
    rud = np.radians([10.0, 20.0, -20.0])
    sw = np.radians([10.0, 20.0, 20.0])
    side = np.sign(rud)
    res = simulate(model, P, np.repeat(x0[None], 3, 0), Zigzag(rud, sw, n0, side), 1200, 2.0, act)
    for i in range(3):
        single = simulate(model, P, x0, Zigzag(rud[i], sw[i], n0, side[i]), 1200, 2.0, act)
        np.testing.assert_allclose(res.states[i], single.states[0], rtol=1e-12, atol=1e-9)
    # the starboard-first and port-first 20/20 differ in the sign of the first heading change
    assert res.states[1, 20, IPSI] > 0 > res.states[2, 20, IPSI]


def test_servo_path_is_the_exact_solution():
    d0, c, T, rate = 0.0, np.radians(35), 1.0, np.radians(2.33)
    # brute-force integration of d' = clip((c - d)/T, -rate, rate)
    d, h = d0, 1e-4
    for _ in range(int(20 / h)):
        d += h * np.clip((c - d) / T, -rate, rate)
    assert servo_path(np.array(d0), np.array(c), 20.0, T, rate) == pytest.approx(d, abs=1e-5)
    # pure rate limit (T = 0) reaches the command and stays
    assert servo_path(np.array(0.0), np.array(0.1), 100.0, 0.0, 0.05) == pytest.approx(0.1)
    assert servo_path(np.array(0.0), np.array(0.1), 1.0, 0.0, 0.05) == pytest.approx(0.05)
    # a switch at ts continues from where the first command left it
    p = rudder_path(np.array(0.0), np.array(0.3), np.array(-0.3), np.array(2.0), 5.0, 1.0, 0.05)
    assert p == pytest.approx(0.1 - 3 * 0.05)
    assert lag_path(np.array(1.0), np.array(2.0), 50.0, 50.0) == pytest.approx(2 - np.exp(-1))


def test_schedule_switch_inside_a_step_is_placed_exactly(tanker):
    model, P, x0, n0 = _tanker_setup(tanker)
    act = Actuators.from_ship(tanker)
    coarse = simulate(model, P, x0, Schedule([0, 101.0], np.radians([20, -20]), [n0, n0]), 300, 2.0, act)
    fine = simulate(model, P, x0, Schedule([0, 101.0], np.radians([20, -20]), [n0, n0]), 300, 0.1, act,
                    record_every=20)
    assert np.allclose(coarse.time, fine.time)
    err = np.hypot(coarse.states[0, :, IX] - fine.states[0, :, IX],
                   coarse.states[0, :, IY] - fine.states[0, :, IY])
    assert err.max() < 0.05


def test_time_series_program_imposes_the_log(tanker):
    model, P, x0, n0 = _tanker_setup(tanker)
    act = Actuators.from_ship(tanker)
    t = np.arange(0, 301.0)
    delta = np.radians(10) * np.sin(t / 30)
    res = simulate(model, P, x0, TimeSeries(t, delta, np.full(t.size, n0)), 300, 1.0, act)
    np.testing.assert_allclose(res.states[0, :, IDELTA], delta, atol=1e-12)


def test_divergence_is_reported_not_propagated(tanker):
    model, P, x0, n0 = _tanker_setup(tanker)
    act = Actuators.from_ship(tanker)
    Pb = dict(P)
    Pb["Tnn"] = np.array([P["Tnn"], -1e-3])    # a propeller that pulls backwards: u falls below 0
    res = simulate(model, Pb, np.repeat(x0[None], 2, 0), Constant(np.radians(20), n0), 600, 2.0, act)
    assert res.status[0].ok
    bad = res.status[1]
    assert not bad.ok and "u <= 0" in bad.reason and 0 < bad.t < 600
    assert bad.state is not None and set(bad.state) >= {"u", "v", "r"}
    m1 = res.member(1)
    assert np.all(np.isfinite(m1["u"])) and m1["time"][-1] < bad.t
    assert np.isfinite(res.states[0]).all()


def test_default_step_is_l_over_u_over_25_and_at_most_the_longest_step():
    assert default_dt(320.0, 8.0) == pytest.approx(320.0 / 8.0 / 25.0)
    # a ship crawling at 1 rpm: L/U/25 would be minutes, and a run overshoots its duration
    assert default_dt(320.0, 0.05) == MAX_DT_S
