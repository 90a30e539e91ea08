"""Exact WGS84 conversions: geodetic <-> ECEF <-> local tangent plane (NED).

Trial logs give GNSS fixes as latitude/longitude; the rest of shipman works in a
local north-east-down frame (x north, y east, z down; docs/index.md and
docs/trial-logs.md).  These functions do the conversion exactly (no flat-earth
or spherical shortcut), so the only approximation left is the tangent plane
itself: a point 10 km away on the ellipsoid lies about 7.8 m *below* the plane
(``d`` > 0), while its ``n`` and ``e`` are the exact projections onto the plane.

All functions are pure, broadcast over numpy arrays and take angles in degrees
(latitude ``lat_deg``, longitude ``lon_deg``) and heights above the ellipsoid in
metres.  No validation is done here (NaN propagates); the trial reader checks
ranges at the boundary.

References
----------
NIMA TR8350.2 (2000), *Department of Defense World Geodetic System 1984*, 3rd ed.
(defining parameters a, 1/f).
"""

from __future__ import annotations

import numpy as np

#: WGS84 semi-major axis [m]
WGS84_A = 6378137.0
#: WGS84 flattening [-]
WGS84_F = 1.0 / 298.257223563
#: WGS84 semi-minor axis [m]
WGS84_B = WGS84_A * (1.0 - WGS84_F)
#: first eccentricity squared [-]
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)

__all__ = [
    "WGS84_A", "WGS84_B", "WGS84_E2", "WGS84_F",
    "geodetic_to_ecef", "ecef_to_geodetic", "ecef_to_ned", "ned_to_ecef",
    "geodetic_to_ned", "ned_to_geodetic", "prime_vertical_radius", "meridian_radius",
]


def prime_vertical_radius(lat_deg):
    """Radius of curvature in the prime vertical N(φ) [m]."""
    s = np.sin(np.radians(lat_deg))
    return WGS84_A / np.sqrt(1.0 - WGS84_E2 * s * s)


def meridian_radius(lat_deg):
    """Radius of curvature in the meridian M(φ) [m]."""
    s = np.sin(np.radians(lat_deg))
    return WGS84_A * (1.0 - WGS84_E2) / (1.0 - WGS84_E2 * s * s) ** 1.5


def geodetic_to_ecef(lat_deg, lon_deg, h_m=0.0):
    """Geodetic latitude, longitude [deg] and height [m] to ECEF X, Y, Z [m]."""
    lat = np.radians(np.asarray(lat_deg, dtype=float))
    lon = np.radians(np.asarray(lon_deg, dtype=float))
    h = np.asarray(h_m, dtype=float)
    n = prime_vertical_radius(np.degrees(lat))
    x = (n + h) * np.cos(lat) * np.cos(lon)
    y = (n + h) * np.cos(lat) * np.sin(lon)
    z = (n * (1.0 - WGS84_E2) + h) * np.sin(lat)
    return x, y, z


def ecef_to_geodetic(x, y, z, iterations: int = 8):
    """ECEF X, Y, Z [m] to geodetic latitude, longitude [deg] and height [m].

    Fixed-point iteration on latitude written without division by cos φ, so it
    is also exact at the poles; from the Bowring starting value it converges to
    below 1e-12 rad (sub-micrometre) in three or four steps for any point within a
    few hundred kilometres of the ellipsoid.  ``iterations`` steps are always done
    (vectorised, no data-dependent branching).
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    z = np.asarray(z, dtype=float)
    p = np.hypot(x, y)
    lon = np.arctan2(y, x)
    # Bowring's parametric starting value
    ep2 = WGS84_E2 / (1.0 - WGS84_E2)
    beta = np.arctan2(z * WGS84_A, p * WGS84_B)
    lat = np.arctan2(z + ep2 * WGS84_B * np.sin(beta) ** 3,
                     p - WGS84_E2 * WGS84_A * np.cos(beta) ** 3)
    for _ in range(iterations):
        s, c = np.sin(lat), np.cos(lat)
        n = WGS84_A / np.sqrt(1.0 - WGS84_E2 * s * s)
        h = p * c + z * s - WGS84_A * WGS84_A / n
        lat = np.arctan2(z, p * (1.0 - WGS84_E2 * n / (n + h)))
    s, c = np.sin(lat), np.cos(lat)
    n = WGS84_A / np.sqrt(1.0 - WGS84_E2 * s * s)
    h = p * c + z * s - WGS84_A * WGS84_A / n
    return np.degrees(lat), np.degrees(lon), h


def _rotation(lat0_deg, lon0_deg):
    """Rows: unit vectors north, east, down at the origin, in ECEF."""
    lat = np.radians(float(lat0_deg))
    lon = np.radians(float(lon0_deg))
    sl, cl = np.sin(lat), np.cos(lat)
    so, co = np.sin(lon), np.cos(lon)
    return np.array([
        [-sl * co, -sl * so, cl],   # north
        [-so, co, 0.0],             # east
        [-cl * co, -cl * so, -sl],  # down
    ])


def ecef_to_ned(x, y, z, lat0_deg, lon0_deg, h0_m=0.0):
    """ECEF [m] to north, east, down [m] in the tangent plane at the origin."""
    x0, y0, z0 = geodetic_to_ecef(lat0_deg, lon0_deg, h0_m)
    dx = np.asarray(x, dtype=float) - x0
    dy = np.asarray(y, dtype=float) - y0
    dz = np.asarray(z, dtype=float) - z0
    rot = _rotation(lat0_deg, lon0_deg)
    n = rot[0, 0] * dx + rot[0, 1] * dy + rot[0, 2] * dz
    e = rot[1, 0] * dx + rot[1, 1] * dy + rot[1, 2] * dz
    d = rot[2, 0] * dx + rot[2, 1] * dy + rot[2, 2] * dz
    return n, e, d


def ned_to_ecef(n, e, d, lat0_deg, lon0_deg, h0_m=0.0):
    """North, east, down [m] at the origin to ECEF [m] (inverse of :func:`ecef_to_ned`)."""
    x0, y0, z0 = geodetic_to_ecef(lat0_deg, lon0_deg, h0_m)
    rot = _rotation(lat0_deg, lon0_deg)
    n = np.asarray(n, dtype=float)
    e = np.asarray(e, dtype=float)
    d = np.asarray(d, dtype=float)
    x = x0 + rot[0, 0] * n + rot[1, 0] * e + rot[2, 0] * d
    y = y0 + rot[0, 1] * n + rot[1, 1] * e + rot[2, 1] * d
    z = z0 + rot[0, 2] * n + rot[1, 2] * e + rot[2, 2] * d
    return x, y, z


def geodetic_to_ned(lat_deg, lon_deg, h_m, lat0_deg, lon0_deg, h0_m=0.0):
    """Geodetic [deg, deg, m] to local NED [m] at the origin (lat0, lon0, h0)."""
    return ecef_to_ned(*geodetic_to_ecef(lat_deg, lon_deg, h_m), lat0_deg, lon0_deg, h0_m)


def ned_to_geodetic(n, e, d, lat0_deg, lon0_deg, h0_m=0.0):
    """Local NED [m] at the origin to geodetic latitude, longitude [deg], height [m].

    To put a horizontal track (n, e) back on the ellipsoid surface, pass the ``d``
    of the surface point: :func:`surface_down` gives it.
    """
    return ecef_to_geodetic(*ned_to_ecef(n, e, d, lat0_deg, lon0_deg, h0_m))


def surface_down(n, e, lat0_deg, lon0_deg, h0_m=0.0, h_m=0.0, iterations: int = 4):
    """The ``d`` [m] at which the point (n, e) of the tangent plane has height ``h_m``.

    Used to invert a horizontal track exactly: ``ned_to_geodetic(n, e,
    surface_down(n, e, ...), ...)`` gives the fixes whose NED ``n``, ``e`` are
    the given ones and whose height is ``h_m``.  Newton iteration on the height
    (dh/dd ≈ -1 near the origin), exact to well below a millimetre within 100 km.
    """
    n = np.asarray(n, dtype=float)
    e = np.asarray(e, dtype=float)
    # spherical first guess: the plane rises above the surface by ~ s^2 / (2R)
    d = (n * n + e * e) / (2.0 * WGS84_A) + (h0_m - np.asarray(h_m, dtype=float))
    for _ in range(iterations):
        _, _, h = ned_to_geodetic(n, e, d, lat0_deg, lon0_deg, h0_m)
        d = d + (h - h_m)
    return d


__all__.append("surface_down")
