"""Engine benchmark: per-simulation wall time of 1500-s 35-degree turning circles.

Run:  python benchmarks/engine.py [--quick]

Prints, for batch sizes 1, 10, 100 and 1000, the wall time per simulation of
the Esso tanker's 35-degree starboard turn at 57 rpm with the default step,
the ratio against a baseline measured in the same run (one scalar
``scipy.integrate.solve_ivp`` RK45 simulation of the same model, rtol 1e-8,
max_step 1 s, the way one would write it without shipman's engine), and the
worst position error of the default integration against a dt = 0.01 s RK4
reference.  Targets: batch 1000 <= 10 ms/simulation with position
error <= 1 m; batch 1 <= 50 ms.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from shipman.engine import Actuators, default_dt, simulate  # noqa: E402
from shipman.io.ship import load_ship  # noqa: E402
from shipman.models import IDELTA, IN, IU, IX, IY, N_STATES, get_model  # noqa: E402
from shipman.programs import Constant  # noqa: E402

DURATION = 1500.0


def setup():
    ship = load_ship(ROOT / "ships" / "esso_190k.yaml")
    model = get_model(ship.model)
    P = model.parameters(ship)
    n0 = 57.0 / 60.0
    x0 = np.zeros(N_STATES)
    x0[IU] = model.surge_equilibrium(n0, P)
    x0[IN] = n0
    return ship, model, P, x0, n0, Actuators.from_ship(ship)


def best_of(fn, repeat):
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def baseline_solve_ivp(model, P, x0, n0, ship):
    """One scalar simulation with scipy's adaptive RK45 (rudder servo as a state)."""
    from scipy.integrate import solve_ivp

    Q = model.prepare(dict(P))
    dmax, rate = ship.rudder_max_rad, ship.rudder_rate_radps
    c = np.radians(35.0)

    def f(t, s):
        X = s[None, :]
        acc = model.accelerations(X, X[:, IDELTA], X[:, IN], Q)[0]
        out = np.zeros(N_STATES)
        out[:3] = acc[:3]
        out[IX] = s[0] * np.cos(s[5]) - s[1] * np.sin(s[5])
        out[IY] = s[0] * np.sin(s[5]) + s[1] * np.cos(s[5])
        out[5] = s[2]
        out[IDELTA] = np.clip(min(c, dmax) - s[IDELTA], -rate, rate)
        return out

    return solve_ivp(f, (0, DURATION), x0, method="RK45", rtol=1e-8, atol=1e-8, max_step=1.0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats, batch up to 100")
    args = ap.parse_args(argv)
    ship, model, P, x0, n0, act = setup()
    dt = default_dt(ship.L, x0[IU])
    prog = lambda: Constant(np.radians(35.0), n0)  # noqa: E731

    base_t, base = best_of(lambda: baseline_solve_ivp(model, P, x0, n0, ship), 1 if args.quick else 3)
    ref = simulate(model, P, x0, prog(), DURATION, 0.01, act, record_every=10)
    print(f"Esso tanker, 35 deg turn at 57 rpm, {DURATION:.0f} s; default dt = {dt:.3f} s (RK4)")
    print(f"baseline: scalar solve_ivp RK45 (rtol 1e-8): {base_t * 1e3:.1f} ms/simulation, "
          f"{base.nfev} right-hand-side evaluations")
    print(f"{'batch':>6} {'ms/sim':>10} {'baseline/this':>14} {'target':>10}")
    sizes = (1, 10, 100) if args.quick else (1, 10, 100, 1000)
    rows = []
    for B in sizes:
        X0 = np.repeat(x0[None], B, 0)
        rep = 1 if (args.quick or B >= 1000) else 3
        el, res = best_of(lambda: simulate(model, P, X0, prog(), DURATION, dt, act), rep)
        per = el / B
        target = {1: "<= 50 ms", 1000: "<= 10 ms"}.get(B, "")
        rows.append((B, per))
        print(f"{B:>6} {per * 1e3:>10.2f} {base_t / per:>14.1f} {target:>10}")
    res = simulate(model, P, x0, prog(), DURATION, dt, act)
    rx = np.interp(res.time, ref.time, ref.states[0, :, IX])
    ry = np.interp(res.time, ref.time, ref.states[0, :, IY])
    inside = res.time <= ref.time[-1]
    err = np.hypot(res.states[0, inside, IX] - rx[inside], res.states[0, inside, IY] - ry[inside])
    print(f"position error of the default step vs dt = 0.01 s reference: max {err.max():.4f} m "
          f"(target <= 1 m)")
    ivp_err = np.hypot(np.interp(ref.time, base.t, base.y[IX]) - ref.states[0, :, IX],
                       np.interp(ref.time, base.t, base.y[IY]) - ref.states[0, :, IY])
    print(f"baseline's own position error vs the same reference: max {ivp_err.max():.4f} m")


if __name__ == "__main__":
    main()
