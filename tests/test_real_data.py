"""Real free-running data (FRT-DS-ESSO, ../shared/data): identification beats the baseline.

Skipped with a reason where ../shared/data is absent.  Fits the particulars-only
Esso Osaka model (ships/esso_osaka_model.yaml) on two real 35-deg turns (one to
each side, 14 Sep 2020) and replays two held-out 35-deg turns (14 Oct 2020)
open loop from their execute: the identified model must predict them better.
"""

from pathlib import Path

import numpy as np
import pytest

from shipman.identification import identify_to_run, prepare_trials
from shipman.io.ship import load_ship
from shipman.io.trial import read_trial
from shipman.replay import replay

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data" / "frt-ds-esso" / "data" / "turning"
COLUMNS = ROOT / "trials" / "frt-ds-esso" / "columns.yaml"
SHIP = ROOT / "ships" / "esso_osaka_model.yaml"

pytestmark = pytest.mark.skipif(not DATA.exists(), reason=f"real dataset not found at {DATA}")


def _heldout_rmsd(ship, names):
    out = []
    for n in names:
        tr = prepare_trials([read_trial(DATA / n, columns=COLUMNS)], from_execute=True)[0]
        out.append(replay(ship, tr).rmsd())
    return out


@pytest.mark.slow
def test_identified_model_predicts_held_out_turns_better(tmp_path):
    train = [DATA / "turn_14-Sep-2020_13_39_32.csv", DATA / "turn_14-Sep-2020_14_16_04.csv"]
    held = ["turn_14-Oct-2020_14_08_51.csv", "turn_14-Oct-2020_15_21_57.csv"]
    summary, path = identify_to_run(SHIP, train, params="Yv,Yr,Nv,Nr,R0", columns=COLUMNS,
                                    out=tmp_path / "id", per_trial=False, diagnose=False,
                                    from_execute=True, segment_s=30.0)
    # every window of both logs is fitted (none read as a divergence at its last sample)
    assert summary["dropped_trials"] == []
    assert summary["segments"]["windows"] == len(summary["trials"]) > 2 * 8
    assert summary["rmsd"]["final"]["heading_deg"] < summary["rmsd"]["initial"]["heading_deg"]
    before = _heldout_rmsd(load_ship(SHIP), held)
    after = _heldout_rmsd(load_ship(path / "ship.identified.yaml"), held)
    hb = np.mean([r["heading_deg"] for r in before])
    ha = np.mean([r["heading_deg"] for r in after])
    pb = np.mean([r["position_m"] for r in before])
    pa = np.mean([r["position_m"] for r in after])
    assert ha < 0.8 * hb, (before, after)
    assert pa < pb, (before, after)
