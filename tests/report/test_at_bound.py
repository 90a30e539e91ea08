"""Coefficients a fit left at their sign bound are shown as ``0 (at bound)`` with no
standard error, in the terminal table, summary.md and the report; and the small
wording of measures (counts as integers, "time to 90°")."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import pytest

from shipman.report.comparison import compare_identify, comparison_section, identify_table
from shipman.report.identify_md import identify_markdown, identify_terminal
from shipman.report.load import Run
from shipman.report.sections.common import Section
from shipman.report.sections.identify import _coefficients
from shipman.report.summary_md import (AT_BOUND_NOTE, at_bound_names, compared_rows, fmt_at_bound,
                                       label_unit, measures_rows, terminal_table)

WARN = ("{}: stopped at its bound (its sign would flip): the data push it outside the physical "
        "range; its standard error does not apply")
FLAG = "{}: at its bound (its sign would flip); not identified"


def _summary(structured=False, flags=True, warnings=True) -> dict:
    """A small identify summary.json as shipman.identification writes it: Yr at its
    bound (value 4.16e-17, std 0.26: a std % of 6.1e+17 if taken at face value)."""
    fit = {"method": "batch-lm", "loss": "linear", "objective": "weighted", "message": "converged",
           "iterations": 7, "max_iterations": 50, "success": True,
           "coefficients": {"Yv": {"initial": -0.4, "identified": -0.35, "std": 0.01},
                            "Yr": {"initial": 0.081166, "identified": 4.1633e-17, "std": 0.26},
                            "Nr": {"initial": -0.05, "identified": -0.06, "std": 0.002}},
           "warnings": [WARN.format("Yr")] if warnings else []}
    if structured:
        fit["at_bound"] = ["Nr"]
    rm = {"position_m": 3.2, "heading_deg": 1.5, "speed_mps": 0.05}
    return {"command": "identify", "ship": {"name": "Tanker", "model": "mmg"},
            "fit": fit, "rmsd": {"initial": rm, "final": rm},
            "trials": [{"name": "turn", "rmsd_initial": rm, "rmsd_final": rm}],
            "diagnosis": {"verdict": "none", "effects": [], "flags": [FLAG.format("Yr")] if flags else []},
            "per_trial_fits": []}


# ----------------------------------------------------------------------------- which names

def test_names_come_from_the_diagnosis_flags_and_the_warnings():
    assert at_bound_names(_summary()) == ["Yr"]
    assert at_bound_names(_summary(flags=False)) == ["Yr"]          # warnings alone
    assert at_bound_names(_summary(warnings=False)) == ["Yr"]       # flags alone
    assert at_bound_names(_summary(flags=False, warnings=False)) == []


def test_a_structured_at_bound_list_is_preferred():
    assert at_bound_names(_summary(structured=True)) == ["Nr"]


def test_warnings_about_other_things_do_not_count():
    s = _summary(flags=False, warnings=False)
    s["fit"]["warnings"] = ["Yv: poorly determined by these trials (std 1 vs value 0.3)",
                            "the data cannot determine the combination 0.7 Yr + 0.7 Nr"]
    s["diagnosis"]["flags"] = ["Nr = -3 is outside the physical range of a damping [-1, 0]: it has "
                               "absorbed something else", FLAG.format("not_a_coefficient")]
    assert at_bound_names(s) == []


def test_the_bound_is_shown_not_the_rounding_noise():
    assert fmt_at_bound({"initial": 0.081166, "identified": 4.1633e-17}) == "0 (at bound)"
    assert fmt_at_bound({"initial": -0.134, "identified": -0.0}) == "0 (at bound)"
    assert fmt_at_bound({"initial": -0.134, "identified": 0.0}) == "0 (at bound)"


# ----------------------------------------------------------------------------- the renderings

def test_terminal_table():
    text = identify_terminal(_summary())
    line = next(ln for ln in text.splitlines() if ln.strip().startswith("Yr "))
    assert line.rstrip().endswith("0 (at bound)")
    assert "±" not in line and "e-17" not in line
    assert "± 0.01" in next(ln for ln in text.splitlines() if ln.strip().startswith("Yv "))


def _row(md: str, name: str) -> list[str]:
    line = next(ln for ln in md.splitlines() if ln.startswith(f"| {name} |"))
    return [c.strip() for c in line.strip("|").split("|")]


def test_summary_md():
    md = identify_markdown(_summary())
    assert _row(md, "Yr") == ["Yr", "0.08117", "0 (at bound)", "—", "—"]
    assert _row(md, "Yv") == ["Yv", "-0.4", "-0.35", "0.01", "2.9"]
    assert AT_BOUND_NOTE in md
    assert "e+17" not in md and "e-17" not in md
    assert AT_BOUND_NOTE not in identify_markdown(_summary(flags=False, warnings=False))


def test_summary_md_joint_vs_per_trial():
    s = _summary()
    s["per_trial_fits"] = [{"trial": "turn", "coefficients": {"Yv": -0.3, "Yr": 0.01, "Nr": -0.05}}]
    md = identify_markdown(s)
    joint = md.split("## Joint fit vs fits to each trial alone")[1]
    assert _row(joint, "Yr")[:2] == ["Yr", "0 (at bound)"]


def test_report_coefficient_table():
    sec = Section()
    _coefficients(sec, _summary())
    md = "\n".join(sec.lines)
    assert _row(md, "Yr") == ["Yr", "0.08117", "0 (at bound)", "—", "—"]
    assert _row(md, "Yv")[2] == "-0.35 ± 0.01"
    assert AT_BOUND_NOTE in md


def _run(tmp: Path, name: str, summary: dict) -> Run:
    return Run(path=tmp / name, kind="identify", summary=summary, manifest={})


def test_report_comparison_neither_quotes_nor_flags_an_at_bound_coefficient(tmp_path):
    free = _summary(flags=False, warnings=False)
    free["fit"]["coefficients"]["Yr"].update(identified=0.08, std=0.001)
    a, b = _run(tmp_path, "a", free), _run(tmp_path, "b", _summary())
    assert identify_table(b)["Yr"][0] == 0.0 and math.isnan(identify_table(b)["Yr"][1])
    # 0.08 -> 0 with a std of 0.26 taken at face value, or of 0.001: not a measured move
    assert [fl["coefficient"] for fl in compare_identify([a, b])] == []
    moved = copy.deepcopy(free)
    moved["fit"]["coefficients"]["Yr"].update(identified=0.05, std=0.001)
    assert [fl["coefficient"] for fl in compare_identify([a, _run(tmp_path, "c", moved)])] == ["Yr"]
    sec = comparison_section([a, b], 3)
    md = "\n".join(sec.lines)
    assert _row(md, "Yr") == ["Yr", "0.08 ± 0.001", "0 (at bound)"]


# ----------------------------------------------------------------------------- wording of measures

def test_counts_are_integers_and_heading_levels_have_degrees():
    meas = {"time_to_90_s": 123.456, "time_to_180_s": 250.0, "n_reversals": 5.0,
            "advance_m": 5.0, "time_to_check_yaw_s": 12.0, "verdict": "stable"}
    rows = {r[0]: r[1:] for r in measures_rows(meas)}
    assert rows["n reversals"] == ("5", "")
    assert rows["time to 90°"] == ("123.46", "s")
    assert rows["time to 180°"] == ("250.00", "s")
    assert rows["advance"] == ("5.00", "m")                 # not a count: decimals kept
    assert rows["time to check yaw"] == ("12.00", "s")
    assert label_unit("time_to_360_s") == ("time to 360°", "s")
    assert label_unit("time_to_dead_in_water_s") == ("time to dead in water", "s")


def test_counts_in_the_terminal_and_replay_tables():
    s = {"ship": {"name": "Tanker"}, "manoeuvre": {"kind": "zigzag"},
         "measures": {"n_reversals": 5.0, "first_overshoot_deg": 7.25, "time_to_90_s": None}}
    text = terminal_table(s)
    assert "n reversals" in text and "5.00" not in text
    assert next(ln for ln in text.splitlines() if "n reversals" in ln).split()[-1] == "5"
    assert "time to 90°" in text
    rows = compared_rows({"n_reversals": 4.0, "period_s": 100.0}, {"n_reversals": 5.0, "period_s": 90.0})
    assert rows[0] == ("n reversals", "4", "5", "")
    assert rows[1] == ("period", "100.00", "90.00", "s")
    assert compared_rows({"n_reversals": None}, {"n_reversals": 2.5})[0][1:3] == ("—", "2.50")


@pytest.mark.parametrize("value", [float("nan"), float("inf")])
def test_a_count_that_is_not_finite_is_not_an_integer(value):
    assert measures_rows({"n_reversals": value})[0][1] != "0"


def test_counts_in_the_report_measures_table():
    from shipman.report.sections.simulate import measures_table
    md = measures_table({"n_reversals": 5.0, "advance_m": 640.0, "time_to_90_s": 80.0}, L=320.0)
    assert _row(md, "n reversals") == ["n reversals", "5", "", ""]
    assert _row(md, "advance") == ["advance", "640.00", "m", "2.00"]
    assert _row(md, "time to 90°") == ["time to 90°", "80.00", "s", ""]
