"""load_yaml: the loader of every YAML input (ship files, column maps, sidecars, studies)."""

import math
import subprocess
import sys

import pytest

from shipman.errors import InputError
from shipman.io.trial import load_column_map
from shipman.io.yamlfile import load_yaml

from _paths import ROOT as REPO


def _load(tmp_path, text, name="f.yaml"):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return load_yaml(p, "test file")


@pytest.mark.parametrize("text, line, first", [
    ("a: 1\nb: 2\na: 3\n", 3, 1),
    ("outer:\n  Lpp_m: 304.8\n  B_m: 47\n  Lpp_m: 100\n", 4, 2),
    ("{a: 1, a: 2}\n", 1, 1),
    ("a: 1\n'a': 2\n", 2, 1),                       # quoting does not make another key
])
def test_a_key_given_twice_is_an_error_naming_it_and_both_lines(tmp_path, text, line, first):
    with pytest.raises(InputError) as err:
        _load(tmp_path, text)
    msg = str(err.value)
    assert "\n" not in msg and "f.yaml" in msg
    assert f"line {line}: key " in msg and "given twice" in msg and f"first at line {first}" in msg


def test_the_same_key_in_different_mappings_and_merge_overrides_are_fine(tmp_path):
    got = _load(tmp_path, "a: {k: 1}\nb: {k: 2}\nl:\n  - {k: 1}\n  - {k: 2}\n"
                          "base: &b {x: 1, y: 2}\nd:\n  <<: *b\n  x: 3\n")
    assert got["d"] == {"x": 3, "y": 2} and got["l"] == [{"k": 1}, {"k": 2}]
    assert _load(tmp_path, "1: a\n'1': b\n") == {1: "a", "1": "b"}    # int and text differ


def test_a_column_map_with_a_repeated_entry_is_refused(tmp_path):
    p = tmp_path / "map.yaml"
    p.write_text("time_s: t\nrpm: n\ntime_s: time\n")
    with pytest.raises(InputError, match=r"map.yaml: line 3: key 'time_s' is given twice"):
        load_column_map(p)


@pytest.mark.parametrize("text, value", [
    ("1e3", 1000.0), ("354e-7", 3.54e-5), ("3.54e-5", 3.54e-5), ("1.0e+3", 1000.0),
    ("-2E2", -200.0), ("+.5e1", 5.0), ("1.e3", 1000.0), (".inf", math.inf), ("-.inf", -math.inf),
])
def test_numbers_with_an_exponent_are_floats_as_in_yaml_1_2(tmp_path, text, value):
    got = _load(tmp_path, f"a: {text}\n")["a"]
    assert isinstance(got, float) and got == value


@pytest.mark.parametrize("text, value", [
    ("12", 12), ("-7", -7), ("0", 0), ("'1.0'", "1.0"), ('"1e3"', "1e3"), ("e3", "e3"),
    ("1e", "1e"), ("v1.0", "v1.0"), ("1.0", 1.0),
])
def test_integers_stay_integers_and_text_stays_text(tmp_path, text, value):
    got = _load(tmp_path, f"a: {text}\n")["a"]
    assert got == value and type(got) is type(value)


@pytest.mark.parametrize("text, value", [
    ("045", 45), ("-007", -7), ("+12", 12), ("0o17", 15), ("0x1F", 31), ("0", 0),
    ("1_000", "1_000"), ("0b101", "0b101"), ("1_000.5", "1_000.5"), ("0.5", 0.5), ("-0.0", -0.0),
])
def test_integers_as_in_yaml_1_2_a_leading_zero_is_not_octal(tmp_path, text, value):
    """PyYAML (YAML 1.1) read heading_deg: 045 as 37 without a word."""
    got = _load(tmp_path, f"a: {text}\n")["a"]
    assert got == value and type(got) is type(value)


def test_nan_is_still_a_float(tmp_path):
    assert math.isnan(_load(tmp_path, "a: .nan\n")["a"])


def test_the_loader_does_not_change_pyyamls_safe_loader():
    import yaml
    assert yaml.safe_load("a: 1e3") == {"a": "1e3"}


SHIP = (REPO / "ships" / "esso_190k.yaml").read_text(encoding="utf-8")


def _shipman(*args, cwd):
    return subprocess.run([sys.executable, "-m", "shipman", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=300)


def test_cli_ship_file_with_a_repeated_key_exits_2_with_one_line(tmp_path):
    assert "  Lpp_m: 304.8\n" in SHIP
    (tmp_path / "s.yaml").write_text(SHIP.replace("  Lpp_m: 304.8\n",
                                                  "  Lpp_m: 304.8\n  Lpp_m: 100\n"))
    p = _shipman("simulate", "s.yaml", "--duration", "30", "--out", "o", cwd=tmp_path)
    assert p.returncode == 2 and not (tmp_path / "o").exists()
    err = p.stderr.strip()
    assert "\n" not in err and "Traceback" not in err
    assert "s.yaml: line " in err and "'Lpp_m' is given twice" in err


def test_ship_file_coefficient_with_a_bare_exponent_is_read(tmp_path):
    from shipman.io.ship import load_ship
    ship0 = load_ship(REPO / "ships" / "esso_190k.yaml")
    assert "  Lpp_m: 304.8\n" in SHIP
    (tmp_path / "s.yaml").write_text(SHIP.replace("  Lpp_m: 304.8\n", "  Lpp_m: 3048e-1\n"))
    ship = load_ship(tmp_path / "s.yaml")
    assert ship.L == pytest.approx(304.8) and ship.L == ship0.L


@pytest.mark.parametrize("text", ["yes", "no", "on", "off", "y", "n", "Yes", "NO", "On", "OFF",
                                  "1:30", "-1:30", "1:30:00", "190:20:30.15"])
def test_yaml_1_1_booleans_and_base_60_numbers_are_text_as_in_yaml_1_2(tmp_path, text):
    """PyYAML (YAML 1.1) took no for false and 1:30 for 90 without a word."""
    got = _load(tmp_path, f"a: {text}\n{text}: 1\nl: [{text}]\n")
    assert got == {"a": text, text: 1, "l": [text]}


@pytest.mark.parametrize("text, value", [("true", True), ("True", True), ("TRUE", True),
                                         ("false", False), ("False", False), ("FALSE", False),
                                         ("!!bool yes", True), ("'12:30'", "12:30")])
def test_true_and_false_are_the_booleans(tmp_path, text, value):
    got = _load(tmp_path, f"a: {text}\n")["a"]
    assert got == value and type(got) is type(value)


def test_the_note_says_what_to_write():
    from shipman.validation import yaml11_note
    assert yaml11_note("no", "bool") == (" ('no' is false in YAML 1.1 only; shipman reads "
                                         "YAML 1.2: write true or false)")
    assert yaml11_note("1:30", "number") == (" ('1:30' is the base-60 number 90 in YAML 1.1 "
                                             "only; shipman reads YAML 1.2: write a decimal "
                                             "number)")
    assert "-5400.5" in yaml11_note("-1:30:00.5", "number")
    for value, expected in (("no", "number"), ("1:30", "bool"), ("maybe", "bool"), (1, "number"),
                            (True, "bool"), ("12.5", "number")):
        assert yaml11_note(value, expected) == ""


@pytest.mark.parametrize("old, new, key, write", [
    ("  max_deg: 35.0\n", "  max_deg: 0:35\n", "rudder.max_deg: expected a number, got str '0:35'",
     "write a decimal number"),
    ("  Lpp_m: 304.8\n", "  Lpp_m: yes\n", "particulars.Lpp_m: expected a number, got str 'yes'",
     None),
])
def test_cli_ship_file_with_a_yaml_1_1_value_exits_2_naming_the_key(tmp_path, old, new, key,
                                                                     write):
    assert old in SHIP
    (tmp_path / "s.yaml").write_text(SHIP.replace(old, new))
    p = _shipman("simulate", "s.yaml", "--duration", "30", "--out", "o", cwd=tmp_path)
    assert p.returncode == 2 and not (tmp_path / "o").exists()
    err = p.stderr.strip()
    assert "\n" not in err and "Traceback" not in err
    assert err.startswith(f"shipman: error: s.yaml: {key}")
    if write:
        assert write in err


def test_column_map_skip_empty_rows_no_is_refused(tmp_path):
    p = tmp_path / "map.yaml"
    p.write_text("skip_empty_rows: no\ny_m: y\n")
    with pytest.raises(InputError) as err:
        load_column_map(p)
    assert str(err.value) == (f"{p}: skip_empty_rows: must be true or false, got 'no' ('no' is "
                              f"false in YAML 1.1 only; shipman reads YAML 1.2: write true or "
                              f"false)")
    p.write_text("skip_empty_rows: false\ny_m: y\n")           # a header named y stays y
    assert load_column_map(p)["columns"]["y_m"]["column"] == "y"
