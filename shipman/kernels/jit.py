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
from . import layout

# state layout (shipman.state); numba freezes globals into its cache, so a changed
# layout must fail here rather than silently replay with stale indices
IU, IV, IR, IX, IY, IPSI, IP, IPHI, IDELTA, IN = range(10)
N_STATES = 10
assert (IU, IV, IR, IX, IY, IPSI, IP, IPHI, IDELTA, IN, N_STATES) == (
    state.IU, state.IV, state.IR, state.IX, state.IY, state.IPSI, state.IP, state.IPHI,
    state.IDELTA, state.IN, state.N_STATES)

TANKER, MMG = layout.TANKER, layout.MMG
STEADY_FORCE, WIND = layout.STEADY_FORCE, layout.WIND
ABSURD, INVALID = layout.ABSURD, layout.INVALID
_C = {k: i for i, k in enumerate(layout.MMG_COLUMNS)}
(M_L, M_T, M_RHO, M_R0, M_XVV, M_XVR, M_XRR, M_XVVVV, M_YV, M_YR, M_YVVV, M_YVVR, M_YVRR,
 M_YRRR, M_NV, M_NR, M_NVVV, M_NVVR, M_NVRR, M_NRRR, M_XP, M_WP0, M_C1, M_C2P, M_C2M, M_ASYM,
 M_DP, M_K0, M_K1, M_K2, M_TP, M_HR, M_KAPPA, M_EPS, M_GRM, M_GRP, M_LR, M_AR, M_FALPHA, M_TR,
 M_AH, M_XR, M_XH, M_MMX, M_MMY, M_XGM, M_INVMMX, M_A11, M_A12, M_A22, M_EPSR, M_UFLOOR,
 M_USIGN, M_G) = range(len(layout.MMG_COLUMNS))
assert _C["xH"] == M_XH and _C["a22_det"] == M_A22 and _C["G"] == M_G
PI = math.pi


@njit(cache=True)
def _maximum(a, b):
    """np.maximum for scalars (NaN propagates)."""
    if a != a or a >= b:
        return a
    return b


@njit(cache=True)
def _minimum(a, b):
    """np.minimum for scalars (NaN propagates)."""
    if a != a or a <= b:
        return a
    return b


@njit(cache=True)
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
@njit(cache=True)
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


@njit(cache=True)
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


@njit(cache=True)
def _tanker_accelerations(u, v, r, delta, n, k, C, inv_mass, tx, ty, tn):
    """du/dt, dv/dt, dr/dt: shipman.models.vbg_tanker.VBGTanker.accelerations.

    ``k`` holds T_uu, T_un, T_nn, cun, cnn; ``C`` (3, 12) the folded coefficients of
    VBGTanker.prepare; the features f_k in the order of VBGTanker.TERMS.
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
    out0 = 0.0
    out1 = 0.0
    out2 = 0.0
    for j in range(3):
        a = (f0 * C[j, 0] + f1 * C[j, 1] + f2 * C[j, 2] + f3 * C[j, 3] + f4 * C[j, 4]
             + f5 * C[j, 5] + f6 * C[j, 6] + f7 * C[j, 7] + f8 * C[j, 8] + f9 * C[j, 9]
             + f10 * C[j, 10] + f11 * C[j, 11])
        if j == 0:
            out0 = a + tx * inv_mass[0]
        elif j == 1:
            out1 = a + ty * inv_mass[1]
        else:
            out2 = a + tn * inv_mass[2]
    return out0, out1, out2


# --------------------------------------------------------------------------- environment
@njit(cache=True)
def _blendermann_loads(Vr, gamma, scale, w):
    """Body loads X, Y, K, N of an apparent wind: shipman.environment.wind.wind_loads
    with blendermann_coefficients (``w``: layout.WINDAGE_KEYS)."""
    rho_air, AF, AL, Loa, sL, sH = w[0], w[1], w[2], w[3], w[4], w[5]
    CDt, bow, stern, dlt, kappa = w[6], w[7], w[8], w[9], w[10]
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


@njit(cache=True)
def _true_wind_loads(u, v, psi, cx, cy, speed, frm, scale, w):
    """shipman.environment.wind.relative_wind, then the Blendermann loads."""
    c = math.cos(psi)
    s = math.sin(psi)
    # kinematics.ground_velocity
    gx = u * c - v * s + cx
    gy = u * s + v * c + cy
    # wind.true_wind_velocity
    wx = -speed * math.cos(frm)
    wy = -speed * math.sin(frm)
    # kinematics.earth_to_body of the air relative to the ship
    ex = wx - gx
    ey = wy - gy
    ua = ex * c + ey * s
    va = -ex * s + ey * c
    return _blendermann_loads(math.hypot(ua, va), math.atan2(-va, -ua), scale, w)


@njit(cache=True)
def _forces(i, kh, u, v, psi, cx, cy, frc):
    """Sum of the body loads X, Y, K, N of the force effects in their order:
    shipman.environment.PreparedEnvironment.forces."""
    kind, index, steady, wspeed, wfrm, wscale, wapp, load_index, loads, windage = frc
    tx = 0.0
    ty = 0.0
    tk = 0.0
    tn = 0.0
    for e in range(kind.shape[0]):
        j = index[e]
        if kind[e] == STEADY_FORCE:
            # environment.steady_force.steady_force_body
            fx = steady[j, i, 0]
            fy = steady[j, i, 1]
            c = math.cos(psi)
            s = math.sin(psi)
            tx += fx * c + fy * s
            ty += -fx * s + fy * c
        elif wapp[j, i]:
            # a logged apparent wind: wind._TabulatedApparentWind / _TabulatedMemberWind
            sc = wscale[j, i]
            a = load_index[j]
            tx += loads[a, i, kh, 0] * sc
            ty += loads[a, i, kh, 1] * sc
            tk += loads[a, i, kh, 2] * sc
            tn += loads[a, i, kh, 3] * sc
        else:
            fx, fy, fk, fn = _true_wind_loads(u, v, psi, cx, cy, wspeed[j, i, kh],
                                              wfrm[j, i, kh], wscale[j, i], windage[j])
            tx += fx
            ty += fy
            tk += fk
            tn += fn
    return tx, ty, tk, tn


# --------------------------------------------------------------------------- integration
@njit(cache=True)
def _rhs(code, i, kh, X, delta, n, mdl, cur, frc, dX):
    """State derivative of member ``i`` at half step ``kh``: shipman.engine._Stepper.rhs."""
    rows, C, inv_mass, grounded = mdl
    has_current, varies, cvx, cvy, cax, cay = cur
    u = X[IU]
    v = X[IV]
    r = X[IR]
    psi = X[IPSI]
    cx = cvx[i, kh] if has_current else 0.0
    cy = cvy[i, kh] if has_current else 0.0
    tx, ty, tk, tn = _forces(i, kh, u, v, psi, cx, cy, frc)
    if code == TANKER:
        du, dv, dr = _tanker_accelerations(u, v, r, delta, n, rows[i], C[i], inv_mass[i],
                                           tx, ty, tn)
    else:
        du, dv, dr = _mmg_accelerations(u, v, r, delta, n, rows[i], tx, ty, tn)
    c = math.cos(psi)
    s = math.sin(psi)
    dX[IU] = du
    dX[IV] = dv
    dX[IR] = dr
    dX[IP] = 0.0
    dX[IX] = u * c - v * s
    dX[IY] = u * s + v * c
    if has_current:
        dX[IX] += cx
        dX[IY] += cy
        if varies:
            ax = cax[i, kh]
            ay = cay[i, kh]
            # water-relative velocity of an unsteady current: -R^T dVc/dt
            dX[IU] -= ax * c + ay * s
            dX[IV] -= -ax * s + ay * c
    dX[IPSI] = r
    dX[IPHI] = X[IP]
    dX[IDELTA] = 0.0
    dX[IN] = 0.0


@njit(cache=True)
def _failure(code, i, X, limits, grounded):
    """0, ABSURD or INVALID: shipman.engine._absurd, then Model.invalid."""
    if not (abs(X[IU]) <= limits[0] and abs(X[IV]) <= limits[1] and abs(X[IR]) <= limits[2]
            and abs(X[IPHI]) <= limits[3]):
        return ABSURD
    if code == TANKER:
        if X[IU] <= 0.0:
            return INVALID
    elif grounded[i]:
        return INVALID
    return 0


@njit(cache=True)
def _step(code, i, k, dt, X, dg, ng, mdl, cur, frc, K, Xs, Xn, Xm):
    """One RK4 step with dense output at its middle: shipman.engine._Stepper.step.

    ``K`` (4, N_STATES) receives the stages k1..k4; the four stages share one
    call site of the right-hand side (which keeps the compiled code small).
    """
    h2 = dt / 2.0
    kh = 2 * k
    for j in range(N_STATES):
        Xs[j] = X[j]
    for st in range(4):
        if st > 0:
            a = dt if st == 3 else h2
            for j in range(N_STATES):
                Xs[j] = X[j] + a * K[st - 1, j]
        q = kh + (st + 1) // 2
        _rhs(code, i, q, Xs, dg[q], ng[q], mdl, cur, frc, K[st])
    w6 = dt / 6.0
    for j in range(N_STATES):
        Xn[j] = X[j] + w6 * (K[0, j] + 2.0 * K[1, j] + 2.0 * K[2, j] + K[3, j])
        # RK4 dense output at theta = 1/2: b = (5/24, 1/6, 1/6, -1/24)
        Xm[j] = X[j] + dt * ((5.0 / 24.0) * K[0, j] + (1.0 / 6.0) * (K[1, j] + K[2, j])
                             - (1.0 / 24.0) * K[3, j])
    Xn[IDELTA] = dg[kh + 2]
    Xn[IN] = ng[kh + 2]
    Xm[IDELTA] = dg[kh + 1]
    Xm[IN] = ng[kh + 1]


@njit(cache=True)
def _copy(dst, src):
    for j in range(N_STATES):
        dst[j] = src[j]


@njit(cache=True)
def _member(code, i, x0, dg, ng, nsteps, t0, dt, end_thr, limits, mdl, cur, frc, rec, state):
    """Replay member ``i``; returns ``(failure code, failure step, stop step, last step)``
    (step -1: at t0; -1 stop step: never stopped).  ``state`` receives the failing state."""
    grounded = mdl[3]
    X = np.empty(N_STATES)
    Xs = np.empty(N_STATES)
    Xn = np.empty(N_STATES)
    Xm = np.empty(N_STATES)
    K = np.empty((4, N_STATES))
    _copy(X, x0)
    f = _failure(code, i, X, limits, grounded)
    if f:
        _copy(state, X)
        return f, -1, -1, -1
    X[IDELTA] = dg[0]
    X[IN] = ng[0]
    _copy(rec[0], X)
    for k in range(nsteps):
        _step(code, i, k, dt, X, dg, ng, mdl, cur, frc, K, Xs, Xn, Xm)
        f = _failure(code, i, Xn, limits, grounded)
        if f:
            _copy(state, Xn)
            return f, k, -1, k
        _copy(X, Xn)
        _copy(rec[2 * k + 1], Xm)
        _copy(rec[2 * k + 2], X)
        # programs.MemberSeries.done: members whose log has ended stop
        tn = (t0 + k * dt) + dt
        if tn >= end_thr[i]:
            return 0, -1, k, k
    return 0, -1, -1, nsteps - 1


@njit(cache=True)
def replay_batch(code, x0, dgrid, ngrid, nsteps, t0, dt, end_thr, limits, mdl, cur, frc,
                 rec, fail_state, out):
    """Replay every member of the batch (layout of the arguments: :mod:`.driver`).

    ``rec`` (B, 2 nsteps + 1, N_STATES) NaN-filled receives the records,
    ``fail_state`` (B, N_STATES) the failing states, ``out`` (B, 4) the
    failure code, failure step, stop step and last active step of each member.
    """
    for i in range(x0.shape[0]):
        a, b, c, d = _member(code, i, x0[i], dgrid[i], ngrid[i], nsteps, t0, dt, end_thr,
                             limits, mdl, cur, frc, rec[i], fail_state[i])
        out[i, 0] = a
        out[i, 1] = b
        out[i, 2] = c
        out[i, 3] = d
