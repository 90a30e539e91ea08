"""Sensitivities from diverged replays are the divergence penalty's: refused when every
trial's replay diverges at the reference, as identify refuses; named when some do."""

from dataclasses import replace
from pathlib import Path

import pytest

from shipman.analysis.problem import FitProblem
from shipman.analysis.sensitivity import sensitivity
from shipman.errors import SimulationError
from shipman.io.ship import load_ship
from shipman.io.trial import read_trial

ROOT = Path(__file__).resolve().parents[2]
TANKER = ROOT / "ships" / "esso_190k.yaml"


@pytest.fixture(scope="module")
def logs():
    """The Esso zigzag, and the same with its time in hours read as seconds and no logged
    velocities (the replay starts at 3600 times the track speed and diverges at once),
    built in memory: the trial reader may refuse such a log."""
    good = read_trial(ROOT / "trials" / "tran2014" / "zigzag.csv")
    bad = replace(good, time=good.time / 3600.0, name="hours",
                  channels={c: v for c, v in good.channels.items() if c not in ("u", "v", "r")})
    return good, bad


def test_sensitivity_refuses_when_every_replay_diverges(logs):
    ship = load_ship(TANKER)
    prob = FitProblem(ship, [logs[1]], ["Nvr", "Yccd"], prior=False)
    with pytest.raises(SimulationError, match="every trial's replay diverged at the starting "
                                              "coefficients: hours: the replay diverged"):
        sensitivity(prob)


def test_sensitivity_names_a_trial_whose_replay_diverged(logs):
    ship = load_ship(TANKER)
    prob = FitProblem(ship, list(logs), ["Nvr", "Yccd"], prior=False)
    res = sensitivity(prob)
    assert any(w.startswith("hours: the replay diverged at t =") for w in res.warnings), res.warnings
    assert not any(w.startswith("zigzag") for w in res.warnings)
