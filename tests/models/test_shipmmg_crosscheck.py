"""Cross-check of the MMG model against ``shipmmg`` 0.0.11 (test only).

``shipmmg.mmg_3dof.simulate_mmg_3dof`` implements the same MMG standard method, with
these differences from :class:`shipman.models.mmg.MMG` (read from its source):

1. Wake: w_P = w_P0 exp(-4 beta_P^2) instead of the 2015 form
   (1 - w_P)/(1 - w_P0) = 1 + (1 - exp(-C1 |beta_P|))(C2 - 1) (C1, C2 unused).
2. Kinematics: U = sqrt(u^2 + (v - x_G r)^2) and beta = asin(-(v - x_G r)/U), i.e. the
   state v is treated as the sway velocity at G there, while its v' = v/U and its
   equations of motion (MMG 2015 eq. 4) are those of the midship velocity.  shipman
   uses the midship v throughout: U = sqrt(u^2 + v_m^2), beta = asin(-v_m/U).
3. Rudder: the same formulas (eqs. 19-28); its J = 0 branch of u_R (never reached here)
   differs dimensionally, shipman writes u_R without J.  Resistance -R'_0 U^2 for any u
   (shipman: sign of u).  No regularisation at U = 0 (it returns 0 there).
4. Inputs: delta(t) and n(t) through a natural cubic spline; solve_ivp RK45.  With the
   default rtol = 1e-3 and max_step = 0.05 s (without a max_step it steps over a rudder
   input that starts after t = 0 and the ship runs straight) its own integration error is
   0.47 % L over an 80-s turn, so the tolerances are tightened (rtol 1e-9).

Measured (KVLCC2 L7, 11.85 rps, 1.179 m/s, max position difference over the run):

===================================  ===================  =================
                                      35-deg turn, 120 s   20/20 zigzag, 100 s
===================================  ===================  =================
1 and 2 aligned (class ``Aligned``)   < 1e-5 L             1e-5 L
wake aligned only (difference 2)      0.8 % L
kinematics aligned only (diff. 1)     10.6 % L
not aligned (``MMG``)                 10.4 % L             34 % L
===================================  ===================  =================
"""

from pathlib import Path

import numpy as np
import pytest

from shipman.analysis.measures import zigzag_measures
from shipman.engine import Actuators, simulate
from shipman.io.ship import load_ship
from shipman.models.base import IN, IU, N_STATES
from shipman.models.mmg import MMG
from shipman.physics import propeller
from shipman.programs import TimeSeries, Zigzag

shipmmg = pytest.importorskip("shipmmg")
from shipmmg.mmg_3dof import (Mmg3DofBasicParams, Mmg3DofManeuveringParams,  # noqa: E402
                              simulate_mmg_3dof)

SHIPS = Path(__file__).resolve().parents[2] / "ships"
U0, N0 = 1.179, 11.85


class ShipmmgWake(MMG):
    """shipmmg's wake (difference 1)."""

    def wake(self, betaP, c):
        return propeller.wake_exponential(betaP, c["wP0"], 4.0)


class ShipmmgKinematics(MMG):
    """shipmmg's speed and drift angle from v - x_G r (difference 2)."""

    def kinematics(self, u, v, r, P):
        vG = v - r * P["xG"]
        U = np.sqrt(u * u + vG * vG)
        return U, U, np.arcsin(-vG / U)


class Aligned(ShipmmgKinematics, ShipmmgWake):
    pass


@pytest.fixture(scope="module")
def ship():
    return load_ship(SHIPS / "kvlcc2_l7.yaml")


def _shipmmg(P, t, delta, n):
    rho, L, d = P["rho"], P["L"], P["T"]
    q2, q4 = 0.5 * rho * L ** 2 * d, 0.5 * rho * L ** 4 * d
    bp = Mmg3DofBasicParams(
        L_pp=L, B=P["B"], d=d, x_G=P["xG"], D_p=P["DP"], m=P["mass"], I_zG=P["IzG"],
        A_R=P["AR"], η=P["DP"] / P["HR"], m_x=P["mx"] * q2, m_y=P["my"] * q2, J_z=P["Jz"] * q4,
        f_α=P["f_alpha"], ϵ=P["epsilon"], t_R=P["tR"], x_R=P["xR"] * L, a_H=P["aH"],
        x_H=P["xH"] * L, γ_R_minus=P["gammaR_minus"], γ_R_plus=P["gammaR_plus"], l_R=P["lR"],
        κ=P["kappa"], t_P=P["tP"], w_P0=P["wP0"], x_P=P["xP"])
    mp = Mmg3DofManeuveringParams(
        k_0=P["k0"], k_1=P["k1"], k_2=P["k2"], R_0_dash=P["R0"], X_vv_dash=P["Xvv"],
        X_vr_dash=P["Xvr"], X_rr_dash=P["Xrr"], X_vvvv_dash=P["Xvvvv"], Y_v_dash=P["Yv"],
        Y_r_dash=P["Yr"], Y_vvv_dash=P["Yvvv"], Y_vvr_dash=P["Yvvr"], Y_vrr_dash=P["Yvrr"],
        Y_rrr_dash=P["Yrrr"], N_v_dash=P["Nv"], N_r_dash=P["Nr"], N_vvv_dash=P["Nvvv"],
        N_vvr_dash=P["Nvvr"], N_vrr_dash=P["Nvrr"], N_rrr_dash=P["Nrrr"])
    sol = simulate_mmg_3dof(bp, mp, t, delta, np.full(t.size, n), u0=U0, ρ=rho,
                            max_step=0.05, rtol=1e-9, atol=1e-10)
    assert sol.success
    return sol.sol(t)


def _replay(model, ship, t, delta, n, dt=0.05):
    x0 = np.zeros(N_STATES)
    x0[IU], x0[IN] = U0, n
    res = simulate(model, model.parameters(ship), x0, TimeSeries(t, delta, np.full(t.size, n)),
                   t[-1] - t[0], dt, Actuators.from_ship(ship))
    return res.member(0)


def _max_distance(d, ref, t):
    xs = np.interp(d["time"], t, ref[3])
    ys = np.interp(d["time"], t, ref[4])
    return float(np.max(np.hypot(d["x"] - xs, d["y"] - ys)))


def test_turning_35_deg(ship):
    t = np.arange(0.0, 120.0 + 1e-9, 0.01)
    delta = np.minimum(np.radians(15.68) * t, np.radians(35.0))
    ref = _shipmmg(MMG().parameters(ship), t, delta, N0)
    L = ship.L
    aligned = _max_distance(_replay(Aligned(), ship, t, delta, N0), ref, t) / L
    assert aligned < 0.005                           # required: 0.5 % L
    assert aligned < 1e-4                            # achieved
    # the differences are real: each one alone moves the track by more than 0.5 % L
    for cls in (MMG, ShipmmgWake, ShipmmgKinematics):
        assert _max_distance(_replay(cls(), ship, t, delta, N0), ref, t) / L > 0.005, cls


def test_zigzag_20_20(ship):
    """Our zigzag (servo rudder, reversal at the 20-degree heading deviation) gives the
    rudder history; shipmmg and the aligned model replay it."""
    m = Aligned()
    x0 = np.zeros(N_STATES)
    x0[IU], x0[IN] = U0, N0
    a = np.radians(20.0)
    zz = simulate(m, m.parameters(ship), x0, Zigzag(a, a, N0), 100.0, 0.05,
                  Actuators.from_ship(ship), record_half_steps=True).member(0)
    t, delta = zz["time"], zz["delta"]
    ref = _shipmmg(m.parameters(ship), t, delta, N0)
    rep = _replay(m, ship, t, delta, N0)
    assert _max_distance(rep, ref, t) / ship.L < 0.005
    ours = zigzag_measures(t, zz["psi"], delta)
    theirs = zigzag_measures(t, ref[5], delta)
    assert ours["first_overshoot_deg"] == pytest.approx(theirs["first_overshoot_deg"], abs=0.02)
    assert ours["second_overshoot_deg"] == pytest.approx(theirs["second_overshoot_deg"], abs=0.02)
