"""MMG coefficients from principal particulars (empirical formulas).

Everything here is nondimensional in the MMG standard-method system
(Yasukawa & Yoshimura 2015): forces by 1/2 rho L d U^2, moments by
1/2 rho L^2 d U^2, masses by 1/2 rho L^2 d, inertia by 1/2 rho L^4 d,
v' = v/U (positive to starboard), r' = rL/U.  Inputs: L = Lpp, B, d (draught)
[m], C_B, and where stated the mass m [kg], the displacement volume [m^3] and
the wake fraction.  k = 2d/L.

Sign conventions between forms.  Kijima et al. (1990) write the forces in the
drift angle beta = -v' (small angles): a term odd in beta changes sign when
written in v' (Y'_beta = -Y'_v, N'_beta = -N'_v, Y'_beta beta r = Y'_vvr ...), a
term even in beta keeps it.  Yoshimura & Masumoto (2012) already use v'.

References
----------
Kijima, K., Katsuno, T., Nakiri, Y., Furukawa, Y. (1990). On the manoeuvring
performance of a ship with the parameter of loading condition. J. Soc. Nav.
Archit. Japan 168, 141-148.
Yoshimura, Y., Masumoto, Y. (2012). Hydrodynamic database and manoeuvring
prediction method with medium high-speed merchant ships and fishing vessels.
Proc. MARSIM 2012, Singapore.
Zhou, D. (1983) (added masses; the formulas are written out in
:func:`added_masses`; the yaw radius
of gyration is (L/100)(...), i.e. proportional to L).
Holtrop, J., Mennen, G. G. J. (1982). An approximate power prediction method.
Int. Shipbuild. Progr. 29, 166-170 (form factor).
ITTC (1957) model-ship correlation line.
Taylor, D. W. (1933). The speed and power of ships (wake w = 0.5 C_B - 0.05).
Harvald, S. A. (1983). Resistance and propulsion of ships. Wiley (t ~ 0.6 w
for single-screw ships).
Yasukawa & Yoshimura (2015), J. Mar. Sci. Technol. 20, 37-52: KVLCC2 values
used as generic defaults where no formula exists (K_T polynomial of the
KVLCC2 propeller MOERI, P/D 0.72; C_1, C_2; x'_P).
"""

from __future__ import annotations

import math

#: kinematic viscosity [m^2/s] of sea water and fresh water at 15 deg C (ITTC 2011)
NU_SEA = 1.1892e-6
NU_FRESH = 1.1386e-6


def hull_derivatives(L, B, d, CB, mx=0.0, my=0.0):
    """Hull derivatives of the cubic MMG model (dict of MMG names, v' form).

    Linear terms: Y'_v, Y'_r of Yoshimura & Masumoto (2012); N'_v, N'_r of
    Kijima et al. (1990) (N'_beta = k, N'_r = -0.54k + k^2, with N'_v = -N'_beta)::

        Y'_v = -(pi k / 2 + 1.4 C_B B/L)          Y'_r = m'_x + 0.5 C_B B/L
        N'_v = -k                                 N'_r = -0.54 k + k^2

    Surge and the pure-v, pure-r cubic terms: Yoshimura & Masumoto (2012)::

        X'_vv = 1.15 C_B B/L - 0.18                X'_vvvv = -6.68 C_B B/L + 1.10
        X'_vr = m'_y - 1.91 C_B B/L + 0.08
        Y'_vvv = -(0.185 L/B + 0.48)              Y'_rrr = -0.051
        N'_vvv = 0.69 C_B - 0.66                  N'_rrr = 0.25 C_B B/L - 0.056

    Mixed terms: Kijima et al. (1990), whose regression covers full-form ships
    (tankers, bulk carriers; Yoshimura & Masumoto's database is of medium and
    high-speed merchant ships and fishing vessels).  Their beta^2 r and
    beta r^2 terms map exactly onto v'^2 r' (same sign) and v' r'^2 (sign
    changed) with beta = -v'::

        Y'_vvr = 1.5 d C_B/B - 0.65               Y'_vrr = -5.95 d (1 - C_B)/B
        N'_vvr = -(57.5 (C_B B/L)^2 - 18.4 C_B B/L + 1.6)
        N'_vrr = 0.5 d C_B/B - 0.05

    (Yoshimura & Masumoto's Y'_vvr = -0.75, N'_vvr = 1.55 C_B B/L - 0.76 gave a
    too large drift angle and speed loss for the Esso Osaka model, whose turning
    times they lengthened by 20-50 % against the free-running data.)

    X'_rr: Lee et al. (1998) as quoted in public MMG code:
    X'_rr = (-0.0027 + 0.0076 C_B d/B) L/d.

    Parameters
    ----------
    L, B, d : float
        Length between perpendiculars, beam, draught [m].
    CB : float
        Block coefficient.
    mx, my : float
        Nondimensional added masses (enter Y'_r and X'_vr).
    """
    k = 2.0 * d / L
    cbl = CB * B / L
    return {
        "Xvv": 1.15 * cbl - 0.18,
        "Xvr": my - 1.91 * cbl + 0.08,
        "Xrr": (-0.0027 + 0.0076 * CB * d / B) * L / d,
        "Xvvvv": -6.68 * cbl + 1.10,
        "Yv": -(0.5 * math.pi * k + 1.4 * cbl),
        "Yr": mx + 0.5 * cbl,
        "Yvvv": -(0.185 * L / B + 0.48),
        "Yvvr": 1.5 * d * CB / B - 0.65,
        "Yvrr": -5.95 * d * (1.0 - CB) / B,
        "Yrrr": -0.051,
        "Nv": -k,
        "Nr": -0.54 * k + k * k,
        "Nvvv": 0.69 * CB - 0.66,
        "Nvvr": -(57.5 * cbl * cbl - 18.4 * cbl + 1.6),
        "Nvrr": 0.5 * d * CB / B - 0.05,
        "Nrrr": 0.25 * cbl - 0.056,
    }


def added_masses(L, B, d, CB, mass, rho):
    """Added masses of Zhou (1983), nondimensional (m'_x, m'_y, J'_z).

    ::

        m_x = 0.05 m
        m_y = m [0.882 - 0.54 C_B (1 - 1.6 d/B) - 0.156 (1 - 0.673 C_B) L/B
                 + 0.826 (d/B)(L/B)(1 - 0.678 d/B) - 0.638 C_B (d/B)(L/B)(1 - 0.669 d/B)]
        J_z = m [(L/100)(33 - 76.85 C_B (1 - 0.784 C_B) + 3.43 (L/B)(1 - 0.63 C_B))]^2

    (the radius in J_z is proportional to L: public codes that drop the L give
    J_z smaller by L^2).  Normalised by 1/2 rho L^2 d and 1/2 rho L^4 d.  For the
    KVLCC2 this gives m'_y = 0.223 and J'_z = 0.011, the measured values.
    """
    q = 0.5 * rho * L * L * d
    dB, LB = d / B, L / B
    my = mass * (0.882 - 0.54 * CB * (1.0 - 1.6 * dB) - 0.156 * (1.0 - 0.673 * CB) * LB
                 + 0.826 * dB * LB * (1.0 - 0.678 * dB) - 0.638 * CB * dB * LB * (1.0 - 0.669 * dB))
    rz = (L / 100.0) * (33.0 - 76.85 * CB * (1.0 - 0.784 * CB) + 3.43 * LB * (1.0 - 0.63 * CB))
    return {"mx": 0.05 * mass / q, "my": my / q, "Jz": mass * rz * rz / (q * L * L)}


def wake_fraction(CB):
    """Straight-ahead effective wake fraction w_P0 = 0.5 C_B - 0.05 (Taylor 1933)."""
    return 0.5 * CB - 0.05


def thrust_deduction(wP0):
    """Thrust deduction t_P = 0.6 w_P0 (single screw; Harvald 1983 rule of thumb)."""
    return 0.6 * wP0


def interaction(L, B, CB, wP0):
    """Hull-rudder interaction coefficients of Yoshimura & Masumoto (2012).

    ::

        t_R = 0.39, a_H = 3.6 C_B B/L, x'_H = -0.4, l'_R = -0.9,
        gamma_R = 2.06 C_B B/L + 0.14 (both sides),
        eps = 2.26 - 1.82 (1 - w_P0), kappa = 0.55/eps

    plus x'_R = -0.5 (rudder at the aft perpendicular).
    """
    cbl = CB * B / L
    eps = 2.26 - 1.82 * (1.0 - wP0)
    gam = 2.06 * cbl + 0.14
    return {"tR": 0.39, "aH": 3.6 * cbl, "xH": -0.4, "lR": -0.9, "xR": -0.5,
            "gammaR_minus": gam, "gammaR_plus": gam, "epsilon": eps, "kappa": 0.55 / eps}


#: Generic propeller and wake-model defaults: the KVLCC2 values of Yasukawa &
#: Yoshimura (2015), Table 2 (K_T of the MOERI KVLCC2 propeller, P/D = 0.721).
PROPELLER_DEFAULTS = {"k0": 0.2931, "k1": -0.2753, "k2": -0.1385, "C1": 2.0, "C2_plus": 1.6,
                      "C2_minus": 1.1, "xP": -0.48}


def wetted_surface(L, d, volume):
    """Wetted surface S = 1.7 L d + V/d [m^2] (Denny-Mumford)."""
    return 1.7 * L * d + volume / d


def form_factor(L, B, d, CB, volume, CM=0.995, lcb_pct=0.0, c_stern=0.0):
    """1 + k of Holtrop & Mennen (1982) (c14 = 1 + 0.011 c_stern; L_R from lcb).

    ::

        1 + k = 0.93 + 0.487118 c14 (B/L)^1.06806 (d/L)^0.46106 (L/L_R)^0.121563
                (L^3/V)^0.36486 (1 - C_P)^-0.604247
        L_R = L (1 - C_P + 0.06 C_P lcb / (4 C_P - 1)),  C_P = C_B/C_M
    """
    CP = CB / CM
    LR = L * (1.0 - CP + 0.06 * CP * lcb_pct / (4.0 * CP - 1.0))
    c14 = 1.0 + 0.011 * c_stern
    return 0.93 + 0.487118 * c14 * (B / L) ** 1.06806 * (d / L) ** 0.46106 * (L / LR) ** 0.121563 \
        * (L ** 3 / volume) ** 0.36486 * (1.0 - CP) ** -0.604247


def resistance_coefficient(L, B, d, CB, volume, speed, nu):
    """Straight-ahead resistance coefficient R'_0 = R / (1/2 rho L d U^2).

    Friction with form factor only: R'_0 = (1 + k) C_F(Re) S / (L d), C_F the
    ITTC-1957 line 0.075/(log10 Re - 2)^2 at Re = U L / nu, 1 + k from
    :func:`form_factor`, S from :func:`wetted_surface`.  Wave resistance and the
    model-ship correlation allowance are neglected (full ships at Fn < 0.15).
    """
    Re = max(speed, 1e-6) * L / nu
    CF = 0.075 / (math.log10(Re) - 2.0) ** 2
    return form_factor(L, B, d, CB, volume) * CF * wetted_surface(L, d, volume) / (L * d)
