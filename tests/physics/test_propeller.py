"""Propeller thrust and wake."""

import numpy as np
import pytest

from shipman.physics import propeller

K = (0.2931, -0.2753, -0.1385)


def test_thrust_equals_kt_form_in_first_quadrant():
    n, uP, D, rho = np.array([11.85, 5.0]), np.array([0.7, 0.2]), 0.216, 1000.0
    J = uP / (n * D)
    T = propeller.thrust(n, uP, D, rho, *K)
    assert T == pytest.approx(rho * n ** 2 * D ** 4 * propeller.kt_polynomial(J, *K), rel=1e-12)


def test_thrust_continuous_through_zero_rpm_and_zero_inflow():
    D, rho = 0.216, 1000.0
    n = np.array([-1e-6, 0.0, 1e-6])
    T = propeller.thrust(n, np.full(3, 0.5), D, rho, *K)
    assert np.all(np.isfinite(T)) and np.ptp(T) < 1e-4
    assert T[1] == pytest.approx(K[2] * rho * D ** 2 * 0.25)     # locked propeller: drag
    uP = np.array([-1e-6, 0.0, 1e-6])
    T = propeller.thrust(np.full(3, 10.0), uP, D, rho, *K)
    assert np.ptp(T) < 1e-3 and T[1] == pytest.approx(rho * 100 * D ** 4 * K[0])   # bollard


def test_mmg2015_wake_is_wP0_straight_ahead():
    # Yasukawa & Yoshimura (2015), eq. 16: (1-wP)/(1-wP0) = 1 + (1 - exp(-C1|bP|))(C2 - 1)
    assert propeller.wake_mmg2015(np.array([0.0]), 0.40, 2.0, 1.6, 1.1) == pytest.approx(0.40)
    b = np.array([0.3, -0.3])
    w = propeller.wake_mmg2015(b, 0.40, 2.0, 1.6, 1.1)
    expect = 1 - 0.6 * (1 + (1 - np.exp(-0.6)) * (np.array([1.6, 1.1]) - 1))
    assert w == pytest.approx(expect)
    assert w[0] < w[1] < 0.40                      # inflow angle reduces the wake


def test_exponential_and_son_nomoto_wakes():
    assert propeller.wake_exponential(np.array([0.0, 0.5]), 0.4) == pytest.approx(
        [0.4, 0.4 * np.exp(-1.0)])
    w = propeller.wake_son_nomoto(np.array([-0.1]), np.array([0.3]), 0.184, 1.09, -0.526)
    assert w == pytest.approx(0.184 - 1.09 * (-0.1 - 0.526 * 0.3) ** 2)


def test_mmg2015_wake_symmetric_mean():
    b = np.array([0.3, -0.3])
    w = propeller.wake_mmg2015(b, 0.40, 2.0, 1.6, 1.1, asymmetry=0.0)
    assert w[0] == pytest.approx(w[1])
    assert w[0] == pytest.approx(1 - 0.6 * (1 + (1 - np.exp(-0.6)) * 0.35))


def test_quadratic_beta_wake():
    """w_P = w_P0 - tau |b| - C_P b^2 (Miyauchi et al. 2022), 1 - w_P in [eps, 1], 0 astern."""
    b = np.array([0.0, 0.3, -0.3, 1.2, 5.0, 0.3])
    u = np.array([1.0, 1.0, 1.0, 1.0, 1.0, -0.1])
    w = propeller.wake_quadratic_beta(b, 0.614, 0.871, -0.359, u)
    assert w[0] == 0.614
    assert w[1] == w[2] == pytest.approx(0.614 - 0.871 * 0.3 + 0.359 * 0.09, rel=1e-15)
    assert w[3] == pytest.approx(0.614 - 0.871 * 1.2 + 0.359 * 1.44, rel=1e-15)
    assert w[4] == pytest.approx(1.0 - np.finfo(float).eps)           # 1 - w_P floored
    assert w[5] == 0.0                                                # astern: no wake
    assert propeller.wake_quadratic_beta(0.3, 0.1, 0.871, 0.0)[()] == 0.0  # 1 - w_P capped at 1
