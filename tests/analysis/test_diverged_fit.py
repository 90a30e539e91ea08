"""A fit whose replay diverges at its end point is no fit (shipman.analysis.least_squares,
diagnosis, identification): not ``success``, status ``diverged``, no ship file, no verdict."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from shipman import identification
from shipman.analysis.diagnosis import diagnose
from shipman.analysis.least_squares import fit
from shipman.analysis.problem import FitProblem
from shipman.identification import identify_to_run
from shipman.io.ship import load_ship
from shipman.io.trial import read_trial
from shipman.report.identify_md import identify_markdown, identify_terminal

ROOT = Path(__file__).resolve().parents[2]
ZIGZAG = ROOT / "trials" / "tran2014" / "zigzag.csv"
TANKER = ROOT / "ships" / "esso_190k.yaml"


@pytest.fixture(scope="module")
def frozen():
    """The Esso zigzag with its positions frozen at the second fix: the recorded track is
    kilometres from any replay, farther than the divergence penalty, so the optimiser's
    cheapest point is a diverged replay (Nvr at its bound 0).  Built in memory: the trial
    reader may refuse such a log; the fit must be honest whatever it is given."""
    tr = read_trial(ZIGZAG)
    return replace(tr, x=np.full_like(tr.x, tr.x[1]), y=np.full_like(tr.y, tr.y[1]),
                   name="stalepos")


def test_a_fit_ending_in_a_diverged_replay_is_not_a_success(frozen):
    res = fit(FitProblem(load_ship(TANKER), [frozen], ["Nvr"]), max_iterations=10,
              input_noise=False)
    assert not res.success
    assert res.message.startswith("the replay diverged at the fitted coefficients: stalepos at t =")
    assert "diverged_at_s" in res.rmsd_final[0]


def test_the_diagnosis_gives_no_verdict_on_a_diverged_fit(frozen):
    d = diagnose(FitProblem(load_ship(TANKER), [frozen], ["Nvr"]), max_iterations=10)
    assert d.verdict is None and d.effects == []       # (the candidates tried are kept)
    assert d.not_made.startswith("not made: the replay diverged at the fitted coefficients: stalepos")
    assert not d.coefficients_only.success
    assert d.to_dict()["verdict"] is None


def test_identify_reports_a_diverged_fit_and_writes_no_ship(frozen, tmp_path, monkeypatch):
    monkeypatch.setattr(identification, "read_trial", lambda path, columns=None: frozen)
    summary, path = identify_to_run(TANKER, [ZIGZAG], params="Nvr", out=tmp_path / "i",
                                    max_iterations=10)
    assert summary["status"] == "diverged"          # exit code 1 (cli: status not ok)
    assert summary["fit"]["success"] is False
    assert summary["diagnosis"]["verdict"] is None
    assert not (path / "ship.identified.yaml").exists()
    term = identify_terminal(summary)
    line = [ln for ln in term.splitlines() if "fit failed" in ln]
    assert len(line) == 1 and "the replay diverged at the fitted coefficients: stalepos" in line[0]
    assert "diagnosis: not made: the replay diverged" in term
    assert "the replay diverged at the fitted coefficients" in identify_markdown(summary)
