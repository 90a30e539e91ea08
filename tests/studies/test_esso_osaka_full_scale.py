"""Pond to full scale (studies/esso_osaka_full_scale.py) in its reduced form.

The identified pond model is the committed ``data/esso_osaka_identified.yaml``
(written by ``data/make_esso_osaka_identified.py``; the identification itself
is not re-run here).  What the study established with it, 35 deg port turn from
7.7 kn, times to 90/180/270/360 deg against the 1979 trial 262/512/820/1150 s:

- Froude scaling alone reproduces the model's own turn from a steady approach at the
  Froude speed: 319/628/1003/1403 s (+22 %), although the model replays the pond run
  14-Sep 14:16:04 (10 rps from 0.345 m/s, still accelerating) at 28.2/55.3/86.7/119.7 s
  against the log's 27.9/57.2/89.6/124.9 s: the steady approach at 0.381 m/s needs 8.5 rps.
- The recommended corrections at 7.7 kn (friction as a ratio, roughness, wake, rudder
  wake with epsilon kept): 351/701/1166/1691 s (+34/+37/+42/+47 %).  The identified R'_0
  (0.0137) is below the model's friction line, so the ITTC-78 subtraction refuses it.  The
  change is the lighter full-scale propeller loading over the rudder (u_R/u 0.95 -> 0.83):
  with kappa set to give the model's u_R/u the scaled ship starts its turn as the model
  does (90 and 180 deg within 3 %).
- The particulars-only model through the same corrections: +55/+66/+69/+70 %; the
  particulars-only full-scale file with R'_0 at 7.7 kn and the roughness allowance
  +62/+72/+74/+75 % (as is: +67/+77/+80/+82 %).
- The pond run itself Froude-scaled: 263/540/847/1180 s (0/+6/+3/+3 %); the pond's two
  other 35-deg turns from an approach are to starboard and scale +12..+33 % slow; from a
  steady approach the model turns 16-21 % slower than it replays each accelerating one.
"""

import importlib.util
import sys

import numpy as np
import pytest

from _paths import ROOT

FIXTURE = ROOT / "tests" / "studies" / "data" / "esso_osaka_identified.yaml"
POND_RUN = ROOT.parent / "shared" / "data" / "frt-ds-esso" / "data" / "turning" / \
    "turn_14-Sep-2020_14_16_04.csv"


def _study():
    spec = importlib.util.spec_from_file_location("esso_osaka_full_scale",
                                                  ROOT / "studies" / "esso_osaka_full_scale.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def reduced(tmp_path_factory):
    study = _study()
    out = tmp_path_factory.mktemp("full_scale")
    results = study.main(["--identified", str(FIXTURE), "--quick", "--out", str(out)])
    return study, results, out


@pytest.mark.slow
def test_reduced_study_writes_loadable_scaled_ships(reduced):
    from shipman.io.ship import load_ship

    study, _results, out = reduced
    for name in ("esso_osaka_identified_full_scale.yaml", "esso_osaka_particulars_full_scale.yaml"):
        ship = load_ship(out / name)
        assert ship.metadata["scaling"]["factor"] == study.LAMBDA
        assert ship.metadata["scaling"]["reynolds"]["speed_ship_kn"] == study.SPEED_KN


@pytest.mark.slow
def test_froude_only_is_the_model_turn_and_corrections_slow_it(reduced):
    study, res, _ = reduced
    froude = res[("identified", "none (Froude only)")]["times"]
    model = res["model_scale_identified"]["times"]
    assert froude == pytest.approx(model, rel=2e-3)
    assert froude == pytest.approx([319, 628, 1003, 1403], rel=0.03)
    rec = res[("identified", study.RECOMMENDED)]
    assert rec["times"] == pytest.approx([351, 701, 1166, 1691], rel=0.03)
    rel = rec["times"] / study.TRIAL - 1
    assert np.all(rel > 0.2) and np.all(rel < 0.6), rel
    assert np.all(rec["times"] > froude)                     # the corrections slow the turn
    # the scale effect is the rudder's: lighter loading, weaker slipstream
    assert rec["uR_over_u"] == pytest.approx(0.83, abs=0.02)
    assert res["model_scale_identified"]["uR_over_u"] == pytest.approx(0.95, abs=0.02)
    back = res[("identified", "diag", "rudder at model effectiveness (kappa)")]["times"]
    assert back[:2] == pytest.approx(froude[:2], rel=0.03)
    # the identified R'_0 lies below the model's friction line: the ITTC-78 subtraction
    # refuses it, the ratio scales it
    assert study.IDENTIFIED_CORRECTIONS[0] == "friction_ratio"
    assert "friction_ratio" in res[("identified", "friction + roughness")]["refused"]
    assert res[("identified", "friction_ratio + roughness")]["times"] == pytest.approx(
        [369, 724, 1198, 1737], rel=0.03)
    # for the particulars' (all viscous) R'_0 the two forms are one
    assert res[("particulars only", "friction + roughness")]["times"] == pytest.approx(
        res[("particulars only", "friction_ratio + roughness")]["times"], rel=1e-6)


@pytest.mark.slow
def test_particulars_only_stays_far_from_the_trial(reduced):
    study, res, _ = reduced
    for key in [("particulars only", study.RECOMMENDED),
                ("full_particulars", "R'_0 at 7.7 kn with roughness allowance")]:
        rel = res[key]["times"] / study.TRIAL - 1
        assert np.all(rel > 0.45), (key, rel)
    fixed = res[("full_particulars", "R'_0 at 7.7 kn with roughness allowance")]["times"]
    as_is = res[("full_particulars", "ships/esso_osaka.yaml as is (R'_0 at 16 kn, no roughness)")]["times"]
    assert np.all(fixed < as_is)                             # the fix helps, a little
    assert np.all(fixed / as_is > 0.93)


@pytest.mark.slow
@pytest.mark.skipif(not POND_RUN.exists(), reason="FRT-DS-ESSO data absent")
def test_the_pond_run_itself_scales_to_the_trial(reduced):
    study, res, _ = reduced
    rel = res["pond_scaled"] / study.TRIAL - 1
    assert np.all(rel > -0.02) and np.all(rel < 0.07), rel


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="the identified pond model, scaled, is +34/+37/+42/+47 % "
                   "slow (module docstring)")
def test_identified_full_scale_within_10_percent_of_the_trial(reduced):
    study, res, _ = reduced
    assert res[("identified", study.RECOMMENDED)]["times"] == pytest.approx(study.TRIAL, rel=0.10)


@pytest.mark.slow
@pytest.mark.skipif(not POND_RUN.exists(), reason="FRT-DS-ESSO data absent")
def test_the_pond_turns_spread_by_side_and_the_steady_approach_is_slower(reduced):
    study, res, _ = reduced
    turns = res["pond_turns"]
    assert {r["side"] for r in turns} == {"port", "starboard"}
    port = [r for r in turns if r["run"] == POND_RUN.name]
    assert len(port) == 1 and port[0]["scaled"] == pytest.approx(res["pond_scaled"])
    for r in turns:
        assert abs(r["rudder_deg"]) == 35.0 and r["u0"] > 0.2, r["run"]
        # the approaches are accelerating: from a steady one the model turns more slowly
        assert np.all(r["steady_over_log"][np.isfinite(r["steady_over_log"])]
                      > r["replay_over_log"][np.isfinite(r["replay_over_log"])] + 0.05), r["run"]
        if r["side"] == "starboard":       # the pond's starboard turns: > 10 % slower than the port trial
            assert r["scaled"][0] > 1.10 * study.TRIAL[0], r["run"]
