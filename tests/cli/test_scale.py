"""``shipman scale``: a loadable full-scale ship file with its corrections recorded; bad input exit 2."""

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from shipman.io.ship import load_ship
from shipman.scaling import DEFAULT_CORRECTIONS, froude_scale

ROOT = Path(__file__).resolve().parents[2]
MODEL = ROOT / "ships" / "esso_osaka_model.yaml"


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "shipman", *map(str, args)], capture_output=True,
                          text=True, timeout=120)


def test_scale_writes_a_loadable_ship_with_the_record(tmp_path):
    out = tmp_path / "full.yaml"
    p = run_cli("scale", MODEL, "--factor", "108.3", "--out", out, "--speed-kn", "7.7")
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip().splitlines()[-1] == str(out)
    ship = load_ship(out)
    assert ship.L == pytest.approx(324.9) and ship.rho == 1025.0
    rec = ship.metadata["scaling"]
    assert rec["factor"] == 108.3 and rec["source"] == str(MODEL)
    assert rec["reynolds"]["speed_ship_kn"] == 7.7
    assert list(dict.fromkeys(c["correction"] for c in rec["corrections"])) == list(DEFAULT_CORRECTIONS)
    for c in rec["corrections"]:
        assert {"coefficient", "before", "after", "formula", "source"} <= set(c)
    # the file holds what the library gives
    ref = froude_scale(load_ship(MODEL), 108.3, speed_kn=7.7, source=str(MODEL))
    assert ship.coefficients == pytest.approx(dict(ref.coefficients))
    assert "R0" in p.stdout and "wP0" in p.stdout


def test_scale_corrections_none_keeps_the_coefficients(tmp_path):
    out = tmp_path / "full.yaml"
    p = run_cli("scale", MODEL, "--factor", "108.3", "--out", out, "--corrections", "none")
    assert p.returncode == 0, p.stderr
    ship, model = load_ship(out), load_ship(MODEL)
    assert dict(ship.coefficients) == pytest.approx(dict(model.coefficients))
    assert ship.metadata["scaling"]["corrections"] == []


def test_existing_output_is_never_overwritten(tmp_path):
    out = tmp_path / "full.yaml"
    out.write_text("precious")
    p = run_cli("scale", MODEL, "--factor", "108.3", "--out", out)
    assert p.returncode == 2 and "exists" in p.stderr and str(out) in p.stderr
    assert out.read_text() == "precious"


def _bad_model(tmp_path, mutate):
    data = yaml.safe_load(MODEL.read_text())
    mutate(data)
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(data))
    return f


@pytest.mark.parametrize("case,args,needle", [
    ("missing file", lambda t: [t / "nope.yaml", "--factor", "108.3"], "nope.yaml"),
    ("not mmg", lambda t: [ROOT / "ships" / "esso_190k.yaml", "--factor", "108.3"], "model"),
    ("factor 1", lambda t: [MODEL, "--factor", "1"], "--factor"),
    ("factor negative", lambda t: [MODEL, "--factor", "-3"], "--factor"),
    ("factor not the file's", lambda t: [MODEL, "--factor", "50"], "particulars.scale"),
    ("already full scale", lambda t: [ROOT / "ships" / "esso_osaka.yaml", "--factor", "108.3"],
     "particulars.scale"),
    ("unknown correction", lambda t: [MODEL, "--factor", "108.3", "--corrections", "friction,magic"],
     "--corrections"),
    ("both friction forms", lambda t: [MODEL, "--factor", "108.3", "--corrections",
                                       "friction,friction_ratio"], "friction_ratio"),
    ("R0 below the friction line", lambda t: [_bad_model(t, lambda d: d.setdefault(
        "coefficients", {}).update(R0=0.005)), "--factor", "108.3", "--corrections", "friction"],
     "friction_ratio"),
    ("bad density", lambda t: [MODEL, "--factor", "108.3", "--rho", "1.2"], "--rho"),
    ("bad speed", lambda t: [MODEL, "--factor", "108.3", "--speed-kn", "0"], "--speed-kn"),
    ("bad ship key", lambda t: [_bad_model(t, lambda d: d["particulars"].pop("T_m")),
                                "--factor", "108.3"], "particulars.T_m"),
])
def test_bad_input_exit_2_one_line_nothing_written(tmp_path, case, args, needle):
    out = tmp_path / "full.yaml"
    p = run_cli("scale", *args(tmp_path), "--out", out)
    assert p.returncode == 2, p.stdout + p.stderr
    assert "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert needle in p.stderr
    assert not out.exists()
    assert [f.name for f in tmp_path.iterdir()] in ([], ["bad.yaml"])


def test_unknown_option_and_missing_factor_exit_2(tmp_path):
    out = tmp_path / "full.yaml"
    for args in (["--factor", "108.3", "--colour", "red"], []):
        p = run_cli("scale", MODEL, *args, "--out", out)
        assert p.returncode == 2 and "Traceback" not in p.stderr
        assert not out.exists()


def test_missing_output_directory_exit_2(tmp_path):
    out = tmp_path / "no" / "such" / "full.yaml"
    p = run_cli("scale", MODEL, "--factor", "108.3", "--out", out)
    assert p.returncode == 2 and "does not exist" in p.stderr and "Traceback" not in p.stderr
