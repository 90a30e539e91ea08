"""Wind loads: Blendermann (1994) and Isherwood (1972) coefficients.

Relative wind
-------------
The air moves *towards* ``from + 180 deg`` with the true wind speed ``Vw``.
The ship moves over the ground with ``R(psi) (u, v) + Vc`` (through-water
velocity plus current).  The apparent (relative) wind is the air velocity
relative to the ship, expressed in the body frame; its speed ``Vr`` and the
angle it comes from, ``gamma`` [rad], 0 = on the bow, **positive from
starboard** (the trial-log convention ``wind_rel_deg``), are returned by
:func:`relative_wind`.  A ship drifting with the air feels no wind.  The yaw
rate's contribution to the local relative wind along the hull is neglected
(as in both coefficient sets).

Loads
-----
``X = q CX AF``, ``Y = q CY AL``, ``K = q CK AL HM``, ``N = q CN AL Loa`` with
``q = 1/2 rho_air Vr^2`` (rho_air 1.224 kg/m^3 at 20 C), ``HM = AL / Loa`` the
mean height of the lateral area.  Body frame: X forward, Y to starboard, K
starboard side down, N bow to starboard, about midship on the waterline.  The
coefficients are those of the sources re-signed to this frame: a wind from
starboard (gamma > 0) pushes to port (CY < 0) and heels to port (CK < 0).
CX is even in gamma; CY, CK, CN are odd (tested).

Blendermann (1994), as in Fossen (2021, §10.1.2) and MSS ``blendermann94.m``, with
``g = |gamma|``, ``s = -sign(gamma)``::

    CX = -CDlAF(g) cos g / D,        CY = s CDt sin g / D,
    CN = (sL/Loa - 0.18 (g - pi/2)) CY,   CK = kappa (sH/HM) CY,
    D  = 1 - delta/2 (1 - CDl/CDt) sin^2(2 g),   CDl = CDlAF(g) AF/AL,

``CDlAF`` = its bow value for g <= 90 deg, its stern value beyond.  The
published form is written for 0 <= g <= pi; the odd extension above keeps CN
antisymmetric (the MSS ``blendermann94.m`` applies the 0..pi form to negative
angles unchanged).  ``sL`` = longitudinal position of the centroid of AL
(forward of midship positive), ``sH`` = its height above the waterline.
Coefficients by ship type: :data:`BLENDERMANN` (Blendermann 1994, Table 2,
as tabulated in Fossen 2021 / MSS; loaded tanker: CDt 0.70, CDlAF 0.90 bow / 0.55
stern, delta 0.40).

Isherwood (1972): regression coefficients A0..A6, B0..B6, C0..C5 every 10 deg
(:data:`ISHERWOOD_CX` ...; as tabulated in MSS ``isherwood72.m``, signs of
Blendermann), linearly interpolated in g::

    CX = -(A0 + A1 2AL/Loa^2 + A2 2AF/B^2 + A3 Loa/B + A4 S/Loa + A5 C/Loa + A6 M)
    CY = s (B0 + B1 2AL/Loa^2 + B2 2AF/B^2 + B3 Loa/B + B4 S/Loa + B5 C/Loa + B6 ASS/AL)
    CN = s (C0 + C1 2AL/Loa^2 + C2 2AF/B^2 + C3 Loa/B + C4 S/Loa + C5 C/Loa)

(S perimeter of the lateral projection without the waterline, C distance of
the lateral centroid from the bow, taken as ``Loa/2 - sL``, M number of mast
groups, ASS lateral area of the superstructure).  Isherwood gives no roll moment; K = sH Y is used.

Windage (ship file ``windage:`` block, all optional)::

    windage:
      ship_type: tanker_loaded     # a key of BLENDERMANN (aliases: tanker, container, ...)
      coefficients: blendermann    # or isherwood
      AF_m2: 1250.0                # frontal projected area above water [m^2]
      AL_m2: 5100.0                # lateral projected area above water [m^2]
      Loa_m: 320.0                 # default particulars.Loa_m, else 1.04 Lpp
      sL_m: -25.0                  # centroid of AL forward of midship [m]
      sH_m: 12.0                   # centroid of AL above the waterline [m]
      A_SS_m2: 800.0               # Isherwood: lateral area of superstructure
      perimeter_m: 400.0           # Isherwood: S
      masts: 1                     # Isherwood: M
      CDt: 0.7                     # override a Blendermann coefficient
      CDl_AF_bow: 0.9
      CDl_AF_stern: 0.55
      delta: 0.4
      kappa: 3.1
      rho_air_kgpm3: 1.224

Missing areas and centroids are estimated from Lpp, B (and CB for the ship type)
with the proportions of :data:`WINDAGE_ESTIMATES` (documented there; rough, a
factor ~1.5 either way; give measured values when you have them).  What was
estimated is listed in ``Windage.estimated`` and in the run summary.

References
----------
Blendermann, W. (1994). Parameter identification of wind loads on ships.
J. Wind Eng. Ind. Aerodyn. 51, 339-351. doi:10.1016/0167-6105(94)90067-1
Isherwood, R. M. (1972). Wind resistance of merchant ships. Trans. RINA 115, 327-338.
Fossen, T. I. (2021). Handbook of Marine Craft Hydrodynamics and Motion Control,
2nd ed., Wiley, §10.1.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Mapping

import numpy as np

from ..errors import InputError
from ..state import IPSI, IU, IV
from ..units import KNOT
from ..kinematics import earth_to_body, ground_velocity
from ..validation import check_keys, get_number, text_number, yaml11_note
from .effect import Effect, PreparedEffect, register_effect
from .grammar import flag_options, speed_at, speed_within

RHO_AIR = 1.224  # [kg/m^3], 20 C

#: [m/s] the strongest wind a flag or a mapping may declare.  The strongest sustained
#: surface winds measured are about 96 m/s (1-min mean, Hurricane Patricia, 2015; the
#: record 113 m/s at Barrow Island, 1996, is a 3-s gust, not the mean wind the loads here
#: take): a speed beyond this is a unit slip (km/h for m/s), not a sea
MAX_WIND_MPS = 100.0
_STRONGEST = "the strongest surface winds measured (about 96 m/s)"

#: Blendermann (1994) coefficients: type -> (CDt, CDl_AF bow, CDl_AF stern, delta, kappa, text)
BLENDERMANN = {
    "car_carrier": (0.95, 0.55, 0.60, 0.80, 1.2, "car carrier"),
    "cargo_loaded": (0.85, 0.65, 0.55, 0.40, 1.7, "general cargo vessel, loaded"),
    "cargo_container_on_deck": (0.85, 0.55, 0.50, 0.40, 1.4, "cargo vessel, containers on deck"),
    "container_loaded": (0.90, 0.55, 0.55, 0.40, 1.4, "container ship, loaded"),
    "destroyer": (0.85, 0.60, 0.65, 0.65, 1.1, "destroyer"),
    "diving_support": (0.90, 0.60, 0.80, 0.55, 1.7, "diving support vessel"),
    "drilling_vessel": (1.00, 0.85, 0.925, 0.10, 1.7, "drilling vessel"),
    "ferry": (0.90, 0.45, 0.50, 0.80, 1.1, "ferry"),
    "fishing_vessel": (0.95, 0.70, 0.70, 0.40, 1.1, "fishing vessel"),
    "lng_tanker": (0.70, 0.60, 0.65, 0.50, 1.1, "liquefied natural gas tanker"),
    "offshore_supply": (0.90, 0.55, 0.80, 0.55, 1.2, "offshore supply vessel"),
    "passenger_liner": (0.90, 0.40, 0.40, 0.80, 1.2, "passenger liner"),
    "research_vessel": (0.85, 0.55, 0.65, 0.60, 1.4, "research vessel"),
    "speed_boat": (0.90, 0.55, 0.60, 0.60, 1.1, "speed boat"),
    "tanker_loaded": (0.70, 0.90, 0.55, 0.40, 3.1, "tanker, loaded"),
    "tanker_ballast": (0.70, 0.75, 0.55, 0.40, 2.2, "tanker, in ballast"),
    "tender": (0.85, 0.55, 0.55, 0.65, 1.1, "tender"),
}
SHIP_TYPE_ALIASES = {"tanker": "tanker_loaded", "vlcc": "tanker_loaded",
                     "container": "container_loaded", "container_ship": "container_loaded",
                     "general_cargo": "cargo_loaded", "cargo": "cargo_loaded",
                     "pctc": "car_carrier", "lng": "lng_tanker", "passenger": "passenger_liner"}

#: Windage proportions for estimates: type -> (AL/(Lpp B), AF/B^2, sL/Lpp, sH/HM).
#: tanker_loaded: the measured wind areas of the Esso Osaka 3 m model (Wakita et al. 2022,
#: doi 10.1007/s00773-021-00867-1: Lpp 3.0, B 0.489, AL 0.520, AT 0.135 m^2); its centroid from a hull strip plus an
#: aft superstructure.  The others: freeboard + deck cargo/superstructure proportions of
#: typical ships of the type (engineering estimates, uncertain by a factor ~1.5):
#: tanker in ballast +0.15 B freeboard; container ship with four tiers over 80 % of the
#: length (S-175: freeboard 6.9 m + 10.4 m containers); general cargo with cranes;
#: car carrier / ferry / liner: a box superstructure about 0.9 B high.
WINDAGE_ESTIMATES = {
    "tanker_loaded": (0.354, 0.565, -0.08, 0.75),
    "tanker_ballast": (0.50, 0.72, -0.07, 0.70),
    "lng_tanker": (0.50, 0.75, -0.05, 0.60),
    "container_loaded": (0.60, 0.80, -0.02, 0.55),
    "cargo_container_on_deck": (0.50, 0.75, -0.03, 0.58),
    "cargo_loaded": (0.35, 0.70, -0.05, 0.65),
    "car_carrier": (0.90, 0.95, 0.00, 0.52),
    "ferry": (0.80, 0.90, 0.00, 0.55),
    "passenger_liner": (0.80, 0.90, 0.00, 0.55),
}

WINDAGE_KEYS = {
    "ship_type": "Blendermann ship type (text)",
    "coefficients": "blendermann or isherwood (text)",
    "AF_m2": "frontal projected area [m^2]", "AL_m2": "lateral projected area [m^2]",
    "Loa_m": "length over all [m]", "sL_m": "centroid of AL forward of midship [m]",
    "sH_m": "centroid of AL above the waterline [m]",
    "A_SS_m2": "lateral area of the superstructure [m^2] (Isherwood)",
    "perimeter_m": "perimeter of the lateral projection without the waterline [m] (Isherwood)",
    "masts": "number of mast groups (Isherwood)",
    "CDt": "Blendermann CDt", "CDl_AF_bow": "Blendermann CDl_AF, bow wind",
    "CDl_AF_stern": "Blendermann CDl_AF, stern wind", "delta": "Blendermann cross-force parameter",
    "kappa": "Blendermann roll-moment factor", "rho_air_kgpm3": "air density [kg/m^3]",
    "notes": "free text",
}

# Isherwood (1972) regression coefficients every 10 deg (0..180) of relative wind angle.
_ISH_ANGLES = np.arange(0.0, 181.0, 10.0)
ISHERWOOD_CX = np.array([  # A0 A1 A2 A3 A4 A5 A6
    [2.152, -5.00, 0.243, -0.164, 0, 0, 0], [1.714, -3.33, 0.145, -0.121, 0, 0, 0],
    [1.818, -3.97, 0.211, -0.143, 0, 0, 0.033], [1.965, -4.81, 0.243, -0.154, 0, 0, 0.041],
    [2.333, -5.99, 0.247, -0.190, 0, 0, 0.042], [1.726, -6.54, 0.189, -0.173, 0.348, 0, 0.048],
    [0.913, -4.68, 0, -0.104, 0.482, 0, 0.052], [0.457, -2.88, 0, -0.068, 0.346, 0, 0.043],
    [0.341, -0.91, 0, -0.031, 0, 0, 0.032], [0.355, 0, 0, 0, -0.247, 0, 0.018],
    [0.601, 0, 0, 0, -0.372, 0, -0.020], [0.651, 1.29, 0, 0, -0.582, 0, -0.031],
    [0.564, 2.54, 0, 0, -0.748, 0, -0.024], [-0.142, 3.58, 0, 0.047, -0.700, 0, -0.028],
    [-0.677, 3.64, 0, 0.069, -0.529, 0, -0.032], [-0.723, 3.14, 0, 0.064, -0.475, 0, -0.032],
    [-2.148, 2.56, 0, 0.081, 0, 1.27, -0.027], [-2.707, 3.97, -0.175, 0.126, 0, 1.81, 0],
    [-2.529, 3.76, -0.174, 0.128, 0, 1.55, 0]])
ISHERWOOD_CY = np.array([  # B0 B1 B2 B3 B4 B5 B6
    [0, 0, 0, 0, 0, 0, 0], [0.096, 0.22, 0, 0, 0, 0, 0], [0.176, 0.71, 0, 0, 0, 0, 0],
    [0.225, 1.38, 0, 0.023, 0, -0.29, 0], [0.329, 1.82, 0, 0.043, 0, -0.59, 0],
    [1.164, 1.26, 0.121, 0, -0.242, -0.95, 0], [1.163, 0.96, 0.101, 0, -0.177, -0.88, 0],
    [0.916, 0.53, 0.069, 0, 0, -0.65, 0], [0.844, 0.55, 0.082, 0, 0, -0.54, 0],
    [0.889, 0, 0.138, 0, 0, -0.66, 0], [0.799, 0, 0.155, 0, 0, -0.55, 0],
    [0.797, 0, 0.151, 0, 0, -0.55, 0], [0.996, 0, 0.184, 0, -0.212, -0.66, 0.34],
    [1.014, 0, 0.191, 0, -0.280, -0.69, 0.44], [0.784, 0, 0.166, 0, -0.209, -0.53, 0.38],
    [0.536, 0, 0.176, -0.029, -0.163, 0, 0.27], [0.251, 0, 0.106, -0.022, 0, 0, 0],
    [0.125, 0, 0.046, -0.012, 0, 0, 0], [0, 0, 0, 0, 0, 0, 0]])
ISHERWOOD_CN = np.array([  # C0 C1 C2 C3 C4 C5
    [0, 0, 0, 0, 0, 0], [0.0596, 0.061, 0, 0, 0, -0.074], [0.1106, 0.204, 0, 0, 0, -0.170],
    [0.2258, 0.245, 0, 0, 0, -0.380], [0.2017, 0.457, 0, 0.0067, 0, -0.472],
    [0.1759, 0.573, 0, 0.0118, 0, -0.523], [0.1925, 0.480, 0, 0.0115, 0, -0.546],
    [0.2133, 0.315, 0, 0.0081, 0, -0.526], [0.1827, 0.254, 0, 0.0053, 0, -0.443],
    [0.2627, 0, 0, 0, 0, -0.508], [0.2102, 0, -0.0195, 0, 0.0335, -0.492],
    [0.1567, 0, -0.0258, 0, 0.0497, -0.457], [0.0801, 0, -0.0311, 0, 0.0740, -0.396],
    [-0.0189, 0, -0.0488, 0.0101, 0.1128, -0.420], [0.0256, 0, -0.0422, 0.0100, 0.0889, -0.463],
    [0.0552, 0, -0.0381, 0.0109, 0.0689, -0.476], [0.0881, 0, -0.0306, 0.0091, 0.0366, -0.415],
    [0.0851, 0, -0.0122, 0.0025, 0, -0.220], [0, 0, 0, 0, 0, 0]])


# ---------------------------------------------------------------------------
# pure functions
# ---------------------------------------------------------------------------

def wrap_pi(a):
    """Angle(s) wrapped to [-pi, pi)."""
    return np.mod(np.asarray(a, dtype=float) + np.pi, 2.0 * np.pi) - np.pi


def true_wind_velocity(speed_mps, from_rad):
    """Earth-frame air velocity ``(wx_north, wy_east)`` [m/s] of a wind from ``from_rad``."""
    speed = np.asarray(speed_mps, dtype=float)
    f = np.asarray(from_rad, dtype=float)
    return -speed * np.cos(f), -speed * np.sin(f)


def relative_wind(u, v, psi, current_x, current_y, speed_mps, from_rad):
    """Apparent wind speed [m/s] and angle [rad] it comes from (0 bow, + starboard).

    Parameters
    ----------
    u, v : array_like
        Through-water body velocities [m/s].
    psi : array_like
        Heading [rad].
    current_x, current_y : array_like
        Current velocity north, east [m/s] (the ship's ground velocity is
        through-water velocity plus current).
    speed_mps, from_rad : array_like
        True wind speed [m/s] and direction it comes from [rad, clockwise from north].
    """
    gx, gy = ground_velocity(u, v, psi, current_x, current_y)
    wx, wy = true_wind_velocity(speed_mps, from_rad)
    ua, va = earth_to_body(wx - gx, wy - gy, psi)   # air relative to the ship, body frame
    return np.hypot(ua, va), np.arctan2(-va, -ua)


def blendermann_coefficients(gamma, AF, AL, Loa, sL, sH, CDt, CDl_AF_bow, CDl_AF_stern,
                             delta, kappa):
    """Blendermann (1994) CX, CY, CK, CN in the body frame (module docstring).

    ``gamma`` [rad]: relative wind angle it comes from, 0 on the bow, + starboard.
    """
    gamma = wrap_pi(gamma)
    g = np.abs(gamma)
    sgn = -np.where(gamma >= 0, 1.0, -1.0)
    cdlaf = np.where(g <= np.pi / 2, CDl_AF_bow, CDl_AF_stern)
    cdl = cdlaf * AF / AL
    den = 1.0 - 0.5 * delta * (1.0 - cdl / CDt) * np.sin(2.0 * g) ** 2
    CX = -cdlaf * np.cos(g) / den
    CY = sgn * CDt * np.sin(g) / den
    HM = AL / Loa
    CK = kappa * (sH / HM) * CY
    CN = (sL / Loa - 0.18 * (g - np.pi / 2)) * CY
    return CX, CY, CK, CN


def isherwood_coefficients(gamma, Loa, B, AL, AF, A_SS, S, C, M):
    """Isherwood (1972) CX, CY, CN in the body frame (module docstring)."""
    gamma = wrap_pi(gamma)
    gd = np.degrees(np.abs(gamma))
    sgn = -np.where(gamma >= 0, 1.0, -1.0)

    def col(T, j):
        return np.interp(gd, _ISH_ANGLES, T[:, j])

    r_L = 2.0 * AL / Loa ** 2
    r_F = 2.0 * AF / B ** 2
    A = [col(ISHERWOOD_CX, j) for j in range(7)]
    Bc = [col(ISHERWOOD_CY, j) for j in range(7)]
    Cc = [col(ISHERWOOD_CN, j) for j in range(6)]
    CX = -(A[0] + A[1] * r_L + A[2] * r_F + A[3] * (Loa / B) + A[4] * (S / Loa)
           + A[5] * (C / Loa) + A[6] * M)
    CY = sgn * (Bc[0] + Bc[1] * r_L + Bc[2] * r_F + Bc[3] * (Loa / B) + Bc[4] * (S / Loa)
                + Bc[5] * (C / Loa) + Bc[6] * A_SS / AL)
    CN = sgn * (Cc[0] + Cc[1] * r_L + Cc[2] * r_F + Cc[3] * (Loa / B) + Cc[4] * (S / Loa)
                + Cc[5] * (C / Loa))
    return CX, CY, CN


def wind_loads(Vr, gamma, windage: "Windage", scale=1.0):
    """Body-frame loads ``(..., 4)`` [N, N, N m, N m] for apparent wind ``Vr``, ``gamma``."""
    w = windage
    q = 0.5 * w.rho_air * np.asarray(Vr, dtype=float) ** 2 * scale
    HM = w.AL_m2 / w.Loa_m
    if w.coefficients == "isherwood":
        CX, CY, CN = isherwood_coefficients(gamma, w.Loa_m, w.B_m, w.AL_m2, w.AF_m2,
                                            w.A_SS_m2, w.perimeter_m,
                                            0.5 * w.Loa_m - w.sL_m, w.masts)
        CK = CY * w.sH_m / HM
    else:
        CX, CY, CK, CN = blendermann_coefficients(gamma, w.AF_m2, w.AL_m2, w.Loa_m, w.sL_m,
                                                  w.sH_m, w.CDt, w.CDl_AF_bow,
                                                  w.CDl_AF_stern, w.delta, w.kappa)
    return np.stack([q * CX * w.AF_m2, q * CY * w.AL_m2, q * CK * w.AL_m2 * HM,
                     q * CN * w.AL_m2 * w.Loa_m], axis=-1)


# ---------------------------------------------------------------------------
# windage from the ship file
# ---------------------------------------------------------------------------

@dataclass(frozen=True)
class Windage:
    """Above-water geometry and coefficient set of a ship (SI; see module docstring)."""

    AF_m2: float
    AL_m2: float
    Loa_m: float
    B_m: float
    sL_m: float
    sH_m: float
    ship_type: str
    coefficients: str = "blendermann"
    CDt: float = 0.0
    CDl_AF_bow: float = 0.0
    CDl_AF_stern: float = 0.0
    delta: float = 0.0
    kappa: float = 0.0
    A_SS_m2: float = 0.0
    perimeter_m: float = 0.0
    masts: float = 1.0
    rho_air: float = RHO_AIR
    estimated: tuple = field(default_factory=tuple)

    def to_dict(self) -> dict:
        d = asdict(self)
        d["estimated"] = list(self.estimated)
        return d


def canonical_ship_type(name: str) -> str:
    key = str(name).strip().lower().replace(" ", "_").replace("-", "_")
    key = SHIP_TYPE_ALIASES.get(key, key)
    if key not in BLENDERMANN:
        raise InputError(f"unknown ship type {name!r} (known: {', '.join(sorted(BLENDERMANN))}; "
                         f"aliases: {', '.join(sorted(SHIP_TYPE_ALIASES))})")
    return key


def guess_ship_type(particulars: Mapping) -> str:
    """Ship type from the block coefficient: >= 0.78 tanker, <= 0.65 container ship, else cargo."""
    CB = particulars.get("CB")
    if CB is None:
        try:
            CB = (float(particulars["displacement_m3"])
                  / (float(particulars["Lpp_m"]) * float(particulars["B_m"]) * float(particulars["T_m"])))
        except (KeyError, ZeroDivisionError, TypeError):
            return "cargo_loaded"
    CB = float(CB)
    if CB >= 0.78:
        return "tanker_loaded"
    if CB <= 0.65:
        return "container_loaded"
    return "cargo_loaded"


def windage_from_ship(ship, overrides: Mapping | None = None) -> Windage:
    """The :class:`Windage` of ``ship`` from its ``windage:`` block and particulars.

    ``overrides`` (e.g. ``{'coefficients': 'isherwood'}`` from an environment
    spec) win over the ship file.  Every problem is reported with its key path.
    """
    block = dict(ship.windage or {})
    block.update({k: v for k, v in (overrides or {}).items() if v is not None})
    problems: list[str] = []
    for k, v in block.items():
        if k not in WINDAGE_KEYS:
            problems.append(f"windage.{k}: unknown key (known: {', '.join(sorted(WINDAGE_KEYS))})")
        elif k in ("ship_type", "coefficients", "notes"):
            if not isinstance(v, str):
                problems.append(f"windage.{k}: expected text, got {v!r}")
        elif not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
            problems.append(f"windage.{k}: expected a number, got {v!r}"
                            f"{yaml11_note(v, 'number')}")
        elif k not in ("sL_m",) and v < 0:
            problems.append(f"windage.{k}: must be >= 0, got {v!r}")
        elif k in ("AF_m2", "AL_m2", "Loa_m", "CDt", "rho_air_kgpm3") and v == 0:
            problems.append(f"windage.{k}: must be > 0, got {v!r}")
    est: list[str] = []
    part = ship.particulars
    try:
        st = block.get("ship_type")
        if st is None:
            st = guess_ship_type(part)
            est.append("ship_type")
        st = canonical_ship_type(st)
    except InputError as err:
        problems.append(f"windage.ship_type: {err}")
        st = "cargo_loaded"
    coef = str(block.get("coefficients", "blendermann")).strip().lower()
    if coef not in ("blendermann", "isherwood"):
        problems.append(f"windage.coefficients: {coef!r} is not blendermann or isherwood")
    if problems:
        raise InputError(problems=problems, source=ship.source)
    L = float(part["Lpp_m"])
    B = float(part["B_m"]) if "B_m" in part else None
    if "Loa_m" in block:
        Loa = float(block["Loa_m"])
    elif "Loa_m" in part:
        Loa = float(part["Loa_m"])
    else:
        Loa = 1.04 * L
        est.append("Loa_m")
    need = [k for k in ("AF_m2", "AL_m2", "sL_m", "sH_m") if k not in block]
    ratios = WINDAGE_ESTIMATES.get(st)
    vals = {k: float(block[k]) for k in ("AF_m2", "AL_m2", "sL_m", "sH_m") if k in block}
    if need:
        if ratios is None or B is None:
            why = ("particulars.B_m is missing" if B is None else
                   f"no estimate for ship type {st!r} (estimates exist for "
                   f"{', '.join(sorted(WINDAGE_ESTIMATES))})")
            raise InputError(f"windage.{need[0]}: missing and cannot be estimated: {why}; "
                             f"give windage.{', windage.'.join(need)}", source=ship.source)
        rL, rF, rx, rz = ratios
        vals.setdefault("AL_m2", rL * L * B)
        vals.setdefault("AF_m2", rF * B * B)
        vals.setdefault("sL_m", rx * L)
        vals.setdefault("sH_m", rz * vals["AL_m2"] / Loa)
        est += need
    if B is None:
        B = math.sqrt(vals["AF_m2"])      # only Isherwood's 2AF/B^2 uses it
        est.append("B_m")
    CDt, bow, stern, delta, kappa, _ = BLENDERMANN[st]
    HM = vals["AL_m2"] / Loa
    extra = {}
    for k, default in (("A_SS_m2", 0.2 * vals["AL_m2"]), ("perimeter_m", Loa + 4.0 * HM),
                       ("masts", 1.0)):
        if k in block:
            extra[k] = float(block[k])
        else:
            extra[k] = default
            if coef == "isherwood":
                est.append(k)
    return Windage(AF_m2=vals["AF_m2"], AL_m2=vals["AL_m2"], Loa_m=Loa, B_m=B,
                   sL_m=vals["sL_m"], sH_m=vals["sH_m"], ship_type=st, coefficients=coef,
                   CDt=float(block.get("CDt", CDt)), CDl_AF_bow=float(block.get("CDl_AF_bow", bow)),
                   CDl_AF_stern=float(block.get("CDl_AF_stern", stern)),
                   delta=float(block.get("delta", delta)), kappa=float(block.get("kappa", kappa)),
                   rho_air=float(block.get("rho_air_kgpm3", RHO_AIR)), estimated=tuple(est),
                   **extra)


# ---------------------------------------------------------------------------
# effects
# ---------------------------------------------------------------------------

_WINDAGE_OPTIONS = ("coefficients", "ship_type")


class _WindBase(Effect):
    needs_ship = True
    provides_forces = True

    def __init__(self, windage_options: Mapping | None = None, **params):
        super().__init__(**params)
        self.options = {k: v for k, v in (windage_options or {}).items() if v is not None}
        self.windage: Windage | None = None

    def bind(self, ship):
        new = self.with_params()
        new.windage = windage_from_ship(ship, self.options)
        new.bound = True
        return new

    def to_dict(self):
        d = super().to_dict()
        if self.windage is not None:
            d["windage"] = self.windage.to_dict()
        elif self.options:
            d["windage_options"] = dict(self.options)
        return d

    def _coef_text(self):
        w = self.windage
        if w is None:
            return self.options.get("coefficients", "blendermann")
        est = f"; estimated {', '.join(w.estimated)}" if w.estimated else ""
        return f"{w.coefficients.capitalize()}, {w.ship_type}{est}"


@register_effect
class Wind(_WindBase):
    """Steady true wind: ``speed_mps`` [m/s] from ``from_deg`` [deg]; ``scale`` multiplies the loads."""

    name = "wind"
    parameter_names = ("speed_mps", "from_deg", "scale")

    def __init__(self, speed_mps=0.0, from_deg=0.0, scale=1.0, windage_options=None,
                 beyond_still_air=False):
        super().__init__(windage_options, speed_mps=speed_mps, from_deg=from_deg, scale=scale)
        #: loads beyond those of the ship's own motion through still air (which a
        #: model fitted to trials has already absorbed into its resistance and
        #: damping): the wind a diagnosis adds to such a model
        self.beyond_still_air = bool(beyond_still_air)

    def forces(self, t, X, current):
        p = self.params
        Vr, gamma = relative_wind(X[:, IU], X[:, IV], X[:, IPSI], current[0], current[1],
                                  p["speed_mps"], np.radians(p["from_deg"]))
        loads = wind_loads(Vr, gamma, self.windage, p["scale"])
        if self.beyond_still_air:
            V0, g0 = relative_wind(X[:, IU], X[:, IV], X[:, IPSI], current[0], current[1], 0.0, 0.0)
            loads = loads - wind_loads(V0, g0, self.windage, p["scale"])
        return loads

    def mirrored(self):
        return self.with_params(from_deg=np.mod(-np.asarray(self.params["from_deg"]), 360.0))

    def to_dict(self):
        d = super().to_dict()
        d["convention"] = "from = direction the wind comes from, clockwise from north"
        return d

    def describe(self):
        p = self.params
        if np.ndim(p["speed_mps"]) or np.ndim(p["from_deg"]):
            return f"wind (per-member), {self._coef_text()}"
        s = "" if np.ndim(p["scale"]) == 0 and p["scale"] == 1.0 else ", scaled"
        return (f"wind {p['speed_mps']:.1f} m/s from {p['from_deg'] % 360:03.0f} deg "
                f"({self._coef_text()}{s})")

    @classmethod
    def from_config(cls, config, path):
        if isinstance(config, str):
            return parse_wind_text(config, path)
        if not isinstance(config, Mapping):
            raise InputError(f"{path}: expected a mapping (speed_mps:, from_deg:) or text SPEED@FROM")
        problems: list[str] = []
        check_keys(config, ("speed_mps", "speed_kn", "from_deg", "scale") + _WINDAGE_OPTIONS,
                   path, problems)
        if "speed_mps" in config and "speed_kn" in config:
            problems.append(f"{path}: give speed_mps or speed_kn, not both")
        kn = get_number(config, "speed_kn", path, problems, lo=0.0, required=False)
        speed = kn * KNOT if kn is not None else \
            get_number(config, "speed_mps", path, problems, lo=0.0)
        speed = speed_within(speed, MAX_WIND_MPS, _STRONGEST,
                             f"{path}.{'speed_kn' if kn is not None else 'speed_mps'}", problems)
        frm = get_number(config, "from_deg", path, problems, lo=0.0, hi=360.0)
        scale = get_number(config, "scale", path, problems, lo=0.0, required=False)
        opts = _windage_options(config, path, problems)
        if problems:
            raise InputError(problems=problems)
        return cls(speed, frm, 1.0 if scale is None else scale, windage_options=opts)

    @classmethod
    def from_flag(cls, text, flag):
        return parse_wind_text(text, flag)


def _windage_options(config, path, problems):
    opts = {}
    if "coefficients" in config:
        c = str(config["coefficients"]).strip().lower()
        if c not in ("blendermann", "isherwood"):
            problems.append(f"{path}.coefficients: {config['coefficients']!r} is not "
                            "blendermann or isherwood")
        opts["coefficients"] = c
    if "ship_type" in config:
        try:
            opts["ship_type"] = canonical_ship_type(config["ship_type"])
        except InputError as err:
            problems.append(f"{path}.ship_type: {err}")
    return opts


@register_effect
class WindSeries(_WindBase):
    """Logged true wind (replay): speed [m/s] and direction from [rad] at times [s].

    Interpolated linearly in the wind's velocity components (so that 359 -> 001
    deg passes through north); outside the log the end values hold.  The time
    axis is the engine's (a replay runs from t = 0 at the log's first sample:
    :func:`wind_from_trial` shifts it).  ``scale`` multiplies the loads.
    """

    name = "wind_series"
    parameter_names = ("scale",)

    def __init__(self, time_s, speed_mps, from_rad, scale=1.0, windage_options=None):
        super().__init__(windage_options, scale=scale)
        t, s, f = _clean_series(time_s, speed_mps, from_rad, "wind series")
        self.time_s = t
        self.wx, self.wy = true_wind_velocity(s, f)

    def true_wind(self, t):
        """Speed [m/s] and direction from [rad] at ``t`` [s]."""
        wx = np.interp(t, self.time_s, self.wx)
        wy = np.interp(t, self.time_s, self.wy)
        return np.hypot(wx, wy), np.arctan2(-wy, -wx)

    def forces(self, t, X, current):
        speed, frm = self.true_wind(t)
        Vr, gamma = relative_wind(X[:, IU], X[:, IV], X[:, IPSI], current[0], current[1],
                                  speed, frm)
        return wind_loads(Vr, gamma, self.windage, self.params["scale"])

    def prepare(self, times, B):
        return _TabulatedWind(self, times, B, *self.true_wind(times))

    def mirrored(self):
        new = self.with_params()
        new.wy = -self.wy
        return new

    def describe(self):
        sp = np.hypot(self.wx, self.wy)
        return (f"logged true wind ({self.time_s.size} samples, {sp.min():.1f}-{sp.max():.1f} m/s; "
                f"{self._coef_text()})")

    def to_dict(self):
        d = super().to_dict()
        sp = np.hypot(self.wx, self.wy)
        d.update(samples=int(self.time_s.size), mean_speed_mps=float(sp.mean()),
                 source="logged true wind")
        return d


@register_effect
class RelativeWindSeries(_WindBase):
    """Logged relative (apparent) wind (replay): the loads follow it directly.

    ``rel_angle_rad``: angle the apparent wind comes from, 0 on the bow, +
    starboard.  Interpolated in the apparent wind's body components.
    """

    name = "relative_wind"
    parameter_names = ("scale",)

    def __init__(self, time_s, rel_speed_mps, rel_angle_rad, scale=1.0, windage_options=None):
        super().__init__(windage_options, scale=scale)
        t, s, a = _clean_series(time_s, rel_speed_mps, rel_angle_rad, "relative wind series")
        self.time_s = t
        self.cx = s * np.cos(a)
        self.cy = s * np.sin(a)

    def apparent_wind(self, t):
        cx = np.interp(t, self.time_s, self.cx)
        cy = np.interp(t, self.time_s, self.cy)
        return np.hypot(cx, cy), np.arctan2(cy, cx)

    def forces(self, t, X, current):
        Vr, gamma = self.apparent_wind(t)
        out = wind_loads(np.full(X.shape[0], Vr), np.full(X.shape[0], gamma), self.windage,
                         self.params["scale"])
        return out

    def prepare(self, times, B):
        Vr, gamma = self.apparent_wind(times)
        loads = wind_loads(Vr, gamma, self.windage, 1.0)        # (n_grid, 4), unscaled
        return _TabulatedApparentWind(self, times, B, loads)

    def mirrored(self):
        new = self.with_params()
        new.cy = -self.cy
        return new

    def describe(self):
        return f"logged relative wind ({self.time_s.size} samples; {self._coef_text()})"

    def to_dict(self):
        d = super().to_dict()
        d.update(samples=int(self.time_s.size), source="logged relative wind")
        return d


class _TabulatedWind(PreparedEffect):
    """Logged true wind on the run's grid: the loads follow the ship's ground velocity."""

    def __init__(self, effect, times, B, speed, frm):
        super().__init__(effect, times, B)
        self.speed, self.frm = speed, frm

    def forces(self, k, X, current):
        e = self.effect
        Vr, gamma = relative_wind(X[:, IU], X[:, IV], X[:, IPSI], current[0], current[1],
                                  self.speed[k], self.frm[k])
        return wind_loads(Vr, gamma, e.windage, e.params["scale"])


class _TabulatedApparentWind(PreparedEffect):
    """Logged apparent wind on the run's grid: the loads are known in advance."""

    def __init__(self, effect, times, B, loads):
        super().__init__(effect, times, B)
        self.loads = loads

    def forces(self, k, X, current):
        scale = np.asarray(self.effect.params["scale"], dtype=float)
        return np.broadcast_to(self.loads[k], (X.shape[0], 4)) * scale[..., None]


def _clean_series(t, a, b, what):
    t = np.asarray(t, dtype=float)
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if not (t.shape == a.shape == b.shape and t.ndim == 1):
        raise InputError(f"{what}: time, speed and angle must be 1-D arrays of equal length")
    ok = np.isfinite(t) & np.isfinite(a) & np.isfinite(b)
    if ok.sum() < 1:
        raise InputError(f"{what}: no finite samples")
    t, a, b = t[ok], a[ok], b[ok]
    if np.any(np.diff(t) <= 0):
        raise InputError(f"{what}: time must be strictly increasing")
    return t, a, b


def wind_from_trial(trial, prefer: str = "true", t0: float | None = None,
                    windage_options: Mapping | None = None):
    """The logged wind of a :class:`~shipman.io.trial.Trial` as an effect, or None.

    ``prefer='true'`` uses the true wind (``wind_speed``, ``wind_from``) when
    logged, else the relative wind (``wind_rel_speed``, ``wind_rel_angle``);
    ``prefer='relative'`` the other way round.  Times are shifted so that the
    first sample is t = 0 (``t0`` overrides the origin), as in a replay.
    """
    ch = trial.channels
    origin = float(trial.time[0]) if t0 is None else float(t0)
    t = np.asarray(trial.time, float) - origin

    def has(*keys):
        return all(k in ch and np.any(np.isfinite(ch[k])) for k in keys)

    order = ("true", "relative") if prefer == "true" else ("relative", "true")
    for kind in order:
        if kind == "true" and has("wind_speed", "wind_from"):
            return WindSeries(t, ch["wind_speed"], ch["wind_from"], windage_options=windage_options)
        if kind == "relative" and has("wind_rel_speed", "wind_rel_angle"):
            return RelativeWindSeries(t, ch["wind_rel_speed"], ch["wind_rel_angle"],
                                      windage_options=windage_options)
    return None


@register_effect
class LoggedWind(_WindBase):
    """Placeholder for "the wind this trial log recorded" (``--wind logged``).

    :meth:`shipman.environment.Environment.for_trial` replaces it by
    :func:`wind_from_trial` of the log (``prefer``: ``'true'`` or
    ``'relative'``); simulating with it unresolved is an input error.
    """

    name = "logged_wind"
    parameter_names = ("scale",)

    def __init__(self, prefer="true", scale=1.0, windage_options=None):
        super().__init__(windage_options, scale=scale)
        if prefer not in ("true", "relative"):
            raise InputError(f"logged wind: prefer must be 'true' or 'relative', got {prefer!r}")
        self.prefer = prefer

    def resolve(self, trial):
        eff = wind_from_trial(trial, prefer=self.prefer, windage_options=self.options)
        if eff is None:
            raise InputError("--wind logged: the trial log has no wind channels (wind_speed_mps + "
                             "wind_from_deg, or wind_rel_speed_mps + wind_rel_deg)",
                             source=getattr(trial, "path", None))
        return eff.with_params(scale=self.params["scale"])

    def resolve_members(self, trials):
        """:meth:`resolve` for a batch whose member ``i`` replays ``trials[i]``."""
        return MemberWind.from_trials(trials, prefer=self.prefer, scale=self.params["scale"],
                                      windage_options=self.options)

    def forces(self, t, X, current):
        raise InputError("--wind logged needs a trial log to replay (--trial)")

    def mirrored(self):
        return self

    def describe(self):
        return f"logged wind ({self.prefer} wind channels of the trial log)"

    @classmethod
    def from_config(cls, config, path):
        if isinstance(config, str):
            return cls(prefer="relative" if "relative" in config else "true")
        raise InputError(f"{path}: expected 'logged' or 'logged relative'")


@register_effect
class MemberWind(_WindBase):
    """The logged wind of each batch member's own trial (several trials in one batch).

    ``series[i]`` is member ``i``'s :class:`WindSeries` or
    :class:`RelativeWindSeries` (members of one trial share the object);
    ``scale`` multiplies the loads (scalar or per member).
    """

    name = "member_wind"
    parameter_names = ("scale",)

    def __init__(self, series, scale=1.0, windage_options=None):
        super().__init__(windage_options, scale=scale)
        self.series = list(series)

    @classmethod
    def from_trials(cls, trials, prefer="true", scale=1.0, windage_options=None):
        """One wind per distinct trial (:func:`wind_from_trial`); a trial without wind
        channels is an input error naming it."""
        seen, series = {}, []
        for tr in trials:
            if id(tr) not in seen:
                eff = wind_from_trial(tr, prefer=prefer, windage_options=windage_options)
                if eff is None:
                    raise InputError("--wind logged: the trial log has no wind channels "
                                     "(wind_speed_mps + wind_from_deg, or wind_rel_speed_mps + "
                                     "wind_rel_deg)", source=getattr(tr, "path", None))
                seen[id(tr)] = eff
            series.append(seen[id(tr)])
        return cls(series, scale=scale, windage_options=windage_options)

    def prepare(self, times, B):
        if len(self.series) != B:
            raise InputError(f"member wind: {len(self.series)} series for a batch of {B}")
        speed = np.zeros((times.size, B))
        frm = np.zeros((times.size, B))
        loads = np.zeros((times.size, B, 4))
        apparent = np.zeros(B, bool)
        done = {}
        for i, e in enumerate(self.series):
            if id(e) not in done:
                if isinstance(e, RelativeWindSeries):
                    Vr, gamma = e.apparent_wind(times)
                    done[id(e)] = ("apparent", wind_loads(Vr, gamma, self.windage, 1.0))
                else:
                    done[id(e)] = ("true", e.true_wind(times))
            kind, val = done[id(e)]
            if kind == "apparent":
                apparent[i] = True
                loads[:, i] = val
            else:
                speed[:, i], frm[:, i] = val
        return _TabulatedMemberWind(self, times, B, speed, frm, loads, apparent)

    def forces(self, t, X, current):
        raise InputError("member wind is evaluated on a prepared grid only")

    def mirrored(self):
        return MemberWind([e.mirrored() for e in self.series], scale=self.params["scale"],
                          windage_options=self.options)

    def describe(self):
        return f"logged wind of each trial ({len({id(e) for e in self.series})} logs; {self._coef_text()})"


class _TabulatedMemberWind(PreparedEffect):
    def __init__(self, effect, times, B, speed, frm, loads, apparent):
        super().__init__(effect, times, B)
        self.speed, self.frm, self.loads, self.apparent = speed, frm, loads, apparent
        self.any_apparent = bool(apparent.any())
        self.all_apparent = bool(apparent.all())

    def forces(self, k, X, current):
        e = self.effect
        scale = np.asarray(e.params["scale"], dtype=float)
        if self.all_apparent:
            return self.loads[k] * scale[..., None]
        Vr, gamma = relative_wind(X[:, IU], X[:, IV], X[:, IPSI], current[0], current[1],
                                  self.speed[k], self.frm[k])
        out = wind_loads(Vr, gamma, e.windage, scale)
        if self.any_apparent:
            out = np.where(self.apparent[:, None], self.loads[k] * scale[..., None], out)
        return out


def parse_wind_text(text: str, flag: str = "--wind"):
    """``SPEED[UNIT]@FROM[,coef=...,type=...,scale=...]`` -> :class:`~shipman.environment.wind.Wind`."""
    head = text.split(",")[0].strip().lower() if isinstance(text, str) else ""
    logged = head in ("logged", "logged:true", "logged:relative")
    if not logged:
        speed, frm = speed_at(text, flag, "FROM", "15@300 (15 m/s from 300 deg), or logged",
                              limit=MAX_WIND_MPS, why=_STRONGEST)
    rest = text.split(",", 1)[1] if "," in text else ""
    opts, problems = flag_options(rest, flag)
    windage = {}
    scale = 1.0
    for k, v in opts.items():
        if k in ("coef", "coefficients"):
            if v.lower() not in ("blendermann", "isherwood"):
                problems.append(f"{flag}: coef={v!r} is not blendermann or isherwood")
            else:
                windage["coefficients"] = v.lower()
        elif k in ("type", "ship_type"):
            try:
                windage["ship_type"] = canonical_ship_type(v)
            except InputError as err:
                problems.append(f"{flag}: type: {err}")
        elif k == "scale":
            s = text_number(v, f"{flag}: {k}", problems, lo=0.0)
            scale = scale if s is None else s
        else:
            problems.append(f"{flag}: unknown option {k!r} (known: coef, type, scale)")
    if problems:
        raise InputError(problems=problems)
    if logged:
        return LoggedWind(prefer="relative" if head.endswith("relative") else "true", scale=scale,
                          windage_options=windage)
    return Wind(speed, frm, scale, windage_options=windage)
