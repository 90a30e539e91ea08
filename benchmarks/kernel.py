"""Replay benchmark: the compiled kernel (numba) against the NumPy engine, by batch size.

Run:  python benchmarks/kernel.py [--quick]

For the 1500-s KVLCC2 turning replay (trials/concealed/current_turning.csv,
ships/kvlcc2.yaml, MMG), the 1200-s tanker zigzag
(trials/concealed/current_zigzag_latlon.csv, ships/esso_190k.yaml, Van
Berlekom & Goddard) and the S-175 turning (trials/concealed/wind_unlogged.csv,
ships/s175.yaml, the 4-DOF mmg4 with roll) it prints, at batch 1, 10, 30, 100 and 300, the CPU
seconds (``time.process_time``, best of 3) of one replay of the whole batch
in the NumPy engine and in the kernel, and their ratio, measured in the same
run; members carry their own coefficients (2 % perturbations), as in an
identification.  Then the kernel's one-off costs, each in a fresh process:
compiling with an empty cache, and the first replay with a warm cache
(importing numba and loading the compiled code).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from shipman.engine import Actuators, simulate  # noqa: E402
from shipman.io.ship import load_ship  # noqa: E402
from shipman.io.trial import read_trial  # noqa: E402
from shipman.models import get_model  # noqa: E402
from shipman.programs import MemberSeries  # noqa: E402
from shipman.replay import initial_state, replay_dt  # noqa: E402
from shipman.state import IU  # noqa: E402

CASES = (("KVLCC2 turning (mmg)", "ships/kvlcc2.yaml", "trials/concealed/current_turning.csv"),
         ("tanker zigzag (vbg_tanker)", "ships/esso_190k.yaml",
          "trials/concealed/current_zigzag_latlon.csv"),
         ("S-175 turning (mmg4)", "ships/s175.yaml", "trials/concealed/wind_unlogged.csv"))


def setup(ship_file, trial_file, B, seed=0):
    """Model, per-member parameters, initial states, logs, duration and step of a replay."""
    ship = load_ship(ROOT / ship_file)
    trial = read_trial(ROOT / trial_file)
    model = get_model(ship.model)
    P = dict(model.parameters(ship))
    rng = np.random.default_rng(seed)
    if B > 1:
        for k in ship.coefficients:
            if k in P and isinstance(P[k], float):
                P[k] = P[k] * (1.0 + 0.02 * rng.standard_normal(B))
    x0, _ = initial_state(trial)
    rel = trial.time - trial.time[0]
    return (model, P, np.repeat(x0[None], B, axis=0), [(rel, trial.delta, trial.n)] * B,
            float(rel[-1]), replay_dt(ship, trial, float(x0[IU])))


def best_cpu(fn, repeat):
    best = np.inf
    for _ in range(repeat):
        t = time.process_time()
        fn()
        best = min(best, time.process_time() - t)
    return best


def one_off(cache_dir):
    """CPU seconds of the first kernel replay in a fresh process using ``cache_dir``."""
    code = ("import sys, time; sys.path.insert(0, %r); sys.argv = ['x']\n"
            "import benchmarks.kernel as k\n"
            "from shipman.kernels.driver import simulate_compiled\n"
            "a = k.setup(*k.CASES[0][1:], 1)\n"
            "t = time.process_time(); simulate_compiled(*a); print(time.process_time() - t)\n"
            % str(ROOT))
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                         cwd=ROOT, check=True)
    return float(out.stdout.split()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="batches up to 30, one repeat")
    args = ap.parse_args(argv)
    from shipman.kernels.driver import simulate_compiled
    sizes = (1, 10, 30) if args.quick else (1, 10, 30, 100, 300)
    repeat = 1 if args.quick else 3
    for case in CASES:                                   # compile (or load) outside the timing
        simulate_compiled(*setup(*case[1:], 1))
    for name, ship_file, trial_file in CASES:
        model, P, X0, logs, duration, dt = setup(ship_file, trial_file, 1)
        print(f"\n{name}: {duration:.0f} s, dt {dt:g} s ({int(np.ceil(duration / dt - 1e-9))} "
              f"RK4 steps); CPU s per replay of the batch, best of {repeat}")
        print(f"{'batch':>6} {'numpy':>10} {'kernel':>10} {'numpy/kernel':>13}")
        for B in sizes:
            model, P, X0, logs, duration, dt = setup(ship_file, trial_file, B)
            t_np = best_cpu(lambda: simulate(model, P, X0, MemberSeries(logs), duration, dt,
                                             Actuators(1.0, 1.0), t0=0.0,
                                             record_half_steps=True), repeat)
            t_k = best_cpu(lambda: simulate_compiled(model, P, X0, logs, duration, dt), repeat)
            print(f"{B:>6} {t_np:>10.4f} {t_k:>10.4f} {t_np / t_k:>13.1f}")
    with tempfile.TemporaryDirectory() as cache:
        cold = one_off(cache)
        warm = one_off(cache)
    print(f"\none-off: first replay with an empty numba cache (compilation) {cold:.1f} CPU s; "
          f"with the cache written (import numba, load) {warm:.2f} CPU s")


if __name__ == "__main__":
    main()
