"""Diagnosis of each real turning run alone (FRT-DS-ESSO): verdict, estimate, RMSD.

Run:  python studies/frt_per_run.py [--out DIR]   (one identify+diagnose per run)

Each log is fitted as ``studies/frt_ds_esso.py`` fits its training logs (whole or from
the execute, :data:`frt_ds_esso.TRAIN_FROM_EXECUTE`; its ship file, column map and
multiple-shooting window), with the hull's coefficients and R'_0 only (``--params``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

sys.path.insert(0, str(ROOT / "studies"))

from shipman.identification import identify_to_run  # noqa: E402
from shipman.io.rundir import script_out_dir  # noqa: E402
from frt_ds_esso import COLUMNS, DATA, SEGMENT_S, SHIP, TRAIN_FROM_EXECUTE  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=None,
                    help="directory of the runs (default: a new runs/frt-per-run-<UTC time>-<hex>)")
    ap.add_argument("--params", default="Yv,Yr,Nv,Nr,R0")
    args = ap.parse_args(argv)
    out = script_out_dir(args.out, "frt-per-run", ROOT / "runs")
    print(f"RMSD over the fit's {SEGMENT_S:g}-s windows, each restarted from the logged state\n")
    print("| run | verdict | estimate | position RMSD coef-only → final [m] | heading RMSD coef-only → final [deg] |")
    print("|---|---|---|---|---|")
    for f in sorted((DATA / "turning").glob("*.csv")):
        s, _ = identify_to_run(SHIP, [f], params=args.params, columns=COLUMNS,
                               out=out / f.stem, per_trial=False,
                               from_execute=TRAIN_FROM_EXECUTE, segment_s=SEGMENT_S)
        d = s["diagnosis"]
        est = "; ".join(", ".join(f"{k} {v:.3g} ± {e['std'][k]:.2g}" for k, v in e["parameters"].items())
                        for e in d["effects"]) or "—"
        rc, rf = s["rmsd"]["coefficients_only"], s["rmsd"]["final"]
        print(f"| {f.stem} | {d['verdict']} | {est} | {rc['position_m']:.3f} → {rf['position_m']:.3f} | "
              f"{rc['heading_deg']:.2f} → {rf['heading_deg']:.2f} |", flush=True)


if __name__ == "__main__":
    main()
