"""Hull forces of MMG-type manoeuvring models, evaluated in dimensional form.

Sign conventions (docs/index.md): body x forward, y to starboard, z down; u, v
at midship [m/s], r [rad/s] positive bow to starboard, roll p [rad/s] and
heel phi [rad] positive starboard side down.  Forces X, Y [N], moments K, N
[N m] about the body axes through midship.

The published models are written in nondimensional form, e.g. (Yasukawa &
Yoshimura 2015, eq. 8)

    Y_H = 1/2 rho L d U^2 Y'_H(v', r'),   v' = v/U,  r' = r L/U,

which is undefined at U = 0.  Every function here multiplies the
nondimensional polynomial by the *true* U^2 = u^2 + v^2 but divides by a
regularised speed in v' and r' (:func:`regularised_speed`)::

    U_e = ((u^2 + v^2)^4 + (eps_r |r| L)^8 + U_floor^8)^(1/8)

a smooth maximum of U and eps_r |r| L.  At manoeuvring speeds (|r'| <~ 2)
U_e = U to better than 1e-5 (relative), so the published model is unchanged;
as U -> 0 the nondimensional rates stay bounded (|r'| <= 1/eps_r) and every
force goes to zero smoothly (U^2 times a bounded function).  There is no NaN
anywhere, including u = v = r = 0.  The resistance term changes sign with u
(:func:`smooth_sign`), so that going astern the resistance still opposes the
motion; otherwise the polynomials are used as published for u < 0, which is
outside their domain of validity (they describe forward motion at moderate
drift angle).

Variants (sibling functions with the same leading arguments ``u, v, r, L, d,
rho``; a ship file selects one per topic, :mod:`shipman.models.mmg`):

- manoeuvring hull forces: :func:`mmg_hull_forces` (cubic polynomial, MMG 2015;
  it includes the constant resistance unless told not to) and
  :func:`crossflow_hull_forces` (Yoshimura's linear terms plus a cross-flow
  drag integral over the length);
- straight-ahead resistance: :func:`resistance_constant` (R'_0 U^2, MMG 2015)
  and :func:`resistance_drift_angle` (X'_0 varying linearly with |beta| from
  ahead to astern, Yoshimura).

The cross-flow family needs no regularised speed: written dimensionally it has
no speed in any denominator (every term is a product of two of u, v, r L), so
it is finite, continuous and continuously differentiable everywhere, U = 0
included, and the yaw rate of a ship turning on the spot is damped by the
cross-flow drag alone.

References
----------
Yasukawa, H. and Yoshimura, Y. (2015). Introduction of MMG standard method for
ship maneuvering predictions. J. Mar. Sci. Technol. 20, 37-52.
doi:10.1007/s00773-014-0293-y
Yoshimura, Y., Nakao, I., Ishibashi, A. (2009). Unified mathematical model
for ocean and harbour manoeuvring. Proc. MARSIM 2009, Panama City (the
cross-flow hull model and the drift-dependent resistance).
Miyauchi, Y., Maki, A., Umeda, N., Rachman, D. M., Akimoto, Y. (2022). System
parameter exploration of ship maneuvering model for automatic docking/berthing
using CMA-ES. J. Mar. Sci. Technol. 27, 1065-1083.
doi:10.1007/s00773-022-00889-3 (that model with a coefficient set for the 3 m
Esso Osaka model; public code: NAOE-5thLab, ``mmg-1p1r-simulator`` on GitHub,
``hullforce.py``).
Son, K. H. and Nomoto, K. (1982). On the coupled motion of steering and rolling
of a high-speed container ship. Naval Architecture and Ocean Engineering 20,
73-83 (from J. Soc. Nav. Archit. Japan 150, 1981); as implemented in Fossen's
MSS toolbox, ``container.m``.
"""

from __future__ import annotations

import numpy as np

G = 9.81  # [m/s^2]

#: eps_r of :func:`regularised_speed`: nondimensional yaw rate bounded by 1/eps_r
EPS_R = 0.25
#: floor speed in units of sqrt(g L) (only matters when u = v = r = 0)
U_FLOOR_FROUDE = 1e-4
#: speed scale of the sign change of the resistance, in units of sqrt(g L)
U_SIGN_FROUDE = 1e-3


def regularised_speed(u, v, r, L, eps_r=EPS_R):
    """True speed U and regularised speed U_e [m/s] (module docstring).

    Parameters
    ----------
    u, v : array_like
        Surge and sway velocity at midship [m/s].
    r : array_like
        Yaw rate [rad/s].
    L : array_like
        Length between perpendiculars [m].
    eps_r : float
        Bound on the nondimensional yaw rate at vanishing speed (|r'| <= 1/eps_r).

    Returns
    -------
    U, U_e : ndarray
        ``sqrt(u^2 + v^2)`` and ``((u^2+v^2)^4 + (eps_r r L)^8 + U_floor^8)^(1/8)``.
    """
    U2 = u * u + v * v
    floor = U_FLOOR_FROUDE * np.sqrt(G * L)
    rl = eps_r * r * L
    Ue = (U2 ** 4 + rl ** 8 + floor ** 8) ** 0.125
    return np.sqrt(U2), Ue


def smooth_sign(u, L):
    """tanh(u / u_s), u_s = 1e-3 sqrt(g L): +1 ahead, -1 astern, smooth through 0."""
    return np.tanh(u / (U_SIGN_FROUDE * np.sqrt(G * L)))


def mmg_hull_forces(u, v, r, L, d, rho, c, U=None, Ue=None, with_resistance=True):
    """Hull forces of the MMG standard method (Yasukawa & Yoshimura 2015, eq. 8).

    ::

        X'_H = -R'_0 + X'_vv v'^2 + X'_vr v'r' + X'_rr r'^2 + X'_vvvv v'^4
        Y'_H = Y'_v v' + Y'_r r' + Y'_vvv v'^3 + Y'_vvr v'^2 r' + Y'_vrr v' r'^2 + Y'_rrr r'^3
        N'_H = N'_v v' + N'_r r' + N'_vvv v'^3 + N'_vvr v'^2 r' + N'_vrr v' r'^2 + N'_rrr r'^3

    X_H, Y_H = 1/2 rho L d U^2 (X'_H, Y'_H);  N_H = 1/2 rho L^2 d U^2 N'_H (about midship),
    with v' = v/U_e, r' = r L/U_e (module docstring) and R'_0 multiplied by the
    smooth sign of u (:func:`resistance_constant`).

    Parameters
    ----------
    u, v, r : array_like
        Surge, sway at midship [m/s] and yaw rate [rad/s].
    L, d, rho : array_like
        Length [m], draught [m], water density [kg/m^3].
    c : mapping
        Nondimensional coefficients ``R0, Xvv, Xvr, Xrr, Xvvvv, Yv, Yr, Yvvv,
        Yvvr, Yvrr, Yrrr, Nv, Nr, Nvvv, Nvvr, Nvrr, Nrrr``.
    U, Ue : array_like, optional
        True and regularised speed (computed when omitted).
    with_resistance : bool
        False leaves out the R'_0 term (``R0`` is then not read), for use with
        another resistance variant.

    Returns
    -------
    X_H, Y_H, N_H : ndarray
        [N], [N], [N m].
    """
    if U is None or Ue is None:
        U, Ue = regularised_speed(u, v, r, L)
    inv = 1.0 / Ue
    vp = v * inv
    rp = r * L * inv
    vv = vp * vp
    rr = rp * rp
    vvv, vvr, vrr, rrr = vv * vp, vv * rp, vp * rr, rr * rp
    Xp = c["Xvv"] * vv + c["Xvr"] * (vp * rp) + c["Xrr"] * rr + c["Xvvvv"] * (vv * vv)
    if with_resistance:
        Xp = Xp - c["R0"] * smooth_sign(u, L)
    Yp = (c["Yv"] * vp + c["Yr"] * rp + c["Yvvv"] * vvv + c["Yvvr"] * vvr
          + c["Yvrr"] * vrr + c["Yrrr"] * rrr)
    Np = (c["Nv"] * vp + c["Nr"] * rp + c["Nvvv"] * vvv + c["Nvvr"] * vvr
          + c["Nvrr"] * vrr + c["Nrrr"] * rrr)
    q = (0.5 * rho * L * d) * (U * U)
    return q * Xp, q * Yp, (q * L) * Np


def resistance_constant(u, v, r, L, d, rho, R0, U=None):
    """Straight-ahead resistance of the MMG standard method [N] (Yasukawa & Yoshimura 2015).

    ::

        X_0 = -1/2 rho L d U^2 R'_0 tanh(u / u_s)

    the R'_0 term of eq. 8 at any drift angle, its sign following u smoothly
    (:func:`smooth_sign`) so that astern it still opposes the motion.  Identical
    to the R'_0 term inside :func:`mmg_hull_forces`.

    Parameters
    ----------
    u, v, r : array_like
        Surge, sway at midship [m/s], yaw rate [rad/s] (r unused).
    L, d, rho : array_like
        Length [m], draught [m], water density [kg/m^3].
    R0 : array_like
        Resistance coefficient R'_0 (by 1/2 rho L d U^2) [-].
    U : array_like, optional
        Speed sqrt(u^2 + v^2) [m/s] (computed when omitted).
    """
    if U is None:
        U = np.sqrt(u * u + v * v)
    return -0.5 * rho * L * d * U * U * R0 * smooth_sign(u, L)


def resistance_drift_angle(u, v, r, L, d, rho, R0, R0_astern):
    """Resistance varying with the drift angle, ahead to astern [N] (Yoshimura et al. 2009).

    ::

        X_0 = 1/2 rho L d X'_0(beta) u U,
        X'_0(beta) = X'_0F + (X'_0A - X'_0F) |beta| / pi,   beta = atan2(-v, u) in [-pi, pi]

    with X'_0F = -R'_0 (ahead, beta = 0) and X'_0A = -R'_0,astern (astern,
    |beta| = pi): X_0 = -1/2 rho L d R'_0 U^2 straight ahead, +1/2 rho L d
    R'_0,astern U^2 straight astern, and at beta = +-90 deg (pure sway) zero,
    the sway drag being the hull model's.  The form of Miyauchi et al. (2022)
    and of the NAOE-5thLab ``mmg-1p1r-simulator`` (``hullforce.py``), there
    written with X'_0F, X'_0A.

    Continuous everywhere and zero at U = 0 (u U -> 0; |beta| is bounded); not
    differentiable in v at v = 0 (|beta|), as published.

    Parameters
    ----------
    u, v, r : array_like
        Surge, sway at midship [m/s], yaw rate [rad/s] (r unused).
    L, d, rho : array_like
        Length [m], draught [m], water density [kg/m^3].
    R0, R0_astern : array_like
        -X'_0F and -X'_0A (by 1/2 rho L d U^2) [-], both positive for a real hull.
    """
    U = np.sqrt(u * u + v * v)
    beta = np.arctan2(-v, u)
    X0 = -(R0 + (R0_astern - R0) * np.abs(beta) / np.pi)
    return 0.5 * rho * L * d * X0 * u * U


#: Gauss-Legendre nodes and weights on [-1, 1] used on each side of the cross-flow
#: stagnation point (3 points integrate polynomials up to degree 5 exactly)
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(3)


def crossflow_integral(a, b, moment=0):
    """int_{-1/2}^{1/2} |a + b x| (a + b x) x^moment dx, vectorised (moment 0 or 1).

    ``a`` is the sway velocity [m/s] and ``b x`` the yaw-induced part at the
    section x L (b = C_r r L); the result is in [m^2/s^2].  The integrand is a
    polynomial on each side of the stagnation point x0 = -a/b, where the local
    cross flow changes sign (its second derivative jumps there), so the length
    is split at x0 (when it lies on the hull) and each part integrated by
    3-point Gauss-Legendre quadrature: exact up to rounding, with a fixed cost
    per member.  A single fixed Gauss rule over the whole length would converge
    only algebraically (error ~ n^-3 for n nodes) because of the kink.  The
    result is continuous and continuously differentiable in a and b, including
    b = 0 (a|a| for moment 0, zero for moment 1) and a = b = 0.

    Parameters
    ----------
    a, b : array_like
        [m/s]; broadcast against each other.
    moment : int
        0 for the sway force, 1 for the yaw moment (weight x).
    """
    a, b = np.broadcast_arrays(np.asarray(a, dtype=float), np.asarray(b, dtype=float))
    nonzero = b != 0.0
    x0 = np.where(nonzero, -a / np.where(nonzero, b, 1.0), 0.5)
    x0 = np.clip(x0, -0.5, 0.5)
    lo = np.stack([np.full_like(x0, -0.5), x0], axis=-1)            # (..., 2)
    hi = np.stack([x0, np.full_like(x0, 0.5)], axis=-1)
    half = 0.5 * (hi - lo)
    x = (0.5 * (hi + lo))[..., None] + half[..., None] * _GL_NODES  # (..., 2, 3)
    s = a[..., None, None] + b[..., None, None] * x
    f = np.abs(s) * s
    if moment:
        f = f * x
    return np.sum(half * np.sum(_GL_WEIGHTS * f, axis=-1), axis=-1)


def crossflow_hull_forces(u, v, r, L, d, rho, c):
    """Hull forces of Yoshimura's cross-flow model, without the resistance [N, N, N m].

    ::

        X_H = 1/2 rho L d  X'_vr v r L
        Y_H = 1/2 rho L d  [Y'_v v |u| + Y'_r r L u   - C_D int |v + C_rY r L x| (v + C_rY r L x) dx]
        N_H = 1/2 rho L^2 d [N'_v v u  + N'_r r L |u| - C_D int |v + C_rN r L x| (v + C_rN r L x) x dx]

    integrals over x = x_section / L from -1/2 (stern) to 1/2 (bow), moments
    about midship (Yoshimura et al. 2009; as used, with a coefficient set for the
    3 m Esso Osaka model, by Miyauchi et al. 2022 and the NAOE-5thLab
    ``mmg-1p1r-simulator``).  In the MMG prime system (v' = v/U, r' = rL/U)
    this is Y'_H = Y'_v v'|u'| + Y'_r r'u' - C_D int |v' + C_rY r'x|(v' + C_rY r'x) dx,
    so Y'_v, Y'_r, N'_v, N'_r are the usual linear derivatives at u > 0, and
    the quadratic cross-flow drag of each section (sway velocity v + C_r r x L,
    with empirical correction factors C_rY, C_rN on the yaw-induced part) carries
    the nonlinearity, large drift angles and sway or yaw at rest included.  The
    pairing of v|u| with r u in Y and v u with r|u| in N is that of the
    published model (the linear terms keep their damping sign astern).  Add the
    resistance (:func:`resistance_drift_angle` or :func:`resistance_constant`).

    No regularised speed is needed (module docstring); the integral is
    :func:`crossflow_integral`.

    Parameters
    ----------
    u, v, r : array_like
        Surge, sway at midship [m/s], yaw rate [rad/s].
    L, d, rho : array_like
        Length [m], draught [m], water density [kg/m^3].
    c : mapping
        ``Xvr, Yv, Yr, Nv, Nr`` (MMG prime system, by 1/2 rho L d U^2 and
        1/2 rho L^2 d U^2), ``CD`` (cross-flow drag coefficient), ``CrY``, ``CrN``
        (yaw-rate correction factors of the cross flow in Y and N) [-].

    Returns
    -------
    X_H, Y_H, N_H : ndarray
        [N], [N], [N m] about midship.
    """
    rl = r * L
    au = np.abs(u)
    q = 0.5 * rho * L * d
    XH = q * c["Xvr"] * v * rl
    YH = q * (c["Yv"] * v * au + c["Yr"] * rl * u - c["CD"] * crossflow_integral(v, c["CrY"] * rl))
    NH = q * L * (c["Nv"] * v * u + c["Nr"] * rl * au
                  - c["CD"] * crossflow_integral(v, c["CrN"] * rl, moment=1))
    return XH, YH, NH


#: monomials of the Son & Nomoto (1982) Y, K, N polynomials (coefficient name suffixes)
_SN_TERMS = ("v", "r", "p", "phi", "vvv", "rrr", "vvr", "vrr", "vvphi", "vphiphi", "rrphi",
             "rphiphi")


def son_nomoto_hull_forces(u, v, r, p, phi, L, rho, c, U=None, Ue=None):
    """4-DOF hull forces of Son & Nomoto (1982), as in MSS ``container.m``.

    Prime system of Son & Nomoto: force 1/2 rho L^2 U^2, moment 1/2 rho L^3 U^2;
    u' = u/U, v' = v/U, r' = r L/U, p' = p L/U, phi in rad::

        X' = X_uu u'|u'| + X_vr v'r' + X_vv v'^2 + X_rr r'^2 + X_phiphi phi^2
        Y' = Y_v v' + Y_r r' + Y_p p' + Y_phi phi + Y_vvv v'^3 + Y_rrr r'^3
             + Y_vvr v'^2 r' + Y_vrr v' r'^2 + Y_vvphi v'^2 phi + Y_vphiphi v' phi^2
             + Y_rrphi r'^2 phi + Y_rphiphi r' phi^2
        K', N' likewise (coefficients K_*, N_*).

    The heel-dependent terms (``*phi*``) are the heel-induced hull forces; the
    roll moment K' is the hydrodynamic roll moment of the hull (the restoring
    moment and the inertia coupling are added by the model).  ``u'|u'|``
    replaces the published ``u'^2`` so that the resistance opposes the motion
    astern (identical for u > 0).  Regularisation of U as in the module
    docstring.

    Parameters
    ----------
    u, v, r, p, phi : array_like
        [m/s], [m/s], [rad/s], [rad/s], [rad].
    L, rho : array_like
        Length [m], water density [kg/m^3].
    c : mapping
        Coefficients ``Xuu, Xvr, Xvv, Xrr, Xphiphi`` and ``Y*, K*, N*`` with the
        suffixes ``v, r, p, phi, vvv, rrr, vvr, vrr, vvphi, vphiphi, rrphi, rphiphi``.

    Returns
    -------
    X, Y, K, N : ndarray
        [N], [N], [N m], [N m].
    """
    if U is None or Ue is None:
        U, Ue = regularised_speed(u, v, r, L)
    up = u / Ue
    vp = v / Ue
    rp = r * L / Ue
    pp = p * L / Ue
    mono = {
        "v": vp, "r": rp, "p": pp, "phi": phi,
        "vvv": vp ** 3, "rrr": rp ** 3, "vvr": vp * vp * rp, "vrr": vp * rp * rp,
        "vvphi": vp * vp * phi, "vphiphi": vp * phi * phi, "rrphi": rp * rp * phi,
        "rphiphi": rp * phi * phi,
    }
    Xp = (c["Xuu"] * up * np.abs(up) + c["Xvr"] * vp * rp + c["Xvv"] * vp * vp
          + c["Xrr"] * rp * rp + c["Xphiphi"] * phi * phi)
    Yp = sum(c["Y" + k] * mono[k] for k in _SN_TERMS)
    Kp = sum(c["K" + k] * mono[k] for k in _SN_TERMS)
    Np = sum(c["N" + k] * mono[k] for k in _SN_TERMS)
    q = 0.5 * rho * L * L * U * U
    return q * Xp, q * Yp, q * L * Kp, q * L * Np


SON_NOMOTO_HULL_KEYS = ("Xuu", "Xvr", "Xvv", "Xrr", "Xphiphi") + tuple(
    f"{f}{k}" for f in "YKN" for k in _SN_TERMS)
CROSSFLOW_HULL_KEYS = ("Xvr", "Yv", "Yr", "Nv", "Nr", "CD", "CrY", "CrN")
MMG_HULL_KEYS = ("R0", "Xvv", "Xvr", "Xrr", "Xvvvv", "Yv", "Yr", "Yvvv", "Yvvr", "Yvrr", "Yrrr",
                 "Nv", "Nr", "Nvvv", "Nvvr", "Nvrr", "Nrrr")
