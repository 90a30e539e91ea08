"""Every command's option flags are checked against the kinds their specs declare, by the
rules a study file's options are checked with (shipman.study.config.check_value): one
line naming the flag, exit 2, nothing written."""

import subprocess
import sys
from pathlib import Path

import pytest

from shipman.cli.options import checked
from shipman.errors import InputError
from shipman.jobs.identify import DiagnoseOptions, IdentifyOptions
from shipman.jobs.replay import ReplayOptions
from shipman.jobs.simulate import SimulateOptions

ROOT = Path(__file__).resolve().parents[2]
TANKER = ROOT / "ships" / "esso_190k.yaml"
MODEL = ROOT / "ships" / "esso_osaka_model.yaml"
TRIAL = ROOT / "trials" / "concealed" / "null.csv"


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "shipman", *map(str, args)], capture_output=True,
                          text=True, timeout=300)


CASES = [
    # --seed seeds numpy's generator, which takes no negative number (was a traceback)
    (["simulate", TANKER, "--as-trial", "--noise", "gps=1", "--seed", "-1", "--duration", "30"],
     "--seed: must be a whole number >= 0, got -1"),
    (["identify", TANKER, TRIAL, "--max-iterations", "-5", "--quiet"],
     "--max-iterations: must be a whole number >= 1, got -5"),
    (["identify", TANKER, TRIAL, "--max-iterations", "0", "--quiet"],
     "--max-iterations: must be a whole number >= 1, got 0"),
    (["identify", TANKER, TRIAL, "--params", "", "--quiet"],
     "--params: empty; give auto or coefficient names NAME,NAME"),
    (["identify", TANKER, TRIAL, "--params", "Yvv,Yuv,Yvv", "--quiet"], "--params: Yvv given twice"),
    (["diagnose", TANKER, TRIAL, "--params", " , ", "--quiet"],
     "--params: empty; give auto or coefficient names NAME,NAME"),
    (["simulate", TANKER, "--trial", TRIAL, "--segment", "0"], "--segment: must be > 0, got 0.0"),
    (["identify", TANKER, TRIAL, "--segment", "0", "--quiet"], "--segment: must be > 0, got 0.0"),
    (["diagnose", TANKER, TRIAL, "--segment", "0", "--quiet"], "--segment: must be > 0, got 0.0"),
    (["identify", TANKER, TRIAL, "--segment", "-5", "--quiet"], "--segment: must be > 0, got -5.0"),
    (["simulate", TANKER, "--heading", "nan", "--duration", "30"],
     "--heading: expected a finite number, got nan"),
    (["simulate", TANKER, "--heading", "inf", "--duration", "30"],
     "--heading: expected a finite number, got inf"),
    (["simulate", TANKER, "--depth", "inf", "--duration", "30"],
     "--depth: expected a finite number, got inf"),
    (["simulate", TANKER, "--speed-kn", "nan", "--dt", "inf"],
     "--speed-kn: expected a finite number, got nan; --dt: expected a finite number, got inf"),
    (["simulate", TANKER, "--rudder", "-inf", "--rpm", "nan", "--duration", "nan"],
     "--rudder: expected a finite number, got -inf; --rpm: expected a finite number, got nan; "
     "--duration: expected a finite number, got nan"),
    (["identify", TANKER, TRIAL, "--threshold", "2", "--quiet"], "--threshold: must be in (0, 1), got 2.0"),
    (["sensitivity", TANKER, TRIAL, "--threshold", "nan"], "--threshold: expected a finite number, got nan"),
    (["scale", MODEL, "--factor", "inf", "--speed-kn", "nan"],
     "--factor: expected a finite number, got inf; --speed-kn: expected a finite number, got nan"),
    (["scale", MODEL, "--factor", "108.3", "--rho", "nan"], "--rho: expected a finite number, got nan"),
]


@pytest.mark.parametrize("args,problem", CASES, ids=[" ".join(map(str, c[0][:1] + c[0][-3:]))
                                                     for c in CASES])
def test_a_bad_flag_value_is_one_line_exit_2_and_nothing_written(tmp_path, args, problem):
    out = tmp_path / ("full.yaml" if args[0] == "scale" else "run")
    p = run_cli(*args, "--out", out)
    assert p.returncode == 2, p.stderr
    assert p.stderr.strip().splitlines() == [f"shipman: error: {problem}"]
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_checked_normalises_and_checks_a_flag_two_classes_share_once():
    v = checked((SimulateOptions, ReplayOptions), {"depth_m": 30, "heading_deg": 5, "seed": None})
    assert v["depth_m"] == 30.0 and isinstance(v["depth_m"], float) and v["seed"] is None
    with pytest.raises(InputError) as e:
        checked((SimulateOptions, ReplayOptions), {"depth_m": float("inf")})
    assert e.value.problems == ["--depth: expected a finite number, got inf"]
    assert checked((IdentifyOptions,), {"params": ",,Yuv,,"})["params"] == "Yuv"
    assert checked((SimulateOptions,), {"seed": 0})["seed"] == 0     # numpy's seeds start at 0
    # the defaults pass
    for cls in (IdentifyOptions, DiagnoseOptions, SimulateOptions, ReplayOptions):
        assert checked((cls,), cls.defaults()) == cls.defaults()


@pytest.mark.parametrize("args,problem", [
    (["--noise", "gps=1"], "--noise only applies with --as-trial (the trial log it writes); add "
                           "--as-trial or drop --noise"),
    (["--sample-dt", "1"], "--sample-dt only applies with --as-trial (the trial log it writes); "
                           "add --as-trial or drop --sample-dt"),
    (["--as-trial", "--seed", "3"], "--seed only applies with --noise (it seeds the noise); add "
                                    "--noise or drop --seed"),
])
def test_an_export_flag_that_would_do_nothing_is_refused(tmp_path, args, problem):
    """As a flag that applies to --trial logs only is (before: silently ignored)."""
    p = run_cli("simulate", TANKER, "--duration", "30", *args, "--out", tmp_path / "run")
    assert p.returncode == 2
    assert p.stderr.strip().splitlines() == [f"shipman: error: {problem}"]
    assert list(tmp_path.iterdir()) == []
