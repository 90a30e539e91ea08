"""MMG standard method, 3 DOF (Yasukawa & Yoshimura 2015).

Surge, sway and yaw of a single-screw, single-rudder ship about midship::

    (m + m_x) du/dt - (m + m_y) v r - x_G m r^2 = X_H + X_P + X_R + X_ext
    (m + m_y) dv/dt + (m + m_x) u r + x_G m dr/dt = Y_H + Y_R + Y_ext
    (I_zG + x_G^2 m + J_z) dr/dt + x_G m (dv/dt + u r) = N_H + N_R + N_ext

(Yasukawa & Yoshimura 2015, eq. 4; v and N at midship, x_G from midship,
forward positive).  Hull forces: :func:`shipman.physics.hull.mmg_hull_forces`
(cubic polynomial, eq. 8); propeller: thrust (1 - t_P) T with
K_T(J_P) = k0 + k1 J + k2 J^2 and the manoeuvring wake of eq. 16
(:func:`shipman.physics.propeller.wake_mmg2015`); rudder: eqs. 19-28
(:mod:`shipman.physics.rudder`).  Shallow water: the deep-water coefficients
are multiplied by the factors of :mod:`shipman.physics.shallow_water` for the
depth ``params['depth']`` [m] (``np.inf`` = deep).

Forms.  Four topics have alternative modules, chosen in the ship file's
``forms:`` mapping (defaults first; a file without ``forms:`` is the MMG
standard method above, evaluated exactly as before the forms existed)::

    forms:
      hull: polynomial | crossflow
      resistance: constant | drift_angle
      wake: mmg2015 | quadratic_beta
      rudder_lateral_inflow: mmg2015 | sway_velocity

- ``hull: crossflow`` -- Yoshimura's linear terms plus cross-flow drag
  (:func:`shipman.physics.hull.crossflow_hull_forces`; coefficients ``Xvr,
  Yv, Yr, Nv, Nr, CD, CrY, CrN``) instead of the cubic polynomial.
- ``resistance: drift_angle`` -- X'_0 interpolated linearly in |beta| from
  ahead (-R'_0) to astern (-R'_0,astern), times u U
  (:func:`shipman.physics.hull.resistance_drift_angle`; ``R0, R0_astern``)
  instead of -R'_0 U^2.
- ``wake: quadratic_beta`` -- w_P = w_P0 - tau_P |beta_P| - C_P beta_P^2
  with beta_P = -(v + x_P r)/U (:func:`shipman.physics.propeller.wake_quadratic_beta`;
  ``wP0, tauP, CP``) instead of eq. 16.
- ``rudder_lateral_inflow: sway_velocity`` -- v_R = -gamma_R (v + l_R r), gamma_R
  by the sign of v + x_R r (:func:`shipman.physics.rudder.lateral_inflow_sway_velocity`)
  instead of U gamma_R beta_R.

The second variants together are the model of Miyauchi et al. (2022) for the
3 m Esso Osaka model (``ships/esso_osaka_model_ou.yaml``).  Shallow water acts
on the coefficients the forms share with the standard method (linear
derivatives, R'_0 and R'_0,astern, w_P0, t_P, gamma_R, added masses); C_D,
C_rY, C_rN, tau_P and C_P are used as given (no correction is known here).

Sign conventions: the interface convention (rudder positive = starboard turn)
*is* the MMG 2015 convention (delta > 0 gives Y_R < 0, N_R > 0), so no sign
is changed.  Drift angle beta = asin(-v/U) > 0 when v < 0 (starboard turn).

Low speed: forces are evaluated in dimensional form with a regularised speed
in the denominators (:mod:`shipman.physics.hull` docstring), the thrust and
rudder inflow without dividing by n or J, so the model is defined and smooth
at U = 0, n = 0 and for u < 0 (where the hull polynomial is a continuation,
not a validated model).  Only a depth at or below the draught is invalid.

Parameters from the ship file (``ships/kvlcc2_l7.yaml`` is an example):

particulars (SI, midship origin)
    ``Lpp_m, B_m, T_m`` and ``displacement_m3`` or ``mass_kg`` (generic keys);
    ``xG_m`` (default 0), ``rho_kgpm3`` (default 1025), ``CB`` (default
    V/(L B T)); model keys ``D_P_m`` propeller diameter, ``A_R_m2`` movable rudder
    area, ``H_R_m`` rudder span, optional ``kzz_m`` yaw radius of gyration about
    G (default 0.25 L).
coefficients (nondimensional, MMG 2015 prime system)
    see :data:`COEFFICIENTS`; any that are missing are estimated from the
    particulars (:meth:`MMG.estimate`).

References
----------
Yasukawa, H. and Yoshimura, Y. (2015). Introduction of MMG standard method for
ship maneuvering predictions. J. Mar. Sci. Technol. 20, 37-52.
doi:10.1007/s00773-014-0293-y
Yoshimura, Y., Nakao, I., Ishibashi, A. (2009). Unified mathematical model for
ocean and harbour manoeuvring. Proc. MARSIM 2009, Panama City.
Miyauchi, Y., Maki, A., Umeda, N., Rachman, D. M., Akimoto, Y. (2022). System
parameter exploration of ship maneuvering model for automatic docking/berthing
using CMA-ES. J. Mar. Sci. Technol. 27, 1065-1083.
doi:10.1007/s00773-022-00889-3; public code NAOE-5thLab ``mmg-1p1r-simulator``.
"""

from __future__ import annotations

import numpy as np

from ..physics import estimation as est
from ..units import KNOT
from ..physics import hull, propeller, rudder, shallow_water
from .base import IR, IU, IV, Model, ParameterSpec, register

#: nondimensional coefficients of the model: name -> description
COEFFICIENTS = {
    "R0": "straight-ahead resistance coefficient R'_0 [-]",
    "Xvv": "X'_vv [-]", "Xvr": "X'_vr [-]", "Xrr": "X'_rr [-]", "Xvvvv": "X'_vvvv [-]",
    "Yv": "Y'_v [-]", "Yr": "Y'_r [-]", "Yvvv": "Y'_vvv [-]", "Yvvr": "Y'_vvr [-]",
    "Yvrr": "Y'_vrr [-]", "Yrrr": "Y'_rrr [-]",
    "Nv": "N'_v [-]", "Nr": "N'_r [-]", "Nvvv": "N'_vvv [-]", "Nvvr": "N'_vvr [-]",
    "Nvrr": "N'_vrr [-]", "Nrrr": "N'_rrr [-]",
    "mx": "added mass m'_x (by 1/2 rho L^2 d) [-]",
    "my": "added mass m'_y (by 1/2 rho L^2 d) [-]",
    "Jz": "added yaw inertia J'_z (by 1/2 rho L^4 d) [-]",
    "tP": "thrust deduction factor t_P [-]",
    "wP0": "effective wake fraction straight ahead w_P0 [-]",
    "k0": "K_T polynomial k0 [-]", "k1": "K_T polynomial k1 [-]", "k2": "K_T polynomial k2 [-]",
    "C1": "wake coefficient C_1 in manoeuvring [-]",
    "C2_plus": "wake coefficient C_2 for beta_P > 0 [-]",
    "C2_minus": "wake coefficient C_2 for beta_P < 0 [-]",
    "xP": "effective longitudinal propeller position x'_P = x_P/L [-]",
    "tR": "steering resistance deduction factor t_R [-]",
    "aH": "rudder force increase factor a_H [-]",
    "xH": "position of the additional lateral force x'_H = x_H/L [-]",
    "xR": "longitudinal rudder position x'_R = x_R/L [-]",
    "gammaR_minus": "flow straightening coefficient gamma_R for beta_R < 0 [-]",
    "gammaR_plus": "flow straightening coefficient gamma_R for beta_R > 0 [-]",
    "lR": "effective longitudinal rudder position in beta_R, l'_R [-]",
    "epsilon": "wake ratio (1 - w_R)/(1 - w_P) [-]",
    "kappa": "propeller-induced rudder inflow factor kappa [-]",
    "f_alpha": "rudder lift gradient coefficient f_alpha [1/rad]",
}

#: coefficients used only by some forms (see :data:`FORMS`): name -> description
FORM_COEFFICIENTS = {
    "CD": "cross-flow drag coefficient C_D of the hull [-] (hull: crossflow)",
    "CrY": "yaw-rate correction C_rY of the cross flow in the sway force [-] (hull: crossflow)",
    "CrN": "yaw-rate correction C_rN of the cross flow in the yaw moment [-] (hull: crossflow)",
    "R0_astern": "resistance coefficient going astern, -X'_0A at |beta| = pi [-] "
                 "(resistance: drift_angle)",
    "tauP": "wake coefficient tau_P of |beta_P| [-] (wake: quadratic_beta)",
    "CP": "wake coefficient C_P of beta_P^2 [-] (wake: quadratic_beta)",
}

#: selectable force modules: topic -> variant -> (coefficients it needs, description);
#: the first variant is the default (module docstring)
FORMS = {
    "hull": {
        "polynomial": (("Xvv", "Xvr", "Xrr", "Xvvvv", "Yv", "Yr", "Yvvv", "Yvvr", "Yvrr", "Yrrr",
                        "Nv", "Nr", "Nvvv", "Nvvr", "Nvrr", "Nrrr"),
                       "cubic polynomial in v', r' (Yasukawa & Yoshimura 2015, eq. 8)"),
        "crossflow": (hull.CROSSFLOW_HULL_KEYS,
                      "linear terms and a cross-flow drag integral (Yoshimura et al. 2009)"),
    },
    "resistance": {
        "constant": (("R0",), "-R'_0 U^2 (MMG 2015)"),
        "drift_angle": (("R0", "R0_astern"), "X'_0(beta) u U, linear in |beta| from ahead to "
                                             "astern (Yoshimura et al. 2009)"),
    },
    "wake": {
        "mmg2015": (("wP0", "C1", "C2_plus", "C2_minus"), "MMG 2015 eq. 16 (C_1, C_2)"),
        "quadratic_beta": (("wP0", "tauP", "CP"), "w_P0 - tau_P |beta_P| - C_P beta_P^2 "
                                                  "(Miyauchi et al. 2022)"),
    },
    "rudder_lateral_inflow": {
        "mmg2015": ((), "v_R = U gamma_R beta_R, gamma_R by the sign of beta_R (MMG 2015)"),
        "sway_velocity": ((), "v_R = -gamma_R (v + l_R r), gamma_R by the sign of v + x_R r "
                              "(Miyauchi et al. 2022)"),
    },
}

PARTICULARS = {
    "D_P_m": "propeller diameter [m]",
    "A_R_m2": "movable rudder area [m^2]",
    "H_R_m": "rudder span [m]",
}
PARTICULARS_OPTIONAL = {
    "kzz_m": (None, "yaw radius of gyration about G [m] (default 0.25 Lpp)"),
}


def ship_geometry(particulars, mass_kg, rho):
    """SI geometry shared by the MMG models: L, B, T, mass, xG, rho, CB, I_zG."""
    L = float(particulars["Lpp_m"])
    B = float(particulars["B_m"])
    T = float(particulars["T_m"])
    volume = mass_kg / rho
    CB = float(particulars.get("CB", volume / (L * B * T)))
    kzz = float(particulars.get("kzz_m", 0.25 * L))
    return {"L": L, "B": B, "T": T, "mass": mass_kg, "xG": float(particulars.get("xG_m", 0.0)),
            "rho": rho, "CB": CB, "IzG": mass_kg * kzz * kzz, "depth": np.inf}


def _particular_mass(particulars):
    rho = float(particulars.get("rho_kgpm3", 1025.0))
    if "mass_kg" in particulars:
        return float(particulars["mass_kg"]), rho
    return rho * float(particulars["displacement_m3"]), rho


def estimate_mmg(particulars, coefficients, missing):
    """Estimates of MMG coefficients from particulars (see :mod:`shipman.physics.estimation`).

    Returns the subset of ``missing`` that can be estimated.  Given
    coefficients are used where a formula depends on another coefficient
    (m'_x, m'_y in Y'_r and X'_vr; w_P0 in t_P, epsilon, kappa).
    """
    mass, rho = _particular_mass(particulars)
    g = ship_geometry(particulars, mass, rho)
    L, B, d, CB = g["L"], g["B"], g["T"], g["CB"]
    out = {}
    out.update(est.added_masses(L, B, d, CB, mass, rho))
    known = {**out, **{k: float(v) for k, v in coefficients.items()}}
    out.update(est.hull_derivatives(L, B, d, CB, mx=known["mx"], my=known["my"]))
    wP0 = float(coefficients.get("wP0", est.wake_fraction(CB)))
    out["wP0"] = wP0
    out["tP"] = est.thrust_deduction(wP0)
    out.update(est.interaction(L, B, CB, wP0))
    out.update(est.PROPELLER_DEFAULTS)
    if "A_R_m2" in particulars and "H_R_m" in particulars:
        aspect = float(particulars["H_R_m"]) ** 2 / float(particulars["A_R_m2"])
        out["f_alpha"] = float(rudder.fujii_lift_slope(aspect))
    speed = particulars.get("design_speed_kn")
    speed = float(speed) * KNOT if speed else 0.12 * np.sqrt(9.81 * L)
    nu = est.NU_FRESH if rho < 1010.0 else est.NU_SEA
    out["R0"] = est.resistance_coefficient(L, B, d, CB, mass / rho, speed, nu)
    return {k: float(out[k]) for k in missing if k in out}


@register
class MMG(Model):
    """MMG standard method, 3 DOF (module docstring)."""

    name = "mmg"
    dof = 3
    spec = ParameterSpec(
        particulars_required=PARTICULARS,
        particulars_optional=PARTICULARS_OPTIONAL,
        coefficients_required=COEFFICIENTS,
        coefficients_optional={k: (None, d) for k, d in FORM_COEFFICIENTS.items()},
    )
    forms = FORMS
    #: ``side_asymmetry`` (1 = published) scales the port/starboard differences of
    #: gamma_R and C_2; :meth:`symmetric_parameters` sets it to 0, which replaces
    #: each pair by its mean (the only deliberate asymmetries of the model).
    asymmetric = ("side_asymmetry",)
    coefficient_names = tuple(COEFFICIENTS)

    # --- parameters -----------------------------------------------------------
    def parameters(self, ship) -> dict:
        """SI parameters; the chosen forms as text entries ``form_<topic>``."""
        forms = getattr(ship, "forms", None) or {}
        required, _optional = self.coefficient_spec(forms)
        P = {k: float(ship.coefficients[k]) for k in required}
        P.update(ship_geometry(ship.particulars, ship.mass_kg, ship.rho))
        P["DP"] = float(ship.particulars["D_P_m"])
        P["AR"] = float(ship.particulars["A_R_m2"])
        P["HR"] = float(ship.particulars["H_R_m"])
        P["side_asymmetry"] = 1.0
        for topic, variant in self.resolve_forms(forms).items():
            P[f"form_{topic}"] = variant
        return P

    def estimate(self, particulars, coefficients, data, missing):
        return estimate_mmg(particulars, coefficients, missing)

    def invalid(self, X, P):
        h = np.broadcast_to(np.asarray(P.get("depth", np.inf), dtype=float), (X.shape[0],))
        return h <= P["T"], "water depth at or below the draught (grounded)"

    # --- evaluation -------------------------------------------------------------
    def coefficients_at_depth(self, P):
        """The coefficients corrected for ``P['depth']`` (deep water: ``P`` itself)."""
        return shallow_water.mmg_corrected(P, P.get("depth", np.inf), P["T"], P["B"], P["L"],
                                           P["CB"])

    def kinematics(self, u, v, r, P):
        """True speed U, regularised speed U_e and drift angle beta at midship."""
        U, Ue = hull.regularised_speed(u, v, r, P["L"])
        # |v| <= U <= U_e: the bound only catches rounding at U_e = U = |v|
        beta = np.arcsin(np.minimum(np.maximum(-v / Ue, -1.0), 1.0))
        return U, Ue, beta

    def wake(self, betaP, c):
        """Effective wake fraction w_P (MMG 2015 eq. 16)."""
        return propeller.wake_mmg2015(betaP, c["wP0"], c["C1"], c["C2_plus"], c["C2_minus"],
                                      c.get("side_asymmetry", 1.0))

    def forces(self, X, delta, n, c):
        """Dimensional hull + propeller + rudder forces: dict of X, Y, K, N [N, N m].

        ``c`` holds the (depth-corrected) coefficients, the geometry and the
        forms (``form_<topic>``, defaults when absent; module docstring).
        """
        u = X[:, IU]
        v = X[:, IV]
        r = X[:, IR]
        L, rho = c["L"], c["rho"]
        hull_form = c.get("form_hull", "polynomial")
        resistance = c.get("form_resistance", "constant")
        U, Ue, beta = self.kinematics(u, v, r, c)
        if hull_form == "polynomial":
            XH, YH, NH = hull.mmg_hull_forces(u, v, r, L, c["T"], rho, c, U, Ue,
                                              with_resistance=resistance == "constant")
        else:
            XH, YH, NH = hull.crossflow_hull_forces(u, v, r, L, c["T"], rho, c)
        if resistance == "drift_angle":
            XH = XH + hull.resistance_drift_angle(u, v, r, L, c["T"], rho, c["R0"], c["R0_astern"])
        elif hull_form != "polynomial":
            XH = XH + hull.resistance_constant(u, v, r, L, c["T"], rho, c["R0"], U)
        rp = r * L / Ue
        # propeller
        if c.get("form_wake", "mmg2015") == "mmg2015":
            wP = self.wake(beta - c["xP"] * rp, c)
        else:
            Uf = np.maximum(U, hull.U_FLOOR_FROUDE * np.sqrt(hull.G * L))
            wP = propeller.wake_quadratic_beta(-(v + c["xP"] * L * r) / Uf, c["wP0"], c["tauP"],
                                               c["CP"], u)
        uP = u * (1.0 - wP)
        T = propeller.thrust(n, uP, c["DP"], rho, c["k0"], c["k1"], c["k2"])
        XP = (1.0 - c["tP"]) * T
        # rudder
        uR = rudder.inflow_mmg2015(uP, T, c["DP"], rho, c["DP"] / c["HR"], c["kappa"],
                                   c["epsilon"])
        if c.get("form_rudder_lateral_inflow", "mmg2015") == "mmg2015":
            vR = rudder.lateral_inflow_mmg2015(U, beta, rp, c["gammaR_minus"], c["gammaR_plus"],
                                               c["lR"], c.get("side_asymmetry", 1.0))
        else:
            vR = rudder.lateral_inflow_sway_velocity(v, r, c["xR"] * L, c["lR"] * L,
                                                     c["gammaR_minus"], c["gammaR_plus"],
                                                     c.get("side_asymmetry", 1.0))
        FN, _ = rudder.normal_force(uR, vR, delta, c["AR"], c["f_alpha"], rho)
        XR, YR, NR = rudder.rudder_forces(FN, delta, c["tR"], c["aH"], c["xR"] * L, c["xH"] * L)
        return {"X": XH + XP + XR, "Y": YH + YR, "K": np.zeros_like(u), "N": NH + NR}

    def added_masses(self, c):
        """Dimensional added masses m_x, m_y [kg] and J_z [kg m^2]."""
        q = 0.5 * c["rho"] * c["L"] ** 2 * c["T"]
        return c["mx"] * q, c["my"] * q, c["Jz"] * q * c["L"] ** 2

    def prepare(self, P):
        """Fold the shallow-water correction into the coefficients once per run.

        Also checks the ``form_<topic>`` entries (parameters built by hand may
        carry a misspelt form, which :meth:`forces` would otherwise take for the
        alternative variant).
        """
        for topic, variants in self.forms.items():
            chosen = P.get(f"form_{topic}", next(iter(variants)))
            if chosen not in variants:
                from ..errors import InputError
                raise InputError(f"form_{topic}: unknown form {chosen!r} "
                                 f"(known: {', '.join(variants)})")
        c = dict(self.coefficients_at_depth(P))
        c["_folded_depth"] = np.asarray(P.get("depth", np.inf), dtype=float)
        c["_inertia"] = self.inertia(c)
        return c

    def _at_depth(self, P):
        # parameters from prepare() at their own depth are used as they are; anything else
        # (raw parameters, as in surge_equilibrium) is corrected here
        folded = P.get("_folded_depth")
        if folded is not None and (folded is P.get("depth") or
                                   np.array_equal(folded, np.asarray(P.get("depth", np.inf)))):
            return P
        return self.coefficients_at_depth(P)

    def accelerations(self, X, delta, n, P, tau=None):
        c = self._at_depth(P)
        F = self.forces(X, delta, n, c)
        if tau is not None:
            F = {"X": F["X"] + tau[:, 0], "Y": F["Y"] + tau[:, 1], "K": F["K"] + tau[:, 2],
                 "N": F["N"] + tau[:, 3]}
        return self.solve(X, F, c)

    def inertia(self, c) -> dict:
        """The mass-matrix terms of the equations of motion (module docstring),
        inverted for sway and yaw: constant within a run."""
        m, xG = c["mass"], c["xG"]
        mx, my, Jz = self.added_masses(c)
        a11 = m + my
        a12 = xG * m
        a22 = c["IzG"] + xG * xG * m + Jz
        det = a11 * a22 - a12 * a12
        return {"m_mx": m + mx, "m_my": m + my, "xGm": a12, "inv_m_mx": 1.0 / (m + mx),
                "a11_det": a11 / det, "a12_det": a12 / det, "a22_det": a22 / det}

    def solve(self, X, F, c):
        """Accelerations from the MMG 2015 equations of motion (module docstring)."""
        u = X[:, IU]
        v = X[:, IV]
        r = X[:, IR]
        k = c.get("_inertia") or self.inertia(c)
        ur = u * r
        b1 = F["Y"] - k["m_mx"] * ur
        b2 = F["N"] - k["xGm"] * ur
        out = np.zeros((X.shape[0], 4))
        out[:, 0] = (F["X"] + k["m_my"] * (v * r) + k["xGm"] * (r * r)) * k["inv_m_mx"]
        out[:, 1] = k["a22_det"] * b1 - k["a12_det"] * b2
        out[:, 2] = k["a11_det"] * b2 - k["a12_det"] * b1
        return out
