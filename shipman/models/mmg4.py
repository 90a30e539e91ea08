"""4-DOF MMG model with roll (surge, sway, roll, yaw): Son & Nomoto (1982).

The modular 4-DOF equations of Seo & Kim (2011, eq. 14),
``I_xx dp/dt = K_H + K_R (+ K_W)``, with the hull, propeller and rudder
models of Son & Nomoto (1982) for the S-175 container ship, as implemented in
Fossen's MSS toolbox (``VESSELS/container.m``).  Dimensional form,
origin at midship (x_G from midship; x_G = 0 for the S-175, where the
equations reduce to those of ``container.m``)::

    (m + m_x) du/dt = X + (m + m_y) v r + x_G m r^2
    | m + m_y              -m_y l_y L     m x_G + m_y a_y L  | |dv/dt|   | Y - (m + m_x) u r      |
    | -m_y l_y L           I_x + J_x      0                  | |dp/dt| = | K + m_x l_x L u r      |
    | m x_G + m_y a_y L    0              I_z + J_z + m x_G^2| |dr/dt|   | N - x_G m u r          |

    X = X_H + (1 - t_P) T + X_R
    Y = Y_H + Y_R
    K = K_H + K_R - rho g V GM phi - 2 zeta sqrt((I_x + J_x) rho g V GM) p
    N = N_H + N_R

- Hull X_H, Y_H, K_H, N_H: :func:`shipman.physics.hull.son_nomoto_hull_forces`
  (cubic polynomials in v', r' with the heel-induced terms in phi, and the
  linear roll damping K'_p p').
- Propeller: K_T = k0 + k1 J (+ k2 J^2), wake of
  :func:`shipman.physics.propeller.wake_son_nomoto`.
- Rudder: Son & Nomoto inflow (:func:`shipman.physics.rudder.inflow_son_nomoto`,
  :func:`~shipman.physics.rudder.lateral_inflow_son_nomoto`), normal force and
  X_R, Y_R, N_R as in the MMG method with 1 - t_R = c_RX
  (:func:`shipman.physics.rudder.rudder_forces`), roll moment K_R = -z_R Y_R
  (z_R below the roll axis, positive down).
- Roll restoring rho g V GM phi (linear, as ``container.m``); roll damping from
  K'_p (proportional to speed) plus an optional speed-independent fraction of
  critical damping ``roll_damping_ratio`` (Seo & Kim 2011, eq. 23; default 0).

Shallow water (``params['depth']``): the factors of
:mod:`shipman.physics.shallow_water` on the sway/yaw derivatives and added masses
(the roll moments K'_v..., K'_r... take the factor of the sway force they come
from), and on w_P, t_P, gamma and X'_uu.

Prime system of Son & Nomoto (the coefficients of the ship file): mass by
1/2 rho L^3, inertia by 1/2 rho L^5, force by 1/2 rho L^2 U^2, moment by
1/2 rho L^3 U^2, lengths (x'_P, x'_R, x'_H, z'_R, l'_x, l'_y, alpha'_y) by L;
u' = u/U, v' = v/U, r' = rL/U, p' = pL/U.  This is **not** the
L d-based system of :mod:`shipman.models.mmg` (a force coefficient there is
L/d times the one here).

Sign conventions: phi positive starboard side down, p = dphi/dt.  Rudder
positive turns to starboard, which is also the sign of ``container.m``
(delta > 0 gives F_N < 0 there, Y_R < 0, N_R > 0), so no sign is changed.
Heel in a steady turn: the hull's lateral force, pointing into the turn,
acts below G; the resulting moment heels the ship *outward* -- to port
(phi < 0) in a turn to starboard -- after a brief inward heel from the rudder
force when the rudder is put over (K_R = -z_R Y_R with Y_R < 0 for delta > 0).

Differences from ``container.m``: regularised low-speed evaluation
(:mod:`shipman.physics.hull`), resistance X'_uu u'|u'| instead of u'^2, thrust
and rudder inflow written without dividing by n or J, and the position
kinematics without the cos(phi) projection of v (engine convention).

Deliberate asymmetries: ``cpv`` and ``cpr`` (terms odd in v', r' in the wake;
zero for the S-175) are listed in :attr:`MMG4.asymmetric`.

References
----------
Son, K. H. and Nomoto, K. (1982). On the coupled motion of steering and rolling
of a high-speed container ship. Naval Architecture and Ocean Engineering 20,
73-83. From J. Soc. Nav. Archit. Japan 150 (1981).
Seo, M.-G. and Kim, Y. (2011). Numerical analysis on ship maneuvering coupled
with ship motion in waves. Ocean Eng. 38, 1934-1945.
Fossen, T. I. MSS toolbox, ``VESSELS/container.m`` (Lauvdal 1994, rev. 2022).
"""

from __future__ import annotations

import numpy as np

from ..physics import hull, propeller, rudder, shallow_water
from .base import IP, IPHI, IR, IU, IV, ParameterSpec, register
from .mmg import MMG, estimate_mmg, ship_geometry

G = 9.81

_HULL_DESC = {k: f"hull coefficient {k}' (Son & Nomoto prime system) [-]"
              for k in hull.SON_NOMOTO_HULL_KEYS}
#: heel-induced and roll-rate hull terms: optional, default 0 (not modelled unless given)
_HEEL_TERMS = tuple(k for k in hull.SON_NOMOTO_HULL_KEYS
                    if "phi" in k or k in ("Yp", "Np"))

COEFFICIENTS = {
    **{k: d for k, d in _HULL_DESC.items() if k not in _HEEL_TERMS},
    "mx": "added mass m'_x (by 1/2 rho L^3) [-]",
    "my": "added mass m'_y (by 1/2 rho L^3) [-]",
    "Ix": "roll moment of inertia I'_x (by 1/2 rho L^5) [-]",
    "Jx": "added roll inertia J'_x (by 1/2 rho L^5) [-]",
    "Iz": "yaw moment of inertia about G, I'_z (by 1/2 rho L^5) [-]",
    "Jz": "added yaw inertia J'_z (by 1/2 rho L^5) [-]",
    "alphay": "sway-yaw added-mass coupling arm alpha'_y (by L) [-]",
    "lx": "vertical arm of m_x in the roll equation l'_x (by L) [-]",
    "ly": "vertical arm of m_y in the roll equation l'_y (by L) [-]",
    "tP": "thrust deduction factor t [-]",
    "wP0": "effective wake fraction straight ahead w_P [-]",
    "tau": "wake change with inflow angle tau [-]",
    "xP": "propeller position x'_P (by L) [-]",
    "k0": "K_T = k0 + k1 J + k2 J^2: k0 [-]",
    "k1": "K_T polynomial k1 [-]",
    "gamma": "rudder flow straightening gamma [-]",
    "cRr": "rudder lateral inflow coefficient on r' [-]",
    "cRX": "rudder surge-force factor c_RX = 1 - t_R [-]",
    "aH": "rudder force increase factor a_H [-]",
    "xH": "position of the additional lateral force x'_H (by L) [-]",
    "xR": "rudder position x'_R (by L) [-]",
    "zR": "rudder centre of effort below the roll axis z'_R (by L) [-]",
    "kappa": "propeller-induced rudder inflow factor kappa [-]",
    "epsilon": "rudder inflow wake ratio epsilon [-]",
    "f_alpha": "rudder lift gradient f_alpha [1/rad] (Fujii: 6.13 Lambda/(Lambda + 2.25))",
}
COEFFICIENTS_OPTIONAL = {
    **{k: (0.0, d) for k, d in _HULL_DESC.items() if k in _HEEL_TERMS},
    "k2": (0.0, "K_T polynomial k2 [-]"),
    "cpv": (0.0, "wake term odd in v' (asymmetric) [-]"),
    "cpr": (0.0, "wake term odd in r' (asymmetric) [-]"),
    "cRrrr": (0.0, "rudder lateral inflow coefficient on r'^3 [-]"),
    "cRrrv": (0.0, "rudder lateral inflow coefficient on r'^2 v' [-]"),
    "roll_damping_ratio": (0.0, "additional linear roll damping, fraction of critical [-]"),
}

#: shallow-water factor (key of :func:`shipman.physics.shallow_water.ankudinov_factors`)
#: for the coefficients of this model; the roll moments follow the sway forces
_DEPTH_FACTOR = {
    **{k: f for k, f in shallow_water.MMG_HULL_FACTOR.items() if k in COEFFICIENTS},
    "Kv": "f_Yv", "Kvvv": "f_Yv", "Kvvr": "f_Yv", "Kvrr": "f_Yv", "Kr": "f_Yr", "Krrr": "f_Yr",
}


@register
class MMG4(MMG):
    """4-DOF Son & Nomoto (1982) model (module docstring)."""

    name = "mmg4"
    dof = 4
    spec = ParameterSpec(
        particulars_required={
            "D_P_m": "propeller diameter [m]",
            "A_R_m2": "movable rudder area [m^2]",
            "GM_m": "transverse metacentric height [m]",
        },
        particulars_optional={
            "H_R_m": (None, "rudder span [m] (for the Fujii lift slope estimate)"),
            "kzz_m": (None, "yaw radius of gyration [m] (for the I'_z estimate; default 0.25 Lpp)"),
        },
        coefficients_required=COEFFICIENTS,
        coefficients_optional=COEFFICIENTS_OPTIONAL,
    )
    asymmetric = ("cpv", "cpr")
    forms = {}                      # Son & Nomoto's modules only: no selectable forms
    coefficient_names = tuple(COEFFICIENTS) + tuple(COEFFICIENTS_OPTIONAL)

    def parameters(self, ship) -> dict:
        P = {k: float(ship.coefficients[k]) for k in self.coefficient_names}
        P.update(ship_geometry(ship.particulars, ship.mass_kg, ship.rho))
        P["DP"] = float(ship.particulars["D_P_m"])
        P["AR"] = float(ship.particulars["A_R_m2"])
        P["GM"] = float(ship.particulars["GM_m"])
        return P

    def estimate(self, particulars, coefficients, data, missing):
        """Son & Nomoto coefficients converted from the MMG estimates.

        The 3-DOF hull derivatives, added masses, wake and rudder interaction
        of :func:`shipman.models.mmg.estimate_mmg` are converted to the
        L^2-based prime system (factor d/L), with gamma = gamma_R,
        c_Rr = gamma_R l'_R (linearised lateral inflow), c_RX = 1 - t_R,
        X'_uu = -R'_0 d/L, I'_z from the yaw radius of gyration, and kappa
        taken equal to the MMG kappa (the two inflow formulas agree to first
        order in the propeller loading).  Roll terms (K'_*, I'_x, J'_x, z'_R,
        l'_x, l'_y, alpha'_y) and tau cannot be estimated here.
        """
        L = float(particulars["Lpp_m"])
        d = float(particulars["T_m"])
        need = ["R0", "mx", "my", "Jz", "wP0", "tP", "xP", "k0", "k1", "k2", "tR", "aH", "xH",
                "xR", "gammaR_minus", "gammaR_plus", "lR", "epsilon", "kappa",
                "Xvv", "Xvr", "Xrr", "Yv", "Yr", "Yvvv", "Yvvr", "Yvrr", "Yrrr",
                "Nv", "Nr", "Nvvv", "Nvvr", "Nvrr", "Nrrr"]
        e = estimate_mmg(particulars, {}, need)
        if "A_R_m2" in particulars and "H_R_m" in particulars:
            aspect = float(particulars["H_R_m"]) ** 2 / float(particulars["A_R_m2"])
            e["f_alpha"] = float(rudder.fujii_lift_slope(aspect))
        s = d / L
        out = {k: e[k] * s for k in ("Xvv", "Xvr", "Xrr", "Yv", "Yr", "Yvvv", "Yvvr", "Yvrr",
                                     "Yrrr", "Nv", "Nr", "Nvvv", "Nvvr", "Nvrr", "Nrrr", "mx",
                                     "my", "Jz")}
        out["Xuu"] = -e["R0"] * s
        mass = (float(particulars["mass_kg"]) if "mass_kg" in particulars else
                float(particulars.get("rho_kgpm3", 1025.0)) * float(particulars["displacement_m3"]))
        rho = float(particulars.get("rho_kgpm3", 1025.0))
        kzz = float(particulars.get("kzz_m", 0.25 * L))
        out["Iz"] = mass * kzz * kzz / (0.5 * rho * L ** 5)
        gam = 0.5 * (e["gammaR_minus"] + e["gammaR_plus"])
        out.update({"gamma": gam, "cRr": gam * e["lR"], "cRX": 1.0 - e["tR"]})
        for k in ("wP0", "tP", "xP", "k0", "k1", "aH", "xH", "xR", "epsilon", "kappa", "f_alpha"):
            if k in e:
                out[k] = e[k]
        return {k: float(out[k]) for k in missing if k in out}

    # --- evaluation -----------------------------------------------------------
    def coefficients_at_depth(self, P):
        h = np.asarray(P.get("depth", np.inf), dtype=float)
        if np.all(np.isinf(h)):
            return P
        c = dict(P)
        fa = shallow_water.ankudinov_factors(h, P["T"], P["B"], P["L"], P["CB"])
        for k, f in _DEPTH_FACTOR.items():
            c[k] = c[k] * fa[f]
        fi = shallow_water.interaction_factors(h, P["T"], P["CB"])
        c["wP0"] = 1.0 - (1.0 - c["wP0"]) * fi["one_minus_wP0"]
        c["tP"] = 1.0 - (1.0 - c["tP"]) * fi["one_minus_tP"]
        c["gamma"] = c["gamma"] * fi["gammaR"]
        c["Xuu"] = c["Xuu"] * fi["R0"]
        return c

    def forces(self, X, delta, n, c):
        u = X[:, IU]
        v = X[:, IV]
        r = X[:, IR]
        p = X[:, IP]
        phi = X[:, IPHI]
        L, rho = c["L"], c["rho"]
        U, Ue = hull.regularised_speed(u, v, r, L)
        XH, YH, KH, NH = hull.son_nomoto_hull_forces(u, v, r, p, phi, L, rho, c, U, Ue)
        vp = v / Ue
        rp = r * L / Ue
        wP = propeller.wake_son_nomoto(vp, rp, c["wP0"], c["tau"], c["xP"], c["cpv"], c["cpr"])
        uP = u * (1.0 - wP)
        T = propeller.thrust(n, uP, c["DP"], rho, c["k0"], c["k1"], c["k2"])
        uR = rudder.inflow_son_nomoto(uP, T, c["DP"], rho, c["kappa"], c["epsilon"])
        vR = rudder.lateral_inflow_son_nomoto(U, vp, rp, c["gamma"], c["cRr"], c["cRrrr"],
                                              c["cRrrv"])
        FN, _ = rudder.normal_force(uR, vR, delta, c["AR"], c["f_alpha"], rho)
        XR, YR, NR = rudder.rudder_forces(FN, delta, 1.0 - c["cRX"], c["aH"], c["xR"] * L,
                                          c["xH"] * L)
        KR = -(c["zR"] * L) * YR
        c44 = G * c["mass"] * c["GM"]          # rho g V GM [N m/rad]
        q5 = 0.5 * rho * L ** 5
        damping = 2.0 * c["roll_damping_ratio"] * np.sqrt((c["Ix"] + c["Jx"]) * q5 * c44)
        K = KH + KR - c44 * phi - damping * p
        return {"X": XH + (1.0 - c["tP"]) * T + XR, "Y": YH + YR, "K": K, "N": NH + NR}

    @staticmethod
    def mass_matrix(c, B):
        """The (B, 3, 3) mass matrix of (v, p, r), added masses included, from the
        prepared parameters ``c``."""
        L, rho = c["L"], c["rho"]
        q3 = 0.5 * rho * L ** 3
        q5 = q3 * L * L
        m, xG = c["mass"], c["xG"]
        my = c["my"] * q3
        M = np.zeros((B, 3, 3))
        M[:, 0, 0] = m + my
        M[:, 0, 1] = M[:, 1, 0] = -my * c["ly"] * L
        M[:, 0, 2] = M[:, 2, 0] = m * xG + my * c["alphay"] * L
        M[:, 1, 1] = (c["Ix"] + c["Jx"]) * q5
        M[:, 2, 2] = (c["Iz"] + c["Jz"]) * q5 + m * xG * xG
        return M

    def solve(self, X, F, c):
        u = X[:, IU]
        v = X[:, IV]
        r = X[:, IR]
        L, rho = c["L"], c["rho"]
        q3 = 0.5 * rho * L ** 3
        m, xG = c["mass"], c["xG"]
        mx, my = c["mx"] * q3, c["my"] * q3
        B = X.shape[0]
        M = self.mass_matrix(c, B)
        rhs = np.stack([F["Y"] - (m + mx) * u * r,
                        F["K"] + mx * c["lx"] * L * u * r,
                        F["N"] - xG * m * u * r], axis=1)
        sol = np.linalg.solve(M, rhs[:, :, None])[:, :, 0]
        out = np.empty((B, 4))
        out[:, 0] = (F["X"] + (m + my) * v * r + xG * m * r * r) / (m + mx)
        out[:, 1] = sol[:, 0]
        out[:, 2] = sol[:, 2]
        out[:, 3] = sol[:, 1]
        return out
