"""The compiled replay: numba-jitted RK4 of a batch with logged (direct) inputs.

A scalar transcription, member by member and step by step, of what
:func:`shipman.engine.simulate` does for a :class:`shipman.programs.MemberSeries`
program with ``record_half_steps=True``.  The NumPy modules are the reference;
every formula below names the function it mirrors, keeps float64 and, where
practical, the same order of operations, and ``tests/kernels`` checks that the
two agree to 1e-10.  A change of physics goes into the NumPy module first and
then here (the agreement test fails until it does).

This module imports numba; :mod:`shipman.kernels` imports it only when the
kernel is first used.  Inputs are plain arrays packed by
:mod:`shipman.kernels.pack` (column layouts in :mod:`shipman.kernels.layout`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .. import state
from ..physics import hull as _hull
from . import layout

# state layout (shipman.state); numba freezes globals into its cache, so a changed
# layout must fail here rather than silently replay with stale indices
IU, IV, IR, IX, IY, IPSI, IP, IPHI, IDELTA, IN = range(10)
N_STATES = 10
assert (IU, IV, IR, IX, IY, IPSI, IP, IPHI, IDELTA, IN, N_STATES) == (
    state.IU, state.IV, state.IR, state.IX, state.IY, state.IPSI, state.IP, state.IPHI,
    state.IDELTA, state.IN, state.N_STATES)

TANKER, MMG, MMG4 = layout.TANKER, layout.MMG, layout.MMG4
TANKER_C, TANKER_INV_MASS = layout.TANKER_C, layout.TANKER_INV_MASS
(GRID_DELTA, GRID_N, GRID_VX, GRID_VY, GRID_AX, GRID_AY) = (
    layout.GRID_DELTA, layout.GRID_N, layout.GRID_VX, layout.GRID_VY, layout.GRID_AX, layout.GRID_AY)
(EFF_KIND, EFF_SPEED, EFF_FROM, EFF_APPARENT, EFF_LOADS, EFF_SCALE, EFF_FX, EFF_FY,
 EFF_STILL, EFF_WINDAGE) = (layout.EFF_KIND, layout.EFF_SPEED, layout.EFF_FROM,
                            layout.EFF_APPARENT, layout.EFF_LOADS, layout.EFF_SCALE,
                            layout.EFF_FX, layout.EFF_FY, layout.EFF_STILL, layout.EFF_WINDAGE)
STEADY_FORCE, WIND, WAVES = layout.STEADY_FORCE, layout.WIND, layout.WAVES
EFF_WAVE_DATA, EFF_WAVE_FROM, EFF_WAVE_QX, EFF_WAVE_Q = (
    layout.EFF_WAVE_DATA, layout.EFF_WAVE_FROM, layout.EFF_WAVE_QX, layout.EFF_WAVE_Q)
WAVE_TABLE, WAVE_SEMI_EMPIRICAL = layout.WAVE_TABLE, layout.WAVE_SEMI_EMPIRICAL
(WV_METHOD, WV_NPIECE, WV_PIECE, WV_NOMEGA, WV_OMEGA, WV_NCHI, WV_CHI, WV_L, WV_G, WV_SQRT_GL,
 WV_TWO_PI_G, WV_CB, WV_TMAX, WV_E1, WV_E2, WV_COS_E1, WV_COS_E2, WV_INV_25L, WV_A1_BASE,
 WV_RATIO_CB, WV_LOG_CB, WV_K_OMEGA_BAR, WV_D_LO, WV_D_HI, WV_SHAPE, WV_REFLECTION,
 WV_FINE_STERN) = range(len(layout.WAVE_KEYS))
assert layout.WAVE_KEYS[WV_FINE_STERN] == "fine_stern" and layout.WAVE_KEYS[WV_D_LO] == "d_lo"
ABSURD, INVALID = layout.ABSURD, layout.INVALID
_C = {k: i for i, k in enumerate(layout.MMG_COLUMNS)}
(M_L, M_T, M_RHO, M_R0, M_XVV, M_XVR, M_XRR, M_XVVVV, M_YV, M_YR, M_YVVV, M_YVVR, M_YVRR,
 M_YRRR, M_NV, M_NR, M_NVVV, M_NVVR, M_NVRR, M_NRRR, M_XP, M_WP0, M_C1, M_C2P, M_C2M, M_ASYM,
 M_DP, M_K0, M_K1, M_K2, M_TP, M_HR, M_KAPPA, M_EPS, M_GRM, M_GRP, M_LR, M_AR, M_FALPHA, M_TR,
 M_AH, M_XR, M_XH, M_MMX, M_MMY, M_XGM, M_INVMMX, M_A11, M_A12, M_A22, M_EPSR, M_UFLOOR,
 M_USIGN, M_G) = range(len(layout.MMG_COLUMNS))
assert _C["xH"] == M_XH and _C["a22_det"] == M_A22 and _C["G"] == M_G
# mmg4 (layout.MMG4_COLUMNS): L, rho, the Son & Nomoto hull block from Q_HULL (X terms,
# then the Y, K, N rows of 12 monomials each), then the named columns below
assert layout.MMG4_HULL_KEYS == _hull.SON_NOMOTO_HULL_KEYS
_C4 = {k: i for i, k in enumerate(layout.MMG4_COLUMNS)}
Q_L, Q_RHO, Q_HULL = _C4["L"], _C4["rho"], _C4["Xuu"]
Q_Y, Q_K, Q_N = _C4["Yv"], _C4["Kv"], _C4["Nv"]
assert (Q_Y, Q_K, Q_N) == (Q_HULL + 5, Q_HULL + 17, Q_HULL + 29)
(Q_WP0, Q_TAU, Q_XP, Q_CPV, Q_CPR, Q_DP, Q_K0, Q_K1, Q_K2, Q_TP, Q_KAPPA, Q_EPS, Q_GAMMA,
 Q_CRR, Q_CRRRR, Q_CRRRV, Q_AR, Q_FALPHA, Q_CRX, Q_AH, Q_XR, Q_XH, Q_ZR, Q_C44, Q_DAMP,
 Q_MMX, Q_MMY, Q_MXLXL, Q_XGM, Q_MINV, Q_EPSR, Q_UFLOOR, Q_G) = (
    _C4[k] for k in ("wP0", "tau", "xP", "cpv", "cpr", "DP", "k0", "k1", "k2", "tP", "kappa",
                     "epsilon", "gamma", "cRr", "cRrrr", "cRrrv", "AR", "f_alpha", "cRX", "aH",
                     "xR", "xH", "zR", "c44", "damping", "m_mx", "m_my", "mxlxL", "xGm",
                     "Minv00", "EPS_R", "U_FLOOR_FROUDE", "G"))
assert _C4["Minv22"] == Q_MINV + 8 and Q_G == len(layout.MMG4_COLUMNS) - 1
PI = math.pi


@njit(cache=True, fastmath=False, error_model="numpy")
def _maximum(a, b):
    """np.maximum for scalars (NaN propagates)."""
    if a != a or a >= b:
        return a
    return b


@njit(cache=True, fastmath=False, error_model="numpy")
def _minimum(a, b):
    """np.minimum for scalars (NaN propagates)."""
    if a != a or a <= b:
        return a
    return b


@njit(cache=True, fastmath=False, error_model="numpy")
def _mod(a, b):
    """np.mod of floats (the sign of the divisor, as numpy's npy_divmod)."""
    m = np.fmod(a, b)
    if m != 0.0:
        if (b < 0.0) != (m < 0.0):
            m += b
    else:
        m = math.copysign(0.0, b)
    return m


# --------------------------------------------------------------------------- models
@njit(cache=True, fastmath=False, error_model="numpy")
def _mmg_forces(u, v, r, delta, n, c):
    """Hull + propeller + rudder forces X, Y, N [N, N, N m]: shipman.models.mmg.MMG.forces
    with the default forms."""
    L = c[M_L]
    rho = c[M_RHO]
    d = c[M_T]
    # physics.hull.regularised_speed
    U2 = u * u + v * v
    floor = c[M_UFLOOR] * math.sqrt(c[M_G] * L)
    rl = c[M_EPSR] * r * L
    Ue = (U2 ** 4.0 + rl ** 8.0 + floor ** 8.0) ** 0.125
    U = math.sqrt(U2)
    # models.mmg.MMG.kinematics
    beta = math.asin(_minimum(_maximum(-v / Ue, -1.0), 1.0))
    # physics.hull.mmg_hull_forces (with the constant resistance)
    inv = 1.0 / Ue
    vp = v * inv
    rp = r * L * inv
    vv = vp * vp
    rr = rp * rp
    vvv = vv * vp
    vvr = vv * rp
    vrr = vp * rr
    rrr = rr * rp
    Xp = c[M_XVV] * vv + c[M_XVR] * (vp * rp) + c[M_XRR] * rr + c[M_XVVVV] * (vv * vv)
    # physics.hull.smooth_sign
    Xp = Xp - c[M_R0] * math.tanh(u / (c[M_USIGN] * math.sqrt(c[M_G] * L)))
    Yp = (c[M_YV] * vp + c[M_YR] * rp + c[M_YVVV] * vvv + c[M_YVVR] * vvr
          + c[M_YVRR] * vrr + c[M_YRRR] * rrr)
    Np = (c[M_NV] * vp + c[M_NR] * rp + c[M_NVVV] * vvv + c[M_NVVR] * vvr
          + c[M_NVRR] * vrr + c[M_NRRR] * rrr)
    q = (0.5 * rho * L * d) * (U * U)
    XH = q * Xp
    YH = q * Yp
    NH = (q * L) * Np
    rpm = r * L / Ue
    # physics.propeller.wake_mmg2015
    betaP = beta - c[M_XP] * rpm
    mean = 0.5 * (c[M_C2P] + c[M_C2M])
    half = 0.5 * (c[M_C2P] - c[M_C2M])
    C2 = mean + c[M_ASYM] * half * (1.0 if betaP >= 0.0 else -1.0)
    wP = 1.0 - (1.0 - c[M_WP0]) * (1.0 + (1.0 - math.exp(-c[M_C1] * abs(betaP))) * (C2 - 1.0))
    uP = u * (1.0 - wP)
    # physics.propeller.thrust
    D = c[M_DP]
    an = abs(n)
    T = rho * D ** 4.0 * (c[M_K0] * n * an + c[M_K1] * an * uP / D
                          + c[M_K2] * uP * abs(uP) / (D * D))
    XP = (1.0 - c[M_TP]) * T
    # physics.rudder.inflow_mmg2015 (and _slipstream_term)
    eta = _minimum(_maximum(D / c[M_HR], 0.0), 1.0)
    s = uP * uP + 8.0 * T / (rho * PI * D * D)
    uRp = uP + c[M_KAPPA] * (math.sqrt(_maximum(s, 0.0)) - abs(uP))
    num = eta * uRp * abs(uRp) + (1.0 - eta) * uP * abs(uP)
    den = math.sqrt(eta * uRp * uRp + (1.0 - eta) * uP * uP + 1e-300)
    uR = c[M_EPS] * num / den
    # physics.rudder.lateral_inflow_mmg2015
    betaR = beta - c[M_LR] * rpm
    gmean = 0.5 * (c[M_GRM] + c[M_GRP])
    ghalf = 0.5 * (c[M_GRP] - c[M_GRM])
    gamma = gmean + c[M_ASYM] * ghalf * (1.0 if betaR > 0.0 else -1.0)
    vR = U * gamma * betaR
    # physics.rudder.normal_force
    alpha = delta - math.atan2(vR, uR)
    FN = 0.5 * rho * c[M_AR] * c[M_FALPHA] * (uR * uR + vR * vR) * math.sin(alpha)
    # physics.rudder.rudder_forces
    sd = math.sin(delta)
    cd = math.cos(delta)
    aH = c[M_AH]
    XR = -(1.0 - c[M_TR]) * FN * sd
    YR = -(1.0 + aH) * FN * cd
    NR = -(c[M_XR] * L + aH * (c[M_XH] * L)) * FN * cd
    return XH + XP + XR, YH + YR, NH + NR


@njit(cache=True, fastmath=False, error_model="numpy")
def _mmg_accelerations(u, v, r, delta, n, c, tx, ty, tn):
    """du/dt, dv/dt, dr/dt: shipman.models.mmg.MMG.accelerations and MMG.solve."""
    X, Y, N = _mmg_forces(u, v, r, delta, n, c)
    X = X + tx
    Y = Y + ty
    N = N + tn
    ur = u * r
    b1 = Y - c[M_MMX] * ur
    b2 = N - c[M_XGM] * ur
    du = (X + c[M_MMY] * (v * r) + c[M_XGM] * (r * r)) * c[M_INVMMX]
    dv = c[M_A22] * b1 - c[M_A12] * b2
    dr = c[M_A11] * b2 - c[M_A12] * b1
    return du, dv, dr


@njit(cache=True, fastmath=False, error_model="numpy")
def _sign(a):
    """np.sign of a float (0 at +-0, NaN propagates)."""
    if a > 0.0:
        return 1.0
    if a < 0.0:
        return -1.0
    if a == 0.0:
        return 0.0
    return a


@njit(cache=True, fastmath=False, error_model="numpy", inline="always")
def _sn_row(c, o, vp, rp, pp, phi, vvv, rrr, vvr, vrr, vvphi, vphiphi, rrphi, rphiphi):
    """One of the Y', K', N' polynomials of physics.hull.son_nomoto_hull_forces (its
    12 coefficients from column ``o``, the monomials in the order of hull._SN_TERMS)."""
    return (c[o] * vp + c[o + 1] * rp + c[o + 2] * pp + c[o + 3] * phi + c[o + 4] * vvv
            + c[o + 5] * rrr + c[o + 6] * vvr + c[o + 7] * vrr + c[o + 8] * vvphi
            + c[o + 9] * vphiphi + c[o + 10] * rrphi + c[o + 11] * rphiphi)


@njit(cache=True, fastmath=False, error_model="numpy")
def _mmg4_forces(u, v, r, p, phi, delta, n, c):
    """Hull + propeller + rudder loads X, Y, K, N [N, N, N m, N m] with the roll
    restoring and damping moments: shipman.models.mmg4.MMG4.forces."""
    L = c[Q_L]
    rho = c[Q_RHO]
    # physics.hull.regularised_speed
    U2 = u * u + v * v
    floor = c[Q_UFLOOR] * math.sqrt(c[Q_G] * L)
    rl = c[Q_EPSR] * r * L
    Ue = (U2 ** 4.0 + rl ** 8.0 + floor ** 8.0) ** 0.125
    U = math.sqrt(U2)
    # physics.hull.son_nomoto_hull_forces
    up = u / Ue
    vp = v / Ue
    rp = r * L / Ue
    pp = p * L / Ue
    vvv = vp ** 3
    rrr = rp ** 3
    vvr = vp * vp * rp
    vrr = vp * rp * rp
    vvphi = vp * vp * phi
    vphiphi = vp * phi * phi
    rrphi = rp * rp * phi
    rphiphi = rp * phi * phi
    h = Q_HULL
    Xp = (c[h] * up * abs(up) + c[h + 1] * vp * rp + c[h + 2] * vp * vp
          + c[h + 3] * rp * rp + c[h + 4] * phi * phi)
    Yp = _sn_row(c, Q_Y, vp, rp, pp, phi, vvv, rrr, vvr, vrr, vvphi, vphiphi, rrphi, rphiphi)
    Kp = _sn_row(c, Q_K, vp, rp, pp, phi, vvv, rrr, vvr, vrr, vvphi, vphiphi, rrphi, rphiphi)
    Np = _sn_row(c, Q_N, vp, rp, pp, phi, vvv, rrr, vvr, vrr, vvphi, vphiphi, rrphi, rphiphi)
    q = 0.5 * rho * L * L * U * U
    XH = q * Xp
    YH = q * Yp
    KH = q * L * Kp
    NH = q * L * Np
    # physics.propeller.wake_son_nomoto
    s = vp + c[Q_XP] * rp
    wP = c[Q_WP0] - c[Q_TAU] * (s * s + c[Q_CPV] * vp + c[Q_CPR] * rp)
    uP = u * (1.0 - wP)
    # physics.propeller.thrust
    D = c[Q_DP]
    an = abs(n)
    T = rho * D ** 4.0 * (c[Q_K0] * n * an + c[Q_K1] * an * uP / D
                          + c[Q_K2] * uP * abs(uP) / (D * D))
    # physics.rudder.inflow_son_nomoto (and _slipstream_term)
    qR = uP * abs(uP) + c[Q_KAPPA] * (8.0 * T / (rho * PI * D * D))
    uR = c[Q_EPS] * _sign(qR) * math.sqrt(abs(qR))
    # physics.rudder.lateral_inflow_son_nomoto
    vR = -U * (c[Q_GAMMA] * vp + c[Q_CRR] * rp + c[Q_CRRRR] * rp ** 3
               + c[Q_CRRRV] * rp * rp * vp)
    # physics.rudder.normal_force
    alpha = delta - math.atan2(vR, uR)
    FN = 0.5 * rho * c[Q_AR] * c[Q_FALPHA] * (uR * uR + vR * vR) * math.sin(alpha)
    # physics.rudder.rudder_forces with t_R = 1 - c_RX, x_R L, x_H L
    sd = math.sin(delta)
    cd = math.cos(delta)
    tR = 1.0 - c[Q_CRX]
    aH = c[Q_AH]
    XR = -(1.0 - tR) * FN * sd
    YR = -(1.0 + aH) * FN * cd
    NR = -(c[Q_XR] * L + aH * (c[Q_XH] * L)) * FN * cd
    KR = -(c[Q_ZR] * L) * YR
    K = KH + KR - c[Q_C44] * phi - c[Q_DAMP] * p
    return XH + (1.0 - c[Q_TP]) * T + XR, YH + YR, K, NH + NR


@njit(cache=True, fastmath=False, error_model="numpy")
def _mmg4_accelerations(u, v, r, p, phi, delta, n, c, tx, ty, tk, tn):
    """du/dt, dv/dt, dr/dt, dp/dt: shipman.models.mmg4.MMG4.accelerations and MMG4.solve
    (the mass matrix inverted once per run, layout.MMG4_CONSTANT_KEYS)."""
    X, Y, K, N = _mmg4_forces(u, v, r, p, phi, delta, n, c)
    X = X + tx
    Y = Y + ty
    K = K + tk
    N = N + tn
    b0 = Y - c[Q_MMX] * u * r
    b1 = K + c[Q_MXLXL] * u * r
    b2 = N - c[Q_XGM] * u * r
    m = Q_MINV
    dv = c[m] * b0 + c[m + 1] * b1 + c[m + 2] * b2
    dp = c[m + 3] * b0 + c[m + 4] * b1 + c[m + 5] * b2
    dr = c[m + 6] * b0 + c[m + 7] * b1 + c[m + 8] * b2
    du = (X + c[Q_MMY] * v * r + c[Q_XGM] * r * r) / c[Q_MMX]
    return du, dv, dr, dp


@njit(cache=True, fastmath=False, error_model="numpy")
def _tanker_accelerations(u, v, r, delta, n, k, tx, ty, tn):
    """du/dt, dv/dt, dr/dt: shipman.models.vbg_tanker.VBGTanker.accelerations.

    ``k`` holds T_uu, T_un, T_nn, cun, cnn, then the folded coefficient matrix C
    (3 x 12) of VBGTanker.prepare and inv_mass (layout.TANKER_KEYS); the
    features f_k in the order of VBGTanker.TERMS.
    """
    d = -delta
    beta = math.atan(v / u)
    un = u * n
    uu = u * u
    av = abs(v)
    gT = k[0] * uu + k[1] * un + k[2] * abs(n) * n
    cc = _maximum(k[3] * un + k[4] * n * n, 0.0)
    ccd = cc * d
    f0 = uu
    f1 = v * r
    f2 = v * v
    f3 = ccd * d
    f4 = ccd * beta
    f5 = gT
    f6 = u * v
    f7 = av * v
    f8 = ccd
    f9 = u * r
    f10 = cc * abs(beta) * beta * abs(d)
    f11 = av * r
    a0 = _tanker_row(k, TANKER_C, f0, f1, f2, f3, f4, f5, f6, f7, f8, f9, f10, f11)
    a1 = _tanker_row(k, TANKER_C + 12, f0, f1, f2, f3, f4, f5, f6, f7, f8, f9, f10, f11)
    a2 = _tanker_row(k, TANKER_C + 24, f0, f1, f2, f3, f4, f5, f6, f7, f8, f9, f10, f11)
    # acc + tau[:, (0, 1, 3)] * inv_mass
    return (a0 + tx * k[TANKER_INV_MASS], a1 + ty * k[TANKER_INV_MASS + 1],
            a2 + tn * k[TANKER_INV_MASS + 2])


@njit(cache=True, fastmath=False, error_model="numpy", inline="always")
def _tanker_row(k, C, f0, f1, f2, f3, f4, f5, f6, f7, f8, f9, f10, f11):
    """One row of F @ C.T (VBGTanker.accelerations), C's row starting at column ``C``."""
    return (f0 * k[C] + f1 * k[C + 1] + f2 * k[C + 2] + f3 * k[C + 3] + f4 * k[C + 4]
            + f5 * k[C + 5] + f6 * k[C + 6] + f7 * k[C + 7] + f8 * k[C + 8]
            + f9 * k[C + 9] + f10 * k[C + 10] + f11 * k[C + 11])


# --------------------------------------------------------------------------- environment
@njit(cache=True, fastmath=False, error_model="numpy")
def _blendermann_loads(Vr, gamma, scale, w, o):
    """Body loads X, Y, K, N of an apparent wind: shipman.environment.wind.wind_loads
    with blendermann_coefficients (``w[o:]``: layout.WINDAGE_KEYS)."""
    rho_air, AF, AL, Loa, sL, sH = w[o], w[o + 1], w[o + 2], w[o + 3], w[o + 4], w[o + 5]
    CDt, bow, stern, dlt, kappa = w[o + 6], w[o + 7], w[o + 8], w[o + 9], w[o + 10]
    # wind.wrap_pi
    gm = _mod(gamma + PI, 2.0 * PI) - PI
    g = abs(gm)
    sgn = -(1.0 if gm >= 0.0 else -1.0)
    cdlaf = bow if g <= PI / 2 else stern
    cdl = cdlaf * AF / AL
    s2 = math.sin(2.0 * g)
    den = 1.0 - 0.5 * dlt * (1.0 - cdl / CDt) * (s2 * s2)
    CX = -cdlaf * math.cos(g) / den
    CY = sgn * CDt * math.sin(g) / den
    HM = AL / Loa
    CK = kappa * (sH / HM) * CY
    CN = (sL / Loa - 0.18 * (g - PI / 2)) * CY
    q = 0.5 * rho_air * (Vr * Vr) * scale
    return q * CX * AF, q * CY * AL, q * CK * AL * HM, q * CN * AL * Loa


@njit(cache=True, fastmath=False, error_model="numpy", inline="always")
def _apparent_wind(c, s, gx, gy, wx, wy):
    """Apparent wind speed and angle of the air ``(wx, wy)`` seen from a ship moving
    over the ground with ``(gx, gy)``, heading ``psi`` (``c, s`` = cos, sin psi):
    the end of shipman.environment.wind.relative_wind."""
    # kinematics.earth_to_body of the air relative to the ship
    ex = wx - gx
    ey = wy - gy
    ua = ex * c + ey * s
    va = -ex * s + ey * c
    return math.hypot(ua, va), math.atan2(-va, -ua)


@njit(cache=True, fastmath=False, error_model="numpy")
def _true_wind_loads(u, v, psi, cx, cy, speed, frm, scale, still, w, o):
    """shipman.environment.wind.relative_wind, then the Blendermann loads; with
    ``still`` those loads less the loads of the ship's own motion through still air
    (wind.Wind.forces with beyond_still_air: relative_wind with true wind speed 0
    from 0, the same windage and scale, subtracted component by component)."""
    c = math.cos(psi)
    s = math.sin(psi)
    # kinematics.ground_velocity
    gx = u * c - v * s + cx
    gy = u * s + v * c + cy
    # wind.true_wind_velocity
    wx = -speed * math.cos(frm)
    wy = -speed * math.sin(frm)
    Vr, gamma = _apparent_wind(c, s, gx, gy, wx, wy)
    fx, fy, fk, fn = _blendermann_loads(Vr, gamma, scale, w, o)
    if still:
        # true_wind_velocity(0.0, 0.0) = (-0.0 * cos 0, -0.0 * sin 0) = (-0.0, -0.0)
        V0, g0 = _apparent_wind(c, s, gx, gy, -0.0, -0.0)
        sx, sy, sk, sn = _blendermann_loads(V0, g0, scale, w, o)
        fx = fx - sx
        fy = fy - sy
        fk = fk - sk
        fn = fn - sn
    return fx, fy, fk, fn


@njit(cache=True, fastmath=False, error_model="numpy")
def _pairwise_block(a, lo, n):
    """np.add.reduce of ``a[lo:lo + n]`` for n <= 128: numpy's pairwise_sum
    (numpy/_core/src/umath/loops_utils.h.src), below 8 in order, else 8 accumulators."""
    if n < 8:
        res = -0.0
        for i in range(n):
            res += a[lo + i]
        return res
    r0 = a[lo]
    r1 = a[lo + 1]
    r2 = a[lo + 2]
    r3 = a[lo + 3]
    r4 = a[lo + 4]
    r5 = a[lo + 5]
    r6 = a[lo + 6]
    r7 = a[lo + 7]
    m = n - n % 8
    i = 8
    while i < m:
        j = lo + i
        r0 += a[j]
        r1 += a[j + 1]
        r2 += a[j + 2]
        r3 += a[j + 3]
        r4 += a[j + 4]
        r5 += a[j + 5]
        r6 += a[j + 6]
        r7 += a[j + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


@njit(cache=True, fastmath=False, error_model="numpy")
def _pairwise_sum(a, lo, n):
    """np.add.reduce of ``a[lo:lo + n]`` as numpy sums a contiguous float64 run (pairwise:
    blocks of up to 128, above that the two halves, the first a multiple of 8 long,
    added), so the sums come out as the NumPy engine's do.  The halving is done with an
    explicit stack (a recursive function does not survive numba's cache)."""
    if n <= 128:
        return _pairwise_block(a, lo, n)
    los = np.empty(128, np.int64)
    ns = np.empty(128, np.int64)
    stage = np.zeros(128, np.int64)
    vals = np.empty(128)
    top = 0
    los[0] = lo
    ns[0] = n
    nv = 0
    while top >= 0:
        m = ns[top]
        if m <= 128:
            vals[nv] = _pairwise_block(a, los[top], m)
            nv += 1
            top -= 1
        elif stage[top] == 0:
            stage[top] = 1
            n2 = m // 2
            n2 -= n2 % 8
            l0 = los[top]
            # the second half first: the first half is then summed first (LIFO)
            los[top + 1] = l0 + n2
            ns[top + 1] = m - n2
            stage[top + 1] = 0
            los[top + 2] = l0
            ns[top + 2] = n2
            stage[top + 2] = 0
            top += 2
        else:
            vals[nv - 2] = vals[nv - 2] + vals[nv - 1]
            nv -= 1
            top -= 1
    return vals[0]


@njit(cache=True, fastmath=False, error_model="numpy")
def _interp(x, d, xo, fo, n):
    """np.interp(x, d[xo:xo + n], d[fo:fo + n]) for a scalar x (numpy's arr_interp)."""
    if n == 1:
        if x < d[xo]:
            return d[fo]
        if x > d[xo]:
            return d[fo]
        return d[fo]
    if x > d[xo + n - 1]:
        return d[fo + n - 1]
    if x < d[xo]:
        return d[fo]
    if x == d[xo + n - 1]:
        return d[fo + n - 1]
    if x != x:
        return x
    lo = 0
    hi = n - 1
    while hi - lo > 1:                     # d[xo + lo] <= x < d[xo + hi]
        mid = (lo + hi) // 2
        if d[xo + mid] <= x:
            lo = mid
        else:
            hi = mid
    j = lo
    xj = d[xo + j]
    fj = d[fo + j]
    if xj == x:
        return fj
    f1 = d[fo + j + 1]
    slope = (f1 - fj) / (d[xo + j + 1] - xj)
    res = slope * (x - xj) + fj
    if res != res:
        res = slope * (x - d[xo + j + 1]) + f1
        if res != res and fj == f1:
            res = fj
    return res


@njit(cache=True, fastmath=False, error_model="numpy")
def _aw_a2(Fr):
    """physics.added_resistance._a2"""
    if Fr < 0.12:
        return 0.0072 + 0.1676 * Fr
    return abs(Fr) ** 1.5 * math.exp(-3.5 * Fr)


@njit(cache=True, fastmath=False, error_model="numpy")
def _aw_draught_factor(Tstar, inv_lam, d, o):
    """physics.added_resistance._draught_factor"""
    return _maximum(1.0 - math.exp(-4.0 * PI * Tstar * (inv_lam - d[o + WV_INV_25L])), 0.0)


@njit(cache=True, fastmath=False, error_model="numpy", inline="always")
def _aw_term(E, cosE, b, tau, ca):
    """the ``term`` of physics.added_resistance._reflection"""
    s = math.sin(E + b)
    return s * s + tau * (cosE * math.cos(E + b) - ca)


@njit(cache=True, fastmath=False, error_model="numpy")
def _aw_coefficient(omega, alpha, U, d, o):
    """C_AW at one wave frequency: physics.added_resistance.added_resistance_coefficient
    (_inputs, _motion = _a1a2 * _motion_shape, _reflection), the hull's run constants
    from the waves block at ``d[o:]`` (layout.WAVE_KEYS)."""
    g = d[o + WV_G]
    # _inputs (fold_heading, the speed floor, Fr)
    a = _mod(alpha, 2.0 * PI)
    if a > PI:
        a = 2.0 * PI - a
    w = _maximum(omega, 1e-9)
    Upos = _maximum(U, 0.0)
    ca = math.cos(a)
    Fr = Upos / d[o + WV_SQRT_GL]
    # _a1a2: _a1 at min(cos alpha, 0), _a2; the following-sea rule
    c0 = _minimum(ca, 0.0)
    a1 = (d[o + WV_A1_BASE] * math.exp(-(1.0 + Fr) * c0 * d[o + WV_LOG_CB])
          * (1.0 - 2.0 * c0) / 3.0)
    head_beam = a1 * _aw_a2(Fr)
    cg = 0.5 * g / w
    Fr_rel = (Upos - cg) / d[o + WV_SQRT_GL]
    fast = Upos > cg
    p = 1.0 + Fr_rel if (fast and Fr_rel >= 0.12) else 1.0
    a1_f = d[o + WV_A1_BASE] * d[o + WV_RATIO_CB] ** p
    if fast:
        a2_f = _aw_a2(_maximum(Fr_rel, 0.0))
    else:
        a2_f = 0.0072 * (2.0 * Upos / cg - 1.0)
    t = _minimum(2.0 * a / PI, 1.0)
    a1a2 = a1_f * a2_f + t * (head_beam - a1_f * a2_f)
    # _motion_shape (_omega_bar)
    heading = (-1.377 * Fr * Fr + 1.157 * Fr) * abs(ca) + 0.618 * (12.0 + 2.0 * ca * ca) / 14.0
    wb = _maximum(d[o + WV_K_OMEGA_BAR] * w * heading, 1e-12)
    below = 1.0 if wb < 1.0 else 0.0
    b1 = -8.5 + 19.5 * below
    d_hi = d[o + WV_D_HI]
    d1 = d_hi + (d[o + WV_D_LO] - d_hi) * below
    lw = math.log(wb)
    shape = math.exp(b1 * lw + b1 / d1 * (1.0 - math.exp(d1 * lw)))
    motion = a1a2 * (d[o + WV_SHAPE] * shape)
    # _reflection
    tau = 2.0 * w * Upos / g
    E1 = d[o + WV_E1]
    E2 = d[o + WV_E2]
    cE1 = d[o + WV_COS_E1]
    cE2 = d[o + WV_COS_E2]
    inv_lam = w * w / d[o + WV_TWO_PI_G]
    T = d[o + WV_TMAX]
    f_head = 1.0 if a >= PI - E1 else 0.0
    bow = (_aw_draught_factor(T, inv_lam, d, o)
           * math.exp((1.0 + 4.0 * math.sqrt(Fr)) * (f_head * -ca) * d[o + WV_LOG_CB]))
    if d[o + WV_FINE_STERN] != 0.0:
        Ts = T * ((4.0 + math.sqrt(abs(ca))) / 5.0)
    else:
        Ts = T * ((2.0 + math.sqrt(abs(ca))) / 3.0)
    stern = _aw_draught_factor(Ts, inv_lam, d, o)
    r = (((1.0 if a >= E1 else 0.0) * _aw_term(E1, cE1, -a, tau, ca)
          + f_head * _aw_term(E1, cE1, a, tau, ca)) * bow
         - ((1.0 if a <= PI - E2 else 0.0) * _aw_term(E2, cE2, a, tau, ca)
            + (1.0 if a <= E2 else 0.0) * _aw_term(E2, cE2, -a, tau, ca)) * stern)
    return motion + d[o + WV_REFLECTION] * r


@njit(cache=True, fastmath=False, error_model="numpy")
def _wave_loads(u, psi, frm, qx, q, scale, d, o, buf):
    """Body loads X, Y, N of the mean wave drift: shipman.environment.waves.Waves.forces
    and Waves.drift_force (encounter_angle; the asymptotic drift integrals from their
    pieces in chi, the added resistance summed over the block's frequencies, or
    the table's columns interpolated in chi), times the member's scale; ``frm`` the
    member's direction [rad], ``qx``, ``q`` its load factors (layout.EFF_WAVE_QX,
    EFF_WAVE_Q), ``d[o:]`` the effect's block, ``buf`` scratch."""
    # waves.encounter_angle
    chi = _mod(frm + PI - psi, 2.0 * PI)
    L = d[o + WV_L]
    if d[o + WV_METHOD] == WAVE_TABLE:
        n = int(d[o + WV_NCHI])
        xo = o + int(d[o + WV_CHI])
        chi0 = d[xo]
        c = _mod(chi - chi0, 2.0 * PI) + chi0
        FX = q * _interp(c, d, xo, xo + n, n) / L
        FY = q * _interp(c, d, xo, xo + 2 * n, n) / L
        FN = q * _interp(c, d, xo, xo + 3 * n, n)
        return FX * scale, FY * scale, FN * scale
    # waves.drift_integrals_from_pieces: the piece that holds chi (binary search, as
    # np.searchsorted side="right", less one; below the first start, the last piece)
    n = int(d[o + WV_NPIECE])
    so = o + int(d[o + WV_PIECE])
    cm = _mod(chi, 2.0 * PI)
    lo = 0
    hi = n
    while lo < hi:
        mid = (lo + hi) // 2
        if d[so + mid] <= cm:
            lo = mid + 1
        else:
            hi = mid
    i = lo - 1 if lo > 0 else n - 1
    co = so + n + 9 * i
    kx = math.cos(chi)
    ky = math.sin(chi)
    xx = kx * kx
    xy = kx * ky
    yy = ky * ky
    GX = d[co] * xx + d[co + 1] * xy + d[co + 2] * yy
    GY = d[co + 3] * xx + d[co + 4] * xy + d[co + 5] * yy
    GN = d[co + 6] * xx + d[co + 7] * xy + d[co + 8] * yy
    if d[o + WV_METHOD] == WAVE_SEMI_EMPIRICAL:
        # Waves.added_resistance_coefficient: sum of C_AW(omega) * weight
        m = int(d[o + WV_NOMEGA])
        wo = o + int(d[o + WV_OMEGA])
        for j in range(m):
            buf[j] = _aw_coefficient(d[wo + j], chi, u, d, o) * d[wo + m + j]
        FX = qx * _pairwise_sum(buf, 0, m)
    else:
        FX = q * GX
    return FX * scale, (q * GY) * scale, (q * GN) * scale


@njit(cache=True, fastmath=False, error_model="numpy", inline="always")
def _forces(kh, u, v, psi, cx, cy, grid, eff, wdat, buf):
    """Sum of the body loads X, Y, K, N of the member's force effects ``eff`` (rows in
    layout order), as shipman.environment.PreparedEnvironment.forces adds them (K is
    used by mmg4 only; the 3-DOF models ignore it, as their NumPy versions do).  A
    wind flagged EFF_STILL contributes its loads less those of still air."""
    tx = 0.0
    ty = 0.0
    tk = 0.0
    tn = 0.0
    for e in range(eff.shape[0]):
        if eff[e, EFF_KIND] == STEADY_FORCE:
            # environment.steady_force.steady_force_body
            fx = eff[e, EFF_FX]
            fy = eff[e, EFF_FY]
            c = math.cos(psi)
            s = math.sin(psi)
            tx += fx * c + fy * s
            ty += -fx * s + fy * c
        elif eff[e, EFF_KIND] == WAVES:
            # environment.waves.Waves: the mean drift (no roll moment); nothing for a
            # member without these waves (scale or height 0: a diagnosis gives each
            # member the waves of its own group only)
            if eff[e, EFF_SCALE] == 0.0 or eff[e, EFF_WAVE_Q] == 0.0:
                continue
            fx, fy, fn = _wave_loads(u, psi, eff[e, EFF_WAVE_FROM], eff[e, EFF_WAVE_QX],
                                     eff[e, EFF_WAVE_Q], eff[e, EFF_SCALE], wdat,
                                     int(eff[e, EFF_WAVE_DATA]), buf)
            tx += fx
            ty += fy
            tn += fn
        elif eff[e, EFF_APPARENT] != 0.0:
            # a logged apparent wind: wind._TabulatedApparentWind, _TabulatedMemberWind
            sc = eff[e, EFF_SCALE]
            a = int(eff[e, EFF_LOADS])
            tx += grid[kh, a] * sc
            ty += grid[kh, a + 1] * sc
            tk += grid[kh, a + 2] * sc
            tn += grid[kh, a + 3] * sc
        else:
            # a true wind; EFF_STILL: its loads beyond those of still air (wind.Wind)
            fx, fy, fk, fn = _true_wind_loads(u, v, psi, cx, cy, grid[kh, int(eff[e, EFF_SPEED])],
                                              grid[kh, int(eff[e, EFF_FROM])], eff[e, EFF_SCALE],
                                              eff[e, EFF_STILL] != 0.0, eff[e], EFF_WINDAGE)
            tx += fx
            ty += fy
            tk += fk
            tn += fn
    return tx, ty, tk, tn


# --------------------------------------------------------------------------- integration
# rows of a member's work array: the state, a stage's state, the stages k1..k4, the
# mid-step state
W_S, W_STAGE, W_K1, W_MID = 0, 1, 2, 6


@njit(cache=True, fastmath=False, error_model="numpy", inline="always")
def _rhs(code, kh, W, src, dst, c, grid, eff, has_current, varies, wdat, buf):
    """State derivative of the state in row ``src`` of ``W`` at half step ``kh``, into
    row ``dst``: shipman.engine._Stepper.rhs (``c``: the member's model parameters,
    ``grid`` its inputs and current on the half steps, ``eff`` its force effects)."""
    u = W[src, IU]
    v = W[src, IV]
    r = W[src, IR]
    psi = W[src, IPSI]
    cx = grid[kh, GRID_VX]
    cy = grid[kh, GRID_VY]
    tx, ty, tk, tn = _forces(kh, u, v, psi, cx, cy, grid, eff, wdat, buf)
    delta = grid[kh, GRID_DELTA]
    n = grid[kh, GRID_N]
    dp = 0.0
    if code == TANKER:
        du, dv, dr = _tanker_accelerations(u, v, r, delta, n, c, tx, ty, tn)
    elif code == MMG4:
        du, dv, dr, dp = _mmg4_accelerations(u, v, r, W[src, IP], W[src, IPHI], delta, n, c,
                                             tx, ty, tk, tn)
    else:
        du, dv, dr = _mmg_accelerations(u, v, r, delta, n, c, tx, ty, tn)
    cs = math.cos(psi)
    sn = math.sin(psi)
    dx = u * cs - v * sn
    dy = u * sn + v * cs
    if has_current:
        dx += cx
        dy += cy
        if varies:
            ax = grid[kh, GRID_AX]
            ay = grid[kh, GRID_AY]
            # water-relative velocity of an unsteady current: -R^T dVc/dt
            du -= ax * cs + ay * sn
            dv -= -ax * sn + ay * cs
    W[dst, IU] = du
    W[dst, IV] = dv
    W[dst, IR] = dr
    W[dst, IX] = dx
    W[dst, IY] = dy
    W[dst, IPSI] = r
    W[dst, IP] = dp
    W[dst, IPHI] = W[src, IP]
    W[dst, IDELTA] = 0.0
    W[dst, IN] = 0.0


@njit(cache=True, fastmath=False, error_model="numpy", inline="always")
def _step(code, k, dt, W, c, grid, eff, has_current, varies, wdat, buf):
    """One RK4 step of ``W[W_S]`` into ``W[W_STAGE]`` (the new state) and ``W[W_MID]``
    (the dense output at the middle): shipman.engine._Stepper.step.  The four stages
    share one call site of the right-hand side, which keeps the compiled code small."""
    h2 = dt / 2.0
    kh = 2 * k
    src = W_S
    for st in range(4):
        _rhs(code, kh + (st + 1) // 2, W, src, W_K1 + st, c, grid, eff, has_current, varies,
             wdat, buf)
        if st < 3:
            a = dt if st == 2 else h2
            for j in range(N_STATES):
                W[W_STAGE, j] = W[W_S, j] + a * W[W_K1 + st, j]
            src = W_STAGE
    w6 = dt / 6.0
    for j in range(N_STATES):
        x = W[W_S, j]
        k1 = W[W_K1, j]
        k2 = W[W_K1 + 1, j]
        k3 = W[W_K1 + 2, j]
        k4 = W[W_K1 + 3, j]
        W[W_STAGE, j] = x + w6 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        # RK4 dense output at theta = 1/2: b = (5/24, 1/6, 1/6, -1/24)
        W[W_MID, j] = x + dt * ((5.0 / 24.0) * k1 + (1.0 / 6.0) * (k2 + k3) - (1.0 / 24.0) * k4)
    W[W_STAGE, IDELTA] = grid[kh + 2, GRID_DELTA]
    W[W_STAGE, IN] = grid[kh + 2, GRID_N]
    W[W_MID, IDELTA] = grid[kh + 1, GRID_DELTA]
    W[W_MID, IN] = grid[kh + 1, GRID_N]


@njit(cache=True, fastmath=False, error_model="numpy", inline="always")
def _failure(code, grounded, W, row, limits):
    """0, ABSURD or INVALID for the state in row ``row``: shipman.engine._absurd, then
    Model.invalid (``grounded``: the member's depth is at or below the draught)."""
    if not (abs(W[row, IU]) <= limits[0] and abs(W[row, IV]) <= limits[1]
            and abs(W[row, IR]) <= limits[2] and abs(W[row, IPHI]) <= limits[3]):
        return ABSURD
    if code == TANKER:
        if W[row, IU] <= 0.0:
            return INVALID
    elif grounded:
        return INVALID
    return 0


@njit(cache=True, fastmath=False, error_model="numpy")
def _member(code, x0, nsteps, t0, dt, end_thr, limits, c, grounded, grid, eff, has_current,
            varies, wdat, nbuf, rec, state):
    """Replay one member; returns ``(failure code, failure step, stop step, last step)``
    (failure step -1: at t0; stop step -1: never stopped).  ``state`` receives the
    failing state, ``rec`` (2 nsteps + 1, N_STATES) the records."""
    W = np.empty((7, N_STATES))
    buf = np.empty(nbuf)
    for j in range(N_STATES):
        W[W_S, j] = x0[j]
    f = _failure(code, grounded, W, W_S, limits)
    if f:
        for j in range(N_STATES):
            state[j] = W[W_S, j]
        return f, -1, -1, -1
    W[W_S, IDELTA] = grid[0, GRID_DELTA]
    W[W_S, IN] = grid[0, GRID_N]
    for j in range(N_STATES):
        rec[0, j] = W[W_S, j]
    for k in range(nsteps):
        _step(code, k, dt, W, c, grid, eff, has_current, varies, wdat, buf)
        f = _failure(code, grounded, W, W_STAGE, limits)
        if f:
            for j in range(N_STATES):
                state[j] = W[W_STAGE, j]
            return f, k, -1, k
        for j in range(N_STATES):
            W[W_S, j] = W[W_STAGE, j]
            rec[2 * k + 1, j] = W[W_MID, j]
            rec[2 * k + 2, j] = W[W_S, j]
        # programs.MemberSeries.done: members whose log has ended stop
        tn = (t0 + k * dt) + dt
        if tn >= end_thr:
            return 0, -1, k, k
    return 0, -1, -1, nsteps - 1


@njit(cache=True, fastmath=False, error_model="numpy")
def replay_batch(code, x0, nsteps, t0, dt, end_thr, limits, rows, grounded, grid, eff,
                 has_current, varies, wdat, nbuf, rec, fail_state, out):
    """Replay every member of the batch (arguments: :func:`shipman.kernels.driver.simulate_compiled`).

    ``rows`` (B, k) the members' model parameters, ``grid`` (B, n_grid, k) their
    inputs, current and winds on the half steps, ``eff`` (B, n_e, k) their force
    effects (columns: :mod:`shipman.kernels.layout`), ``wdat`` the waves' blocks
    (layout.WAVE_KEYS) and ``nbuf`` the length of the scratch their drift needs.  ``rec`` (B, 2 nsteps + 1,
    N_STATES) NaN-filled receives the records, ``fail_state`` (B, N_STATES) the
    failing states, ``out`` (B, 4) the failure code, failure step, stop step and
    last active step of each member.
    """
    for i in range(x0.shape[0]):
        a, b, c, d = _member(code, x0[i], nsteps, t0, dt, end_thr[i], limits, rows[i],
                             grounded[i], grid[i], eff[i], has_current, varies, wdat, nbuf,
                             rec[i], fail_state[i])
        out[i, 0] = a
        out[i, 1] = b
        out[i, 2] = c
        out[i, 3] = d
