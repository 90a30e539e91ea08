"""Trial logs the fuzz run found mishandled: ragged rows, ambiguous headers, a YAML file
given as the log, time in milliseconds, ignored columns."""

import json
import subprocess
import sys

import numpy as np
import pytest

from shipman.errors import InputError
from shipman.io.trial import read_trial

from _paths import ROOT

HEADER = "time_s,x_m,y_m,heading_deg,rudder_deg,rpm"
ROWS = ["0,0,0,10,0,80", "1,5,0.5,10,0,80", "2,10,1,10,1,80", "3,15,1.5,11,2,80"]


def write(tmp_path, lines, name="run.csv"):
    p = tmp_path / name
    p.write_text("".join(line + "\n" for line in lines))
    return p


def one_line(err) -> str:
    text = str(err.value)
    assert "\n" not in text
    return text


# ---------------------------------------------------------------------------
# rows with fewer (or more) fields than the header
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("row, fields", [
    ("2,10,1,1,80", 5),          # a field dropped in the middle: values would shift left
    ("2,10,1,10,1", 5),          # the last field missing
    ("2,10", 2),
])
def test_a_row_with_fewer_fields_than_the_header_is_an_error(tmp_path, row, fields):
    p = write(tmp_path, [HEADER, ROWS[0], ROWS[1], row, ROWS[3]])
    with pytest.raises(InputError) as err:
        read_trial(p)
    assert one_line(err) == (f"{p}: row 4: has {fields} fields, the header has 6; fix or delete "
                             f"the row (or check the delimiter)")


def test_every_short_row_is_named_at_once(tmp_path):
    p = write(tmp_path, [HEADER, ROWS[0], "1,5,0.5,10,0", "2,10,1,10", ROWS[3]])
    with pytest.raises(InputError, match=r"rows 3, 4: fewer fields than the header \(e.g. row 3: "
                                         r"5 fields, the header has 6\)"):
        read_trial(p)


def test_an_empty_cell_is_not_a_missing_field(tmp_path):
    # the field is there but empty: an empty optional cell is a missing value ...
    tr = read_trial(write(tmp_path, [HEADER + ",u_mps"] + [r + ",5" for r in ROWS[:2]]
                          + [ROWS[2] + ","] + [ROWS[3] + ",5"]))
    assert tr.meta["missing_values"] == {"u_mps": 1}
    # ... and an empty required cell the error the docs describe
    with pytest.raises(InputError, match=r"row 4: rpm \(column 'rpm'\) is empty"):
        read_trial(write(tmp_path, [HEADER, ROWS[0], ROWS[1], "2,10,1,10,1,", ROWS[3]], "b.csv"))


@pytest.mark.parametrize("how", ["every line", "header only", "rows only"])
def test_a_trailing_delimiter_is_fine_wherever_it_is(tmp_path, how):
    head = HEADER + ("," if how != "rows only" else "")
    rows = [r + ("," if how != "header only" else "") for r in ROWS]
    tr = read_trial(write(tmp_path, [head] + rows))
    ref = read_trial(write(tmp_path, [HEADER] + ROWS, "ref.csv"))
    for key in ("time", "x", "y", "psi", "delta", "n"):
        assert np.array_equal(getattr(tr, key), getattr(ref, key)), key
    assert tr.meta["ignored_columns"] == [] and tr.meta["warnings"] == []


def test_a_long_first_row_does_not_shift_the_columns(tmp_path):
    # pandas would take the extra field of a long first row as the index
    p = write(tmp_path, [HEADER, ROWS[0] + ",9"] + ROWS[1:])
    with pytest.raises(InputError) as err:
        read_trial(p)
    assert one_line(err).endswith("row 2: has 7 fields, the header has 6; fix or delete the row "
                                  "(or check the delimiter)")


def test_a_quoted_delimiter_is_part_of_its_field(tmp_path):
    tr = read_trial(write(tmp_path, [HEADER + ",note"] + [r + ',"a, b"' for r in ROWS]))
    assert list(tr.extra["note"]) == ["a, b"] * 4
    with pytest.raises(InputError, match=r"row 3: has 6 fields, the header has 7"):
        read_trial(write(tmp_path, [HEADER + ",note", ROWS[0] + ',"a, b"', "1,5,0.5,10,0,80"]
                         + [r + ',"a, b"' for r in ROWS[2:]], "b.csv"))


def test_a_short_row_in_a_whitespace_delimited_log(tmp_path):
    lines = [line.replace(",", "  ") for line in [HEADER] + ROWS]
    (tmp_path / "w.columns.yaml").write_text("delimiter: whitespace\n")
    assert len(read_trial(write(tmp_path, lines, "w.csv"))) == 4
    lines[2] = "1  5  0.5  10  80"
    with pytest.raises(InputError, match=r"row 3: has 5 fields, the header has 6"):
        read_trial(write(tmp_path, lines, "w.csv"))


def test_empty_and_comment_lines_are_not_short_rows(tmp_path):
    (tmp_path / "c.columns.yaml").write_text("comment: '#'\n")
    tr = read_trial(write(tmp_path, [HEADER, ROWS[0], "", "# a note, here", ROWS[1], ",,",
                                     *ROWS[2:]], "c.csv"))
    assert len(tr) == 4 and tr.meta["empty_rows_dropped"] == 2


# ---------------------------------------------------------------------------
# headers that are the same column after case-folding
# ---------------------------------------------------------------------------

def test_two_headers_equal_but_for_case_are_named_as_ambiguous(tmp_path):
    p = write(tmp_path, [HEADER.replace("rpm", "RPM") + ",Rpm"] + [r + ",0" for r in ROWS])
    with pytest.raises(InputError) as err:
        read_trial(p)
    msg = one_line(err)
    assert "rpm: the headers 'RPM' and 'Rpm' are ambiguous" in msg
    assert "missing required" not in msg


def test_an_exact_match_wins_over_a_case_folded_one(tmp_path):
    tr = read_trial(write(tmp_path, [HEADER + ",RPM"] + [r + ",0" for r in ROWS]))
    assert tr.n[0] == pytest.approx(80 / 60) and tr.meta["ignored_columns"] == ["RPM"]


def test_a_mapped_header_that_is_ambiguous(tmp_path):
    (tmp_path / "m.columns.yaml").write_text("rpm: Prop\n")
    p = write(tmp_path, [HEADER.replace("rpm", "prop") + ",PROP"] + [r + ",0" for r in ROWS],
              "m.csv")
    with pytest.raises(InputError, match=r"rpm: the headers 'prop' and 'PROP' are ambiguous"):
        read_trial(p)
    (tmp_path / "m.columns.yaml").write_text("rpm: PROP\n")          # exact: not ambiguous
    assert read_trial(p).n[0] == 0.0


# ---------------------------------------------------------------------------
# a YAML file given where the log is expected
# ---------------------------------------------------------------------------

SHIP_TEXT = (ROOT / "ships" / "esso_190k.yaml").read_text(encoding="utf-8")


@pytest.mark.parametrize("name, why", [
    ("ship.yaml", "a .yaml file"),            # it would be its own sidecar column map
    ("ship.YML", "a .yaml file"),
    ("ship.csv", "it looks like YAML: 'name: Esso 190,000 dwt tanker'"),
    ("ship", "it looks like YAML"),
])
def test_a_yaml_file_as_the_log_is_one_short_line(tmp_path, name, why):
    p = tmp_path / name
    p.write_text(SHIP_TEXT)
    with pytest.raises(InputError) as err:
        read_trial(p)
    msg = one_line(err)
    assert msg.startswith(f"{p}: not a CSV trial log ({why}") and len(msg) < 300


def test_a_log_with_a_comment_preamble_and_colons_is_not_taken_for_yaml(tmp_path):
    (tmp_path / "p.columns.yaml").write_text("comment: '#'\n")
    lines = ["# vessel: test", "# date: 2020-10-14", "# note: a: b", HEADER] + ROWS
    assert len(read_trial(write(tmp_path, lines, "p.csv"))) == 4
    lines = ["Trial: 7", HEADER] + ROWS                     # a preamble line, skipped
    (tmp_path / "q.columns.yaml").write_text("skip_rows: 1\n")
    assert len(read_trial(write(tmp_path, lines, "q.csv"))) == 4


def test_cli_sensitivity_with_the_ship_file_as_the_log(tmp_path):
    ship = ROOT / "ships" / "esso_190k.yaml"
    p = subprocess.run([sys.executable, "-m", "shipman", "sensitivity", str(ship), str(ship)],
                       cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert p.returncode == 2
    err = p.stderr.strip()
    assert "\n" not in err and len(err) < 300
    assert err.startswith(f"shipman: error: {ship}: not a CSV trial log")


def test_a_short_log_after_a_long_key_value_preamble_is_not_taken_for_yaml(tmp_path):
    (tmp_path / "k.columns.yaml").write_text("skip_rows: 8\n")
    lines = [f"key{i}: value {i}" for i in range(8)] + [HEADER] + ROWS
    assert len(read_trial(write(tmp_path, lines, "k.csv"))) == 4


# ---------------------------------------------------------------------------
# time logged in milliseconds
# ---------------------------------------------------------------------------

def _moving(n=200, dt=1.0, time_scale=1.0, speed=5.0):
    """A ship going north at ``speed`` m/s, sampled every ``dt`` s, its time column
    written ``time_scale`` times the seconds; with a logged u_mps."""
    lines = [HEADER + ",u_mps"]
    for k in range(n):
        t = k * dt
        lines.append(f"{t * time_scale:.10g},{speed * t:.10g},0,0,{5 * (k % 40 < 20):g},80,"
                     f"{speed:g}")
    return lines


def test_time_in_milliseconds_is_refused_naming_the_column_and_the_unit(tmp_path):
    """The track crawls at 5 mm/s while u_mps logs 5 m/s: a fit of it "succeeded"."""
    p = write(tmp_path, _moving(time_scale=1000.0))
    with pytest.raises(InputError) as err:
        read_trial(p)
    assert one_line(err) == (
        f"{p}: time_s (column 'time_s', unit s): the median interval between samples is "
        f"1e+03 s and the track runs at 0.005 m/s while u_mps logs 5 m/s, which is no ship's "
        f"log (sampled every 0.01 to 10 s, at most ~30 m/s): it looks like milliseconds (1-s "
        f"intervals, 5 m/s); set unit: ms in the column map (time_s: {{column: 'time_s', "
        f"unit: ms}}) or convert the column to seconds")


def test_a_10_hz_log_in_milliseconds_is_caught_at_the_limit(tmp_path):
    with pytest.raises(InputError, match="it looks like milliseconds"):
        read_trial(write(tmp_path, _moving(n=2000, dt=0.1, time_scale=1000.0)))
    # without a logged speed: 5 mm/s is no ship's manoeuvre either
    lines = [ln.rsplit(",", 1)[0] for ln in _moving(time_scale=1000.0)]
    with pytest.raises(InputError, match=r"0.005 m/s, which is no ship's log .* milliseconds"):
        read_trial(write(tmp_path, lines, "nou.csv"))


@pytest.mark.parametrize("scale, unit, name", [(1 / 3600, "h", "hours"), (1 / 86400, "d", "days"),
                                               (1 / 60, "min", "minutes")])
def test_time_in_hours_days_or_minutes_is_refused_with_the_unit_to_declare(tmp_path, scale, unit,
                                                                           name):
    """Read as seconds the ship ran at 1000s of m/s: the replay diverged at t = 0."""
    lines = _moving(time_scale=scale)
    if unit == "d":                      # a spreadsheet's day serial numbers
        lines = [lines[0]] + [f"{45291.5 + float(ln.split(',', 1)[0]):.12f},"
                              + ln.split(",", 1)[1] for ln in lines[1:]]
    p = write(tmp_path, lines)
    with pytest.raises(InputError) as err:
        read_trial(p)
    text = one_line(err)
    assert text.startswith(f"{p}: time_s (column 'time_s', unit s): the median interval")
    assert f"it looks like {name} (1-s intervals, 5 m/s)" in text
    assert f"set unit: {unit} in the column map" in text
    assert ("day serial numbers" in text) == (unit == "d")
    (tmp_path / "run.columns.yaml").write_text(f"time_s: {{column: time_s, unit: {unit}}}\n")
    tr = read_trial(p)
    assert tr.meta["dt_median_s"] == pytest.approx(1.0, rel=1e-6) and tr.meta["warnings"] == []


def test_a_fast_track_without_a_logged_speed_names_both_units_that_fit(tmp_path):
    lines = [ln.rsplit(",", 1)[0] for ln in _moving(time_scale=1 / 3600)]
    with pytest.raises(InputError, match=r"it looks like hours \(1-s intervals, 5 m/s\) or days "
                                         r"\(24-s intervals, 0.208 m/s\); set unit: h"):
        read_trial(write(tmp_path, lines))


def test_a_track_faster_than_any_ship_with_no_unit_that_fits_says_to_check_both(tmp_path):
    with pytest.raises(InputError, match=r"1e-09 s .* check the unit of the time column \(a "
                                         r"column map takes unit: s, ms, min, h, d\) and of x_m"):
        read_trial(write(tmp_path, _moving(time_scale=1e-9)))


def test_time_mapped_in_ms_and_logs_sampled_up_to_10_s_are_not_warned_about(tmp_path):
    (tmp_path / "ms.columns.yaml").write_text("time_s: {column: time_s, unit: ms}\n")
    tr = read_trial(write(tmp_path, _moving(time_scale=1000.0), "ms.csv"))
    assert tr.meta["warnings"] == [] and tr.meta["dt_median_s"] == 1.0
    for dt in (0.01, 0.1, 1.0, 10.0, 60.0):
        tr = read_trial(write(tmp_path, _moving(dt=dt), f"dt{dt}.csv"))
        assert not any("interval between samples" in w for w in tr.meta["warnings"]), dt


def test_a_mapped_unit_that_still_gives_100_s_intervals_is_questioned(tmp_path):
    # a plausible track: 2 min between samples at 5 m/s, only warned about
    (tmp_path / "m.columns.yaml").write_text("time_s: {column: time_s, unit: min}\n")
    tr = read_trial(write(tmp_path, _moving(dt=120.0, time_scale=1 / 60), "m.csv"))
    hit = [w for w in tr.meta["warnings"] if "interval between samples" in w]
    assert hit == ["time_s (column 'time_s', unit min): the median interval between samples is "
                   "120 s, not the 0.01 to 10 s of a manoeuvring log: check the unit in the "
                   "column map"]
    # the track 60 x slower than the logged speed: the unit is wrong, and said so
    (tmp_path / "w.columns.yaml").write_text("time_s: {column: time_s, unit: min}\n")
    with pytest.raises(InputError, match=r"unit min\): the median interval between samples is "
                                         r"120 s .* it looks like seconds \(2-s intervals, 5 "
                                         r"m/s\); set unit: s in the column map \(time_s: "
                                         r"\{column: 'time_s', unit: s\}\)$"):
        read_trial(write(tmp_path, _moving(dt=2.0), "w.csv"))


@pytest.mark.parametrize("log", sorted(p.relative_to(ROOT).as_posix()
                                       for p in (ROOT / "trials").glob("*/*.csv")))
def test_no_bundled_log_is_taken_for_milliseconds(log):
    tr = read_trial(ROOT / log)
    assert not any("interval between samples" in w or "time in ms" in w
                   for w in tr.meta["warnings"])


# ---------------------------------------------------------------------------
# columns no contract column uses are listed; a contract name without its unit warns
# ---------------------------------------------------------------------------

def test_ignored_columns_are_listed_not_warned_about(tmp_path):
    tr = read_trial(write(tmp_path, [HEADER + ",operator,temp_C"]
                          + [r + ",bob,12.5" for r in ROWS]))
    assert tr.meta["ignored_columns"] == ["operator", "temp_C"]
    assert tr.meta["warnings"] == []
    assert list(tr.extra["operator"]) == ["bob"] * 4


def test_a_contract_name_without_its_unit_is_pointed_at(tmp_path):
    tr = read_trial(write(tmp_path, [HEADER + ",SOG,roll_deg"] + [r + ",5,0" for r in ROWS]))
    assert "sog" not in tr.channels
    assert tr.meta["ignored_columns"] == ["SOG", "roll_deg"]
    assert tr.meta["warnings"] == ["column 'SOG' is kept but not used: perhaps sog_mps? rename "
                                   "it or map it in a column map"]


def test_a_log_without_other_columns_has_no_such_warning(tmp_path):
    tr = read_trial(write(tmp_path, [HEADER] + ROWS))
    assert tr.meta["warnings"] == [] and tr.meta["ignored_columns"] == []


def test_cli_replay_summary_lists_the_ignored_columns(tmp_path):
    lines = _moving(n=60, speed=8.0)
    write(tmp_path, [lines[0] + ",operator"] + [r + ",bob" for r in lines[1:]])
    p = subprocess.run([sys.executable, "-m", "shipman", "simulate",
                        str(ROOT / "ships" / "esso_190k.yaml"), "--trial", "run.csv", "--out", "o"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["trial"]["ignored_columns"] == ["operator"]
    assert summary["trial"]["warnings"] == []
    assert "kept but not used: `operator`" in (tmp_path / "o" / "summary.md").read_text()


# ---------------------------------------------------------------------------
# a corrupt timestamp: one step longer than the rest of the record
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("last", ["1e7", "90000"])
def test_a_last_timestamp_beyond_the_rest_of_the_record_is_refused(tmp_path, last):
    """A replay would integrate over the whole step (a 1e7-s grid ran out of memory)."""
    lines = _moving(n=200)
    lines[-1] = last + lines[-1][lines[-1].index(","):]
    p = write(tmp_path, lines)
    with pytest.raises(InputError) as err:
        read_trial(p)
    text = one_line(err)
    assert text.startswith(f"{p}: row 201: time_s jumps from 198 s (row 200) to {float(last):g} s")
    assert "longer than the rest of the record (198 s): a corrupt timestamp" in text
    assert text.endswith("fix or delete row 201")


def test_a_corrupt_first_timestamp_names_the_first_row_and_one_far_beyond_the_median(tmp_path):
    lines = _moving(n=200)
    lines[1] = "-5000" + lines[1][1:]
    with pytest.raises(InputError, match=r"row 3: time_s jumps from -5000 s \(row 2\) .* fix or "
                                         r"delete row 2$"):
        read_trial(write(tmp_path, lines))
    # 2 x 1000 s at 10 Hz and a step of 25 min between: shorter than the rest, but 1.5e4
    # x the median interval
    t = np.r_[np.arange(10_000) * 0.1, 2500 + np.arange(10_000) * 0.1]
    lines = [HEADER] + [f"{ti:.10g},{ti:.10g},0,0,0,80" for ti in t]
    with pytest.raises(InputError, match=r"row 10002: .* 1.5e\+04 x the median interval 0.1 s: a "
                                         r"corrupt timestamp, not a dropout; fix the timestamps "
                                         r"there"):
        read_trial(write(tmp_path, lines, "long.csv"))


def test_a_long_dropout_is_still_a_gap_warning(tmp_path):
    lines = _moving(n=400)
    del lines[101:250]                  # 149 s missing of 399 s
    tr = read_trial(write(tmp_path, lines))
    assert [g["row"] for g in tr.meta["gaps"]] == [102]
    assert any(w.startswith("1 time gap(s) longer than 3 x") for w in tr.meta["warnings"])


@pytest.mark.parametrize("pos_scale, guess", [(0.25, "positions in km? time in ms?"),
                                              (4.0, "positions in cm or ft? time in min or h?")])
def test_the_speed_check_points_the_way_the_track_is_off(tmp_path, pos_scale, guess):
    lines = [HEADER + ",u_mps"] + [f"{k},{5 * k * pos_scale:g},0,0,{5 * (k % 40 < 20)},80,5"
                                   for k in range(200)]
    tr = read_trial(write(tmp_path, lines))
    (hit,) = [w for w in tr.meta["warnings"] if w.startswith("u_mps")]
    assert hit.endswith(f"({guess}); set the unit in the column map")


# ---------------------------------------------------------------------------
# encodings that are not a file's character encoding
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("codec", ["rot13", "base64", "hex", "zlib"])
def test_a_codec_that_is_not_a_text_encoding_is_refused_naming_the_key(tmp_path, codec):
    """raw.decode('rot13') raised LookupError: 'rot13' is not a text encoding."""
    (tmp_path / "run.columns.yaml").write_text(f"encoding: {codec}\n")
    with pytest.raises(InputError) as err:
        read_trial(write(tmp_path, [HEADER] + ROWS))
    assert one_line(err) == (f"{tmp_path / 'run.columns.yaml'}: encoding: {codec!r} is a data "
                             f"transform, not a text encoding; give the character encoding of "
                             f"the log (e.g. utf-8, latin-1, cp1252)")


def test_a_text_codec_that_fails_on_the_log_is_one_clean_line(tmp_path):
    (tmp_path / "run.columns.yaml").write_text("encoding: punycode\n")
    with pytest.raises(InputError) as err:
        read_trial(write(tmp_path, [HEADER] + ["0,0,0,10.5,0,80"] + ROWS[1:]))
    assert one_line(err).startswith(f"{tmp_path / 'run.csv'}: cannot decode the log as punycode (")


# ---------------------------------------------------------------------------
# an optional column empty in every row; a finite value no log can hold
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("col", ["u_mps", "sog_mps"])
def test_an_all_nan_optional_column_is_absent_with_one_warning(tmp_path, col):
    """numpy's 'All-NaN slice encountered' leaked from the unit checks."""
    import warnings
    lines = [HEADER + f",{col}"] + [r + ",NaN" for r in ROWS]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        tr = read_trial(write(tmp_path, lines))
    assert tr.channels == {} and tr.meta["missing_values"] == {}
    assert tr.meta["warnings"] == [f"{col} (column {col!r}) is empty in every row: treated as "
                                   f"not logged"]


@pytest.mark.parametrize("cell, unit", [("1e308", "m"), ("1e307", "km")])
def test_a_position_of_1e308_is_refused_like_an_infinite_one(tmp_path, cell, unit):
    """It overflowed the checks and the replay (RMSD null, exit 0)."""
    import warnings
    (tmp_path / "run.columns.yaml").write_text(f"x_m: {{column: x_m, unit: {unit}}}\n")
    rows = list(ROWS)
    rows[2] = "2," + cell + ",1,10,1,80"
    p = write(tmp_path, [HEADER] + rows)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError) as err:
            read_trial(p)
    value = "1e+308" if unit == "m" else "inf"
    assert one_line(err) == (f"{p}: row 4, column 'x_m' (x_m): {value} m is beyond ±1e+08 m, no "
                             f"value a log can hold; fix or delete the row(s)")
