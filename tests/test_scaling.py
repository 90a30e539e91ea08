"""Froude scaling (shipman.scaling): the similarity laws, each ITTC-78 correction, the record.

Oracle: with no corrections, the scaled ship's turn is the model's turn with times
x sqrt(lambda) and distances x lambda (the nondimensional coefficients carry over).
"""

import math
from pathlib import Path

from dataclasses import replace

import pytest
import yaml

from shipman.errors import InputError
from shipman.io.ship import load_ship, ship_from_dict
from shipman.manoeuvres import Manoeuvre, run_manoeuvre
from shipman.units import KNOT as KN
from shipman.scaling import (DEFAULT_CORRECTIONS, IDENTIFIED_CORRECTIONS,
                             friction_coefficient, froude_scale, full_scale_wake,
                             parse_corrections, reynolds_conditions, roughness_allowance,
                             scale_effect_corrections)

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "ships" / "esso_osaka_model.yaml"
LAM = 108.3


@pytest.fixture(scope="module")
def model():
    return load_ship(MODEL)


def test_ittc57_line_and_roughness_allowance():
    assert friction_coefficient(1.0, 1e6, 1.0) == pytest.approx(0.075 / 16.0)
    # ITTC-78 roughness allowance for k_s = 150 um: 0.17e-3 at L = 325 m
    assert roughness_allowance(325.0) == pytest.approx((105 * (150e-6 / 325) ** (1 / 3) - 0.64) * 1e-3)
    assert roughness_allowance(325.0) == pytest.approx(1.72e-4, abs=1e-6)
    assert roughness_allowance(1e4) == 0.0                                      # clipped


def test_full_scale_wake_formula():
    # w_s = (t + 0.04) + (w_m - t - 0.04) ((1+k) C_Fs + dC_F) / ((1+k) C_Fm)
    ws = full_scale_wake(0.5, 0.2, 0.004, 0.0015, 1.3, 0.0002)
    assert ws == pytest.approx(0.24 + 0.26 * (1.3 * 0.0015 + 0.0002) / (1.3 * 0.004))
    assert full_scale_wake(0.2, 0.2, 0.004, 0.0015, 1.3) == 0.2   # below t + 0.04: unchanged


def test_parse_corrections():
    assert parse_corrections("all") == DEFAULT_CORRECTIONS == ("friction", "roughness", "wake",
                                                               "rudder_wake")
    assert parse_corrections(None) == DEFAULT_CORRECTIONS
    assert parse_corrections(",".join(IDENTIFIED_CORRECTIONS)) == IDENTIFIED_CORRECTIONS
    assert parse_corrections("none") == ()
    assert parse_corrections("wake, friction") == ("friction", "wake")   # applied in a fixed order
    with pytest.raises(InputError, match="--corrections.*'magic'"):
        parse_corrections("friction,magic")
    with pytest.raises(InputError, match="'friction' and 'friction_ratio'"):
        parse_corrections("friction,friction_ratio")


def test_froude_only_scaling_reproduces_the_model_turn(model):
    full = froude_scale(model, LAM, corrections=())
    assert {k: full.coefficients[k] for k in model.coefficients} == dict(model.coefficients)
    assert full.L == pytest.approx(LAM * model.L)
    assert full.mass_kg == pytest.approx(model.mass_kg * LAM ** 3 * 1025.0 / 1000.0)
    assert full.windage["AL_m2"] == pytest.approx(model.windage["AL_m2"] * LAM ** 2)
    assert full.rudder["rate_degps"] == pytest.approx(model.rudder["rate_degps"] / math.sqrt(LAM))
    u_m = 0.38
    sq = math.sqrt(LAM)
    a = run_manoeuvre(model, Manoeuvre("turning", rudder_deg=-35, speed_kn=u_m / KN, duration_s=200))
    b = run_manoeuvre(full, Manoeuvre("turning", rudder_deg=-35, speed_kn=u_m * sq / KN,
                                      duration_s=200 * sq))
    assert b.approach["rpm"] == pytest.approx(a.approach["rpm"] / sq, rel=1e-6)
    for k in ("time_to_90_s", "time_to_180_s", "time_to_360_s"):
        assert b.measures[k] == pytest.approx(a.measures[k] * sq, rel=1e-4), k
    for k in ("advance_m", "tactical_diameter_m"):
        assert b.measures[k] == pytest.approx(a.measures[k] * LAM, rel=1e-4), k


def test_each_correction_changes_its_coefficient_by_its_formula(model):
    cond = reynolds_conditions(model, LAM, 7.7)
    assert cond["speed_model_mps"] == pytest.approx(7.7 * KN / math.sqrt(LAM))
    assert cond["Re_model"] == pytest.approx(1.0e6, rel=0.01)      # fresh water, 3 m
    assert cond["Re_ship"] == pytest.approx(1.08e9, rel=0.01)      # sea water, 325 m
    k1, S = cond["form_factor"], cond["S_over_Ld"]
    c0 = model.coefficients
    given = model.with_coefficients({"R0": 0.025})         # as an identified R'_0
    assert "R0" not in given.estimated
    f = froude_scale(given, LAM, corrections=("friction",), speed_kn=7.7)
    assert f.coefficients["R0"] == pytest.approx(
        0.025 - k1 * (cond["C_F_model"] - cond["C_F_ship"]) * S)
    # an R'_0 estimated from the particulars (at the design speed) is re-estimated at the
    # model speed first: the result is the ship's own (1 + k) C_F,s S/(L d)
    assert "R0" in model.estimated
    fe = froude_scale(model, LAM, corrections=("friction",), speed_kn=7.7)
    assert fe.coefficients["R0"] == pytest.approx(k1 * cond["C_F_ship"] * S)
    assert [c["coefficient"] for c in fe.metadata["scaling"]["corrections"]] == ["R0", "R0"]
    assert fe.coefficients["wP0"] == c0["wP0"] and fe.coefficients["epsilon"] == c0["epsilon"]
    r = froude_scale(model, LAM, corrections=("roughness",), speed_kn=7.7)
    assert r.coefficients["R0"] == pytest.approx(c0["R0"] + cond["dC_F"] * S)
    # propeller wake alone: the rudder's own wake epsilon (1 - w_P0) is kept
    w = froude_scale(model, LAM, corrections=("wake",), speed_kn=7.7)
    assert w.coefficients["wP0"] == pytest.approx(full_scale_wake(
        c0["wP0"], c0["tP"], cond["C_F_model"], cond["C_F_ship"], k1))
    assert w.coefficients["wP0"] < c0["wP0"]
    assert w.coefficients["epsilon"] * (1 - w.coefficients["wP0"]) == \
        pytest.approx(c0["epsilon"] * (1 - c0["wP0"]))
    # the rudder's wake scaled with it: epsilon kept, more inflow at the rudder
    rw = froude_scale(model, LAM, corrections=("wake", "rudder_wake"), speed_kn=7.7)
    assert rw.coefficients["wP0"] == pytest.approx(w.coefficients["wP0"])
    assert rw.coefficients["epsilon"] == pytest.approx(c0["epsilon"])
    # the rudder's wake alone: 1 - w_R scaled by the propeller's (1 - w_P0,s)/(1 - w_P0,m)
    ro = froude_scale(model, LAM, corrections=("rudder_wake",), speed_kn=7.7)
    assert ro.coefficients["wP0"] == c0["wP0"]
    assert ro.coefficients["epsilon"] == pytest.approx(
        c0["epsilon"] * (1 - w.coefficients["wP0"]) / (1 - c0["wP0"]))
    for s in (fe, r, w, rw, ro):
        for k in set(c0) - {"R0", "wP0", "epsilon"}:
            assert s.coefficients[k] == c0[k], k


def test_the_record_names_every_correction_with_values_and_sources(model):
    full = froude_scale(model, LAM, speed_kn=7.7, source="ships/esso_osaka_model.yaml")
    rec = full.metadata["scaling"]
    assert rec["factor"] == LAM and rec["source"] == "ships/esso_osaka_model.yaml"
    assert rec["reynolds"]["speed_ship_kn"] == 7.7
    assert list(dict.fromkeys(c["correction"] for c in rec["corrections"])) == list(DEFAULT_CORRECTIONS)
    for c in rec["corrections"]:
        assert c["source"] and c["formula"]
        assert c["coefficient"] in ("R0", "wP0", "epsilon")
        assert c["before"] != c["after"] or c["w_R_before"] != c["w_R_after"]
    R0 = [c for c in rec["corrections"] if c["coefficient"] == "R0"]
    assert R0[0]["before"] == pytest.approx(model.coefficients["R0"])
    assert R0[-1]["after"] == pytest.approx(full.coefficients["R0"])
    # the record survives a round trip through YAML and the loader
    back = ship_from_dict(yaml.safe_load(full.to_yaml()))
    assert back.metadata["scaling"] == rec
    assert back.coefficients == pytest.approx(full.coefficients)
    assert back.particulars["scale"] == 1.0


def test_default_speed_is_the_scaled_design_speed(model):
    full = froude_scale(model, LAM)
    assert full.metadata["scaling"]["reynolds"]["speed_ship_kn"] == pytest.approx(
        model.particulars["design_speed_kn"] * math.sqrt(LAM))
    assert full.particulars["design_speed_kn"] == pytest.approx(
        model.particulars["design_speed_kn"] * math.sqrt(LAM))


@pytest.mark.parametrize("change,needle", [
    (dict(scale=1.0), "--factor"),
    (dict(scale=0.5), "--factor"),
    (dict(scale=50.0), "particulars.scale"),
    (dict(rho_ship=10.0), "--rho"),
    (dict(speed_kn=-1.0), "--speed-kn"),
    (dict(speed_kn=0.001), "Reynolds number 130, below"),
    (dict(corrections="wakes"), "--corrections"),
    (dict(corrections=" , "), "--corrections: empty"),
])
def test_bad_arguments_are_refused(model, change, needle):
    kw = dict(scale=LAM)
    kw.update(change)
    with pytest.raises(InputError, match=needle.replace(".", r"\.")):
        froude_scale(model, **kw)


def test_refuses_non_mmg_and_full_scale_ships():
    with pytest.raises(InputError, match="model"):
        froude_scale(load_ship(ROOT / "ships" / "esso_190k.yaml"), LAM)
    with pytest.raises(InputError, match="already full scale"):
        froude_scale(load_ship(ROOT / "ships" / "esso_osaka.yaml"), LAM)
    # a full-scale file that does not say so: the hull it would make says it
    full = load_ship(ROOT / "ships" / "esso_osaka.yaml")
    undeclared = replace(full, particulars={k: v for k, v in full.particulars.items()
                                            if k != "scale"})
    with pytest.raises(InputError, match="7,800 m long .* already full scale"):
        froude_scale(undeclared, 24.0)


def test_friction_below_the_model_line_is_refused(model):
    low = model.with_coefficients({"R0": 0.005})
    with pytest.raises(InputError, match="coefficients.R0"):
        froude_scale(low, LAM, corrections=("friction",))
    assert froude_scale(low, LAM, corrections=("roughness", "wake")).coefficients["R0"] > 0.005


def test_friction_as_a_ratio(model):
    """``friction_ratio`` scales R'_0 by C_F,s/C_F,m: the ITTC-78 result for an R'_0 that is
    all viscous, and for an identified R'_0 below the model's friction line (the ITTC form
    refuses it) a positive one in proportion, continuous across that line."""
    cond = reynolds_conditions(model, LAM, 7.7)
    ratio = cond["C_F_ship"] / cond["C_F_model"]
    assert 0.25 < ratio < 0.4
    # the particulars' R'_0 (re-estimated at the model speed, all viscous): both forms agree
    fr = froude_scale(model, LAM, corrections=("friction_ratio",), speed_kn=7.7)
    fi = froude_scale(model, LAM, corrections=("friction",), speed_kn=7.7)
    assert fr.coefficients["R0"] == pytest.approx(fi.coefficients["R0"], rel=1e-9)
    assert [c["correction"] for c in fr.metadata["scaling"]["corrections"]] == ["friction_ratio"] * 2
    # identified R'_0 values either side of the model's line (1 + k) C_F,m S/(L d)
    line = cond["form_factor"] * cond["C_F_model"] * cond["S_over_Ld"]
    for R0 in (0.5 * line, 0.999 * line, 1.001 * line, 1.5 * line):
        s = froude_scale(model.with_coefficients({"R0": R0}), LAM, corrections=("friction_ratio",),
                         speed_kn=7.7)
        assert s.coefficients["R0"] == pytest.approx(R0 * ratio)
        (c,) = s.metadata["scaling"]["corrections"]
        assert c["correction"] == "friction_ratio" and c["ratio"] == pytest.approx(ratio)
    below = model.with_coefficients({"R0": 0.5 * line})
    with pytest.raises(InputError, match="friction_ratio"):
        froude_scale(below, LAM, corrections=("friction",), speed_kn=7.7)
    full = froude_scale(below, LAM, corrections=IDENTIFIED_CORRECTIONS, speed_kn=7.7)
    assert full.coefficients["R0"] == pytest.approx(0.5 * line * ratio + cond["dC_F"] * cond["S_over_Ld"])


def test_the_corrections_are_checked_where_they_are_applied(model):
    """``scale_effect_corrections`` called directly refuses what ``froude_scale`` refuses."""
    cond = reynolds_conditions(model, LAM, 7.7)
    with pytest.raises(InputError, match="two forms"):
        scale_effect_corrections(model.coefficients, cond, ("friction", "friction_ratio"))
    with pytest.raises(InputError, match="unknown correction 'wakes'"):
        scale_effect_corrections(model.coefficients, cond, ("wakes",))
    c, rec = scale_effect_corrections(model.coefficients, cond, ("wake", "friction_ratio"))
    assert [r["correction"] for r in rec][0] == "friction_ratio"      # applied in CORRECTIONS order
