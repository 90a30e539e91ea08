"""simulate --trial: replay end to end, and every malformed-log class exits 2."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
TANKER = ROOT / "ships" / "esso_190k.yaml"


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "shipman", *map(str, args)], capture_output=True,
                          text=True, timeout=300)


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    d = tmp_path_factory.mktemp("exp")
    p = run_cli("simulate", TANKER, "-m", "zigzag", "--rudder", "20", "--zigzag", "20", "--rpm", "80",
                "--duration", "600", "--as-trial", "--out", d / "sim")
    assert p.returncode == 0, p.stderr
    return d / "sim" / "trial.csv"


def test_export_then_replay_round_trip(exported, tmp_path):
    out = tmp_path / "rep"
    p = run_cli("simulate", TANKER, "--trial", exported, "--out", out, "--json")
    assert p.returncode == 0, p.stderr
    s = json.loads(p.stdout)
    assert s["rmsd"]["position_m"] < 1e-6 and s["rmsd"]["heading_deg"] < 1e-6
    assert s["manoeuvre"]["kind"] == "zigzag"
    cols = (out / "fit.csv").read_text().splitlines()[0].split(",")
    for c in ("time_s", "x_m", "x_sim_m", "heading_deg", "heading_sim_deg", "speed_mps", "speed_sim_mps"):
        assert c in cols
    manifest = json.loads((out / "manifest.json").read_text())
    assert str(exported) in manifest["inputs"]


def test_noisy_export_is_seeded(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    for out in (a, b):
        p = run_cli("simulate", TANKER, "--duration", "200", "--as-trial", "--noise",
                    "gps=1.0,heading=0.1,rudder=0.1", "--seed", "7", "--out", out)
        assert p.returncode == 0, p.stderr
    assert (a / "trial.csv").read_text() == (b / "trial.csv").read_text()


GOOD = "time_s,x_m,y_m,heading_deg,rudder_deg,rpm\n" + "".join(
    f"{i},{8.0 * i},0,0,0,80\n" for i in range(30))


def _rows(text):
    return text.splitlines(keepends=True)


MALFORMED = {
    "missing column": ("time_s,x_m,y_m,heading_deg,rpm\n0,0,0,0,80\n1,8,0,0,80\n", "rudder_deg"),
    "text in numeric": (GOOD.replace("\n5,40.0,0,0,0,80\n", "\n5,40.0,zero,0,0,80\n"), "row 7"),
    "non-monotonic time": (GOOD.replace("\n5,40.0,", "\n3,40.0,"), "row 7"),
    "empty file": ("", "empty"),
    "wrong delimiter": (GOOD.replace(",", ";"), "delimit"),
    "binary junk": ("\x00\x01\x02\x89PNG\x00\x00" * 20, ""),
    "lat out of range": ("time_s,lat_deg,lon_deg,heading_deg,rudder_deg,rpm\n0,59.0,10.0,0,0,80\n"
                         "1,95.0,10.0,0,0,80\n2,59.0,10.0,0,0,80\n", "row 3"),
}


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_malformed_log_exit_2_names_file_and_row(tmp_path, case):
    text, needle = MALFORMED[case]
    f = tmp_path / "log.csv"
    if case == "binary junk":
        f.write_bytes(text.encode("latin-1"))
    else:
        f.write_text(text)
    out = tmp_path / "run"
    p = run_cli("simulate", TANKER, "--trial", f, "--out", out)
    assert p.returncode == 2, p.stdout + p.stderr
    assert "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1
    assert str(f) in p.stderr and needle in p.stderr
    assert not out.exists() and list(tmp_path.iterdir()) == [f]


def test_missing_log(tmp_path):
    p = run_cli("simulate", TANKER, "--trial", tmp_path / "nope.csv")
    assert p.returncode == 2 and "nope.csv" in p.stderr


def test_the_same_log_twice_is_refused(exported, tmp_path):
    """Given twice (a shell glob and its file), a log would count double in the fit."""
    out = tmp_path / "id"
    p = run_cli("identify", TANKER, exported, Path(exported).parent / ".." / Path(exported).parent.name
                / Path(exported).name, "--params", "Nccd", "--quiet", "--out", out)
    assert p.returncode == 2 and "given twice" in p.stderr and len(p.stderr.splitlines()) == 1
    assert not out.exists()


def test_a_byte_identical_copy_of_a_log_is_refused(exported, tmp_path):
    """A copy under another name (a download's 'run1 (1).csv') was fitted twice."""
    import shutil
    copy = tmp_path / "run1 (1).csv"
    shutil.copy(exported, copy)
    out = tmp_path / "id"
    p = run_cli("identify", TANKER, exported, copy, "--params", "Nccd", "--quiet", "--out", out)
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert f"{copy}: the same content as {exported} (byte-identical, sha256 " in p.stderr
    assert "give each log once" in p.stderr and not out.exists()


def test_a_log_that_looks_wrong_is_warned_about_where_the_user_looks(exported, tmp_path):
    """A heading logged in radians under heading_deg: the log's warning is on the
    terminal and in summary.md, not only in summary.json, and comes before the fit's."""
    import pandas as pd
    df = pd.read_csv(exported)
    df["heading_deg"] = np.radians(df["heading_deg"])
    log = tmp_path / "radians.csv"
    df.to_csv(log, index=False)
    out = tmp_path / "id"
    p = run_cli("identify", TANKER, log, "--params", "Nccd", "--no-diagnose", "--no-per-trial",
                "--quiet", "--out", out)
    assert p.returncode in (0, 1), p.stderr
    warned = [ln for ln in p.stdout.splitlines() if ln.startswith("  warning:")]
    assert warned and "radians" in warned[0] and warned[0].startswith("  warning: radians:")
    md = (out / "summary.md").read_text()
    assert "radians: heading_deg" in md.split("## Warnings")[1]
    # and a replay of the same log says so on the terminal too
    p = run_cli("simulate", TANKER, "--trial", log, "--out", tmp_path / "replay")
    assert p.returncode == 0, p.stderr
    warned = [ln for ln in p.stdout.splitlines() if ln.startswith("  warning:")]
    assert warned and "heading_deg" in warned[0]


@pytest.mark.parametrize("command", ["identify", "sensitivity", "simulate"])
def test_a_log_of_a_ship_at_rest_is_refused_when_read(tmp_path, command):
    """A moored ship's log (rudder over, propeller turning, positions constant up to 1 m
    of GPS noise) is refused by the reader, not fitted: identify said 'no coefficient
    passed the sensitivity threshold' or 'the replay diverged at t = 0'."""
    rng = np.random.default_rng(4)
    t = np.arange(600.0)
    rows = ["time_s,x_m,y_m,heading_deg,rudder_deg,rpm"] + [
        f"{ti:g},{100 + rng.normal(0, 1):.3f},{50 + rng.normal(0, 1):.3f},45,"
        f"{20 if ti > 60 else 0},30" for ti in t]
    log = tmp_path / "moored.csv"
    log.write_text("\n".join(rows) + "\n")
    out = tmp_path / "run"
    args = ["--trial", log] if command == "simulate" else [log]
    p = run_cli(command, TANKER, *args, "--out", out)
    assert p.returncode == 2, p.stdout + p.stderr
    assert "Traceback" not in p.stderr and len(p.stderr.strip().splitlines()) == 1
    assert f"{log}: the ship does not move" in p.stderr and "manoeuvre" in p.stderr
    assert not out.exists() and list(tmp_path.iterdir()) == [log]
