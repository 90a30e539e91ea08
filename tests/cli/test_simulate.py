"""CLI end to end: each manoeuvre, --json, bad input (exit 2), interruption."""

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from _signals import INTERRUPTIBLE

ROOT = Path(__file__).resolve().parents[2]
TANKER = ROOT / "ships" / "esso_190k.yaml"


def run_cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "shipman", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd, timeout=300)


MANOEUVRES = [
    ("turning", ["--rudder", "35", "--rpm", "57", "--duration", "1500"], "tactical_diameter_m"),
    ("turning", ["--rudder", "-35", "--speed-kn", "10", "--duration", "1200"], "advance_m"),
    ("initial_turning", ["--rudder", "10", "--rpm", "80"], "distance_run_m"),
    ("zigzag", ["--rudder", "20", "--zigzag", "20", "--rpm", "80"], "first_overshoot_deg"),
    ("zigzag", ["--rudder", "-10", "--zigzag", "10", "--rpm", "80"], "second_overshoot_deg"),
    ("pullout", ["--rudder", "20", "--rpm", "80", "--duration", "2000"], "verdict"),
    ("spiral", ["--rudder", "15", "--rpm", "80", "--hold", "500"], "loop_width_deg"),
    ("reverse_spiral", ["--rudder", "20", "--rpm", "80", "--hold", "400"], "loop_width_deg"),
    ("stopping", ["--rpm", "80", "--astern-rpm", "-60", "--depth", "30"], "track_reach_m"),
]


@pytest.mark.parametrize("kind,args,key", MANOEUVRES, ids=[f"{m[0]}{m[1][1]}" for m in MANOEUVRES])
def test_each_manoeuvre_writes_a_complete_run(tmp_path, kind, args, key):
    out = tmp_path / "run"
    p = run_cli("simulate", TANKER, "--manoeuvre", kind, *args, "--out", out)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip().splitlines()[-1] == str(out)
    assert {f.name for f in out.iterdir()} >= {"manifest.json", "timeseries.csv", "summary.json", "summary.md"}
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "ok"
    assert key in summary["measures"] and summary["measures"][key] is not None
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["status"] == "complete"
    assert len(manifest["inputs"][str(TANKER)]) == 64
    header = (out / "timeseries.csv").read_text().splitlines()[0].split(",")
    assert header[:11] == ["time_s", "x_m", "y_m", "heading_deg", "u_mps", "v_mps", "r_degps",
                           "rudder_deg", "rpm", "speed_mps", "drift_deg"]


def test_json_output_equals_summary_file(tmp_path):
    out = tmp_path / "zz"
    p = run_cli("simulate", TANKER, "-m", "zigzag", "--rudder", "20", "--zigzag", "20", "--rpm", "80",
                "--out", out, "--json")
    assert p.returncode == 0, p.stderr
    # stdout is one JSON document (the run directory goes to stderr)
    assert json.loads(p.stdout) == json.loads((out / "summary.json").read_text())
    assert p.stderr.strip().splitlines()[-1] == str(out)


def test_imo_verdicts_and_check_exit_code(tmp_path):
    p = run_cli("simulate", TANKER, "--rudder", "35", "--rpm", "80", "--out", tmp_path / "a",
                "--check-imo")
    assert p.returncode == 0, p.stderr
    s = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert {r["criterion"].split(" (")[0] for r in s["imo"]} == {"turning advance", "turning tactical diameter"}
    # a ship with a tiny rudder fails the tactical diameter criterion: exit 1, run still written
    data = yaml.safe_load(TANKER.read_text())
    data["coefficients"]["Yccd"] *= 0.15
    data["coefficients"]["Nccd"] *= 0.15
    weak = tmp_path / "weak.yaml"
    weak.write_text(yaml.safe_dump(data))
    p = run_cli("simulate", weak, "--rudder", "35", "--rpm", "80", "--duration", "3000",
                "--out", tmp_path / "b", "--check-imo")
    assert p.returncode == 1, p.stdout + p.stderr
    assert "FAIL" in p.stdout
    assert (tmp_path / "b" / "summary.json").exists()


def _bad_ship(tmp_path, mutate):
    data = yaml.safe_load(TANKER.read_text())
    mutate(data)
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(data))
    return f


BAD_SHIPS = {
    "unknown key": (lambda d: d["particulars"].update(Lpp_ft=1000), "particulars.Lpp_ft"),
    "missing key": (lambda d: d["particulars"].pop("T_m"), "particulars.T_m"),
    "wrong type": (lambda d: d["particulars"].update(B_m="wide"), "particulars.B_m"),
    "negative length": (lambda d: d["particulars"].update(Lpp_m=-304.8), "particulars.Lpp_m"),
    "missing coefficient": (lambda d: d["coefficients"].pop("Nvr"), "coefficients.Nvr"),
    "unknown coefficient": (lambda d: d["coefficients"].update(Nxyz=1.0), "coefficients.Nxyz"),
    "unknown model": (lambda d: d.update(model="warp_drive"), "model"),
    "rudder rate": (lambda d: d["rudder"].update(rate_degps=0), "rudder.rate_degps"),
    "rudder rate in rad/s": (lambda d: d["rudder"].update(rate_degps=0.0405), "in rad/s?"),
    "GM beyond the hull's": (lambda d: d["particulars"].update(GM_m=100), "particulars.GM_m"),
}


@pytest.mark.parametrize("case", sorted(BAD_SHIPS))
def test_bad_ship_file_exit_2_one_line_naming_the_key(tmp_path, case):
    mutate, key = BAD_SHIPS[case]
    f = _bad_ship(tmp_path, mutate)
    out = tmp_path / "run"
    p = run_cli("simulate", f, "--out", out)
    assert p.returncode == 2
    assert "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1
    assert str(f) in p.stderr and key in p.stderr
    assert not out.exists()


def test_all_problems_reported_together(tmp_path):
    f = _bad_ship(tmp_path, lambda d: (d["particulars"].update(Lpp_m=-1, CB=1.5),
                                       d["rudder"].pop("max_deg")))
    p = run_cli("simulate", f)
    assert p.returncode == 2
    for key in ("particulars.Lpp_m", "particulars.CB", "rudder.max_deg"):
        assert key in p.stderr


@pytest.mark.parametrize("text,needle", [
    ("name: x\nmodel: [unclosed\n", "YAML syntax error at line"),
    ("", "empty ship file"),
    ("- just\n- a list\n", "mapping"),
])
def test_malformed_yaml(tmp_path, text, needle):
    f = tmp_path / "s.yaml"
    f.write_text(text)
    p = run_cli("simulate", f)
    assert p.returncode == 2 and needle in p.stderr and "Traceback" not in p.stderr


@pytest.mark.parametrize("args,needle", [
    (["--depth", "15"], "--depth"),
    (["--rudder", "40"], "--rudder"),
    (["-m", "zigzag", "--zigzag", "95"], "--zigzag"),
    (["-m", "stopping", "--astern-rpm", "30"], "--astern-rpm"),
    (["-m", "loop"], "--manoeuvre"),
    (["--rpm", "-5"], "--rpm"),
    (["--rpm", "200"], "propulsion.max_rpm"),
    (["--speed-kn", "40"], "--speed-kn"),
    (["--noise", "gps=abc", "--as-trial"], "--noise"),
    (["--noise", "gps=1,gps=2", "--as-trial"], "--noise: gps given twice"),
    (["--heading", "-1e9"], "--heading"),
    # an option the manoeuvre does not use
    (["-m", "spiral", "--duration", "10"], "lasts its steps times --hold"),
    (["-m", "turning", "--zigzag", "10"], "--zigzag applies to a zigzag only"),
    (["-m", "turning", "--astern-rpm", "-50"], "--astern-rpm applies to a stopping only"),
    (["-m", "zigzag", "--hold", "100"], "--hold applies to a pullout"),
    (["-m", "pullout", "--hold", "1e5"], "--hold: the release at 100000 s is not before the end"),
    # an exported log of one row, or of millions
    (["--duration", "30", "--as-trial", "--sample-dt", "100"], "a trial needs at least two"),
    (["--duration", "30", "--as-trial", "--sample-dt", "1e-6"], "give a longer --sample-dt"),
])
def test_bad_options_exit_2(tmp_path, args, needle):
    out = tmp_path / "run"
    p = run_cli("simulate", TANKER, *args, "--out", out)
    assert p.returncode == 2, p.stdout + p.stderr
    assert needle in p.stderr and "Traceback" not in p.stderr
    assert not out.exists()


def test_missing_ship_file(tmp_path):
    p = run_cli("simulate", tmp_path / "nope.yaml")
    assert p.returncode == 2 and "nope.yaml" in p.stderr and "not found" in p.stderr


def test_existing_output_is_never_overwritten(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "summary.json").write_text("precious")
    p = run_cli("simulate", TANKER, "--out", out)
    assert p.returncode == 2 and "not empty" in p.stderr
    assert (out / "summary.json").read_text() == "precious"


def test_debug_shows_traceback(tmp_path):
    p = run_cli("--debug", "simulate", tmp_path / "nope.yaml")
    assert p.returncode != 0 and "Traceback" in p.stderr


def _slow_run(out):
    # a long direct spiral: several seconds of work
    return subprocess.Popen([sys.executable, "-m", "shipman", "simulate", str(TANKER), "-m", "spiral",
                             "--rudder", "20", "--hold", "20000", "--dt", "0.5", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, **INTERRUPTIBLE)


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_interrupted_run_leaves_nothing(tmp_path, sig):
    out = tmp_path / "run"
    proc = _slow_run(out)
    time.sleep(2.5)
    proc.send_signal(sig)
    proc.wait(timeout=60)
    assert proc.returncode != 0
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []


def test_killed_run_leaves_no_final_dir_and_is_swept(tmp_path):
    out = tmp_path / "run"
    proc = _slow_run(out)
    time.sleep(2.5)
    proc.kill()
    proc.wait(timeout=60)
    assert not out.exists()
    leftovers = [p for p in tmp_path.iterdir()]
    assert all(p.name.startswith(".run.part-") for p in leftovers)
    p = run_cli("simulate", TANKER, "--out", tmp_path / "next")
    assert p.returncode == 0
    assert sorted(x.name for x in tmp_path.iterdir()) == ["next"]


def test_default_run_dir_name(tmp_path):
    p = run_cli("simulate", TANKER, "--duration", "300", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    path = Path(p.stdout.strip().splitlines()[-1])
    assert path.parent.name == "runs"
    import re
    assert re.fullmatch(r"simulate-\d{8}T\d{6}-[0-9a-f]{6}", path.name)
    assert (tmp_path / path / "summary.json").exists()
