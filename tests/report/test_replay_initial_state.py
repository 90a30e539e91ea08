"""A replay's summary.md says the initial state it started from, with its uncertainty."""

import re
from pathlib import Path

from shipman.simulation import replay_to_run

ROOT = Path(__file__).resolve().parents[2]


def test_replay_summary_states_the_initial_state_and_its_uncertainty(tmp_path):
    summary, path = replay_to_run(ROOT / "ships" / "esso_190k.yaml",
                                  ROOT / "trials" / "concealed" / "null.csv", out=tmp_path / "r")
    md = (path / "summary.md").read_text()
    init = summary["initial_state"]
    assert "fitted" in init["method"]
    for key, unit in (("x", "m"), ("y", "m"), ("heading", "deg")):
        m = re.search(rf"\b{key} (-?[\d.]+) ± ([\d.e-]+) {unit}\b", md)
        assert m, (key, md[:600])
        assert abs(float(m.group(1)) - init[f"{key}_{unit}"]) < 0.01
        assert float(m.group(2)) > 0
