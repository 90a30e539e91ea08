"""--current, --wind and --waves refuse what no sea holds (a current beyond the fastest tidal
streams, a wind beyond the strongest measured, waves at or beyond the breaking steepness
1/7): exit 2, one line saying the limit, nothing written."""

import math
import subprocess
import sys
from pathlib import Path

import pytest

from shipman.environment import environment_from_flags, environment_from_mapping
from shipman.environment.current import MAX_CURRENT_MPS
from shipman.environment.waves import BREAKING_STEEPNESS, wavelength_from_period
from shipman.environment.wind import MAX_WIND_MPS
from shipman.errors import InputError
from shipman.units import KNOT

ROOT = Path(__file__).resolve().parents[2]
TANKER = ROOT / "ships" / "esso_190k.yaml"


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "shipman", *map(str, args)], capture_output=True,
                          text=True, timeout=300)


@pytest.mark.parametrize("flag,text,needle", [
    ("--current", "500@070", "--current: 500 m/s is beyond the fastest tidal streams known"),
    ("--wind", "5000@300", "--wind: 5000 m/s is beyond the strongest surface winds measured"),
    ("--waves", "H=30,lambda=50,from=0", "--waves: H / lambda = 30 m / 50 m = 0.6 is at or beyond "
                                         "the breaking limit 1/7"),
])
def test_an_impossible_sea_is_refused_with_its_limit(tmp_path, flag, text, needle):
    p = run_cli("simulate", TANKER, flag, text, "--duration", "30", "--out", tmp_path / "run")
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"shipman: error: {needle}"), lines
    assert list(tmp_path.iterdir()) == []


def test_the_limits_sit_between_the_strongest_seas_and_the_impossible():
    # the strongest of each still parses (knots too), the next step beyond does not
    environment_from_flags(current=f"{MAX_CURRENT_MPS}@070", wind=f"{MAX_WIND_MPS}@300",
                           waves="H=3,T=9,from=000")
    environment_from_flags(current=f"{MAX_CURRENT_MPS / KNOT * 0.999:.3f}kn@070")
    for kw, limit in (("current", MAX_CURRENT_MPS), ("wind", MAX_WIND_MPS)):
        with pytest.raises(InputError, match=f"must be <= {limit:g} m/s"):
            environment_from_flags(**{kw: f"{limit * 1.01:g}@070"})
        with pytest.raises(InputError, match=f"must be <= {limit:g} m/s"):
            environment_from_flags(**{kw: f"{limit / KNOT * 1.01:g}kn@070"})
    assert MAX_CURRENT_MPS < 20 and MAX_WIND_MPS < 150     # no silent "anything goes"


@pytest.mark.parametrize("waves,steep", [
    ("H=1,lambda=7", True), ("H=0.99,lambda=7", False),
    (f"H={0.99 * BREAKING_STEEPNESS * float(wavelength_from_period(9)):.3f},T=9", False),
    (f"H={1.01 * BREAKING_STEEPNESS * float(wavelength_from_period(9)):.3f},T=9", True),
    ("Hs=10,Tp=6", True), ("Hs=5,Tp=12", False),
])
def test_waves_at_the_breaking_steepness_are_refused(waves, steep):
    assert math.isclose(BREAKING_STEEPNESS, 1 / 7)
    if steep:
        with pytest.raises(InputError, match="breaking limit 1/7"):
            environment_from_flags(waves=waves)
    else:
        environment_from_flags(waves=waves)


def test_a_mapping_has_the_same_limits():
    """A trial sidecar's or run config's environment: mapping goes through the same checks."""
    with pytest.raises(InputError) as e:
        environment_from_mapping({"current": {"speed_mps": 50, "set_deg": 70},
                                  "wind": {"speed_kn": 400, "from_deg": 300},
                                  "waves": {"height_m": 20, "wavelength_m": 100}})
    text = str(e.value)
    assert "current.speed_mps: 50 m/s is beyond" in text
    assert "wind.speed_kn: 205.8 m/s is beyond" in text
    assert "H / lambda = 20 m / 100 m = 0.2 is at or beyond the breaking limit 1/7" in text
    environment_from_mapping({"current": {"speed_mps": 2.5, "set_deg": 70},
                              "wind": {"speed_kn": 60, "from_deg": 300},
                              "waves": {"height_m": 5, "wavelength_m": 100}})
