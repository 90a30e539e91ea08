"""Diagnosis on concealed effects (trials/concealed/, made by trials/generate_concealed.py).

Each trial hides one effect; its truth (trials/concealed/truth/, never read by
shipman) gives the verdict and the value the estimate must come near.  The
null case must say ``none``.
"""

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from shipman.identification import identify_to_run

ROOT = Path(__file__).resolve().parents[2]
CASES = ROOT / "trials" / "concealed"

#: estimate tolerances: effect -> parameter -> absolute tolerance (``depth_m``: relative);
#: the standard error must be below it and the estimate within 4 standard errors
#: (plus a fifth of it) of the truth
TOLERANCE = {
    "current": {"speed_mps": 0.02, "set_deg": 3.0},
    "tidal_current": {"speed_start_mps": 0.02, "set_start_deg": 3.0, "speed_end_mps": 0.02,
                      "set_end_deg": 3.0},
    "wind": {"scale": 0.05, "speed_mps": 1.0, "from_deg": 5.0},
    "shallow_water": {"depth_m": 0.03},
    "rudder_bias": {"offset_deg": 0.1},
    "compass_deviation": {k: 0.1 for k in ("A_deg", "B_deg", "C_deg", "D_deg", "E_deg")},
}
CASE_NAMES = sorted(p.stem for p in (CASES / "truth").glob("*.yaml"))


def _truth(case):
    return yaml.safe_load((CASES / "truth" / f"{case}.yaml").read_text())


def _run(case, tmp_path):
    t = _truth(case)
    files = [CASES / f for f in t.get("trials") or [f"{case}.csv"]]
    summary, path = identify_to_run(ROOT / "ships" / t["ship"], files,
                                    params=t["params"], per_trial=False, out=tmp_path / case)
    return t, summary


def _wanted(name, truth_values, estimate):
    """The values the estimate must come near: a logged wind is fitted as a scale on
    the logged wind, which is the truth itself (scale 1)."""
    if name == "wind" and "scale" in estimate:
        return {"scale": 1.0}
    return dict(truth_values)


@pytest.mark.slow
@pytest.mark.parametrize("case", CASE_NAMES)
def test_concealed_effect_is_found(case, tmp_path):
    truth, s = _run(case, tmp_path)
    d = s["diagnosis"]
    assert d["verdict"] == truth["verdict"], d["candidates"]
    hidden = {k: v for k, v in truth["effect"].items() if k != "outside_catalogue"}
    if truth["verdict"] == "none":
        assert d["effects"] == []
        assert s["rmsd"]["final"] == s["rmsd"]["coefficients_only"]
        if truth["effect"].get("outside_catalogue"):
            # physics the catalogue cannot express: no false claim, and not called complete
            # unless the coefficients really did reach the noise
            noise_rmsd = math.sqrt(2) * truth["noise"]["gps"]
            if s["rmsd"]["final"]["position_m"] > 1.3 * noise_rmsd:
                assert not d["complete"] and d["unexplained"]
        return
    # the final fit reaches the noise level
    noise_rmsd = math.sqrt(2) * truth["noise"]["gps"]
    assert s["rmsd"]["final"]["position_m"] < 1.3 * noise_rmsd
    assert s["rmsd"]["final"]["heading_deg"] < 1.5 * truth["noise"]["heading"] + 0.02
    assert d["complete"]
    assert [e["name"] for e in d["effects"]] == truth["verdict"].split("+")
    # the effects made a real difference over the coefficients alone
    assert s["rmsd"]["final"]["position_m"] < 0.5 * s["rmsd"]["coefficients_only"]["position_m"] \
        or s["rmsd"]["final"]["heading_deg"] < 0.5 * s["rmsd"]["coefficients_only"]["heading_deg"]
    for e in d["effects"]:
        assert e["evidence"]
        want = _wanted(e["name"], hidden[e["name"]], e["parameters"])
        for key, value in want.items():
            got, std = e["parameters"][key], e["std"][key]
            tol = TOLERANCE[e["name"]][key]
            if key == "depth_m":
                tol *= value
            err = got - value
            if key.endswith("_deg") and ("set" in key or "from" in key):
                err = (err + 180.0) % 360.0 - 180.0
            # the data determine it, and the truth lies within the quoted uncertainty
            assert std < tol, (e["name"], key, got, std)
            assert abs(err) < 4 * std + 0.2 * tol, (e["name"], key, got, value, std)
    assert d["mismatch"]
    # one story, one set of numbers: a window's signature names the kind of misfit the
    # coefficients left, never a drift rate that would contradict the effect's estimate
    assert all("m/s" not in w["signature"] for w in d["mismatch"] + d["remaining"])
    jumps = truth.get("gps_jumps")
    n_samples = sum(sum(1 for _ in open(CASES / f)) - 1
                    for f in truth.get("trials") or [f"{case}.csv"])
    if jumps:
        # the glitches are found and left out, never taken for an effect
        assert 0.5 * jumps["fraction"] * n_samples <= d["outliers"]["count"] <= \
            2 * jumps["fraction"] * n_samples
        assert s["rmsd"]["final"]["position_m"] < d["outliers"]["rmsd_with_outliers"]["position_m"]
    else:
        assert d["outliers"]["count"] <= 0.002 * n_samples


def test_truth_files_are_not_read_by_the_tool():
    """The tool's inputs are the CSV and its sidecar; the truth lives elsewhere."""
    for f in CASES.glob("*.yaml"):
        text = f.read_text()
        assert "current" not in text and "offset" not in text and "wind" not in text.lower().replace("windage", "")
        assert "depth_m" not in text or "shallow" not in f.name


#: with --params auto the coefficient set is what the sensitivity picks, not what the
#: generator perturbed; where the picked set cannot express the generator's change,
#: the left-over model error is explained as a little more than the truth (strict xfail:
#: they pass once the diagnosis tells model error from an effect)
AUTO_LIMITS = {
    "current_zigzag_latlon": "a nearly constant tidal current (start and end within 0.03 m/s "
                             "and 9 deg) instead of the constant one",
    "wind_unlogged": "the wind within 2 %, and a 0.02 m/s current on top",
}


@pytest.mark.slow
@pytest.mark.parametrize("case", [pytest.param(c, marks=pytest.mark.xfail(
    reason=AUTO_LIMITS[c], strict=True)) if c in AUTO_LIMITS else c for c in CASE_NAMES])
def test_the_defaults_name_the_concealed_effect(case, tmp_path):
    """What a user runs, ``shipman identify SHIP TRIAL...``: the verdict is the
    truth's, with the coefficients --params auto chose (an effect leading the race
    with an implausible estimate does not stop the right one)."""
    t = _truth(case)
    files = [CASES / f for f in t.get("trials") or [f"{case}.csv"]]
    summary, _ = identify_to_run(ROOT / "ships" / t["ship"], files, per_trial=False,
                                 out=tmp_path / case)
    assert summary["diagnosis"]["verdict"] == t["verdict"], summary["diagnosis"]["candidates"]
