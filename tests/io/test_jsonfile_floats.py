"""JSON files: floats to 12 significant digits, ints as ints, the null convention kept."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from shipman.io.jsonfile import FLOAT_DIGITS, dumps, json_text, jsonable, rounded


def test_float_noise_is_rounded_away():
    text = json_text({"sample_rate_hz": 9.999999999999858, "sum": 0.1 + 0.2})
    assert '"sample_rate_hz": 10.0' in text
    assert '"sum": 0.3' in text
    assert "9.999999999999858" not in text and "0.30000000000000004" not in text
    assert json.loads(text) == {"sample_rate_hz": 10.0, "sum": 0.3}


@pytest.mark.parametrize("value", [1e-300, 6.02e23, -6.02e23, 5e-324, 1.7976931348623157e308,
                                   123456789012.0, 0.1, 1.0 / 3.0, -2.5e-12, 0.0])
def test_large_and_small_values_round_trip(value):
    back = json.loads(json_text({"v": value}))["v"]
    assert isinstance(back, float)
    assert back == float(f"{value:.{FLOAT_DIGITS}g}")
    assert math.isclose(back, value, rel_tol=1e-11, abs_tol=0.0) or value == 0.0
    assert json.loads(json_text({"v": back}))["v"] == back       # rounding is idempotent


def test_large_and_small_values_are_kept_exactly():
    back = json.loads(json_text([1e-300, 6.02e23]))
    assert back == [1e-300, 6.02e23]


def test_ints_stay_ints_and_bools_bools():
    text = json_text({"n": 3, "big": 12345678901234567890, "ok": True, "x": [1, 2.0]})
    back = json.loads(text)
    assert back == {"n": 3, "big": 12345678901234567890, "ok": True, "x": [1, 2.0]}
    assert isinstance(back["n"], int) and isinstance(back["x"][0], int)
    assert isinstance(back["x"][1], float) and back["ok"] is True
    assert '"big": 12345678901234567890' in text


def test_non_finite_convention_is_unchanged():
    # jsonable (and dumps) turn NaN and inf into null; json_text still refuses them
    assert json.loads(dumps({"a": float("nan"), "b": np.inf, "c": np.float64(-np.inf)})) == \
        {"a": None, "b": None, "c": None}
    with pytest.raises(ValueError):
        json_text({"a": float("nan")})
    assert math.isnan(rounded(float("nan"))) and rounded(math.inf) == math.inf


def test_numpy_values_and_nesting():
    obj = jsonable({"a": np.array([0.1 + 0.2, 1.0]), "b": (np.float64(9.999999999999858),),
                    "c": {"d": [np.int64(7)]}})
    assert json.loads(json_text(obj)) == {"a": [0.3, 1.0], "b": [10.0], "c": {"d": [7]}}
    assert rounded({"k": (0.1 + 0.2,)}) == {"k": [0.3]}
    assert rounded("0.30000000000000004") == "0.30000000000000004"       # text stays text


def test_jsonable_rounds_too_so_json_on_stdout_matches_the_file():
    # summaries are built with jsonable and printed with json.dumps by --json
    summary = jsonable({"sample_rate_hz": np.float64(1.0) / np.float64(0.1000000000000014)})
    assert summary == {"sample_rate_hz": 10.0}
    assert json.loads(json.dumps(summary)) == json.loads(json_text(summary))
    assert jsonable(0.1 + 0.2) == 0.3 and jsonable(6.02e23) == 6.02e23 and jsonable(1e-300) == 1e-300
    assert jsonable(5) == 5 and isinstance(jsonable(np.int64(5)), int)


def test_run_directories_write_rounded_json(tmp_path):
    from shipman.io.rundir import RunDir
    with RunDir(tmp_path / "run", command="test", argv=["test"]) as rd:
        rd.write_json("summary.json", {"sample_rate_hz": 9.999999999999858})
    assert '"sample_rate_hz": 10.0' in (tmp_path / "run" / "summary.json").read_text()
