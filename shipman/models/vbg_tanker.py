"""Van Berlekom & Goddard (1972) model of the Esso 190,000 dwt tanker.

Three degrees of freedom (surge, sway, yaw) with shallow-water terms through
the parameter z = T / (h - T).  Equations and coefficients as implemented in
Fossen's MSS toolbox (``tanker.m``, Lauvdal 1994, rev. 2005; Fossen 2011).

In the published model a positive rudder angle turns the ship to **port**.
shipman's interface convention is the opposite (positive = starboard), so the
rudder angle is negated once, at the top of :meth:`VBGTanker.accelerations`.

The propeller speed enters the equations in rev/s.  The model is undefined for
u <= 0 (drift angle atan(v/u)); such members are reported as invalid.

References
----------
Van Berlekom, W. B. and Goddard, T. A. (1972). Maneuvering of large tankers.
Trans. SNAME 80, 264-298.
Fossen, T. I. (2011). Handbook of Marine Craft Hydrodynamics and Motion Control.
Wiley. (MSS toolbox, ``tanker.m``.)
"""

from __future__ import annotations

import numpy as np

from .base import IR, IU, IV, Model, ParameterSpec, register

_C = {
    # propulsion and rudder inflow
    "t": "thrust deduction factor [-]",
    "cun": "rudder inflow coefficient on u*n [m/rev]",
    "cnn": "rudder inflow coefficient on n^2 [m^2/rev^2]",
    "Tuu": "thrust coefficient on u^2 [-]",
    "Tun": "thrust coefficient on u*n [-]",
    "Tnn": "thrust coefficient on |n|*n [-]",
    # inertia and Coriolis (nondimensional as in MSS)
    "m11": "1 - Xudot [-]", "m22": "1 - Yvdot [-]", "m33": "kz^2 - Nrdot [-]",
    "d11": "1 + Xvr [-]", "d22": "Yur - 1 [-]", "d33": "Nur - xG [-]",
    # surge
    "Xuu": "", "Xvv": "", "Xccdd": "", "Xccbd": "", "Xuuz": "", "Xvrz": "", "Xvvzz": "",
    "Xudotz": "",
    # sway
    "YT": "propeller side force [-]", "Yvv": "", "Yuv": "", "Yccd": "", "Yccbbd": "",
    "Yurz": "", "Yvvz": "", "Yuvz": "", "Yccbbdz": "", "Yvdotz": "",
    # yaw
    "NT": "propeller yaw moment [-]", "Nvr": "", "Nuv": "", "Nccd": "", "Nccbbd": "",
    "Nurz": "", "Nvrz": "", "Nuvz": "", "Nccbbdz": "", "Nrdotz": "",
}

#: The coefficient set of ``tanker.m`` in Fossen's MSS toolbox (after Van Berlekom &
#: Goddard 1972).
MSS_COEFFICIENTS = {
    "t": 0.22, "cun": 0.605, "cnn": 38.2, "Tuu": -0.00695, "Tun": -0.00063, "Tnn": 0.0000354,
    "m11": 1.050, "m22": 2.020, "m33": 0.1232, "d11": 2.020, "d22": -0.752, "d33": -0.231,
    "Xuu": -0.0377, "Xvv": 0.3, "Xccdd": -0.093, "Xccbd": 0.152, "Xuuz": -0.0061,
    "Xvrz": 0.387, "Xvvzz": 0.0125, "Xudotz": -0.05,
    "YT": 0.04, "Yvv": -2.400, "Yuv": -1.205, "Yccd": 0.208, "Yccbbd": -2.16, "Yurz": 0.182,
    "Yvvz": -1.5, "Yuvz": 0.0, "Yccbbdz": -0.191, "Yvdotz": -0.387,
    "NT": -0.02, "Nvr": -0.300, "Nuv": -0.451, "Nccd": -0.098, "Nccbbd": 0.688,
    "Nurz": -0.047, "Nvrz": -0.120, "Nuvz": -0.241, "Nccbbdz": 0.344, "Nrdotz": -0.0045,
}


@register
class VBGTanker(Model):
    """Van Berlekom & Goddard tanker (module docstring)."""

    name = "vbg_tanker"
    dof = 3
    spec = ParameterSpec(
        particulars_required={
            "Lpp_m": "length between perpendiculars [m]",
            "T_m": "draught [m]",
        },
        coefficients_required={k: (v or "hydrodynamic coefficient [-]") for k, v in _C.items()},
    )
    asymmetric = ("YT", "NT")

    def parameters(self, ship) -> dict[str, float]:
        P = {k: float(ship.coefficients[k]) for k in _C}
        P["L"] = float(ship.particulars["Lpp_m"])
        P["T"] = float(ship.particulars["T_m"])
        P["mass"] = float(ship.mass_kg)
        P["depth"] = np.inf
        return P

    def invalid(self, X, P):
        return X[:, IU] <= 0.0, "u <= 0: the Van Berlekom & Goddard model needs forward speed"

    #: the terms of the three equations, in the order of :meth:`prepare`'s matrix
    TERMS = ("u u", "v r", "v v", "cc d d", "cc beta d", "g_T", "u v", "|v| v", "cc d", "u r",
             "cc |beta| beta |d|", "|v| r")

    def prepare(self, P):
        """Fold depth and denominators into one coefficient matrix (once per run).

        The accelerations are linear in the model's coefficients::

            [du/dt, dv/dt, dr/dt] = sum_k  C[:, k] f_k(u, v, r, delta, n)

        with the terms f_k of :attr:`TERMS` (cc = |c| c, d the rudder angle in the
        model's sign, g_T the thrust polynomial); the shallow-water terms
        (z = T/(h-T)) and the inertia denominators m11 - Xudotz z etc. are folded
        into ``C`` (shape (3, 12), or (batch, 3, 12) when coefficients differ
        between members).
        """
        L = P["L"]
        h = np.asarray(P["depth"], dtype=float)
        # a member whose mass terms a fit took to their bound 0 (or a depth to the keel)
        # gives inf here, which the engine reports as that member's divergence
        with np.errstate(divide="ignore", invalid="ignore"):
            z = np.where(np.isfinite(h), P["T"] / (h - P["T"]), 0.0)
            Yuvz = np.where(z >= 0.8, -0.85 * (1.0 - 0.8 / np.where(z > 0, z, 1.0)), P["Yuvz"])
            mX = P["m11"] - P["Xudotz"] * z
            mY = P["m22"] - P["Yvdotz"] * z
            mN = L * L * (P["m33"] - P["Nrdotz"] * z)
            zero = 0.0 * mX
            x = [(P["Xuu"] + z * P["Xuuz"]) / L / mX, (P["d11"] + z * P["Xvrz"]) / mX,
                 (P["Xvv"] + z * z * P["Xvvzz"]) / L / mX, P["Xccdd"] / L / mX, P["Xccbd"] / L / mX,
                 (1.0 - P["t"]) / mX, zero, zero, zero, zero, zero, zero]
            y = [zero, zero, zero, zero, zero, P["YT"] / mY, (P["Yuv"] + z * Yuvz) / L / mY,
                 (P["Yvv"] + z * P["Yvvz"]) / L / mY, P["Yccd"] / L / mY,
                 (P["d22"] + z * P["Yurz"]) / mY, (P["Yccbbd"] + z * P["Yccbbdz"]) / L / mY, zero]
            n = [zero, zero, zero, zero, zero, L * P["NT"] / mN, (P["Nuv"] + z * P["Nuvz"]) / mN,
                 zero, P["Nccd"] / mN, L * (P["d33"] + z * P["Nurz"]) / mN,
                 (P["Nccbbd"] + z * P["Nccbbdz"]) / mN, L * (P["Nvr"] + z * P["Nvrz"]) / mN]
            cells = np.broadcast_arrays(*x, *y, *n)
            C = np.ascontiguousarray(np.stack(cells, axis=-1).reshape(cells[0].shape + (3, 12)))
            Q = dict(P)
            Q.update(
                T_uu=P["Tuu"] / L, T_un=P["Tun"], T_nn=L * P["Tnn"], C=C,
                inv_mass=np.stack(np.broadcast_arrays(1.0 / (P["mass"] * mX), 1.0 / (P["mass"] * mY),
                                                      1.0 / (P["mass"] * mN)), axis=-1),
            )
        return Q

    def accelerations(self, X, delta, n, P, tau=None):
        if "C" not in P:
            P = self.prepare(P)
        u = X[:, IU]
        v = X[:, IV]
        r = X[:, IR]
        d = -delta                      # model sign: positive rudder = port turn
        beta = np.arctan(v / u)
        un = u * n
        uu = u * u
        av = np.abs(v)
        gT = P["T_uu"] * uu + P["T_un"] * un + P["T_nn"] * np.abs(n) * n
        # |c| c with c = sqrt(cun u n + cnn n^2); where that is negative (hard astern
        # at speed) MSS's square root is imaginary: shipman takes the inflow as zero.
        cc = np.maximum(P["cun"] * un + P["cnn"] * n * n, 0.0)
        ccd = cc * d
        F = np.stack((uu, v * r, v * v, ccd * d, ccd * beta, gT, u * v, av * v, ccd, u * r,
                      cc * np.abs(beta) * beta * np.abs(d), av * r), axis=-1)
        C = P["C"]
        acc = F @ C.T if C.ndim == 2 else np.einsum("bk,bjk->bj", F, C)
        if tau is not None:
            acc = acc + tau[:, (0, 1, 3)] * P["inv_mass"]
        out = np.zeros((X.shape[0], 4))
        out[:, :3] = acc
        return out
