"""simulate --manoeuvre straight, --program FILE (hold / interpolate), the zigzag and
stopping defaults, and the calm-water notice of a replay of a log with wind."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[2]
KVLCC2 = ROOT / "ships" / "kvlcc2.yaml"          # symmetric and course stable: runs straight
OSAKA_MODEL = ROOT / "ships" / "esso_osaka_model.yaml"
WIND_LOG = ROOT / "trials" / "concealed" / "wind_logged.csv"


def run_cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "shipman", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd, timeout=300)


def _summary(out):
    return json.loads((out / "summary.json").read_text())


def _one_line_exit_2(p, out, *needles):
    assert p.returncode == 2, p.stdout + p.stderr
    assert "Traceback" not in p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    for n in needles:
        assert n in lines[0], (n, lines[0])
    assert not out.exists()


# --------------------------------------------------------------------------- straight running

def test_straight_in_a_current_drifts_east_of_the_course_line(tmp_path):
    out = tmp_path / "drift"
    p = run_cli("simulate", KVLCC2, "--manoeuvre", "straight", "--duration", "300",
                "--current", "0.5@090", "--out", out)
    assert p.returncode == 0, p.stderr
    s = _summary(out)
    assert s["manoeuvre"]["kind"] == "straight" and s["manoeuvre"]["rudder_deg"] == 0.0
    ts = pd.read_csv(out / "timeseries.csv")
    t_end = ts["time_s"].iloc[-1]
    lat = s["measures"]["lateral_deviation_m"]
    assert lat == pytest.approx(0.5 * t_end, rel=0.03)          # set towards east = starboard
    assert ts["y_m"].iloc[-1] == pytest.approx(lat, rel=1e-9)    # heading north: east of the line
    assert np.all(ts["rudder_deg"] == 0.0)
    assert "lateral deviation" in p.stdout and "lateral deviation" in (out / "summary.md").read_text()


def test_straight_without_current_stays_on_the_course_line(tmp_path):
    out = tmp_path / "calm"
    p = run_cli("simulate", KVLCC2, "-m", "straight", "--duration", "300", "--heading", "45",
                "--out", out)
    assert p.returncode == 0, p.stderr
    m = _summary(out)["measures"]
    assert abs(m["lateral_deviation_m"]) < 1e-6
    assert abs(m["heading_change_deg"]) < 1e-9
    assert m["distance_along_course_m"] > 2000


def test_help_lists_straight_and_the_defaults():
    p = run_cli("simulate", "--help")
    assert p.returncode == 0
    text = " ".join(p.stdout.split())
    assert "straight" in text and "--program" in text and "--program-mode" in text
    assert "-0.8 x the approach rpm" in text
    assert "default: the --rudder angle" in text


def test_turning_with_zero_rudder_still_refused(tmp_path):
    out = tmp_path / "run"
    p = run_cli("simulate", KVLCC2, "--rudder", "0", "--out", out)
    _one_line_exit_2(p, out, "--rudder", "non-zero")


# --------------------------------------------------------------------------- defaults

def test_zigzag_defaults_to_the_rudder_angle(tmp_path):
    out = tmp_path / "zz"
    p = run_cli("simulate", KVLCC2, "-m", "zigzag", "--rudder", "10", "--out", out)
    assert p.returncode == 0, p.stderr
    s = _summary(out)
    assert s["manoeuvre"]["zigzag_deg"] == 10.0
    assert s["measures"]["switching_heading_deg"] == pytest.approx(10.0, abs=0.1)
    assert any(r["criterion"].startswith("10/10 zigzag") for r in s["imo"])


def test_stopping_defaults_to_minus_0_8_of_the_approach_rpm(tmp_path):
    out = tmp_path / "stop"
    p = run_cli("simulate", KVLCC2, "-m", "stopping", "--rpm", "90", "--out", out)
    assert p.returncode == 0, p.stderr
    s = _summary(out)
    assert s["manoeuvre"]["astern_rpm"] == pytest.approx(-72.0)
    assert s["measures"]["track_reach_m"] > 0


# --------------------------------------------------------------------------- --program

PROGRAMME = "time_s,rudder_deg\n0,0\n40,10\n120,-10\n200,-10\n"


def _programme_rudder(t, mode):
    """The programme's rudder command at ``t`` [s] in ``mode``."""
    rows_t, rows_d = np.array([0, 40, 120, 200.0]), np.array([0, 10, -10, -10.0])
    if mode == "interpolate":
        return np.interp(t, rows_t, rows_d)
    return rows_d[np.searchsorted(rows_t, t, side="right") - 1]


@pytest.fixture(scope="module")
def programme_runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("prog")
    f = d / "programme.csv"
    f.write_text(PROGRAMME)
    runs = {}
    for mode in ("hold", "interpolate"):
        out = d / mode
        p = run_cli("simulate", KVLCC2, "--program", f, "--program-mode", mode, "--out", out)
        assert p.returncode == 0, p.stderr
        runs[mode] = out
    return f, runs


@pytest.mark.parametrize("mode", ["hold", "interpolate"])
def test_program_reproduces_its_rudder(programme_runs, mode):
    f, runs = programme_runs
    out = runs[mode]
    s = _summary(out)
    assert s["manoeuvre"]["kind"] == "program"
    prog = s["manoeuvre"]["program"]
    assert prog["mode"] == mode and prog["file"] == str(f)
    assert prog["time_s"] == [0, 40, 120, 200] and prog["rudder_deg"] == [0, 10, -10, -10]
    assert prog["rpm"] is None                                   # no rpm column: approach rpm held
    assert s["manoeuvre"]["duration_s"] == 200.0                 # default: the last time
    assert str(f) in json.loads((out / "manifest.json").read_text())["inputs"]
    ts = pd.read_csv(out / "timeseries.csv")
    t = ts["time_s"].to_numpy()
    assert t[-1] == pytest.approx(200.0, abs=2.0)
    assert np.allclose(ts["rpm"], s["approach"]["rpm"])
    # away from the steps the actual rudder follows the programme (servo lag < 1 deg)
    steady = np.ones(t.size, bool)
    for t_step in (40.0, 120.0):
        steady &= ~((t >= t_step) & (t < t_step + 12.0))
    want = _programme_rudder(t, mode)
    assert np.max(np.abs(ts["rudder_deg"].to_numpy()[steady] - want[steady])) < 1.0


def test_program_hold_and_interpolate_differ(programme_runs):
    _, runs = programme_runs
    h, i = (pd.read_csv(runs[m] / "timeseries.csv") for m in ("hold", "interpolate"))
    k = int(np.argmin(np.abs(h["time_s"] - 20.0)))
    assert h["rudder_deg"][k] == pytest.approx(0.0, abs=1e-9)      # held at row 1
    assert i["rudder_deg"][k] == pytest.approx(5.0, abs=1.0)        # half-way to row 2
    assert abs(h["heading_deg"].iloc[-1] - i["heading_deg"].iloc[-1]) > 1.0


def test_program_yaml_rows_with_rpm(tmp_path):
    f = tmp_path / "prog.yaml"
    f.write_text("- {time_s: 0, rudder_deg: 5, rpm: 90}\n- {time_s: 60, rudder_deg: -5, rpm: 60}\n"
                 "- {time_s: 100, rudder_deg: -5, rpm: 60}\n")
    out = tmp_path / "run"
    p = run_cli("simulate", KVLCC2, "--program", f, "--out", out)
    assert p.returncode == 0, p.stderr
    ts = pd.read_csv(out / "timeseries.csv")
    late = ts["time_s"] > 80
    assert np.allclose(ts["rpm"][late], 60.0, atol=0.5)
    assert np.allclose(ts["rudder_deg"][late], -5.0, atol=0.05)
    assert _summary(out)["manoeuvre"]["program"]["rpm"] == [90, 60, 60]


def test_program_yaml_columns_equal_csv(tmp_path, programme_runs):
    f = tmp_path / "cols.yaml"
    f.write_text("time_s: [0, 40, 120, 200]\nrudder_deg: [0, 10, -10, -10]\n")
    out = tmp_path / "run"
    p = run_cli("simulate", KVLCC2, "--program", f, "--out", out)
    assert p.returncode == 0, p.stderr
    a = pd.read_csv(out / "timeseries.csv")
    b = pd.read_csv(programme_runs[1]["hold"] / "timeseries.csv")
    pd.testing.assert_frame_equal(a, b)


BAD_PROGRAMMES = {
    "time backwards": ("p.csv", "time_s,rudder_deg\n0,0\n20,10\n10,5\n", ["row 4", "time"]),
    "duplicated time": ("p.csv", "time_s,rudder_deg\n0,0\n20,10\n20,5\n", ["row 4", "time"]),
    "NaN": ("p.csv", "time_s,rudder_deg\n0,0\n20,nan\n", ["row 3", "rudder_deg", "NaN"]),
    "empty cell": ("p.csv", "time_s,rudder_deg,rpm\n0,0,80\n20,5,\n", ["row 3", "'rpm'"]),
    "unknown column": ("p.csv", "time_s,rudder_deg,rmp\n0,0,80\n", ["'rmp'", "did you mean 'rpm'"]),
    "missing column": ("p.csv", "time_s,rpm\n0,80\n", ["missing column", "rudder_deg"]),
    "text": ("p.csv", "time_s,rudder_deg\n0,port\n", ["row 2", "rudder_deg", "'port'"]),
    "beyond the rudder limit": ("p.csv", "time_s,rudder_deg\n0,0\n30,40\n",
                                ["row 3", "rudder_deg", "rudder.max_deg = 35"]),
    "beyond max rpm": ("p.csv", "time_s,rudder_deg,rpm\n0,0,80\n30,5,500\n",
                       ["row 3", "'rpm'", "propulsion.max_rpm"]),
    "negative time": ("p.csv", "time_s,rudder_deg\n-10,0\n30,5\n", ["row 2", "time_s", "negative"]),
    "header only": ("p.csv", "time_s,rudder_deg\n", ["no data rows"]),
    "yaml NaN": ("p.yaml", "- {time_s: 0, rudder_deg: 0}\n- {time_s: 9, rudder_deg: .nan}\n",
                 ["row 2", "rudder_deg", "nan"]),
    "yaml unknown key": ("p.yaml", "- {time_s: 0, rudder: 0}\n", ["'rudder'", "rudder_deg"]),
    "yaml ragged columns": ("p.yaml", "time_s: [0, 10]\nrudder_deg: [0, 1, 2]\n", ["differ in length"]),
    "yaml rpm in some rows": ("p.yaml", "- {time_s: 0, rudder_deg: 0, rpm: 80}\n- {time_s: 9, rudder_deg: 1}\n",
                              ["row 2", "rpm"]),
    "yaml syntax": ("p.yaml", "time_s: [0, 10\n", ["YAML syntax error", "line"]),
}


@pytest.mark.parametrize("case", sorted(BAD_PROGRAMMES))
def test_bad_programme_exit_2_one_line(tmp_path, case):
    name, text, needles = BAD_PROGRAMMES[case]
    f = tmp_path / name
    f.write_text(text)
    out = tmp_path / "run"
    p = run_cli("simulate", KVLCC2, "--program", f, "--out", out)
    _one_line_exit_2(p, out, str(f), *needles)


@pytest.mark.parametrize("args,needles", [
    (["--program", "{missing}"], ["programme file not found", "nope.csv"]),
    (["--program", "{prog}", "--program-mode", "linear"], ["--program-mode", "'linear'"]),
    (["--program", "{prog}", "-m", "zigzag"], ["--program", "--manoeuvre zigzag"]),
    (["--program", "{prog}", "--rudder", "10"], ["--rudder", "does not apply to --program"]),
])
def test_bad_program_options_exit_2(tmp_path, args, needles):
    prog = tmp_path / "p.csv"
    prog.write_text(PROGRAMME)
    args = [a.format(missing=tmp_path / "nope.csv", prog=prog) for a in args]
    out = tmp_path / "run"
    p = run_cli("simulate", KVLCC2, *args, "--out", out)
    _one_line_exit_2(p, out, *needles)


# --------------------------------------------------------------------------- replay notices

def test_replay_of_a_wind_log_in_calm_water_says_so(tmp_path):
    out = tmp_path / "rep"
    p = run_cli("simulate", OSAKA_MODEL, "--trial", WIND_LOG, "--initial", "log", "--out", out)
    assert p.returncode == 0, p.stderr
    s = _summary(out)
    assert s["environment"]["text"] == "calm water, no current"
    assert len(s["notices"]) == 1 and "--wind logged" in s["notices"][0]
    md = (out / "summary.md").read_text()
    assert "## Notices" in md
    notice = [line for line in md.splitlines() if "--wind logged" in line]
    assert notice and "calm water, no current" in notice[0] and "wind channels" in notice[0]
    assert "--wind logged" in p.stderr and "shipman: note:" in p.stderr


def test_replay_notice_only_without_the_logged_wind():
    from shipman.environment import environment_from_flags
    from shipman.io.trial import read_trial
    from shipman.simulation import replay_notices

    trial = read_trial(WIND_LOG)
    assert "calm water, no current" in replay_notices(trial, None)[0]
    logged = environment_from_flags(wind="logged").for_trial(trial)
    assert replay_notices(trial, logged) == []
    fixed = environment_from_flags(wind="5@270")
    assert "--wind logged" in replay_notices(trial, fixed)[0]
    no_wind = read_trial(ROOT / "trials" / "concealed" / "null.csv")
    assert replay_notices(no_wind, None) == []
