"""A usage error (a flag's value that is no number, a missing argument or option, an unknown
flag or command) is one line on stderr and exit 2, like every input error; --help is
click's, unchanged."""

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TANKER = ROOT / "ships" / "esso_190k.yaml"
MODEL = ROOT / "ships" / "esso_osaka_model.yaml"


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "shipman", *map(str, args)], capture_output=True,
                          text=True, timeout=120)


@pytest.mark.parametrize("args,line", [
    (["simulate", TANKER, "--duration", "ten"],
     "shipman: error: Invalid value for '--duration': Input should be a valid number, unable to "
     "parse string as a number, got 'ten' (see shipman simulate --help)"),
    (["simulate"], "shipman: error: Missing argument 'SHIP' (see shipman simulate --help)"),
    (["identify", TANKER], "shipman: error: Missing argument 'TRIAL...' (see shipman identify --help)"),
    (["report"], "shipman: error: Missing argument 'RUN_DIR...' (see shipman report --help)"),
    (["scale", MODEL], "shipman: error: Missing option '--factor' (see shipman scale --help)"),
    (["frobnicate"], "shipman: error: No such command 'frobnicate' (see shipman --help)"),
])
def test_a_usage_error_is_one_line_and_exit_2(args, line):
    p = run_cli(*args)
    assert p.returncode == 2
    assert p.stderr.strip().splitlines() == [line]
    assert p.stdout == ""


def test_an_unknown_flag_is_one_line_naming_it():
    p = run_cli("sensitivity", TANKER, "x.csv", "--bogus", "1")
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "--bogus" in lines[0] and lines[0].startswith("shipman: error: ")


def test_help_is_unchanged():
    p = run_cli("simulate", "--help")
    assert p.returncode == 0 and p.stdout.startswith("Usage: shipman simulate [OPTIONS] [SHIP]")
    assert "--duration" in p.stdout and p.stderr == ""
    # shipman alone shows the help, as before
    p = run_cli()
    assert "Usage: shipman [OPTIONS] COMMAND [ARGS]..." in p.stdout + p.stderr
    assert "Commands:" in p.stdout + p.stderr
