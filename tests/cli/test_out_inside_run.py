"""Every writing command refuses an ``--out`` inside a finished run directory (exit 2, one
line, nothing written); ``report RUN`` still writes ``RUN/report/`` (docs/outputs.md)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TANKER = ROOT / "ships" / "esso_190k.yaml"
MODEL = ROOT / "ships" / "esso_osaka_model.yaml"
TRIAL = ROOT / "trials" / "concealed" / "null.csv"


def run_cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "shipman", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd, timeout=300)


@pytest.fixture
def run(tmp_path):
    """A finished run directory (what makes one: its manifest.json)."""
    d = tmp_path / "base"
    d.mkdir()
    (d / "manifest.json").write_text(json.dumps({"command": "simulate", "shipman_version": "0",
                                                 "status": "complete"}))
    return d


def _study(tmp_path):
    f = tmp_path / "study.yaml"
    f.write_text(f"ships: [{TANKER}]\nmanoeuvres:\n  - {{kind: turning, duration_s: 30}}\n")
    return f


COMMANDS = {
    "simulate": lambda t, out: ["simulate", TANKER, "--duration", "30", "--out", out],
    "replay": lambda t, out: ["simulate", TANKER, "--trial", TRIAL, "--out", out],
    "sensitivity": lambda t, out: ["sensitivity", TANKER, TRIAL, "--out", out],
    "identify": lambda t, out: ["identify", TANKER, TRIAL, "--quiet", "--out", out],
    "diagnose": lambda t, out: ["diagnose", TANKER, TRIAL, "--quiet", "--out", out],
    "study": lambda t, out: ["simulate", "--config", _study(t), "--workers", "1", "--out", out],
    "scale": lambda t, out: ["scale", MODEL, "--factor", "108.3", "--out", out],
    "report": lambda t, out: ["report", t / "base", "--out", out],
}


@pytest.mark.parametrize("name", list(COMMANDS))
def test_an_out_inside_a_run_directory_is_refused(tmp_path, run, name):
    before = sorted(p.name for p in run.iterdir())
    for sub in ("sub", "a/b/c"):
        p = run_cli(*COMMANDS[name](tmp_path, run / sub))
        assert p.returncode == 2, (name, p.stderr)
        lines = p.stderr.strip().splitlines()
        assert lines == [f"shipman: error: --out {run / sub} is inside the run directory {run}; "
                         f"choose a path outside it"], (name, p.stderr)
    assert sorted(p.name for p in run.iterdir()) == before


def test_a_relative_out_is_told_as_given(tmp_path, run):
    p = run_cli("simulate", TANKER, "--duration", "30", "--out", "base/sub", cwd=tmp_path)
    assert p.returncode == 2
    assert p.stderr.strip() == ("shipman: error: --out base/sub is inside the run directory base; "
                                "choose a path outside it")


def test_report_still_writes_into_the_run_it_reports(tmp_path):
    out = tmp_path / "sim"
    assert run_cli("simulate", TANKER, "--duration", "30", "--out", out).returncode == 0
    p = run_cli("report", out)
    assert p.returncode == 0, p.stderr
    assert (out / "report" / "report.md").is_file()


def test_an_out_below_a_file_names_the_file_and_what_to_do(tmp_path):
    f = tmp_path / "afile.txt"
    f.write_text("x")
    p = run_cli("simulate", TANKER, "--duration", "30", "--out", f / "sub")
    assert p.returncode == 2
    assert p.stderr.strip() == (f"shipman: error: --out {f / 'sub'}: {f} is a file, not a "
                                f"directory; choose another path")
