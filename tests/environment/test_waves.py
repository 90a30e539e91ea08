"""Waves: the short-wave asymptotic drift against exact wall cases, tables, irregular
seas, and turning in regular waves (the circle drifts downwave, ~H^2)."""

import dataclasses
import math

import numpy as np
import pytest

from shipman.analysis.current_estimate import estimate_current_from_turn
from shipman.engine import Actuators, default_dt, simulate
from shipman.environment import Environment
from shipman.environment.waves import (Waves, asymptotic_drift_integrals, bilinear,
                                       closed_waterline, drift_integrals_from_pieces,
                                       drift_pieces, drift_table_from_mapping,
                                       encounter_angle, finite_draught_factor, ittc_spectrum,
                                       jonswap, wavelength_from_period,
                                       waterline_from_particulars, waterline_segments)
from shipman.errors import InputError
from shipman.io.ship import load_ship
from shipman.manoeuvres import approach_condition
from shipman.models import IN, IU, N_STATES, get_model
from shipman.programs import Constant

from _paths import SHIPS

RHO, G = 1025.0, 9.81


def _box(L=100.0, B=20.0):
    return closed_waterline(np.array([-L / 2, -L / 2 + 1e-9, L / 2 - 1e-9, L / 2]),
                            np.array([0.0, B / 2, B / 2, 0.0]))


def test_asymptotic_drift_on_a_box_is_the_wall_result():
    L, B = 100.0, 20.0
    seg = waterline_segments(*_box(L, B))
    # beam sea travelling to starboard: the port side (length L) reflects
    GX, GY, GN = asymptotic_drift_integrals(math.radians(90.0), seg)
    assert (GX, GY, GN) == pytest.approx((0.0, L, 0.0), abs=1e-6)
    # head sea: the bow (width B) reflects, force astern
    GX, GY, GN = asymptotic_drift_integrals(math.pi, seg)
    assert (GX, GY) == pytest.approx((-B, 0.0), abs=1e-6)
    # oblique 135 deg: sin^2 45 = 1/2 on the port side and on the bow
    GX, GY, GN = asymptotic_drift_integrals(math.radians(135.0), seg)
    assert (GX, GY, GN) == pytest.approx((-0.5 * B, 0.5 * L, 0.0), abs=1e-6)
    # in physical units: 1/2 rho g zeta^2 per metre of wall, times the draught factor
    k = 2 * np.pi / 50.0
    assert finite_draught_factor(k, 5.0) == pytest.approx(1 - math.exp(-2 * k * 5.0))


@pytest.mark.parametrize("waterline", ["box", "particulars"])
def test_drift_pieces_are_the_segment_sums(waterline):
    """The pieces in chi give the segment loop's integrals to rounding: at random angles
    of any sign and size, at every breakpoint and just either side of it (where a
    segment turns lit), and on a box whose walls light up all at once."""
    X, Y = _box() if waterline == "box" else waterline_from_particulars(175.0, 25.4, 0.56)
    seg = waterline_segments(X, Y)
    pieces = drift_pieces(seg)
    assert np.all(np.diff(pieces.start) > 0) and 0 <= pieces.start[0] and pieces.start[-1] < 2 * np.pi
    s = pieces.start
    chi = np.concatenate([np.random.default_rng(3).uniform(-20.0, 20.0, 5000), s, s + 1e-12,
                          s - 1e-12, s + 2 * np.pi, [0.0, math.pi, -math.pi, 2 * math.pi]])
    want = np.array(asymptotic_drift_integrals(chi, seg))
    got = np.array(drift_integrals_from_pieces(chi, pieces))
    force = np.abs(want[:2]).max()         # the moment's scale: that times the half length
    scale = np.array([[force], [force], [force * np.abs(X).max()]])
    assert np.all(np.abs(got - want) <= 1e-13 * scale)
    # the wall results come out of the pieces too
    if waterline == "box":
        assert np.array(drift_integrals_from_pieces(math.radians(135.0), pieces)) == pytest.approx(
            (-10.0, 50.0, 0.0), abs=1e-6)


def test_encounter_angle_convention():
    # waves from north on a ship heading north: head seas (chi 180)
    assert math.degrees(encounter_angle(0.0, 0.0)) == pytest.approx(180.0)
    # waves from the west on a ship heading north travel to starboard: chi 90
    assert math.degrees(encounter_angle(0.0, math.radians(270.0))) == pytest.approx(90.0)
    # following seas
    assert math.degrees(encounter_angle(math.radians(45.0), math.radians(225.0))) % 360 == pytest.approx(0.0)


def test_asymptotic_drift_of_a_ship_waterline_is_symmetric(tanker):
    w = Waves(2.0, 0.0, period_s=8.0).bind(tanker)
    chi = np.radians(np.arange(0.0, 361.0, 15.0))
    F = w.drift_force(chi, 2.0)
    Fm = w.drift_force(-chi, 2.0)
    np.testing.assert_allclose(Fm[:, 0], F[:, 0], atol=1e-6 * np.abs(F).max())
    np.testing.assert_allclose(Fm[:, 1:], -F[:, 1:], atol=1e-6 * np.abs(F).max())
    beam = w.drift_force(math.radians(90.0), 2.0)
    assert beam[1] > 0                                  # pushed the way the waves travel
    lam = wavelength_from_period(8.0)
    alpha = 1 - math.exp(-2 * (2 * math.pi / lam) * 18.46)
    # a full reflection along nearly the whole (parallel) length: of order 1/2 rho g zeta^2 L
    ratio = beam[1] / (0.5 * RHO * G * 1.0 * alpha * tanker.L)
    assert 0.85 < ratio < 1.0
    head = w.drift_force(math.pi, 2.0)
    assert head[0] < 0 and abs(head[1]) < 1e-6 * abs(head[0])


def test_bilinear_is_exact_for_bilinear_functions():
    xg = np.array([0.2, 0.5, 1.0, 2.0])
    yg = np.array([0.0, 1.0, 3.0])
    f = lambda x, y: 1.5 + 2 * x - 0.7 * y + 0.3 * x * y
    Z = f(xg[:, None], yg[None, :])
    x = np.array([0.3, 0.77, 1.9, 0.2, 3.0])
    y = np.array([0.1, 2.5, 0.4, 3.0, 1.0])
    np.testing.assert_allclose(bilinear(xg, yg, Z, x[:4], y[:4]), f(x[:4], y[:4]))
    assert bilinear(xg, yg, Z, 3.0, 1.0) == pytest.approx(f(2.0, 1.0))     # clamped


def _table_from_asymptotic(ship, lamL, chi_deg):
    rows = {k: [] for k in ("CXW", "CYW", "CNW")}
    L, B = ship.L, ship.particulars["B_m"]
    for ll in lamL:
        w = Waves(2.0, 0.0, wavelength_m=ll * L, method="asymptotic").bind(ship)
        F = w.drift_force(np.radians(chi_deg), 2.0)      # zeta_a = 1 m
        rows["CXW"].append(list(F[:, 0] / (RHO * G * B ** 2 / L)))
        rows["CYW"].append(list(F[:, 1] / (RHO * G * B ** 2 / L)))
        rows["CNW"].append(list(F[:, 2] / (RHO * G * B ** 2)))
    return {"lambda_over_L": list(lamL), "chi_deg": list(chi_deg), **rows,
            "source": "asymptotic formula (test)"}


def test_table_method_reproduces_its_nodes_and_extends_by_symmetry(tanker):
    lamL = [0.3, 0.5, 0.8, 1.2]
    chi = [0.0, 45.0, 90.0, 135.0, 180.0]
    ship = dataclasses.replace(tanker, waves={"drift_coefficients": _table_from_asymptotic(tanker, lamL, chi)})
    for ll in (0.5, 0.8):
        tab = Waves(3.0, 0.0, wavelength_m=ll * tanker.L).bind(ship)
        asy = Waves(3.0, 0.0, wavelength_m=ll * tanker.L, method="asymptotic").bind(ship)
        assert tab.method_used == "table" and asy.method_used == "asymptotic"
        for c in (45.0, 135.0, 225.0, 315.0, 180.0):        # 225, 315: mirrored columns
            np.testing.assert_allclose(tab.drift_force(math.radians(c), 3.0),
                                       asy.drift_force(math.radians(c), 3.0),
                                       rtol=1e-9, atol=1e-6)
    # the sway force is odd in chi: starboard-going and port-going waves push opposite ways
    tab = Waves(3.0, 0.0, wavelength_m=0.65 * tanker.L).bind(ship)
    a, b = tab.drift_force(math.radians(100.0), 3.0), tab.drift_force(math.radians(260.0), 3.0)
    assert a[0] == pytest.approx(b[0]) and a[1] == pytest.approx(-b[1]) and a[2] == pytest.approx(-b[2])


def test_table_normalisation(tanker):
    ship = dataclasses.replace(tanker, waves={"drift_coefficients": {
        "lambda_over_L": [0.5, 1.0], "chi_deg": [0.0, 180.0],
        "CXW": [[0.0, -2.0], [0.0, -2.0]], "CYW": [[0.0, 0.0], [0.0, 0.0]],
        "CNW": [[0.0, 0.0], [0.0, 0.0]]}})
    w = Waves(4.0, 0.0, period_s=10.0).bind(ship)       # zeta_a = 2 m
    B, L = tanker.particulars["B_m"], tanker.L
    assert w.drift_force(math.pi, 4.0)[0] == pytest.approx(-2.0 * RHO * G * 4.0 * B ** 2 / L)


def test_bad_tables_report_every_problem(tanker):
    with pytest.raises(InputError) as err:
        drift_table_from_mapping({"lambda_over_L": [1.0, 0.5], "chi_deg": [0, 90, 400],
                                  "CXW": [[1, 2]], "colour": "red"})
    msg = str(err.value)
    for part in ("colour: unknown key", "lambda_over_L: must be strictly increasing",
                 "chi_deg: values must be in [0, 360]", "CYW: missing", "CNW: missing"):
        assert part in msg
    ship = dataclasses.replace(tanker, waves={"method": "table"})
    with pytest.raises(InputError, match="drift_coefficients: missing"):
        Waves(1.0, 0.0, period_s=8.0).bind(ship)



@pytest.mark.parametrize("value", ["no", "off", "n", "false", 0])
def test_finite_draught_must_be_true_or_false(tanker, value):
    """It was bool(value): 'n' or 'false' (text) turned the factor on, silently; 'no',
    which PyYAML took for false, is text to the YAML 1.2 loader and refused as well."""
    ship = dataclasses.replace(tanker, waves={"finite_draught": value, "method": "asymptotic"},
                               source="ship.yaml")
    with pytest.raises(InputError) as e:
        Waves(3.0, 0.0, period_s=10.0).bind(ship)
    assert str(e.value).startswith(f"ship.yaml: waves.finite_draught: must be true or false, "
                                   f"got {value!r}")
    assert ("write true or false" in str(e.value)) == (value in ("no", "off", "n"))
    for ok in (True, False):
        w = Waves(3.0, 0.0, period_s=10.0).bind(dataclasses.replace(
            tanker, waves={"finite_draught": ok, "method": "asymptotic"}))
        assert w.finite_draught is ok

def test_spectra_integrate_to_hs_squared_over_16():
    w = np.linspace(0.01, 6.0, 60000)
    trap = getattr(np, "trapezoid", None) or getattr(np, "trapz")
    for S in (jonswap(w, 3.0, 9.0), jonswap(w, 3.0, 9.0, gamma=1.0), ittc_spectrum(w, 3.0, 9.0)):
        assert trap(S, w) == pytest.approx(9.0 / 16.0, rel=2e-3)
    # gamma = 1 is Pierson-Moskowitz
    np.testing.assert_allclose(jonswap(w, 3.0, 9.0, gamma=1.0), ittc_spectrum(w, 3.0, 9.0),
                               rtol=2e-3, atol=1e-6)


def test_irregular_drift_is_two_integral_S_C(tanker):
    # constant coefficients: F = rho g B^2/L C Hs^2/8 (2 int S = Hs^2/8)
    ship = dataclasses.replace(tanker, waves={"drift_coefficients": {
        "lambda_over_L": [0.1, 5.0], "chi_deg": [0.0, 90.0, 180.0],
        "CXW": [[1.0, 0.0, -3.0]] * 2, "CYW": [[0.0, 5.0, 0.0]] * 2, "CNW": [[0.0, 0.4, 0.0]] * 2}})
    w = Waves(3.0, 0.0, spectrum="jonswap", peak_period_s=10.0).bind(ship)
    B, L = tanker.particulars["B_m"], tanker.L
    F = w.drift_force(math.radians(90.0), 3.0)
    q = RHO * G * B ** 2 * 9.0 / 8.0
    assert F == pytest.approx([0.0, 5.0 * q / L, 0.4 * q], rel=5e-3, abs=1e-6 * q)
    # asymptotic without the draught factor: irregular Hs = regular of zeta_a^2 = Hs^2/8
    # (frequency-independent, so exact; the semi-empirical surge force is not)
    ship2 = dataclasses.replace(tanker, waves={"finite_draught": False, "method": "asymptotic"})
    irr = Waves(3.0, 0.0, spectrum="ittc", peak_period_s=10.0).bind(ship2)
    reg = Waves(3.0 / math.sqrt(2.0), 0.0, period_s=10.0).bind(ship2)
    np.testing.assert_allclose(irr.drift_force(2.0, 3.0), reg.drift_force(2.0, 3.0 / math.sqrt(2.0)),
                               rtol=5e-3)


def _turn_in_waves(ship, heights, rudder_deg, frm=0.0, lam_over_L=1.0):
    """35-deg turns of a batch (per-member wave height and rudder); drift per turn [m] and set."""
    model = get_model(ship.model)
    P = dict(model.parameters(ship))
    L = ship.L
    n0, u0 = approach_condition(ship, model, P)
    B = len(heights)
    env = Environment.for_ship(ship, [Waves(np.asarray(heights, float), frm,
                                            wavelength_m=lam_over_L * L)])
    x0 = np.zeros((B, N_STATES))
    x0[:, IU] = u0
    x0[:, IN] = n0
    res = simulate(model, P, x0, Constant(np.radians(rudder_deg), n0), 80 * L / u0,
                   default_dt(L, u0), Actuators.from_ship(ship), environment=env)
    assert all(s.ok for s in res.status)
    out = []
    for i in range(B):
        m = res.member(i)
        e = estimate_current_from_turn(m["time"], m["x"], m["y"], m["psi"])
        period = float(np.mean(e.pairs["t1_s"] - e.pairs["t0_s"]))
        out.append((e.speed_mps * period, e.set_deg))
    return out


def _angle(a, b):
    return (a - b + 180.0) % 360.0 - 180.0


def test_turning_in_regular_waves_drifts_downwave_with_height_squared():
    """S-175, 35-deg turn starting in head waves, lambda/L = 1, H/L = 1/100 and 1/50 (the
    conditions of the S-175 turning-in-waves tests Seo & Kim 2011 compare with): the circle
    drifts, turn after turn, roughly the way the waves travel, and the drift grows as H^2."""
    path = SHIPS / "s175.yaml"
    if not path.exists():
        pytest.skip("ships/s175.yaml not available yet")
    try:
        ship = load_ship(path)
    except InputError as err:
        pytest.skip(f"s175.yaml: {err}")
    L = ship.L
    H = [0.0, L / 100.0, L / 50.0, L / 100.0, L / 50.0]
    (d0, _), (d1, s1), (d2, s2), (p1, q1), (p2, q2) = _turn_in_waves(
        ship, H, [35.0, 35.0, 35.0, -35.0, -35.0])
    assert d0 < 0.01 * L                                 # calm water: the circles close
    downwave = 180.0                                     # waves from north travel south
    # starboard turns drift 34-38 deg clockwise of downwave, port turns the mirror image
    # (32-37 deg with the old, purely asymptotic surge drift)
    for s in (s1, s2):
        assert 0.0 < _angle(s, downwave) < 45.0
    for q in (q1, q2):
        assert -45.0 < _angle(q, downwave) < 0.0
    assert 3.3 < d2 / d1 < 4.7                           # measured 3.76 (H^2: 4)
    assert p2 == pytest.approx(d2, rel=1e-6)             # mirror image
    # with the Liu & Papanikolaou added resistance in its ITTC 2021 (SNNM) form (2.09 L and
    # 0.55 L with the mean draught and the former following-sea rule; 1.81 L and 0.48 L with
    # the asymptotic surge drift alone)
    assert 1.0 * L < d2 < 3.0 * L                        # measured 2.14 L per turn at H/L = 1/50
    assert 0.3 * L < d1 < 0.7 * L                        # measured 0.57 L at H/L = 1/100


def test_tanker_turning_in_waves_drift_grows_with_height_squared(tanker):
    """The Esso tanker: the same H^2 law; its drift is turned further from the wave
    direction (measured 96 deg clockwise of downwave in a starboard turn)."""
    L = tanker.L
    (d1, s1), (d2, s2), (p2, q2) = _turn_in_waves(tanker, [L / 100.0, L / 50.0, L / 50.0],
                                                  [35.0, 35.0, -35.0])
    assert 3.3 < d2 / d1 < 4.7                           # measured 4.51 (4.14 asymptotic only)
    assert 1.0 * L < d2 < 5.0 * L                        # measured 3.29 L per turn (2.67 before)
    assert _angle(s2, 180.0) > 0 > _angle(q2, 180.0)     # turned with the turn, both sides


def test_turning_in_waves_mirror_image():
    """A port turn in waves from 330 deg mirrors a starboard turn in waves from 030 deg."""
    ship = load_ship(SHIPS / "esso_190k.yaml")
    model = get_model(ship.model)
    P = model.symmetric_parameters(dict(model.parameters(ship)))
    n0, u0 = approach_condition(ship, model, P)
    x0 = np.zeros(N_STATES)
    x0[IU], x0[IN] = u0, n0
    env = Environment.for_ship(ship, [Waves(4.0, 30.0, period_s=10.0)])
    a = simulate(model, P, x0, Constant(math.radians(35), n0), 1200.0, 2.0,
                 Actuators.from_ship(ship), environment=env).member(0)
    b = simulate(model, P, x0, Constant(math.radians(-35), n0), 1200.0, 2.0,
                 Actuators.from_ship(ship), environment=env.mirrored()).member(0)
    assert env.mirrored()["waves"].params["from_deg"] == pytest.approx(330.0)
    np.testing.assert_allclose(b["x"], a["x"], atol=1e-8)
    np.testing.assert_allclose(b["y"], -a["y"], atol=1e-8)
    np.testing.assert_allclose(b["psi"], -a["psi"], atol=1e-12)


@pytest.mark.slow
def test_drift_direction_turns_with_the_wave_direction():
    """S-175, 35-deg starboard turns at Fn 0.15 in regular waves (lambda/L = 1, H/L = 1/50) from
    000, 090, 180 and 270 deg, one batch: the drift of the circle (IMO MSC/Circ.1053 pairs of
    positions 360 deg of heading apart) keeps its angle to the wave direction and its size.
    Measured: 2.620-2.622 L per turn, 30.6-30.7 deg clockwise of downwave for all four."""
    ship = load_ship(SHIPS / "s175.yaml")
    model = get_model(ship.model)
    P = dict(model.parameters(ship))
    L = ship.L
    U0 = 0.15 * math.sqrt(G * L)
    n0, u0 = approach_condition(ship, model, P, speed_kn=U0 * 3600.0 / 1852.0)
    froms = np.array([0.0, 90.0, 180.0, 270.0])
    env = Environment.for_ship(ship, [Waves(np.full(4, L / 50.0), froms, wavelength_m=L)])
    x0 = np.zeros((4, N_STATES))
    x0[:, IU] = u0
    x0[:, IN] = n0
    res = simulate(model, P, x0, Constant(math.radians(35.0), n0,
                                          stop_heading_change=math.radians(180 + 3 * 360 + 5)),
                   300 * L / u0, default_dt(L, u0), Actuators.from_ship(ship), environment=env)
    drift, rel = [], []
    for i, frm in enumerate(froms):
        m = res.member(i)
        e = estimate_current_from_turn(m["time"], m["x"], m["y"], m["psi"])
        period = float(np.mean(e.pairs["t1_s"] - e.pairs["t0_s"]))
        drift.append(e.speed_mps * period / L)
        rel.append(_angle(e.set_deg, frm + 180.0))
    # rotating the waves by 90 deg rotates the drift by 90 deg (+-10), same size (+-10 %)
    assert np.ptp(rel) < 10.0, rel
    assert 20.0 < np.mean(rel) < 45.0                    # clockwise of downwave in a starboard turn
    assert np.ptp(drift) < 0.1 * np.mean(drift), drift
    assert 1.5 < np.mean(drift) < 3.5
