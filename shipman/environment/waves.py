"""Waves: the mean (second-order) wave drift force on a manoeuvring ship.

Only the mean drift enters the manoeuvring equations (the two-time-scale
approach of Seo & Kim 2011, eq. 14: ``X_W, Y_W, N_W``); first-order motions
are not simulated.  Deep water throughout: ``k = omega^2 / g``, ``lambda = g T^2 /
(2 pi)``.

Angles
------
Waves are given by the direction they come *from* [deg, clockwise from north].
The **encounter angle** ``chi`` is the direction they travel *towards*,
relative to the bow, clockwise (towards starboard) positive:
``chi = from + 180 deg - psi``; chi = 180 deg head seas, 0 following seas,
90 deg waves travelling to starboard (coming from the port beam).

(a) Coefficient tables (ship file ``waves.drift_coefficients``)
    ``X_W = rho g zeta_a^2 (B^2/L) C_XW``, ``Y_W = rho g zeta_a^2 (B^2/L) C_YW``,
    ``N_W = rho g zeta_a^2 B^2 C_NW`` (forces made nondimensional like the
    added-resistance coefficient R_AW / (rho g zeta_a^2 B^2/L) of Liu &
    Papanikolaou 2020, the moment with one more L), with ``C(lambda/L, chi)``
    bilinearly interpolated (:func:`bilinear`); outside the table's lambda/L range
    the end values hold.  Body frame: X forward, Y starboard, N bow to
    starboard.  A table given for chi in [0, 180] is extended to the other side
    by port/starboard symmetry (C_XW even, C_YW and C_NW odd in chi).

(b) Semi-empirical (default without a table): the surge force is the added
    resistance of Liu & Papanikolaou (2020, the ITTC 2021 formula; motion-induced
    plus reflection part, any heading, at the ship's instantaneous speed
    through the water), ``X_W = -R_AW`` (:mod:`shipman.physics.added_resistance`);
    the sway force and yaw moment are those of the short-wave asymptotic
    formula (c).  Why the split: the asymptotic formula has no motion-induced
    part, which dominates the surge drift near lambda/L ~ 1 (the S-175 head-sea
    C_XW is -0.1 by (c) where strip theory -- the ShipX (VERES) S-175 results in
    Fossen's MSS toolbox, HYDRO/vessels_shipx/s175 -- gives -5 to -11 at
    Fn 0.12-0.25 and this formula -5.4 to -10.2);
    the lateral drift in beam and oblique seas is reflection-dominated (the
    ship barely moves laterally in short and moderate waves), so (c) is kept
    for Y_W, N_W -- it is the zero-speed, fully-reflecting limit and gives
    C_YW = 10.5 at lambda/L = 1 in beam seas for the S-175 (strip theory ~ 12).
    No motion-induced yaw moment or sway force is modelled.  The particulars:
    L, B, mean T, C_B, trim |T_aft - T_fore|, pitch radius of gyration
    ``particulars.kyy_m`` (default 0.25 L) and the lengths of entrance and run
    ``waves.entrance_length_m``, ``waves.run_length_m`` (default: where the
    waterline (offsets, else the generated one) reaches 99 % of the half
    breadth).  Speed: the surge velocity through the water ``u`` of each
    batch member (negative treated as zero).

(c) Short-wave asymptotic formula (Faltinsen et al. 1980; Sakamoto & Baba 1986)
    The incident wave is totally reflected by the waterline facing it::

        F = 1/2 rho g zeta_a^2 alpha(k T) ∮_illuminated sin^2(theta + beta) (-n) dl
        alpha = 1 - exp(-2 k T)          (finite-draught factor)

    with ``sin^2(theta + beta) = (k_hat . n)^2`` (k_hat the propagation direction,
    n the outward normal), integrated over the part of the waterline where
    ``k_hat . n < 0``; ``N = ∮ (x dF_y - y dF_x)``.  Zero-speed form (no forward
    speed correction).  The waterline comes from ship-file offsets
    (``waves.waterline``) or is generated from L, B and C_B
    (:func:`waterline_from_particulars`).  For a wall across the waves the
    force per unit length is ``1/2 rho g zeta_a^2`` (tested).

Ship file ``waves:`` block (all optional)::

    waves:
      method: table               # or semi-empirical, asymptotic; default: table if
                                  # drift_coefficients are given, else semi-empirical
      drift_coefficients:         # (a)
        lambda_over_L: [0.3, 0.5, 0.7, 1.0, 1.5]        # increasing
        chi_deg: [0, 45, 90, 135, 180]                   # increasing; [0, 180] = symmetric
        CXW: [[...5 values...], ...]                     # one row per lambda_over_L
        CYW: [[...], ...]
        CNW: [[...], ...]
        symmetric: true           # default: true when chi_deg lies within [0, 180]
        source: free text
      waterline:                  # (b), (c) offsets, symmetric port/starboard
        x_m: [-87.5, ..., 87.5]   # from midship, forward positive, increasing
        half_breadth_m: [0.0, ..., 0.0]
      finite_draught: true        # the (1 - exp(-2kT)) factor of (c)
      entrance_length_m: 60.0     # (b) bow to 99 % of the half breadth
      run_length_m: 50.0          # (b) stern to 99 % of the half breadth

Irregular, long-crested seas (JONSWAP or ITTC/Bretschneider spectrum)
    ``F = 2 ∫ S(omega) F_reg(omega) / zeta_a^2 domega`` (e.g. Faltinsen 1990,
    eq. 5.37), ``F_reg`` the regular-wave drift force; ``2 ∫ S domega = Hs^2/8``.
    The speed-dependent added resistance of (b) is integrated at every call on
    a coarser grid (:data:`N_OMEGA_SPEED` frequencies, 0.4-4 omega_p).

Effects on the propeller and rudder inflow (wave orbital velocities, added
resistance changing the propeller loading) are not modelled beyond what the
slower ship speed implies: the project's references give no formula usable
without first-order motions.

References
----------
Liu, S. and Papanikolaou, A. (2020). Regression analysis of experimental data
for added resistance in waves of arbitrary heading and development of a
semi-empirical formula. Ocean Eng. 206, 107357. doi:10.1016/j.oceaneng.2020.107357
(ITTC 2021, Recommended Procedure 7.5-02-07-02.2).
Faltinsen, O. M., Minsaas, K. J., Liapis, N. and Skjørdal, S. O. (1980).
Prediction of resistance and propulsion of a ship in a seaway. Proc. 13th
Symp. Naval Hydrodynamics, Tokyo, 505-529.
Sakamoto, T. and Baba, E. (1986). Minimization of resistance of slowly moving
full hull forms in short waves. Proc. 16th Symp. Naval Hydrodynamics, Berkeley.
Fossen, T. I. MSS toolbox, HYDRO/vessels_shipx/s175: ShipX (VERES) strip-theory
data of the S-175 (T 9.5 m, C_B 0.570).
Seo, M.-G. and Kim, Y. (2011). Numerical analysis on ship maneuvering coupled
with ship motion in waves. Ocean Eng. 38, 1934-1945. doi:10.1016/j.oceaneng.2011.09.023
Hasselmann, K. et al. (1973). Measurements of wind-wave growth and swell decay
during JONSWAP. Dtsch. Hydrogr. Z. A8(12).
ITTC (1978). Report of the Seakeeping Committee (two-parameter spectrum).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from ..errors import InputError
from ..state import IPSI, IU
from ..physics import added_resistance as aw
from ..validation import check_bool, check_keys, get_number, text_number, yaml11_note
from .effect import Effect, register_effect
from .grammar import flag_options

G = 9.81
#: the steepest waves, height over length: a Stokes wave breaks at H / lambda = 0.142
#: (Michell 1893), about 1/7; a sea's Hs / lambda_p stays well below it (DNV-RP-C205,
#: 2010, sec. 3.5.5.4: 1/15 at Tp <= 8 s).  Declared waves must be less steep; the
#: diagnosis' plausible waves too (docs/diagnosis.md)
BREAKING_STEEPNESS = 1.0 / 7.0

_trapz = getattr(np, "trapezoid", None) or getattr(np, "trapz")

WAVES_KEYS = ("method", "drift_coefficients", "waterline", "finite_draught", "entrance_length_m",
              "run_length_m", "notes")
METHODS = ("semi-empirical", "table", "asymptotic")
#: frequencies of the per-call spectral integral of the speed-dependent added resistance
N_OMEGA_SPEED = 160
TABLE_KEYS = ("lambda_over_L", "chi_deg", "CXW", "CYW", "CNW", "symmetric", "source", "notes")


# ---------------------------------------------------------------------------
# pure functions
# ---------------------------------------------------------------------------

def wavelength_from_period(T_s, g=G):
    """Deep-water wave length [m] of period ``T_s`` [s]."""
    return g * np.asarray(T_s, dtype=float) ** 2 / (2.0 * np.pi)


def period_from_wavelength(lam_m, g=G):
    return np.sqrt(2.0 * np.pi * np.asarray(lam_m, dtype=float) / g)


def encounter_angle(psi, from_rad):
    """Encounter angle chi [rad, 0..2pi): travel direction relative to the bow, + starboard."""
    return np.mod(np.asarray(from_rad, dtype=float) + np.pi - np.asarray(psi, dtype=float),
                  2.0 * np.pi)


def finite_draught_factor(k, T):
    """``alpha = 1 - exp(-2 k T)``, the finite-draught factor of the short-wave asymptotic
    formula (Faltinsen et al. 1980; Sakamoto & Baba 1986)."""
    return 1.0 - np.exp(-2.0 * np.asarray(k, dtype=float) * T)


def bilinear(xg, yg, Z, x, y):
    """Bilinear interpolation of ``Z[i, j] = f(xg[i], yg[j])`` at (x, y), clamped to the grid."""
    xg = np.asarray(xg, dtype=float)
    yg = np.asarray(yg, dtype=float)
    Z = np.asarray(Z, dtype=float)
    x = np.clip(np.asarray(x, dtype=float), xg[0], xg[-1])
    y = np.clip(np.asarray(y, dtype=float), yg[0], yg[-1])
    i = np.clip(np.searchsorted(xg, x, side="right") - 1, 0, max(xg.size - 2, 0))
    j = np.clip(np.searchsorted(yg, y, side="right") - 1, 0, max(yg.size - 2, 0))
    if xg.size == 1:
        tx = np.zeros_like(x)
        i1 = i
    else:
        tx = (x - xg[i]) / (xg[i + 1] - xg[i])
        i1 = i + 1
    if yg.size == 1:
        ty = np.zeros_like(y)
        j1 = j
    else:
        ty = (y - yg[j]) / (yg[j + 1] - yg[j])
        j1 = j + 1
    return ((1 - tx) * (1 - ty) * Z[i, j] + tx * (1 - ty) * Z[i1, j]
            + (1 - tx) * ty * Z[i, j1] + tx * ty * Z[i1, j1])


def jonswap(omega, Hs, Tp, gamma=3.3):
    """JONSWAP spectrum S(omega) [m^2 s] (DNV-RP-C205 form), normalised to m0 = Hs^2/16.

    ``S = A S_PM gamma^exp(-(omega - wp)^2 / (2 sigma^2 wp^2))``, sigma 0.07 / 0.09
    below / above the peak, ``S_PM = 5/16 Hs^2 wp^4 omega^-5 exp(-5/4 (wp/omega)^4)``;
    the normalisation is done numerically on a fine grid (instead of A = 1 - 0.287 ln gamma).
    """
    w = np.asarray(omega, dtype=float)
    wp = 2.0 * np.pi / Tp

    def shape(w):
        with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
            pm = np.where(w > 0, 5.0 / 16.0 * wp ** 4 * w ** -5.0 * np.exp(-1.25 * (wp / w) ** 4), 0.0)
            sig = np.where(w <= wp, 0.07, 0.09)
            pk = gamma ** np.exp(-((w - wp) ** 2) / (2.0 * sig ** 2 * wp ** 2))
        return np.nan_to_num(pm * pk)

    fine = np.linspace(0.05 * wp, 12.0 * wp, 20000)
    m0 = _trapz(shape(fine), fine)
    return Hs ** 2 / 16.0 * shape(w) / m0


def ittc_spectrum(omega, Hs, Tp):
    """ITTC two-parameter (Bretschneider / Pierson-Moskowitz) spectrum [m^2 s].

    ``S = 5/16 Hs^2 wp^4 omega^-5 exp(-5/4 (wp/omega)^4)``, ``wp = 2 pi / Tp``
    (the ITTC 1978 form in the mean period T1 = 0.772 Tp).
    """
    w = np.asarray(omega, dtype=float)
    wp = 2.0 * np.pi / Tp
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        S = np.where(w > 0, 5.0 / 16.0 * Hs ** 2 * wp ** 4 * w ** -5.0 * np.exp(-1.25 * (wp / w) ** 4), 0.0)
    return np.nan_to_num(S)


SPECTRA = {"jonswap": jonswap, "ittc": ittc_spectrum}


def waterline_from_particulars(L, B, CB, n=81):
    """A closed waterline polygon ``(x, y)`` [m] from L, B and C_B.

    Half-breadth ``y = B/2 (1 - |2x/L|^p)`` with ``p = C_WP / (1 - C_WP)`` so that
    its area coefficient is the waterplane coefficient ``C_WP = (1 + 2 C_B)/3``
    (a common estimate).  Fore-aft symmetric; pointed ends.  x from midship,
    forward positive; y to starboard.
    """
    cwp = min((1.0 + 2.0 * CB) / 3.0, 0.98)
    p = cwp / (1.0 - cwp)
    s = np.linspace(-1.0, 1.0, n)
    xi = np.sin(0.5 * np.pi * s)            # points clustered towards the ends
    x = 0.5 * L * xi
    hb = 0.5 * B * (1.0 - np.abs(xi) ** p)
    return closed_waterline(x, hb)


def closed_waterline(x, half_breadth):
    """Closed polygon: starboard side stern to bow, then port side back."""
    x = np.asarray(x, dtype=float)
    hb = np.asarray(half_breadth, dtype=float)
    X = np.concatenate([x, x[::-1][1:]])
    Y = np.concatenate([hb, -hb[::-1][1:]])
    return X, Y


@dataclass(frozen=True)
class Segments:
    """Waterline segments: midpoints ``xm, ym`` [m], outward normals ``nx, ny``, lengths ``dl`` [m]."""

    xm: np.ndarray
    ym: np.ndarray
    nx: np.ndarray
    ny: np.ndarray
    dl: np.ndarray


def waterline_segments(X, Y) -> Segments:
    """Segments of a closed polygon (either orientation; duplicate points dropped)."""
    X = np.asarray(X, dtype=float)
    Y = np.asarray(Y, dtype=float)
    if X[0] != X[-1] or Y[0] != Y[-1]:
        X = np.append(X, X[0])
        Y = np.append(Y, Y[0])
    dx, dy = np.diff(X), np.diff(Y)
    dl = np.hypot(dx, dy)
    keep = dl > 0
    area = 0.5 * np.sum(X[:-1] * Y[1:] - X[1:] * Y[:-1])
    sgn = 1.0 if area > 0 else -1.0          # counter-clockwise: outward = (ty, -tx)
    tx, ty = dx[keep] / dl[keep], dy[keep] / dl[keep]
    return Segments(xm=0.5 * (X[:-1] + X[1:])[keep], ym=0.5 * (Y[:-1] + Y[1:])[keep],
                    nx=sgn * ty, ny=-sgn * tx, dl=dl[keep])


def asymptotic_drift_integrals(chi, seg: Segments):
    """``∮_illuminated (k_hat . n)^2 (-n) dl`` and its moment, for travel direction ``chi``.

    Returns ``(GX, GY, GN)`` [m, m, m^2]; the drift force is
    ``1/2 rho g zeta_a^2 alpha (GX, GY, GN)``.  ``chi`` [rad] any shape.
    """
    chi = np.asarray(chi, dtype=float)
    kx = np.cos(chi)[..., None]
    ky = np.sin(chi)[..., None]
    c = kx * seg.nx + ky * seg.ny
    w = np.where(c < 0.0, c * c, 0.0) * seg.dl
    fx = -w * seg.nx
    fy = -w * seg.ny
    return fx.sum(-1), fy.sum(-1), (seg.xm * fy - seg.ym * fx).sum(-1)


@dataclass(frozen=True)
class DriftPieces:
    """:func:`asymptotic_drift_integrals` of one waterline, exactly, as pieces in ``chi``.

    A segment is lit while ``k_hat . n < 0``, so the lit set changes only where
    ``chi`` is a segment normal's direction plus or minus 90 deg; between two such
    breakpoints each integral is a quadratic form in ``(cos chi, sin chi)``.
    ``start`` [rad], increasing in [0, 2 pi): where each piece begins (the last
    runs on to the first plus 2 pi); ``coef (n, 3, 3)``: for GX, GY, GN the
    factors of ``cos^2 chi``, ``cos chi sin chi``, ``sin^2 chi``.  The same sums as
    the segment loop, regrouped: one lookup and nine products per angle instead
    of a pass over the segments (the replay's cost for a ship in waves).
    """

    start: np.ndarray
    coef: np.ndarray


def drift_pieces(seg: Segments) -> DriftPieces:
    """The pieces of :class:`DriftPieces` for the waterline ``seg``."""
    phi = np.arctan2(seg.ny, seg.nx)
    start = np.unique(np.mod(np.concatenate([phi + 0.5 * np.pi, phi - 0.5 * np.pi]), 2 * np.pi))
    mid = 0.5 * (start + np.append(start[1:], start[0] + 2 * np.pi))
    lit = (np.cos(mid)[:, None] * seg.nx + np.sin(mid)[:, None] * seg.ny) < 0.0
    # (k . n)^2 = kx^2 nx^2 + kx ky 2 nx ny + ky^2 ny^2; fx = -(k . n)^2 dl nx, ...
    basis = np.stack([seg.nx * seg.nx, 2.0 * seg.nx * seg.ny, seg.ny * seg.ny], axis=-1)
    ax, ay = -seg.dl * seg.nx, -seg.dl * seg.ny
    arms = np.stack([ax, ay, seg.xm * ay - seg.ym * ax])            # (3, n_seg)
    coef = np.einsum("ps,os,sb->pob", lit.astype(float), arms, basis)
    return DriftPieces(start=start, coef=coef)


def drift_integrals_from_pieces(chi, pieces: DriftPieces):
    """``(GX, GY, GN)`` of :func:`asymptotic_drift_integrals` from its pieces (same
    values to rounding); ``chi`` [rad] any shape."""
    chi = np.asarray(chi, dtype=float)
    i = np.searchsorted(pieces.start, np.mod(chi, 2 * np.pi), side="right") - 1
    c = pieces.coef[np.where(i < 0, pieces.start.size - 1, i)]      # (..., 3, 3)
    kx, ky = np.cos(chi), np.sin(chi)
    xx, xy, yy = kx * kx, kx * ky, ky * ky
    return tuple(c[..., o, 0] * xx + c[..., o, 1] * xy + c[..., o, 2] * yy for o in range(3))


def _spectral_grid(Tp, n=600):
    wp = 2.0 * np.pi / Tp
    return np.linspace(0.3 * wp, 6.0 * wp, n)


# ---------------------------------------------------------------------------
# drift-coefficient table
# ---------------------------------------------------------------------------

@dataclass(frozen=True)
class DriftTable:
    """C_XW, C_YW, C_NW on a (lambda/L, chi) grid; chi extended to a full circle."""

    lam_L: np.ndarray
    chi: np.ndarray            # [rad], increasing, spans 2 pi (periodic)
    CX: np.ndarray
    CY: np.ndarray
    CN: np.ndarray
    source: str = ""

    def at(self, lam_L, chi):
        chi = np.mod(np.asarray(chi, dtype=float) - self.chi[0], 2 * np.pi) + self.chi[0]
        return (bilinear(self.lam_L, self.chi, self.CX, lam_L, chi),
                bilinear(self.lam_L, self.chi, self.CY, lam_L, chi),
                bilinear(self.lam_L, self.chi, self.CN, lam_L, chi))


def drift_table_from_mapping(d: Mapping, path: str = "waves.drift_coefficients") -> DriftTable:
    """Validate and build a :class:`DriftTable` (all problems with key paths)."""
    problems: list[str] = []
    if not isinstance(d, Mapping):
        raise InputError(f"{path}: expected a mapping (lambda_over_L:, chi_deg:, CXW:, CYW:, CNW:)")
    for k in d:
        if k not in TABLE_KEYS:
            problems.append(f"{path}.{k}: unknown key (known: {', '.join(TABLE_KEYS)})")

    def vec(key):
        v = d.get(key)
        if v is None:
            problems.append(f"{path}.{key}: missing")
            return None
        try:
            a = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            problems.append(f"{path}.{key}: expected a list of numbers")
            return None
        if a.ndim != 1 or a.size < 1 or not np.all(np.isfinite(a)):
            problems.append(f"{path}.{key}: expected a non-empty list of finite numbers")
            return None
        if a.size > 1 and np.any(np.diff(a) <= 0):
            problems.append(f"{path}.{key}: must be strictly increasing")
            return None
        return a

    lam = vec("lambda_over_L")
    chi = vec("chi_deg")
    if lam is not None and np.any(lam <= 0):
        problems.append(f"{path}.lambda_over_L: values must be > 0")
    mats = {}
    for key in ("CXW", "CYW", "CNW"):
        v = d.get(key)
        if v is None:
            problems.append(f"{path}.{key}: missing (a list of rows, one per lambda_over_L)")
            continue
        try:
            a = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            problems.append(f"{path}.{key}: expected a list of rows of numbers")
            continue
        if lam is not None and chi is not None and a.shape != (lam.size, chi.size):
            problems.append(f"{path}.{key}: shape {a.shape}, expected ({lam.size}, {chi.size}) "
                            "= (len(lambda_over_L), len(chi_deg))")
            continue
        if not np.all(np.isfinite(a)):
            problems.append(f"{path}.{key}: non-finite values")
            continue
        mats[key] = a
    if chi is not None and (chi[0] < 0 or chi[-1] > 360):
        problems.append(f"{path}.chi_deg: values must be in [0, 360]")
    sym = d.get("symmetric")
    if chi is not None and sym is None:
        sym = bool(chi[-1] <= 180.0)
    if sym and chi is not None and chi[-1] > 180.0:
        problems.append(f"{path}.symmetric: true needs chi_deg within [0, 180]")
    if problems:
        raise InputError(problems=problems)
    CX, CY, CN = mats["CXW"], mats["CYW"], mats["CNW"]
    c = np.radians(chi)
    if sym:
        # mirror: C(2pi - chi): X even, Y and N odd
        m = c < np.pi - 1e-12
        inner = c[m][::-1]
        inner = inner[inner > 1e-12]
        idx = [list(c).index(v) for v in inner]
        c = np.concatenate([c, 2 * np.pi - inner])
        CX = np.concatenate([CX, CX[:, idx]], axis=1)
        CY = np.concatenate([CY, -CY[:, idx]], axis=1)
        CN = np.concatenate([CN, -CN[:, idx]], axis=1)
    # periodic closure at chi0 + 2 pi
    if c[-1] < c[0] + 2 * np.pi - 1e-12:
        c = np.append(c, c[0] + 2 * np.pi)
        CX = np.concatenate([CX, CX[:, :1]], axis=1)
        CY = np.concatenate([CY, CY[:, :1]], axis=1)
        CN = np.concatenate([CN, CN[:, :1]], axis=1)
    return DriftTable(lam_L=lam, chi=c, CX=CX, CY=CY, CN=CN, source=str(d.get("source", "")))


def waterline_from_mapping(d: Mapping, path: str = "waves.waterline"):
    """Closed waterline from offsets ``{x_m: [...], half_breadth_m: [...]}``."""
    problems: list[str] = []
    if not isinstance(d, Mapping):
        raise InputError(f"{path}: expected a mapping (x_m:, half_breadth_m:)")
    for k in d:
        if k not in ("x_m", "half_breadth_m", "notes"):
            problems.append(f"{path}.{k}: unknown key (known: x_m, half_breadth_m, notes)")
    try:
        x = np.asarray(d.get("x_m"), dtype=float)
        hb = np.asarray(d.get("half_breadth_m"), dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{path}: x_m and half_breadth_m must be lists of numbers")
    if x.ndim != 1 or hb.shape != x.shape or x.size < 3:
        problems.append(f"{path}: x_m and half_breadth_m must be lists of equal length (>= 3)")
    elif not (np.all(np.isfinite(x)) and np.all(np.isfinite(hb))):
        problems.append(f"{path}: non-finite offsets")
    else:
        if np.any(np.diff(x) <= 0):
            problems.append(f"{path}.x_m: must increase strictly from stern to bow")
        if np.any(hb < 0):
            problems.append(f"{path}.half_breadth_m: must be >= 0")
    if problems:
        raise InputError(problems=problems)
    return closed_waterline(x, hb)


def added_resistance_hull(ship, waterline=None, block: Mapping | None = None) -> aw.HullParticulars:
    """The :class:`~shipman.physics.added_resistance.HullParticulars` of ``ship``.

    L, B, mean T, C_B (``particulars.CB``, else displacement / (L B T)), trim
    ``|T_aft - T_fore|`` (0 unless both are given), ``kyy = particulars.kyy_m / L``
    (default 0.25), and the waterline angles of entrance and run from
    ``waves.entrance_length_m`` / ``waves.run_length_m``, else from ``waterline``
    (a closed polygon ``(X, Y)``; default: the ship file's offsets, else the one
    generated from L, B, C_B) where it first reaches 99 % of the half breadth.
    """
    part = ship.particulars
    block = dict(ship.waves or {}) if block is None else dict(block)
    L, B, T = float(part["Lpp_m"]), float(part["B_m"]), float(part["T_m"])
    CB = part.get("CB")
    if CB is None:
        CB = float(part.get("displacement_m3", ship.mass_kg / ship.rho)) / (L * B * T)
    CB = float(CB)
    trim = (abs(float(part["T_aft_m"]) - float(part["T_fore_m"]))
            if "T_aft_m" in part and "T_fore_m" in part else 0.0)
    kyy = float(part.get("kyy_m", 0.25 * L)) / L
    if waterline is None:
        waterline = (waterline_from_mapping(block["waterline"]) if "waterline" in block
                     else waterline_from_particulars(L, B, CB))
    X, Y = (np.asarray(a, dtype=float) for a in waterline)
    stbd = Y >= 0
    order = np.argsort(X[stbd], kind="stable")
    xs, hs = X[stbd][order], Y[stbd][order]
    LE, LR = aw.entrance_and_run_lengths(xs, hs)
    LE = float(block.get("entrance_length_m", LE))
    LR = float(block.get("run_length_m", LR))
    return aw.HullParticulars(L=L, B=B, T=T, CB=CB, kyy=kyy, trim_m=trim,
                              E1=float(aw.waterline_angle(B, max(LE, 1e-6 * L))),
                              E2=float(aw.waterline_angle(B, max(LR, 1e-6 * L))))


# ---------------------------------------------------------------------------
# the effect
# ---------------------------------------------------------------------------

@register_effect
class Waves(Effect):
    """Mean wave drift in regular or irregular long-crested waves.

    Parameters (``params``; scalars or per-member arrays): ``height_m`` — wave
    height H (regular; amplitude H/2) or significant height Hs (irregular)
    [m]; ``from_deg`` — direction the waves come from [deg]; ``scale`` —
    multiplies the drift loads.

    Options: regular waves take ``period_s`` or ``wavelength_m``; irregular
    seas ``spectrum`` (``'jonswap'`` or ``'ittc'``), ``peak_period_s`` and
    ``gamma`` (JONSWAP peak enhancement, default 3.3).  ``method``:
    ``'table'`` (ship file drift coefficients), ``'semi-empirical'`` (added
    resistance of Liu & Papanikolaou at the ship's speed; lateral force and
    yaw moment asymptotic), ``'asymptotic'`` (all three by the short-wave
    asymptotic formula, zero speed), or None (table if the ship file has
    one, else semi-empirical).

    :meth:`drift_force` evaluates the loads for arrays of encounter angle,
    height and speed (one per batch member), so a fit can scale them.
    """

    name = "waves"
    parameter_names = ("height_m", "from_deg", "scale")
    provides_forces = True
    needs_ship = True

    def __init__(self, height_m, from_deg=0.0, period_s=None, wavelength_m=None, spectrum=None,
                 peak_period_s=None, gamma=3.3, method=None, scale=1.0):
        super().__init__(height_m=height_m, from_deg=from_deg, scale=scale)
        if spectrum is None:
            if (period_s is None) == (wavelength_m is None):
                raise InputError("waves: give the period or the wave length (one of them)")
            if period_s is not None:
                wavelength_m = float(wavelength_from_period(period_s))
            else:
                period_s = float(period_from_wavelength(wavelength_m))
            if not (wavelength_m > 0):
                raise InputError("waves: period and wave length must be > 0")
        else:
            if spectrum not in SPECTRA:
                raise InputError(f"waves: unknown spectrum {spectrum!r} (known: {', '.join(SPECTRA)})")
            if peak_period_s is None or not peak_period_s > 0:
                raise InputError("waves: an irregular sea needs the peak period (> 0 s)")
        if method not in (None,) + METHODS:
            raise InputError(f"waves: unknown method {method!r} ({', '.join(METHODS)})")
        self.period_s = period_s
        self.wavelength_m = wavelength_m
        self.spectrum = spectrum
        self.peak_period_s = peak_period_s
        self.gamma = float(gamma)
        self.method = method
        self._k = None

    # --- binding -----------------------------------------------------------------
    def bind(self, ship):
        new = self.with_params()
        part = ship.particulars
        block = dict(ship.waves or {})
        problems = [f"waves.{k}: unknown key (known: {', '.join(WAVES_KEYS)})"
                    for k in block if k not in WAVES_KEYS]
        if problems:
            raise InputError(problems=problems, source=ship.source)
        L = float(part["Lpp_m"])
        T = float(part["T_m"])
        B = float(part["B_m"]) if "B_m" in part else None
        method = self.method or block.get("method")
        if method is None:
            method = "table" if "drift_coefficients" in block else "semi-empirical"
        if method not in METHODS:
            raise InputError(f"waves.method: {method!r} is not table or asymptotic or "
                             "semi-empirical", source=ship.source)
        for key in ("entrance_length_m", "run_length_m"):
            v = block.get(key)
            if v is not None and not (isinstance(v, (int, float)) and not isinstance(v, bool)
                                      and math.isfinite(v) and v > 0):
                problems.append(f"waves.{key}: must be a length > 0 [m], got {v!r}"
                                f"{yaml11_note(v, 'number')}")
        if "finite_draught" in block:
            check_bool("waves.finite_draught", block["finite_draught"], problems)
        if problems:
            raise InputError(problems=problems, source=ship.source)
        new.method_used = method
        new.L, new.T, new.rho, new.g = L, T, float(ship.rho), G
        new.waterline_source = None
        if method == "table":
            if "drift_coefficients" not in block:
                raise InputError("waves.drift_coefficients: missing (the table method needs them; "
                                 "or use method=asymptotic)", source=ship.source)
            if B is None:
                raise InputError("particulars.B_m: missing (the drift coefficients are "
                                 "normalised by B^2/L)", source=ship.source)
            try:
                new.table = drift_table_from_mapping(block["drift_coefficients"])
            except InputError as err:
                raise InputError(problems=err.problems, source=ship.source)
            new.B = B
            new._prepare_table()
        else:
            if "waterline" in block:
                try:
                    X, Y = waterline_from_mapping(block["waterline"])
                except InputError as err:
                    raise InputError(problems=err.problems, source=ship.source)
                new.waterline_source = "ship file offsets"
            else:
                if B is None:
                    raise InputError("particulars.B_m: missing (needed to generate a waterline)",
                                     source=ship.source)
                CB = part.get("CB")
                if CB is None:
                    CB = float(ship.particulars.get("displacement_m3", ship.mass_kg / ship.rho)) / (L * B * T)
                X, Y = waterline_from_particulars(L, B, float(CB))
                new.waterline_source = f"generated from L, B, CB = {float(CB):.3f}"
            new.B = B
            new.pieces = drift_pieces(waterline_segments(X, Y))
            new.finite_draught = bool(block.get("finite_draught", True))
            new._prepare_asymptotic()
            if method == "semi-empirical":
                new.hull = added_resistance_hull(ship, (X, Y), block)
                new._prepare_added_resistance()
        new.bound = True
        return new

    def _omega_grid(self):
        w = _spectral_grid(self.peak_period_s)
        S1 = SPECTRA[self.spectrum](w, 1.0, self.peak_period_s,
                                    **({"gamma": self.gamma} if self.spectrum == "jonswap" else {}))
        return w, S1

    def _prepare_table(self):
        tab = self.table
        if self.spectrum is None:
            lamL = self.wavelength_m / self.L
            self._amp2_factor = 0.25             # zeta_a^2 = (H/2)^2
            self._cols = [bilinear(tab.lam_L, tab.chi, C, np.full(tab.chi.size, lamL), tab.chi)
                          for C in (tab.CX, tab.CY, tab.CN)]
        else:
            w, S1 = self._omega_grid()
            lamL = 2 * np.pi * G / w ** 2 / self.L
            self._amp2_factor = 1.0              # Hs^2 times the integral below (Hs = 1)
            self._cols = []
            for C in (tab.CX, tab.CY, tab.CN):
                vals = bilinear(tab.lam_L, tab.chi, C, lamL[:, None], tab.chi[None, :])
                self._cols.append(2.0 * _trapz(S1[:, None] * vals, w, axis=0))

    def _prepare_asymptotic(self):
        fd = self.finite_draught
        if self.spectrum is None:
            k = 2 * np.pi / self.wavelength_m
            alpha = float(finite_draught_factor(k, self.T)) if fd else 1.0
            self._zeta2_factor = 0.25 * alpha              # zeta_a^2 alpha / H^2
        else:
            w, S1 = self._omega_grid()
            alpha = finite_draught_factor(w ** 2 / G, self.T) if fd else np.ones_like(w)
            self._zeta2_factor = 2.0 * float(_trapz(S1 * alpha, w))   # per Hs^2

    def _prepare_added_resistance(self):
        if self.spectrum is None:
            self._aw_omega = np.array([2.0 * np.pi / self.period_s])
            self._aw_weight = np.array([0.25])            # zeta_a^2 / H^2
        else:
            wp = 2.0 * np.pi / self.peak_period_s
            w = np.linspace(0.4 * wp, 4.0 * wp, N_OMEGA_SPEED)
            S1 = SPECTRA[self.spectrum](w, 1.0, self.peak_period_s,
                                        **({"gamma": self.gamma} if self.spectrum == "jonswap" else {}))
            weights = np.full(w.size, w[1] - w[0])        # trapezoid rule
            weights[[0, -1]] *= 0.5
            self._aw_omega = w
            self._aw_weight = 2.0 * S1 * weights          # 2 S(omega) domega per Hs^2

    def added_resistance_coefficient(self, chi, speed_mps):
        """Spectrum-weighted ``C_AW`` [-]: the surge drift is ``-rho g H^2 B^2/L`` times this.

        Regular waves: ``C_AW / 4`` (zeta_a = H/2); irregular: ``2 ∫ S C_AW domega``
        for Hs = 1 m.  ``chi`` [rad] and ``speed_mps`` broadcast (one per batch member).
        """
        chi, U = np.broadcast_arrays(np.asarray(chi, dtype=float), np.asarray(speed_mps, dtype=float))
        c = aw.added_resistance_coefficient(self._aw_omega, chi[..., None], U[..., None], self.hull,
                                            self.g)
        return (c * self._aw_weight).sum(-1)

    # --- forces ------------------------------------------------------------------
    def drift_force(self, chi, height_m, speed_mps=0.0):
        """Mean drift loads ``(..., 3)`` X [N], Y [N], N [N m].

        ``chi`` encounter angle [rad], ``height_m`` H or Hs [m], ``speed_mps`` the
        surge speed through the water [m/s] (used by the semi-empirical added
        resistance only); all broadcast, e.g. one value per batch member.
        """
        qx, q = self.load_factors(height_m)
        if self.method_used == "table":
            tab = self.table
            c = np.mod(np.asarray(chi, dtype=float) - tab.chi[0], 2 * np.pi) + tab.chi[0]
            CX, CY, CN = (np.interp(c, tab.chi, col) for col in self._cols)
            return np.stack(np.broadcast_arrays(q * CX / self.L, q * CY / self.L, q * CN), axis=-1)
        GX, GY, GN = drift_integrals_from_pieces(chi, self.pieces)
        if self.method_used == "semi-empirical":
            FX = qx * self.added_resistance_coefficient(chi, speed_mps)
        else:
            FX = q * GX
        return np.stack(np.broadcast_arrays(FX, q * GY, q * GN), axis=-1)

    def load_factors(self, height_m):
        """The factors that turn the drift method's coefficients into loads at wave
        height ``height_m`` [m] (H or Hs): ``(qx, q)``, ``qx`` [N] on the added-
        resistance coefficient C_AW (semi-empirical; else 0), ``q`` on the table's
        coefficients or the asymptotic integrals."""
        H2 = np.asarray(height_m, dtype=float) ** 2
        if self.method_used == "table":
            return np.zeros(()), self.rho * self.g * self._amp2_factor * H2 * self.B ** 2
        q = 0.5 * self.rho * self.g * self._zeta2_factor * H2
        qx = (-self.rho * self.g * H2 * self.B ** 2 / self.L if self.method_used == "semi-empirical"
              else np.zeros(()))
        return qx, q

    def forces(self, t, X, current):
        p = self.params
        chi = encounter_angle(X[:, IPSI], np.radians(p["from_deg"]))
        F = self.drift_force(chi, p["height_m"], X[:, IU]) \
            * np.asarray(p["scale"], dtype=float)[..., None]
        out = np.zeros((X.shape[0], 4))
        out[:, 0] = F[:, 0]
        out[:, 1] = F[:, 1]
        out[:, 3] = F[:, 2]
        return out

    # --- description -------------------------------------------------------------
    def mirrored(self):
        return self.with_params(from_deg=np.mod(-np.asarray(self.params["from_deg"]), 360.0))

    def to_dict(self):
        d = super().to_dict()
        d["convention"] = "from = direction the waves come from, clockwise from north"
        if self.spectrum is None:
            d.update(kind="regular", period_s=self.period_s, wavelength_m=self.wavelength_m)
        else:
            d.update(kind="irregular", spectrum=self.spectrum, peak_period_s=self.peak_period_s)
            if self.spectrum == "jonswap":
                d["gamma"] = self.gamma
        if self.bound:
            d["method"] = self.method_used
            d["wavelength_over_L"] = (None if self.wavelength_m is None
                                      else self.wavelength_m / self.L)
            if self.method_used in ("asymptotic", "semi-empirical"):
                d["waterline"] = self.waterline_source
                d["finite_draught"] = self.finite_draught
            if self.method_used == "semi-empirical":
                h = self.hull
                d["added_resistance"] = {
                    "formula": "Liu & Papanikolaou (2020), ITTC 2021", "CB": h.CB, "kyy_over_L": h.kyy,
                    "trim_m": h.trim_m, "entrance_angle_deg": math.degrees(h.E1),
                    "run_angle_deg": math.degrees(h.E2)}
            else:
                d["table_source"] = self.table.source
        elif self.method:
            d["method"] = self.method
        return d

    def describe(self):
        p = self.params
        try:
            H = float(p["height_m"])
            frm = float(p["from_deg"]) % 360
        except TypeError:
            return "waves (per-member parameters)"
        if self.spectrum is None:
            head = f"regular waves H {H:.2f} m, T {self.period_s:.1f} s (lambda {self.wavelength_m:.0f} m)"
        else:
            head = f"{self.spectrum.upper()} sea Hs {H:.2f} m, Tp {self.peak_period_s:.1f} s"
        how = ""
        if self.bound:
            how = {"table": ", drift from coefficient table",
                   "asymptotic": f", drift by the short-wave asymptotic formula "
                                 f"(waterline {self.waterline_source})",
                   "semi-empirical": ", added resistance by Liu & Papanikolaou (2020), lateral "
                                     "drift by the short-wave asymptotic formula"}[self.method_used]
        return f"{head} from {frm:03.0f} deg{how}"

    @classmethod
    def from_config(cls, config, path):
        if isinstance(config, str):
            return parse_waves_text(config, path)
        return parse_waves_mapping(config, path)

    @classmethod
    def from_flag(cls, text, flag):
        return parse_waves_text(text, flag)


_WAVE_FLAG_KEYS = ("h", "hs", "t", "tp", "lambda", "wavelength", "from", "spectrum", "gamma",
                   "method", "scale")


def parse_waves_text(text: str, flag: str = "--waves"):
    """``H=3,T=9,from=000`` (and the irregular form) -> :class:`~shipman.environment.waves.Waves`."""
    if not isinstance(text, str) or not text.strip():
        raise InputError(f"{flag}: expected key=value pairs, e.g. H=3,T=9,from=000")
    opts, problems = flag_options(text, flag)
    for k in opts:
        if k not in _WAVE_FLAG_KEYS:
            problems.append(f"{flag}: unknown key {k!r} (known: H, Hs, T, Tp, lambda, from, "
                            "spectrum, gamma, method, scale)")
    cfg: dict = {}
    num = {"h": ("height_m", 0.0, True), "hs": ("height_m", 0.0, True),
           "t": ("period_s", 0.0, True), "tp": ("peak_period_s", 0.0, True),
           "lambda": ("wavelength_m", 0.0, True), "wavelength": ("wavelength_m", 0.0, True),
           "from": ("from_deg", None, False), "gamma": ("gamma", 1.0, False),
           "scale": ("scale", 0.0, False)}
    for k, v in opts.items():
        if k in num:
            key, lo, lo_open = num[k]
            f = text_number(v, f"{flag}: {k}", problems, lo=lo, lo_open=lo_open,
                            hi=360.0 if k == "from" else None)
            if k == "from" and f is not None and f < 0:
                problems.append(f"{flag}: from must be in [0, 360] deg, got {v}")
                f = None
            if f is not None:
                if key in cfg:
                    problems.append(f"{flag}: give one of H/Hs, T/Tp, lambda/wavelength")
                cfg[key] = f
        elif k in ("spectrum", "method"):
            cfg[k] = v.lower()
    if "h" in opts and "hs" in opts:
        problems.append(f"{flag}: give H (regular) or Hs (irregular), not both")
    irregular = "hs" in opts or "tp" in opts or cfg.get("spectrum") not in (None, "regular")
    if cfg.get("spectrum") == "regular":
        cfg.pop("spectrum")
    if irregular:
        cfg.setdefault("spectrum", "jonswap")
        if "period_s" in cfg and "peak_period_s" not in cfg:
            cfg["peak_period_s"] = cfg.pop("period_s")
    if problems:
        raise InputError(problems=problems)
    return parse_waves_mapping(cfg, flag, flag_style=True)


_WAVE_KEYS = ("height_m", "period_s", "wavelength_m", "from_deg", "spectrum", "peak_period_s",
              "gamma", "method", "scale")


def parse_waves_mapping(config: Mapping, path: str = "environment.waves", flag_style=False):
    """Mapping -> :class:`~shipman.environment.waves.Waves` (keys in the module docstring)."""
    if not isinstance(config, Mapping):
        raise InputError(f"{path}: expected a mapping (height_m:, period_s:, from_deg:) or text "
                         "H=3,T=9,from=000")
    problems: list[str] = []
    sep = ": " if flag_style else "."

    def name(k):
        return {"height_m": "H", "period_s": "T", "wavelength_m": "lambda", "from_deg": "from",
                "peak_period_s": "Tp"}.get(k, k) if flag_style else k

    if not flag_style:
        check_keys(config, _WAVE_KEYS, path, problems)
    H = get_number(config, "height_m", path, problems, lo=0.0, required=False)
    if "height_m" not in config:
        problems.append(f"{path}{sep}{name('height_m')}: missing (wave height [m])")
    frm = get_number(config, "from_deg", path, problems, lo=0.0, hi=360.0, required=False)
    spectrum = config.get("spectrum")
    if spectrum is not None and spectrum not in SPECTRA:
        problems.append(f"{path}{sep}spectrum: {spectrum!r} is not one of {', '.join(SPECTRA)}")
    method = config.get("method")
    if method is not None and method not in ("table", "asymptotic", "semi-empirical"):
        problems.append(f"{path}{sep}method: {method!r} is not table or asymptotic or "
                        "semi-empirical")
    T = get_number(config, "period_s", path, problems, lo=0.0, lo_open=True, required=False)
    lam = get_number(config, "wavelength_m", path, problems, lo=0.0, lo_open=True, required=False)
    Tp = get_number(config, "peak_period_s", path, problems, lo=0.0, lo_open=True, required=False)
    gamma = get_number(config, "gamma", path, problems, lo=1.0, required=False)
    scale = get_number(config, "scale", path, problems, lo=0.0, required=False)
    if spectrum is None:
        if T is None and lam is None and "period_s" not in config and "wavelength_m" not in config:
            problems.append(f"{path}{sep}{name('period_s')}: missing (regular waves need the period "
                            f"{name('period_s')} or the wave length {name('wavelength_m')})")
        if T is not None and lam is not None:
            problems.append(f"{path}: give the period or the wave length, not both")
        if Tp is not None:
            problems.append(f"{path}{sep}{name('peak_period_s')}: a peak period needs a spectrum "
                            "(jonswap or ittc)")
    else:
        if Tp is None and "peak_period_s" not in config:
            problems.append(f"{path}{sep}{name('peak_period_s')}: missing (an irregular sea needs "
                            "the peak period)")
        if lam is not None or T is not None:
            problems.append(f"{path}: an irregular sea takes the peak period, not "
                            f"{name('period_s')}/{name('wavelength_m')}")
    steep = _steepness_problem(H, lam, T if spectrum is None else Tp, spectrum is not None, path)
    if steep:
        problems.append(steep)
    if problems:
        raise InputError(problems=problems)
    return Waves(H, 0.0 if frm is None else frm, period_s=T, wavelength_m=lam, spectrum=spectrum,
                 peak_period_s=Tp, gamma=3.3 if gamma is None else gamma, method=method,
                 scale=1.0 if scale is None else scale)


def _steepness_problem(H, lam, T, irregular: bool, where: str) -> str | None:
    """Why waves of height ``H`` [m] and length ``lam`` [m] (else of the deep-water
    length of period ``T`` [s]; a sea: ``Hs`` and the peak period) cannot exist, or
    None: at :data:`BREAKING_STEEPNESS` and steeper they break."""
    if H is None or (lam is None and T is None):
        return None
    length = float(lam if lam is not None else wavelength_from_period(T))
    if H < BREAKING_STEEPNESS * length:
        return None
    what = "Hs / lambda_p" if irregular else "H / lambda"
    return (f"{where}: {what} = {H:g} m / {length:.4g} m = {H / length:.3g} is at or beyond the "
            f"breaking limit 1/7 (such waves break); lower the height or make the waves longer")
