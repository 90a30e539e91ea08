"""Trial CSV reader/writer: contract, column maps, validation, initial state."""

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from shipman.errors import InputError
from shipman.io import geodesy
from shipman.initial_state import estimate_initial_state
from shipman.io.trial import Trial, load_column_map, read_trial, validate_column_map, write_trial


# ---------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------

def track(n=121, dt=1.0, speed=5.0, psi0_deg=30.0, r_degps=0.0, seed=None, pos_noise=0.0,
          hdg_noise_deg=0.0):
    """A contract table of a ship going at constant speed and yaw rate (no drift)."""
    t = np.arange(n) * dt
    psi = np.radians(psi0_deg + r_degps * t)
    if r_degps == 0.0:
        x = speed * np.cos(psi) * t
        y = speed * np.sin(psi) * t
    else:
        r = math.radians(r_degps)
        x = speed / r * (np.sin(psi) - math.sin(psi[0]))
        y = -speed / r * (np.cos(psi) - math.cos(psi[0]))
    rng = np.random.default_rng(seed)
    if pos_noise:
        x = x + rng.normal(0, pos_noise, n)
        y = y + rng.normal(0, pos_noise, n)
    hdg = np.degrees(psi) + (rng.normal(0, hdg_noise_deg, n) if hdg_noise_deg else 0.0)
    return pd.DataFrame({"time_s": t, "x_m": x, "y_m": y, "heading_deg": np.mod(hdg, 360.0),
                         "rudder_deg": np.zeros(n), "rpm": np.full(n, 80.0)})


def write(tmp_path, text, name="run.csv", mode="w"):
    p = tmp_path / name
    if isinstance(text, bytes):
        p.write_bytes(text)
    else:
        p.write_text(text)
    return p


SIMPLE = ("time_s,x_m,y_m,heading_deg,rudder_deg,rpm\n"
          "0,0,0,10,0,80\n1,5,0.5,10,0,80\n2,10,1,10,1,80\n3,15,1.5,11,2,80\n")


def one_line(err):
    text = str(err.value)
    assert "\n" not in text
    return text


# ---------------------------------------------------------------------------
# round trips
# ---------------------------------------------------------------------------

def test_round_trip_write_read(tmp_path):
    df = track(n=200, r_degps=2.0)            # turns through 400 deg: heading wraps
    df["rudder_deg"] = 10.0
    df["u_mps"] = 5.0
    df["v_mps"] = -0.3
    df["r_degps"] = 2.0
    df["wind_speed_mps"] = 7.0
    df["wind_from_deg"] = 350.0
    df["wind_rel_deg"] = -20.0
    df["depth_m"] = 40.0
    src = write_trial(df, tmp_path / "a.csv")
    tr = read_trial(src)
    out = write_trial(tr, tmp_path / "b.csv")
    tr2 = read_trial(out)
    for key in ("time", "x", "y", "psi", "delta", "n"):
        np.testing.assert_allclose(getattr(tr2, key), getattr(tr, key), rtol=0, atol=1e-12)
    assert set(tr2.channels) == {"u", "v", "r", "wind_speed", "wind_from", "wind_rel_angle",
                                 "depth"}
    for key in tr.channels:
        np.testing.assert_allclose(tr2.channels[key], tr.channels[key], atol=1e-12)
    # SI inside, contract units outside
    assert tr.n[0] == pytest.approx(80 / 60)
    assert tr.delta[0] == pytest.approx(math.radians(10))
    assert tr.channels["r"][0] == pytest.approx(math.radians(2))
    assert tr.channels["wind_rel_angle"][0] == pytest.approx(math.radians(-20))
    back = tr2.to_frame()
    np.testing.assert_allclose(back["heading_deg"], df["heading_deg"], atol=1e-9)
    np.testing.assert_allclose(back["rpm"], 80.0)
    json.dumps(tr.meta)                        # meta is plain data


def test_xy_and_latlon_give_the_same_trajectory(tmp_path):
    """A 10-km track as x/y and as lat/lon (made with the exact inverse) agree < 0.1 m."""
    df = track(n=2001, dt=1.0, speed=5.0, psi0_deg=40.0)          # 10 km straight
    turn = track(n=600, dt=1.0, speed=5.0, psi0_deg=40.0, r_degps=0.5)
    turn["time_s"] += 2001
    turn["x_m"] += df["x_m"].iloc[-1]
    turn["y_m"] += df["y_m"].iloc[-1]
    xy = pd.concat([df, turn], ignore_index=True)
    assert np.hypot(xy.x_m, xy.y_m).max() > 10_000
    lat0, lon0 = 57.70, 11.90
    d = geodesy.surface_down(xy.x_m, xy.y_m, lat0, lon0)
    lat, lon, h = geodesy.ned_to_geodetic(xy.x_m, xy.y_m, d, lat0, lon0)
    ll = xy.drop(columns=["x_m", "y_m"]).assign(lat_deg=lat, lon_deg=lon)
    a = read_trial(write_trial(xy, tmp_path / "xy.csv"))
    b = read_trial(write_trial(ll, tmp_path / "ll.csv"))
    assert b.meta["position_source"] == "latlon"
    assert b.meta["origin"]["lat_deg"] == pytest.approx(lat0, abs=1e-12)
    err = np.hypot(a.x - b.x, a.y - b.y)
    assert err.max() < 0.1
    assert err.max() < 1e-5                    # in fact exact to rounding


# ---------------------------------------------------------------------------
# malformed input: every class -> InputError naming the file and the row/column
# ---------------------------------------------------------------------------

BAD_CASES = {
    "missing column": ("time_s,x_m,y_m,heading_deg,rpm\n0,0,0,1,80\n1,1,0,1,80\n",
                       ["missing required", "rudder_deg", "found: time_s"]),
    "text in numeric": (SIMPLE.replace("2,10,1,10,1,80", "2,10,1,abc,1,80"),
                        ["row 4", "heading_deg", "'abc'", "not a number"]),
    "non-monotonic time": (SIMPLE.replace("2,10,1", "0.5,10,1"),
                           ["row 4", "backwards", "sort"]),
    "duplicated time": (SIMPLE.replace("2,10,1", "1,10,1"), ["row 4", "duplicated time"]),
    "empty file": ("", ["empty"]),
    "blank file": ("\n\n  \n", ["empty"]),
    "header only": ("time_s,x_m,y_m,heading_deg,rudder_deg,rpm\n", ["no data rows"]),
    "header and empty rows": ("time_s,x_m,y_m,heading_deg,rudder_deg,rpm\n,,,,,\n\n",
                              ["no data rows"]),
    "wrong delimiter": (SIMPLE.replace(",", ";"), ["looks like ';'-delimited", "delimiter"]),
    "binary junk": (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR" + bytes(range(256)) * 4,
                    ["binary"]),
    "undecodable": ("time_s,x_m,y_m,heading_deg,rudder_deg,rpm,note\n0,0,0,1,0,80,caf\xe9\n"
                    .encode("latin-1"), ["line 2", "encoding"]),
    "lat out of range": ("time_s,lat_deg,lon_deg,heading_deg,rudder_deg,rpm\n"
                         "0,57.7,11.9,0,0,80\n1,97.7,11.9,0,0,80\n2,57.7,11.9,0,0,80\n",
                         ["row 3", "latitude", "±90"]),
    "lon out of range": ("time_s,lat_deg,lon_deg,heading_deg,rudder_deg,rpm\n"
                         "0,57.7,11.9,0,0,80\n1,57.7,191.9,0,0,80\n",
                         ["row 3", "longitude", "±180"]),
    "NaN in required": (SIMPLE.replace("1,5,0.5,10,0,80", "1,5,,10,0,80"),
                        ["row 3", "y_m", "empty or NaN", "fill it or delete"]),
    "literal NaN in required": (SIMPLE.replace("1,5,0.5,10,0,80", "1,5,0.5,10,NaN,80"),
                                ["row 3", "rudder_deg"]),
    "too many fields": (SIMPLE.replace("3,15,1.5,11,2,80", "3,15,1.5,11,2,80,7"),
                        ["row 5", "7 fields", "header has 6"]),
    "duplicate header": ("time_s,x_m,y_m,x_m,heading_deg,rudder_deg,rpm\n0,0,0,0,0,0,80\n",
                         ["line 1", "'x_m' appears twice"]),
    "no header": ("0,0,0,10,0,80\n1,5,0.5,10,0,80\n", ["line 1", "header"]),
}


@pytest.mark.parametrize("case", sorted(BAD_CASES))
def test_malformed_input_is_an_input_error(tmp_path, case):
    content, needles = BAD_CASES[case]
    p = write(tmp_path, content, name="log_under_test.csv")
    with pytest.raises(InputError) as err:
        read_trial(p)
    text = one_line(err)
    assert text.startswith(str(p) + ":")
    for needle in needles:
        assert needle in text, (needle, text)
    assert isinstance(err.value, ValueError)


def test_all_problems_reported_at_once(tmp_path):
    bad = SIMPLE.replace("1,5,0.5,10,0,80", "1,5,x,10,0,80").replace("3,15,1.5,11,2,80",
                                                                   "3,15,1.5,11,2,fast")
    with pytest.raises(InputError) as err:
        read_trial(write(tmp_path, bad))
    assert len(err.value.problems) == 2
    assert "row 3" in str(err.value) and "row 5" in str(err.value)


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(InputError, match="not found"):
        read_trial(tmp_path / "nope.csv")
    with pytest.raises(InputError, match="directory"):
        read_trial(tmp_path)


def test_missing_column_hint(tmp_path):
    p = write(tmp_path, "t,north,east,gyro heading,rudder,rpm\n0,0,0,0,0,80\n1,1,0,0,0,80\n")
    with pytest.raises(InputError) as err:
        read_trial(p)
    text = one_line(err)
    assert "time_s" in text and "x_m, y_m (or lat_deg, lon_deg)" in text
    assert "heading_deg: {column: 'gyro heading'}" in text


BAD_MAPS = {
    "unknown top key": ({"headng_deg": "psi"}, ["headng_deg: unknown key",
                                                "did you mean heading_deg"]),
    "unknown entry key": ({"heading_deg": {"column": "psi", "unti": "rad"}},
                          ["heading_deg.unti: unknown key"]),
    "bad unit": ({"rudder_deg": {"column": "d", "unit": "kn"}},
                 ["rudder_deg.unit: 'kn' is not an angle unit", "deg, rad"]),
    "bad sign": ({"rudder_deg": {"column": "d", "sign": 2}}, ["rudder_deg.sign: must be 1 or -1"]),
    "bad frame": ({"heading_deg": {"column": "h", "frame": "to"}},
                  ["heading_deg.frame: not applicable"]),
    "bad trial key": ({"trial": {"ship": "x", "environment": {"curent": {}}}},
                      ["trial.environment.curent: unknown key", "did you mean current"]),
    "bad current": ({"trial": {"environment": {"current": {"speed_mps": -1, "set_deg": 400}}}},
                    ["trial.environment.current.speed_mps: must be >= 0",
                     "trial.environment.current.set_deg: must be <= 360"]),
    "bad delimiter": ({"delimiter": ";;"}, ["delimiter:"]),
    "unknown encoding": ({"encoding": "klingon-8"}, ["encoding: unknown codec 'klingon-8'"]),
    "encoding with a NUL": ({"encoding": "utf\x008"}, ["encoding: unknown codec"]),
}


@pytest.mark.parametrize("case", sorted(BAD_MAPS))
def test_bad_column_map_names_the_key_path(tmp_path, case):
    data, needles = BAD_MAPS[case]
    mp = tmp_path / "map.yaml"
    mp.write_text(yaml.safe_dump(data))
    p = write(tmp_path, SIMPLE)
    with pytest.raises(InputError) as err:
        read_trial(p, columns=mp)
    text = one_line(err)
    assert text.startswith(str(mp) + ":")
    for needle in needles:
        assert needle in text, (needle, text)


def test_column_map_collects_every_problem():
    with pytest.raises(InputError) as err:
        validate_column_map({"rudder_deg": {"column": "d", "unit": "furlong", "sign": 0},
                             "bogus": 1})
    assert len(err.value.problems) == 3


def test_column_map_yaml_syntax_error(tmp_path):
    mp = tmp_path / "map.yaml"
    mp.write_text("heading_deg: {column: psi\nrudder_deg: d\n")
    with pytest.raises(InputError, match=r"map.yaml: YAML syntax error at line \d+"):
        load_column_map(mp)


def test_mapped_column_absent_from_file(tmp_path):
    p = write(tmp_path, SIMPLE)
    with pytest.raises(InputError) as err:
        read_trial(p, columns={"heading_deg": {"column": "Gyro", "unit": "deg"}})
    assert "heading_deg: column 'Gyro'" in one_line(err) and "not in the file" in str(err.value)


# ---------------------------------------------------------------------------
# column maps, sidecars, declarations
# ---------------------------------------------------------------------------

def test_column_map_units_signs_offsets_and_options(tmp_path):
    text = ("# logger v2\n# exported 2024-05-01\n"
            "Zeit;Nord;Ost;Kurs;Ruder;Drehzahl;Fahrt;Windrichtung;Extra\n"
            "0;0,0;0,0;0,5236;1,5;1,2;10,0;1,0;a\n"
            "# operator note\n"
            "1;5,0;0,5;0,5236;1,5;1,2;10,0;1,0;b\n"
            "2;10,0;1,0;0,5236;-8,5;1,2;10,0;1,0;c\n")
    p = write(tmp_path, text)
    cmap = {"delimiter": ";", "decimal": ",", "skip_rows": 2, "comment": "#",
            "time_s": "Zeit", "x_m": "Nord", "y_m": {"column": "Ost"},
            "heading_deg": {"column": "Kurs", "unit": "rad"},
            "rudder_deg": {"column": "Ruder", "sign": -1, "offset": 1.5},
            "rps": {"column": "Drehzahl"},
            "sog_mps": {"column": "Fahrt", "unit": "kn"},
            "wind_from_deg": {"column": "Windrichtung", "unit": "rad", "frame": "to"}}
    tr = read_trial(p, columns=cmap)
    np.testing.assert_allclose(np.degrees(tr.psi), 30.0, atol=1e-3)
    np.testing.assert_allclose(np.degrees(tr.delta), [0, 0, 10.0])      # -(raw - 1.5)
    np.testing.assert_allclose(tr.n, 1.2)
    np.testing.assert_allclose(tr.channels["sog"], 10 * 1852 / 3600)
    np.testing.assert_allclose(tr.channels["wind_from"], math.radians(180 + math.degrees(1.0)))
    assert tr.meta["ignored_columns"] == ["Extra"]
    assert list(tr.extra["Extra"]) == ["a", "b", "c"]
    assert tr.meta["comment_lines"] == 1 and tr.meta["empty_rows_dropped"] == 0
    assert tr.meta["column_map"]["rudder_deg"] == {"column": "Ruder", "unit": "deg", "sign": -1,
                                                   "offset": 1.5}
    # row numbers stay the spreadsheet's through preamble and comment lines
    bad = text.replace("2;10,0;1,0", "2;10,0;x")
    with pytest.raises(InputError, match="row 7, column 'Ost'"):
        read_trial(write(tmp_path, bad, name="bad.csv"), columns=cmap)


def test_sidecar_declarations_and_explicit_map_wins(tmp_path):
    p = write(tmp_path, SIMPLE.replace("heading_deg", "hdg"), name="run7.csv")
    (tmp_path / "run7.yaml").write_text(yaml.safe_dump({
        "heading_deg": "hdg",
        "trial": {"ship": "ships/esso_190k.yaml", "manoeuvre": "turning 35 stbd",
                  "environment": {"current": {"speed_mps": 0.5, "set_deg": 90}}}}))
    tr = read_trial(p)
    assert tr.meta["declared"] == {"ship": "ships/esso_190k.yaml",
                                   "manoeuvre": "turning 35 stbd",
                                   "environment": {"current": {"speed_mps": 0.5,
                                                               "set_deg": 90.0}}}
    assert "wind" not in tr.meta["declared"]["environment"]       # nothing assumed
    assert tr.meta["column_map_source"].endswith("run7.yaml")
    # an explicit map wins for columns; the sidecar's declarations still apply
    with pytest.raises(InputError, match="heading_deg"):
        read_trial(p, columns={"trial": {"depth_m": 30}})
    tr = read_trial(p, columns={"heading_deg": "hdg", "trial": {"depth_m": 30,
                                                                "ship": "other"}})
    assert tr.meta["declared"]["depth_m"] == 30.0
    assert tr.meta["declared"]["ship"] == "other"
    assert tr.meta["declared"]["manoeuvre"] == "turning 35 stbd"


def test_sidecar_declares_waves_as_declared(tmp_path):
    """trial.environment.waves: the waves effect's own mapping grammar, stored as declared
    (nothing filled in: no scale, method or wave length appear that were not given)."""
    p = write(tmp_path, SIMPLE, name="run8.csv")
    waves = {"height_m": 3.5, "period_s": 10.6, "from_deg": 30}
    (tmp_path / "run8.yaml").write_text(yaml.safe_dump({"trial": {"environment": {"waves": waves}}}))
    tr = read_trial(p)
    assert tr.meta["declared"] == {"environment": {"waves": waves}}
    irregular = {"height_m": 2.0, "peak_period_s": 8.0, "spectrum": "jonswap", "from_deg": 270}
    tr = read_trial(p, columns={"trial": {"environment": {"waves": irregular}}})
    assert tr.meta["declared"]["environment"]["waves"] == irregular


@pytest.mark.parametrize("waves, needles", [
    # no height, and a misspelt key: both named, in one error
    ({"heigth_m": 3.5, "period_s": 10.6, "from_deg": 30},
     ["trial.environment.waves.heigth_m: unknown key", "did you mean 'height_m'",
      "trial.environment.waves.height_m: missing"]),
    # regular waves without a period or wave length, from outside [0, 360]
    ({"height_m": 3.5, "from_deg": 400},
     ["trial.environment.waves.period_s: missing", "trial.environment.waves.from_deg: must be <= 360"]),
    # the direction is never assumed
    ({"height_m": 3.5, "period_s": 10.6}, ["trial.environment.waves.from_deg: missing"]),
    ("H=3.5,T=10.6,from=030", ["trial.environment.waves: expected a mapping"]),
])
def test_malformed_waves_declaration_is_one_error_naming_the_key_path(tmp_path, waves, needles):
    p = write(tmp_path, SIMPLE, name="run9.csv")
    side = tmp_path / "run9.yaml"
    side.write_text(yaml.safe_dump({"trial": {"ship": "x", "environment": {"waves": waves}}}))
    with pytest.raises(InputError) as err:
        read_trial(p)
    assert len(err.value.problems) == len([n for n in needles if "did you mean" not in n])
    text = one_line(err)
    assert text.startswith(str(side) + ":")
    for needle in needles:
        assert needle in text, (needle, text)


def test_nothing_declared_means_empty_declarations(tmp_path):
    tr = read_trial(write(tmp_path, SIMPLE))
    assert tr.meta["declared"] == {}


# ---------------------------------------------------------------------------
# validation that warns, counts or reports
# ---------------------------------------------------------------------------

def test_empty_rows_dropped_and_counted(tmp_path):
    lines = SIMPLE.splitlines()
    text = "\n".join(lines[:3] + [",,,,,", "", " , , ,,,"] + lines[3:]) + "\n" + ",,,,,\n" * 5
    p = write(tmp_path, text)
    tr = read_trial(p)
    assert len(tr) == 4
    assert tr.meta["empty_rows_dropped"] == 8
    assert tr.meta["empty_rows"] == [[4, 6], [9, 13]]
    assert tr.meta["n_rows"] == 12
    with pytest.raises(InputError, match="row 8, column 'heading_deg'"):   # rows still right
        read_trial(write(tmp_path, text.replace("3,15,1.5,11", "3,15,1.5,x"), name="b.csv"))
    with pytest.raises(InputError, match="rows 4, 5, 6, 9, 10 and 3 more are empty"):
        read_trial(p, columns={"skip_empty_rows": False})


def test_heading_unwrapped(tmp_path):
    df = track(n=400, dt=1.0, psi0_deg=350.0, r_degps=-3.0)      # 350 -> -847 deg
    tr = read_trial(write_trial(df, tmp_path / "t.csv"))
    assert 0 <= tr.psi[0] < 2 * math.pi
    assert np.degrees(tr.psi[0]) == pytest.approx(350.0)
    np.testing.assert_allclose(np.diff(np.degrees(tr.psi)), -3.0, atol=1e-9)
    assert np.degrees(tr.psi[-1] - tr.psi[0]) == pytest.approx(-3.0 * 399)


def test_wrong_unit_warnings(tmp_path):
    df = track(n=100, r_degps=1.0)
    df["rudder_deg"] = np.radians(np.linspace(-20, 20, 100))       # radians in a deg column
    tr = read_trial(write_trial(df, tmp_path / "a.csv"))
    assert any("rudder_deg" in w and "radians" in w for w in tr.meta["warnings"])
    df = track(n=100, psi0_deg=10.0, r_degps=1.0)
    df["heading_deg"] = np.radians(df["heading_deg"]) - 2.0         # radians in ±pi
    tr = read_trial(write_trial(df, tmp_path / "b.csv"))
    assert any("heading_deg" in w and "radians" in w for w in tr.meta["warnings"])
    clean = read_trial(write_trial(track(n=100, r_degps=1.0), tmp_path / "c.csv"))
    assert clean.meta["warnings"] == []


def test_channel_consistency_warnings(tmp_path):
    df = track(n=200, r_degps=1.5)
    df["r_degps"] = -1.5                                            # sign inverted
    df["sog_mps"] = 5.0 * 3600 / 1852                                # knots in m/s column
    tr = read_trial(write_trial(df, tmp_path / "a.csv"))
    w = " | ".join(tr.meta["warnings"])
    assert "r_degps" in w and "sign" in w
    assert "sog_mps" in w and "knots" in w
    swapped = track(n=200, r_degps=1.5).rename(columns={"x_m": "y_m", "y_m": "x_m"})
    tr = read_trial(write_trial(swapped, tmp_path / "b.csv"))
    assert any("track direction" in w for w in tr.meta["warnings"])


def _weave(psi0_deg, n=600, speed=5.0, amp_deg=20.0, period_s=120.0):
    """A contract table of a ship weaving about a course (a zigzag's heading), no drift."""
    t = np.arange(n, dtype=float)
    psi = np.radians(psi0_deg + amp_deg * np.sin(2 * np.pi * t / period_s))
    x = np.concatenate([[0.0], np.cumsum(speed * np.cos(0.5 * (psi[1:] + psi[:-1])))])
    y = np.concatenate([[0.0], np.cumsum(speed * np.sin(0.5 * (psi[1:] + psi[:-1])))])
    return pd.DataFrame({"time_s": t, "x_m": x, "y_m": y, "heading_deg": np.degrees(psi) % 360,
                         "rudder_deg": np.zeros(n), "rpm": np.full(n, 80.0)})


@pytest.mark.parametrize("course,mirror", [(45.0, "swap"), (0.0, "negate y")])
def test_a_mirrored_track_that_keeps_near_the_heading_is_warned_about(tmp_path, course, mirror):
    """On a course of 45 deg, x and y swapped keep the track within 40 deg of the heading
    (the direction check cannot see it), on a course of 0 a negated y too; the track then
    turns against the heading, which it does on no course."""
    df = _weave(course)
    bad = (df.rename(columns={"x_m": "y_m", "y_m": "x_m"}) if mirror == "swap"
           else df.assign(y_m=-df["y_m"]))
    tr = read_trial(write_trial(bad, tmp_path / "m.csv"))
    w = " | ".join(tr.meta["warnings"])
    assert "turns against the heading" in w and "track direction" not in w
    assert read_trial(write_trial(df, tmp_path / "ok.csv")).meta["warnings"] == []


def test_gaps_sampling_and_position_jumps(tmp_path):
    df = track(n=300, dt=0.5, seed=1, pos_noise=0.05)
    df = df.drop(index=range(100, 110)).reset_index(drop=True)     # a 5.5-s gap
    df.loc[200, "x_m"] += 40.0                                      # a GPS glitch
    tr = read_trial(write_trial(df, tmp_path / "g.csv"))
    assert tr.meta["sample_rate_hz"] == pytest.approx(2.0)
    assert tr.meta["dt_median_s"] == pytest.approx(0.5)
    assert [g["row"] for g in tr.meta["gaps"]] == [102]
    assert tr.meta["gaps"][0]["dt_s"] == pytest.approx(5.5)
    rows = [j["row"] for j in tr.meta["position_jumps"]]
    assert rows == [202, 203]                                       # out and back
    assert any("position jump" in w and "rows 202, 203" in w for w in tr.meta["warnings"])


def test_slice(tmp_path):
    tr = read_trial(write_trial(track(n=100), tmp_path / "s.csv"))
    part = tr.slice(10, 20)
    assert part.time[0] == 10 and part.time[-1] == 20 and len(part) == 11
    assert part.meta["duration_s"] == 10
    with pytest.raises(InputError, match="keeps 0 sample"):
        tr.slice(500, 600)


def test_datetime_time_column(tmp_path):
    text = ("time,x_m,y_m,heading_deg,rudder_deg,rpm\n"
            "2024-05-01T10:00:00Z,0,0,0,0,80\n2024-05-01T10:00:01.5Z,1,0,0,0,80\n"
            "2024-05-01T10:00:03Z,2,0,0,0,80\n")
    tr = read_trial(write(tmp_path, text), columns={"time_s": {"column": "time",
                                                               "unit": "datetime"}})
    np.testing.assert_allclose(tr.time, [0, 1.5, 3.0])
    assert tr.meta["time_origin"].startswith("2024-05-01T10:00:00")


# ---------------------------------------------------------------------------
# a ship that does not move
# ---------------------------------------------------------------------------

def at_rest(n=600, dt=1.0, gps=0.0, speed_noise=None, seed=0):
    """A log of a ship lying still (moored, or before the trial began): the rudder
    put over and the propeller turning, the position constant up to the GPS noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * dt
    df = pd.DataFrame({"time_s": t, "x_m": 120.0 + rng.normal(0, gps, n) if gps else 120.0,
                       "y_m": -40.0 + rng.normal(0, gps, n) if gps else -40.0,
                       "heading_deg": 45.0 + rng.normal(0, 0.1, n),
                       "rudder_deg": np.where(t > 60, 20.0, 0.0), "rpm": 30.0})
    if speed_noise is not None:
        df["u_mps"] = rng.normal(0, speed_noise, n)
        df["v_mps"] = rng.normal(0, speed_noise, n)
    return df


@pytest.mark.parametrize("case", ["still", "gps noise 1 m", "logged speeds ~0", "lat/lon"])
def test_a_ship_at_rest_is_refused_naming_the_file(tmp_path, case):
    """Nothing in such a log tells a coefficient apart: identify said 'no coefficient
    passed the sensitivity threshold' or 'the replay diverged at t = 0'."""
    df = {"still": lambda: at_rest(),
          "gps noise 1 m": lambda: at_rest(gps=1.0),
          "logged speeds ~0": lambda: at_rest(gps=0.02, speed_noise=0.005),
          "lat/lon": lambda: at_rest(gps=0.5)}[case]()
    if case == "lat/lon":
        lat, lon, _ = geodesy.ned_to_geodetic(df.x_m, df.y_m, 0.0, 57.7, 11.9)
        df = df.drop(columns=["x_m", "y_m"]).assign(lat_deg=lat, lon_deg=lon)
    path = write_trial(df, tmp_path / "moored.csv")
    with pytest.raises(InputError) as err:
        read_trial(path)
    text = one_line(err)
    assert text.startswith(f"{path}: the ship does not move")
    assert "a manoeuvre" in text and " m of the median position over 599 s" in text
    if case == "logged speeds ~0":
        assert "logged speed at most 0.0" in text
    else:
        assert "no speed logged" in text


@pytest.mark.parametrize("case", ["3 m model at 0.35 m/s", "slow model with GPS noise",
                                  "starts from rest", "fix frozen for a while, logged speed"])
def test_a_ship_that_moves_however_slowly_loads(tmp_path, case):
    """Model-scale logs and logs that start from rest are manoeuvres."""
    if case == "3 m model at 0.35 m/s":      # 20 s at 10 Hz, optical tracking
        df = track(n=201, dt=0.1, speed=0.35, r_degps=5.0, pos_noise=0.005, seed=1)
    elif case == "slow model with GPS noise":   # 7 m in 20 s, 0.3 m noise, no speed logged
        df = track(n=21, dt=1.0, speed=0.35, pos_noise=0.3, seed=2)
    elif case == "starts from rest":
        df = pd.concat([at_rest(n=300, gps=1.0).assign(x_m=0.0, y_m=0.0),
                        track(n=60, speed=0.5).assign(time_s=lambda d: d.time_s + 300)],
                       ignore_index=True)
    else:                                       # the position froze, then came back
        df = pd.concat([at_rest(n=50).assign(u_mps=5.0),
                        track(n=50, speed=5.0).assign(time_s=lambda d: d.time_s + 50,
                                                      u_mps=5.0)], ignore_index=True)
    tr = read_trial(write_trial(df, tmp_path / "slow.csv"))
    assert len(tr) == len(df)


@pytest.mark.parametrize("case", ["logged speed", "heading turning", "lat/lon"])
def test_a_position_frozen_over_the_whole_log_is_refused(tmp_path, case):
    """The ship is under way but every fix is the same: identify exited 0 with nonsense."""
    df = at_rest(n=100)
    if case == "logged speed":
        df = df.assign(u_mps=5.0)
    elif case == "heading turning":
        df = df.assign(heading_deg=np.linspace(10.0, 60.0, 100))
    else:
        df = df.drop(columns=["x_m", "y_m"]).assign(lat_deg=57.7, lon_deg=11.9, sog_mps=4.0)
    path = write_trial(df, tmp_path / "frozen.csv")
    with pytest.raises(InputError) as err:
        read_trial(path)
    pair = "lat_deg, lon_deg (columns 'lat_deg', 'lon_deg')" if case == "lat/lon" else \
        "x_m, y_m (columns 'x_m', 'y_m')"
    why = {"logged speed": "u_mps logs 5 m/s", "heading turning": "the heading turns through 50 deg",
           "lat/lon": "sog_mps logs 4 m/s"}[case]
    assert one_line(err) == (f"{path}: {pair} hold the same position in every row while {why}: a "
                             f"frozen GNSS fix, from which nothing can be fitted; give the log "
                             f"with live positions (or map the position columns that change)")


def test_lat_lon_0_0_is_the_no_fix_placeholder(tmp_path):
    df = track(n=100, speed=5.0)
    lat, lon, _ = geodesy.ned_to_geodetic(df.x_m, df.y_m, 0.0, 57.7, 11.9)
    df = df.drop(columns=["x_m", "y_m"]).assign(lat_deg=lat, lon_deg=lon)
    df.loc[40:44, ["lat_deg", "lon_deg"]] = 0.0
    path = write_trial(df, tmp_path / "nofix.csv")
    with pytest.raises(InputError) as err:
        read_trial(path)
    assert one_line(err) == (f"{path}: rows 42, 43, 44, 45, 46: lat_deg, lon_deg (columns "
                             f"'lat_deg', 'lon_deg') are 0, 0, the 'no fix' placeholder of a "
                             f"GNSS receiver, not a position; delete the row(s)")
    df = df.assign(lat_deg=0.0, lon_deg=0.0, u_mps=5.0)
    with pytest.raises(InputError, match=r"are 0, 0 in every row: the 'no fix' placeholder"):
        read_trial(write_trial(df, tmp_path / "nofix.csv"))
    # a track that does pass 0, 0 (off West Africa) is a track
    lat, lon, _ = geodesy.ned_to_geodetic(track(n=100).x_m - 250.0, 0.0, 0.0, 0.0, 0.0)
    lat[50], lon[50] = 0.0, 0.0
    df = track(n=100).drop(columns=["x_m", "y_m"]).assign(lat_deg=lat, lon_deg=lon)
    assert len(read_trial(write_trial(df, tmp_path / "guinea.csv"))) == 100


def test_a_depth_column_not_above_zero_is_refused(tmp_path):
    df = track(n=50).assign(depth_m=25.0)
    df.loc[10:12, "depth_m"] = -30.0
    path = write_trial(df, tmp_path / "d.csv")
    with pytest.raises(InputError) as err:
        read_trial(path)
    assert one_line(err) == (f"{path}: rows 12, 13, 14: water depth -30 m (column 'depth_m', "
                             f"depth_m) is not above 0; a depth is measured down from the surface "
                             f"to the seabed: check its sign and unit in the column map, or fix "
                             f"or delete the row(s)")


def test_a_declared_depth_that_contradicts_the_depth_column_is_refused(tmp_path):
    """A sidecar's 60 m beside a logged 25 m was used silently (60 m won)."""
    path = write_trial(track(n=50).assign(depth_m=np.linspace(24.0, 26.0, 50)), tmp_path / "d.csv")
    (tmp_path / "d.yaml").write_text("trial:\n  depth_m: 60\n")
    with pytest.raises(InputError) as err:
        read_trial(path)
    assert one_line(err) == (f"{path}: trial.depth_m: 60 m (declared in {tmp_path / 'd.yaml'}) "
                             f"contradicts the logged depth_m column 'depth_m' (24 to 26 m); "
                             f"declare the depth the log measured, or leave trial.depth_m out")
    (tmp_path / "d.yaml").write_text("trial:\n  depth_m: 27\n")        # within 10 %
    assert read_trial(path).meta["declared"]["depth_m"] == 27.0


def test_every_bundled_log_is_far_from_at_rest():
    """The slowest bundled log (the 3 m model of wind_logged.csv, 0.375 m/s) reaches
    10 m from its median position, 20 x the rest limit."""
    from shipman.io.trial.read import REST_DISTANCE_M, REST_NOISE_FACTOR, position_noise
    files = sorted((Path(__file__).resolve().parents[2] / "trials").rglob("*.csv"))
    assert len(files) >= 20
    for f in files:
        tr = read_trial(f)
        reach = np.max(np.hypot(tr.x - np.median(tr.x), tr.y - np.median(tr.y)))
        limit = max(REST_DISTANCE_M, REST_NOISE_FACTOR * position_noise(tr.x, tr.y))
        assert reach > 15 * limit, f


def test_position_noise_is_the_gps_sigma_of_a_moving_ship():
    df = track(n=900, dt=1.0, speed=6.0, r_degps=0.8, pos_noise=1.5, seed=3)
    from shipman.io.trial.read import position_noise
    assert position_noise(df.x_m.to_numpy(), df.y_m.to_numpy()) == pytest.approx(1.5, rel=0.1)


# ---------------------------------------------------------------------------
# initial state
# ---------------------------------------------------------------------------

def _trial_from(df):
    t = df.time_s.to_numpy()
    return Trial(name="syn", path="syn.csv", time=t, x=df.x_m.to_numpy(), y=df.y_m.to_numpy(),
                 psi=np.unwrap(np.radians(df.heading_deg.to_numpy())),
                 delta=np.radians(df.rudder_deg.to_numpy()), n=df.rpm.to_numpy() / 60)


def test_initial_state_noisy_straight_track():
    """1 m GPS noise per axis, gyro 0.1 deg, 1 Hz, 60-s straight approach: within 0.01 m/s.

    A 5-s difference would be ~0.3 m/s off (measured on such logs, see
    :mod:`shipman.initial_state`).  The 1-sigma of a 61-sample
    linear fit of 1-m noise is 0.0073 m/s, so 0.01 m/s is only a 1.4-sigma bound: about
    one noise draw in six misses it with *any* unbiased estimator.  This test uses one
    fixed draw (seed 4); the next test checks the estimator over 200 draws, seed-free.
    """
    df = track(n=61, dt=1.0, speed=7.5, psi0_deg=5.0, seed=4, pos_noise=1.0, hdg_noise_deg=0.1)
    est = estimate_initial_state(_trial_from(df))
    assert abs(est["u"] - 7.5) < 0.01
    assert abs(est["v"]) < 0.01
    assert abs(est["r"]) < math.radians(0.01)
    assert 0.004 < est["u_std"] < 0.012 and 0.004 < est["v_std"] < 0.012
    assert est["n_samples"] == 61 and "constant body velocity fit of x, y" in est["method"]
    # a 5-s difference, for contrast
    u5 = np.hypot(df.x_m[5] - df.x_m[0], df.y_m[5] - df.y_m[0]) / 5
    assert abs(u5 - 7.5) > 5 * abs(est["u"] - 7.5)


def test_initial_state_uncertainty_is_calibrated():
    """Over 200 noise draws: unbiased, mean |error| < 0.01 m/s, and the std is honest."""
    z, err = [], []
    for seed in range(200):
        df = track(n=61, dt=1.0, speed=6.0, psi0_deg=120.0, seed=100 + seed, pos_noise=1.0,
                   hdg_noise_deg=0.1)
        est = estimate_initial_state(_trial_from(df))
        err += [est["u"] - 6.0, est["v"]]
        z += [(est["u"] - 6.0) / est["u_std"], est["v"] / est["v_std"]]
    z, err = np.asarray(z), np.asarray(err)
    assert np.mean(np.abs(err)) < 0.01          # expected 0.8 sigma = 0.006 m/s
    assert abs(err.mean()) < 0.002
    assert abs(z.mean()) < 0.2
    assert 0.8 < z.std() < 1.25


def test_initial_state_window_stops_when_the_rudder_moves():
    df = track(n=200, dt=1.0, speed=5.0, seed=3, pos_noise=0.5)
    df.loc[40:, "rudder_deg"] = 20.0
    est = estimate_initial_state(_trial_from(df))
    assert est["n_samples"] == 40 and est["window_s"] == 39
    assert "before the rudder moved" in est["method"]
    est = estimate_initial_state(_trial_from(df), window_s=20)
    assert est["n_samples"] == 21


def test_initial_state_turning_and_logged_velocities():
    df = track(n=60, dt=1.0, speed=5.0, psi0_deg=0.0, r_degps=1.0)     # already turning
    est = estimate_initial_state(_trial_from(df))
    assert est["u"] == pytest.approx(5.0, abs=1e-3)
    assert est["v"] == pytest.approx(0.0, abs=1e-3)
    assert est["r"] == pytest.approx(math.radians(1.0), rel=1e-6)
    tr = _trial_from(df)
    rng = np.random.default_rng(0)
    tr = Trial(**{**tr.__dict__, "channels": {"u": 4.0 + rng.normal(0, 0.05, 60),
                                              "v": np.full(60, -0.2),
                                              "r": np.full(60, 0.01)}})
    est = estimate_initial_state(tr)
    assert est["method"].startswith("logged u (mean), v (mean)")
    assert est["u"] == pytest.approx(4.0, abs=0.03) and est["v"] == pytest.approx(-0.2)
    assert est["r"] == pytest.approx(0.01)
    assert est["u_std"] == pytest.approx(0.05 / math.sqrt(60), rel=0.3)


def test_initial_state_too_short():
    df = track(n=3)
    with pytest.raises(InputError, match="needs at least"):
        estimate_initial_state(_trial_from(df))


def test_trailing_delimiter_rps_and_rpm_and_utf16(tmp_path):
    text = "".join(line + ",\n" for line in SIMPLE.splitlines())        # "a,b,...,rpm,"
    tr = read_trial(write(tmp_path, text))
    assert len(tr) == 4 and tr.meta["ignored_columns"] == []
    bad = text.replace("3,15,1.5,11,2,80,", "3,15,1.5,11,2,80,9")
    with pytest.raises(InputError, match="column 7 has no header but holds data"):
        read_trial(write(tmp_path, bad, name="b.csv"))
    both = SIMPLE.replace("rpm\n", "rpm,rps\n").replace(",80\n", ",80,1.3333333333333333\n")
    tr = read_trial(write(tmp_path, both, name="c.csv"))
    assert tr.n[0] == pytest.approx(4 / 3) and tr.meta["warnings"] == []
    wide = write(tmp_path, SIMPLE.encode("utf-16"), name="d.csv")
    with pytest.raises(InputError, match="UTF-16"):
        read_trial(wide)
    assert len(read_trial(wide, columns={"encoding": "utf-16"})) == 4


def test_an_unquoted_date_in_the_trial_block_is_kept_as_iso_text(tmp_path):
    """YAML reads 2024-05-01 as a date: the sidecar was refused with 'expected text, got date'."""
    path = write(tmp_path, SIMPLE, "d.csv")
    (tmp_path / "d.yaml").write_text("trial:\n  date: 2024-05-01\n  notes: 2024-05-01 10:30:00\n")
    declared = read_trial(path).meta["declared"]
    assert declared == {"date": "2024-05-01", "notes": "2024-05-01T10:30:00"}
    json.dumps(declared)
