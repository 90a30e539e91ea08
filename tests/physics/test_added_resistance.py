"""Added resistance in waves (Liu & Papanikolaou 2020 as ITTC 7.5-04-01-01.1 (2021) states it,
SNNM): the S-175 head-sea peaks against the ShipX (VERES) strip-theory data of Fossen's MSS
toolbox (HYDRO/vessels_shipx/s175), the published identities and the ITTC following-sea rule by
hand, values of an independent implementation (Johann426/sta.js), calm water, mirror symmetry."""

import math

import numpy as np
import pytest

from shipman.environment.waves import Waves, added_resistance_hull, closed_waterline
from shipman.io.ship import load_ship
from shipman.physics import added_resistance as aw

from _paths import SHIPS

G = aw.G
#: head-sea C_AW peaks of the S-175 at these Froude numbers: ShipX (VERES) strip theory,
#: MSS toolbox HYDRO/vessels_shipx/s175 (T 9.5 m, C_B 0.570)
S175_PEAKS = {0.0: 2.5, 0.124: 5.1, 0.186: 8.3, 0.248: 11.3}


@pytest.fixture(scope="module")
def s175():
    return load_ship(SHIPS / "s175.yaml")


@pytest.fixture(scope="module")
def hull(s175):
    return added_resistance_hull(s175)


def head_sea_peak(hull, Fn):
    """Peak of C_AW over lambda/L 0.3-2.0 in head seas, and where it is."""
    lam_L = np.linspace(0.3, 2.0, 681)
    w = np.sqrt(2.0 * np.pi * G / (lam_L * hull.L))
    c = aw.added_resistance_coefficient(w, math.pi, Fn * math.sqrt(G * hull.L), hull)
    i = int(np.argmax(c))
    return float(c[i]), float(lam_L[i])


@pytest.mark.parametrize("Fn", [0.124, 0.186, 0.248])
def test_s175_head_sea_peak_within_30_percent_of_reference(hull, Fn):
    """Measured with ships/s175.yaml (T 8.5 m, trim 1 m so T_max 9.0 m, C_B 0.562, k_yy 0.24 L,
    E1 9.6 deg): 5.69 at lambda/L 0.91, 8.51 at 1.02, 10.78 at 1.12 (reference 5.1, 8.3, 11.3)."""
    peak, where = head_sea_peak(hull, Fn)
    ref = S175_PEAKS[Fn]
    assert abs(peak / ref - 1.0) < 0.30, (Fn, peak, ref)
    assert 0.6 <= where <= 1.25                        # strip theory: peaks near lambda/L 0.6-1.1


#: the ShipX loading of the reference data (MSS s175.hyd: T 9.5 m, C_B 0.570, even keel, r55 42 m)
#: with E1, E2 from the ShipX hull offsets (S175.shipx_ship: 99 % of B/2 at 74 m from the bow, 58 m
#: from the stern)
S175_SHIPX = aw.HullParticulars(175.0, 25.4, 9.5, 0.570, 0.24, 0.0, E1=math.radians(9.68),
                                E2=math.radians(12.2))


@pytest.mark.xfail(strict=True, reason=(
    "limit of the formula at zero speed, not an implementation error: at U = 0 Liu & Papanikolaou "
    "(2016, 2020; ITTC 2021) have a2 = 0.0072, so the motion peak is 4 a1 0.0072 a3 (1.28 here, "
    "T_max 9.0 m; 1.17 at the ShipX loading T 9.5 m, C_B 0.570, even keel), and the reflection adds "
    "2.25/2 alpha_T sin^2 E1 (0.87/C_B) L/B = 0.18 (E1 9.6-9.7 deg, estimate and hull offsets "
    "agree); peak 1.46 (test loading) / 1.35 (ShipX loading) against ShipX (VERES) 2.48, "
    "-41 %/-46 %; 1.75 would need E1 = 15.6 / 17.5 deg"))
def test_s175_zero_speed_peak_within_30_percent_of_reference(hull):
    peak, _ = head_sea_peak(hull, 0.0)
    assert abs(peak / S175_PEAKS[0.0] - 1.0) < 0.30


def test_s175_zero_speed_peak_is_what_the_formula_gives(hull):
    """Pins the zero-speed values the xfail above refers to, at both loadings.
    ships/s175.yaml (T 8.5 m, trim 1 m, T_max 9.0 m, C_B 0.562): peak 1.46 near lambda/L 0.64.
    ShipX loading (T 9.5 m, C_B 0.570, even keel): 1.35 near 0.65, of which the motion part
    is exactly 4 a1 a2 with a2 = 0.0072 (a3 = 1)."""
    peak, where = head_sea_peak(hull, 0.0)
    assert peak == pytest.approx(1.46, abs=0.03)
    assert where == pytest.approx(0.64, abs=0.03)
    h = S175_SHIPX
    peak, where = head_sea_peak(h, 0.0)
    assert peak == pytest.approx(1.35, abs=0.03)
    assert where == pytest.approx(0.65, abs=0.03)
    assert h.T_max == h.T                                # even keel
    a1 = 60.3 * h.CB ** 1.34 * (4 * h.kyy) ** 2 * (0.87 / h.CB) / math.log(h.B / h.T)
    lam = np.linspace(0.3, 2.0, 681) * h.L
    motion = aw.motion_part(np.sqrt(2 * math.pi * G / lam), math.pi, 0.0, h)
    assert motion.max() == pytest.approx(4 * a1 * 0.0072, rel=1e-3)
    # the ShipX loading does not rescue the forward speeds either: still within 30 %
    for Fn, ref in list(S175_PEAKS.items())[1:]:
        assert abs(head_sea_peak(h, Fn)[0] / ref - 1.0) < 0.30


def test_head_sea_peak_grows_with_speed_and_moves_to_longer_waves(hull):
    peaks = [head_sea_peak(hull, Fn) for Fn in (0.0, 0.124, 0.186, 0.248)]
    assert all(a[0] < b[0] and a[1] < b[1] for a, b in zip(peaks, peaks[1:]))


def test_motion_peak_is_four_a1_a2_a3_by_hand():
    """At wbar = 1 the motion part is 4 a1 a2 a3; here evaluated by hand from the
    published formula for a trimmed S-175-like hull at Fn 0.186 in head seas: the draught in
    B/T is T_max = max(T_A, T_F) = T + trim/2 (ITTC 2021), the trim enters a3."""
    L, B, T, CB, kyy, trim = 175.0, 25.4, 9.5, 0.57, 0.25, 0.5
    h = aw.HullParticulars(L, B, T, CB, kyy, trim)
    Tm = T + trim / 2                                   # T_A 9.75 m, T_F 9.25 m
    assert h.T_max == Tm
    Fr = 0.186
    U = Fr * math.sqrt(G * L)
    a1 = 60.3 * CB ** 1.34 * 1.0 * (0.87 / CB) ** (1 + Fr) / math.log(B / Tm)
    a2 = Fr ** 1.5 * math.exp(-3.5 * Fr)
    a3 = 1 + 28.7 * math.atan(trim / L)
    # wbar = 1: omega sqrt(L/(2 pi g)) = 1 / (2.142 kyy^(1/3) shape heading)
    shape = (1 - 0.111 / CB * (math.log(B / Tm) - math.log(2.75))) * (CB / 0.65) ** 0.17
    heading = (-1.377 * Fr ** 2 + 1.157 * Fr) + 0.618
    w1 = 1.0 / (2.142 * kyy ** (1 / 3) * shape * heading) / math.sqrt(L / (2 * math.pi * G))
    assert aw.omega_bar(w1, math.pi, U, h) == pytest.approx(1.0, rel=1e-12)
    assert aw.motion_part(w1, math.pi, U, h) == pytest.approx(4 * a1 * a2 * a3, rel=1e-12)
    # and it is the maximum over frequency (zero slope on both branches)
    w = w1 * np.array([0.97, 0.99, 1.01, 1.03])
    assert np.all(aw.motion_part(w, math.pi, U, h) < 4 * a1 * a2 * a3)


def test_reflection_head_sea_zero_speed_by_hand():
    """Head seas, U = 0: both bow sides reflect, R = 2.25/2 rho g B zeta^2 alpha_T sin^2 E1 (0.87/C_B),
    alpha_T of T* = T_max (mean 9.0 m, trim 1 m: T_max 9.5 m).  Beam seas, U = 0: the bow side
    facing the waves reflects, the two stern sides (T* = T_max 4/5) subtract."""
    h = aw.HullParticulars(175.0, 25.4, 9.0, 0.57, 0.25, 1.0, E1=math.radians(12.0), E2=math.radians(15.0))
    Tm = 9.5
    lam = 0.5 * h.L
    w = math.sqrt(2 * math.pi * G / lam)

    def alpha_T(Ts):
        return 1 - math.exp(-4 * math.pi * (Ts / lam - Ts / (2.5 * h.L)))

    expect = 2.25 / 2 * alpha_T(Tm) * math.sin(h.E1) ** 2 * (0.87 / h.CB) * h.L / h.B
    assert aw.reflection_part(w, math.pi, 0.0, h) == pytest.approx(expect, rel=1e-12)
    beam = 2.25 / 4 * h.L / h.B * (alpha_T(Tm) * math.sin(h.E1 - math.pi / 2) ** 2
                                   - alpha_T(Tm * (4 + math.sqrt(abs(math.cos(math.pi / 2)))) / 5)
                                   * math.sin(h.E2 + math.pi / 2) ** 2)
    assert aw.reflection_part(w, math.pi / 2, 0.0, h) == pytest.approx(beam, rel=1e-12)
    # no reflection beyond lambda = 2.5 L (the draught factor is zero there)
    w_long = math.sqrt(2 * math.pi * G / (2.6 * h.L))
    assert aw.reflection_part(w_long, np.radians([0, 90, 180]), 5.0, h) == pytest.approx(0.0, abs=1e-15)


def test_following_sea_rule_for_the_motion_part():
    """ITTC 2021, alpha = 0 (the ITTC's 180 deg), worked by hand for a trimmed S-175-like hull at
    lambda/L 0.8: a1 = 60.3 C_B^1.34 (4 kyy)^2 (0.87/C_B)^p / ln(B/T_max) (head-sea form, positive),
    a2 = 0.0072 (2 U/c_g - 1) and p = 1 for U <= c_g = g/(2 omega), so the motion part at U = 0 is
    minus its head-sea value and zero at U = c_g/2; above c_g the head-sea a2 of
    Fr_rel = (U - c_g)/sqrt(g L) and p = 1 + Fr_rel from Fr_rel = 0.12.  For 0 < alpha < pi/2,
    a1 a2 is linear in alpha between following and beam seas, the frequency shape
    wbar^b1 exp(b1/d1 (1 - wbar^d1)) taken at the actual heading and speed."""
    L, B, T, CB, kyy, trim = 175.0, 25.4, 9.25, 0.57, 0.24, 0.5
    h = aw.HullParticulars(L, B, T, CB, kyy, trim)
    Tm = T + trim / 2
    tr = math.atan(trim / L)
    a3 = 1 + 28.7 * tr
    lam = 0.8 * L
    w = math.sqrt(2 * math.pi * G / lam)
    cg = G / (2 * w)

    def shape(alpha, U):
        Fr = U / math.sqrt(G * L)
        wbar = (2.142 * kyy ** (1 / 3) * math.sqrt(L / lam) * (CB / 0.65) ** 0.17
                * (1 - 0.111 / CB * (math.log(B / Tm) - math.log(2.75)))
                * ((-1.377 * Fr ** 2 + 1.157 * Fr) * abs(math.cos(alpha))
                   + 0.618 * (13 + math.cos(2 * alpha)) / 14))
        b1, d1 = ((11.0, 566 * (L * CB / B) ** -2.66) if wbar < 1
                  else (-8.5, -566 * (L / B) ** -2.66 * (4 - 125 * tr)))
        return 4 * a3 * wbar ** b1 * math.exp(b1 / d1 * (1 - wbar ** d1))

    base = 60.3 * CB ** 1.34 * (4 * kyy) ** 2 / math.log(B / Tm)
    a1_f = base * 0.87 / CB
    for U in (0.0, 0.25 * cg, 0.5 * cg, 0.9 * cg, cg):
        a2_f = 0.0072 * (2 * U / cg - 1)
        assert aw.motion_part(w, 0.0, U, h) == pytest.approx(a1_f * a2_f * shape(0.0, U),
                                                             rel=1e-12, abs=1e-15)
    m = aw.motion_part(w, 0.0, np.array([0.0, 0.5 * cg, cg, 1.2 * cg]), h)
    assert m[0] < 0 and m[1] == pytest.approx(0.0, abs=1e-15) and m[2] > 0 and m[3] > 0
    assert m[0] == pytest.approx(-aw.motion_part(w, math.pi, 0.0, h), rel=1e-12)
    # above the group velocity: Fr_rel 0.05 (p = 1) and 0.15 (p = 1.15)
    for Fr_rel, p in ((0.05, 1.0), (0.15, 1.15)):
        U = cg + Fr_rel * math.sqrt(G * L)
        a2 = 0.0072 + 0.1676 * Fr_rel if Fr_rel < 0.12 else Fr_rel ** 1.5 * math.exp(-3.5 * Fr_rel)
        assert aw.motion_part(w, 0.0, U, h) == pytest.approx(base * (0.87 / CB) ** p * a2 * shape(0.0, U),
                                                             rel=1e-12)
    # between following and beam seas
    U = 0.25 * cg
    Fr = U / math.sqrt(G * L)
    p_f = a1_f * 0.0072 * (2 * 0.25 - 1)
    p_beam = base / 3 * (0.0072 + 0.1676 * Fr)
    for deg in (30.0, 60.0):
        alpha = math.radians(deg)
        expect = (p_f + deg / 90.0 * (p_beam - p_f)) * shape(alpha, U)
        assert aw.motion_part(w, alpha, U, h) == pytest.approx(expect, rel=1e-12)
    # continuity in speed at c_g and in heading at beam seas
    c = aw.added_resistance_coefficient(w, 0.0, np.array([cg - 1e-7, cg + 1e-7]), h)
    assert abs(c[1] - c[0]) < 1e-5
    a = np.array([0.5 * np.pi - 1e-9, 0.5 * np.pi + 1e-9])
    assert np.ptp(aw.motion_part(w, a, 6.0, h)) < 1e-6


def test_finite_for_every_heading_speed_and_frequency(hull):
    w = np.geomspace(0.05, 5.0, 60)[:, None, None]
    a = np.radians(np.arange(-360.0, 361.0, 7.5))[None, :, None]
    U = np.array([-2.0, 0.0, 1e-9, 3.0, 6.2, 9.0, 15.0])[None, None, :]
    c = aw.added_resistance_coefficient(w, a, U, hull)
    assert c.shape == (60, a.size, 7) and np.all(np.isfinite(c))
    # astern speed counts as zero speed
    np.testing.assert_array_equal(c[..., 0], c[..., 1])
    # centre-plane symmetry of the pure function (the heading is folded into [0, pi])
    b = a + math.radians(0.37)
    c = aw.added_resistance_coefficient(w, b, U, hull)
    for mirror in (-b, 2 * np.pi - b):
        np.testing.assert_allclose(aw.added_resistance_coefficient(w, mirror, U, hull), c,
                                   rtol=1e-12, atol=1e-14)


def test_zero_in_calm_water(s175, hull):
    w = np.linspace(0.2, 2.0, 10)
    assert np.all(aw.added_resistance(0.0, w, np.radians(150.0), 6.0, hull) == 0.0)
    R1, R2 = (aw.added_resistance(z, 0.6, 2.5, 6.0, hull) for z in (0.5, 1.0))
    assert R2 == pytest.approx(4.0 * R1, rel=1e-12)
    for kw in ({"wavelength_m": 175.0}, {"spectrum": "jonswap", "peak_period_s": 10.0}):
        waves = Waves(0.0, 30.0, **kw).bind(s175)
        chi = np.radians(np.arange(0.0, 360.0, 15.0))
        F = waves.drift_force(chi, 0.0, np.full(chi.size, 6.0))
        assert np.all(F == 0.0)
    # and it grows as H^2 from there
    waves = Waves(1.0, 0.0, wavelength_m=175.0).bind(s175)
    F1, F2 = (waves.drift_force(math.radians(160.0), H, 6.0) for H in (1e-3, 2e-3))
    np.testing.assert_allclose(F2, 4.0 * F1, rtol=1e-12)


@pytest.mark.parametrize("kw", [{"wavelength_m": 175.0}, {"wavelength_m": 122.5},
                                {"spectrum": "jonswap", "peak_period_s": 9.0}])
def test_mirrored_headings_surge_even_sway_and_yaw_odd(s175, kw):
    waves = Waves(3.5, 0.0, **kw).bind(s175)
    chi = np.radians(np.arange(0.0, 360.0, 5.0) + 0.37)
    U = np.linspace(0.0, 8.0, chi.size)                 # one speed per member
    H = np.linspace(0.5, 4.0, chi.size)
    F = waves.drift_force(chi, H, U)
    Fm = waves.drift_force(2.0 * np.pi - chi, H, U)
    scale = np.abs(F).max(axis=0)
    assert F.shape == (chi.size, 3)
    np.testing.assert_allclose(Fm[:, 0], F[:, 0], rtol=0, atol=1e-12 * scale[0])
    for k in (1, 2):
        np.testing.assert_allclose(Fm[:, k], -F[:, k], rtol=0, atol=1e-12 * scale[k])
    # the same through the environment's mirror image (from_deg -> -from_deg, psi -> -psi)
    X = np.zeros((chi.size, 10))
    X[:, 0] = U
    X[:, 5] = np.radians(np.linspace(-170, 170, chi.size))
    w2 = waves.with_params(from_deg=np.linspace(0.0, 350.0, chi.size), height_m=H)
    Xm = X.copy()
    Xm[:, 5] = -X[:, 5]
    a, b = w2.forces(0.0, X, None), w2.mirrored().forces(0.0, Xm, None)
    np.testing.assert_allclose(b[:, 0], a[:, 0], rtol=1e-12, atol=1e-12 * np.abs(a[:, 0]).max())
    for k in (1, 3):
        np.testing.assert_allclose(b[:, k], -a[:, k], rtol=1e-12, atol=1e-12 * np.abs(a[:, k]).max())


def test_the_surge_drift_replaces_the_asymptotic_one(s175):
    """Head seas, lambda/L = 1, Fn 0.15: C_XW = X/(rho g zeta^2 B^2/L) about -6 (was -0.1 by the
    short-wave asymptotic formula, which has no motion-induced part); lateral loads unchanged."""
    L, B = s175.L, s175.particulars["B_m"]
    q = 1025.0 * G * 1.0 * B ** 2 / L                   # zeta_a = 1 m
    U = 0.15 * math.sqrt(G * L)
    new = Waves(2.0, 0.0, wavelength_m=L).bind(s175)
    old = Waves(2.0, 0.0, wavelength_m=L, method="asymptotic").bind(s175)
    assert new.method_used == "semi-empirical"
    cx_new = new.drift_force(math.pi, 2.0, U)[0] / q
    cx_old = old.drift_force(math.pi, 2.0, U)[0] / q
    assert -8.0 < cx_new < -4.0 and -0.5 < cx_old < 0.0
    for c in np.radians([30.0, 90.0, 135.0]):
        np.testing.assert_allclose(new.drift_force(c, 2.0, U)[1:], old.drift_force(c, 2.0, U)[1:])
    # tables still override it
    import dataclasses
    tab = dataclasses.replace(s175, waves={"drift_coefficients": {
        "lambda_over_L": [0.5, 1.5], "chi_deg": [0.0, 180.0], "CXW": [[0.0, -2.0]] * 2,
        "CYW": [[0.0, 0.0]] * 2, "CNW": [[0.0, 0.0]] * 2}})
    w = Waves(2.0, 0.0, wavelength_m=L).bind(tab)
    assert w.method_used == "table" and w.drift_force(math.pi, 2.0, U)[0] / q == pytest.approx(-2.0)


def test_irregular_added_resistance_is_the_spectral_integral(s175):
    """2 int S C_AW domega on the 160-point grid against a 40000-point reference: within 2 %."""
    from shipman.environment.waves import jonswap
    waves = Waves(1.0, 0.0, spectrum="jonswap", peak_period_s=10.0).bind(s175)
    chi = np.radians([0.0, 60.0, 120.0, 180.0])
    got = waves.added_resistance_coefficient(chi, 6.0)
    w = np.linspace(0.05, 5.0, 40000)
    S = jonswap(w, 1.0, 10.0)
    trap = getattr(np, "trapezoid", None) or getattr(np, "trapz")
    ref = [trap(2 * S * aw.added_resistance_coefficient(w, c, 6.0, waves.hull), w) for c in chi]
    np.testing.assert_allclose(got, ref, rtol=0.02)


def test_entrance_and_run_from_offsets():
    # half breadth rises linearly over 40 m at the stern and 60 m at the bow, B/2 = 10 m
    x = np.array([-100.0, -60.0, 40.0, 100.0])
    hb = np.array([0.0, 10.0, 10.0, 0.0])
    LE, LR = aw.entrance_and_run_lengths(x, hb)
    assert LE == pytest.approx(0.99 * 60.0) and LR == pytest.approx(0.99 * 40.0)
    assert aw.waterline_angle(20.0, 0.99 * 60.0) == pytest.approx(math.atan(10.0 / 60.0))


def test_hull_particulars_from_the_ship_file(s175):
    h = added_resistance_hull(s175)
    assert (h.L, h.B, h.T, h.trim_m) == (175.0, 25.4, 8.5, 1.0)
    assert h.T_max == 9.0                               # T_A 9.0 m, T_F 8.0 m
    assert h.CB == pytest.approx(21222.0 / (175.0 * 25.4 * 8.5))
    assert h.kyy == pytest.approx(0.24)
    assert 5.0 < math.degrees(h.E1) < 20.0
    import dataclasses
    part = dict(s175.particulars)
    part.pop("kyy_m")
    given = dataclasses.replace(s175, particulars=part, waves={"entrance_length_m": 50.0,
                                                               "run_length_m": 40.0})
    h2 = added_resistance_hull(given)
    assert h2.kyy == 0.25
    assert h2.E1 == pytest.approx(math.atan(0.495 * 25.4 / 50.0))
    assert h2.E2 == pytest.approx(math.atan(0.495 * 25.4 / 40.0))
    X, Y = closed_waterline([-87.5, 0.0, 87.5], [0.0, 12.7, 0.0])
    h3 = added_resistance_hull(s175, (X, Y))
    assert h3.E1 == pytest.approx(math.atan(0.495 * 25.4 / (0.99 * 87.5)))


# --- an independent implementation of the ITTC (2021) statement, SNNM -----------------------------

def test_matches_an_independent_implementation_of_snnm():
    """Values of the executed snnm() of Johann426/sta.js (index.js; ITTC convention 0 deg = head
    seas, speed in knots, g = 9.80665, coefficient there R / (4 rho g zeta^2 B^2/L), here times 4)
    for L 175, B 25.4, T_F 8.0, T_A 9.0, C_B 0.562, kyy 0.24, E1 9.6 deg, E2 12.0 deg: five of
    the 441 points over lambda/L 0.3-2, 0-20 kn and all headings that agreed to 1e-13."""
    h = aw.HullParticulars(175.0, 25.4, 8.5, 0.562, 0.24, 1.0, E1=math.radians(9.6),
                           E2=math.radians(12.0))
    g = 9.80665
    cases = [  # lambda/L, knots, deg off the bow (from), motion, reflection
        (0.9, 16, 0, 6.930568230326525, 0.5493779592573719),
        (0.5, 6, 90, 0.6999584688670878, 0.7926387064278193),
        (1.1, 12, 120, 0.11508014952833942, -0.04378462095958535),
        (1.5, 20, 150, 0.3275499723360036, -0.07472705709705989),
        (0.7, 0, 180, -1.1074579417114494, -0.16269894197479567)]
    for lamL, kn, deg, motion, refl in cases:
        w = math.sqrt(2 * math.pi * g / (lamL * h.L))
        U, alpha = kn * 1852 / 3600, math.pi - math.radians(deg)
        assert aw.motion_part(w, alpha, U, h, g) == pytest.approx(motion, rel=1e-10)
        assert aw.reflection_part(w, alpha, U, h, g) == pytest.approx(refl, rel=1e-10)
