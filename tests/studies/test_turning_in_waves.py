"""The turning-in-waves study (studies/turning_in_waves.py) in a reduced form."""

import importlib.util
import math
import sys

import pytest

from _paths import ROOT


def _study():
    spec = importlib.util.spec_from_file_location("turning_in_waves",
                                                  ROOT / "studies" / "turning_in_waves.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod                    # dataclasses look their module up
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.slow
def test_reduced_study_runs_and_the_drift_rotates_with_the_waves(tmp_path, capsys):
    """lambda/L = 1, waves from 000 and 090, three turns: tables, figures, and a drift
    that rotates by the 90 deg the waves rotate (measured 211 and 301 deg, 2.68 L per turn)."""
    study = _study()
    results, calm, old = study.main(["--lambda", "1.0", "--from", "0,90", "--turns", "3",
                                     "--no-compare", "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert "| calm |" in out and "| lambda/L 1, from 000 |" in out and "| lambda/L 1, from 090 |" in out
    assert "## Comparison with published data" in out
    for name in ("tracks.png", "drift_vectors.png", "added_resistance_head_seas.png",
                 "speed_heel_lambda_1.png", "summary.md"):
        assert (tmp_path / name).stat().st_size > 1000, name
    head, beam = sorted(results[1.0], key=lambda t: t.from_deg)
    assert calm.drift_per_turn_L < 0.01                  # calm: the circles close
    turned = (beam.drift_dir_deg - head.drift_dir_deg) % 360.0
    assert abs(turned - 90.0) < 10.0, turned
    assert abs(head.drift_rel_downwave_deg - beam.drift_rel_downwave_deg) < 10.0
    assert beam.drift_per_turn_L == pytest.approx(head.drift_per_turn_L, rel=0.1)
    assert 1.0 < head.drift_per_turn_L < 4.0
    # waves slow the ship further than calm water does
    assert head.u_min_over_u0 < calm.u_min_over_u0
    assert all(math.isfinite(t.heel_peak_deg) for t in (calm, head, beam))
