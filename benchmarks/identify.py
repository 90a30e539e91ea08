"""Identification benchmark: the Tran et al. (2014) problem, shipman's methods vs a naive loop.

Run:  python benchmarks/identify.py [--quick] [--baseline-seconds 240]

Problem: the Esso tanker, 14 coefficients (the paper's sensitive set),
jointly from the synthetic turning circle and 20/20 zigzag in trials/tran2014
(made by trials/generate_tran2014.py).  For each shipman method (trf, lm,
slsqp, bfgs) it prints iterations, batched simulations, ship simulations,
wall time and the final RMSD; then the baseline measured in the same run: one
scalar ``scipy.integrate.solve_ivp`` simulation per objective evaluation (RK45,
rtol 1e-6, inputs interpolated from the log), scipy's default finite
differences, SLSQP — capped at ``--baseline-seconds``; its ratio is then a
lower bound.  Target: >= 20x faster than the baseline, <= 15 s.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from shipman.analysis.least_squares import fit  # noqa: E402
from shipman.analysis.problem import FitProblem, aggregate_rmsd  # noqa: E402
from shipman.io.ship import load_ship  # noqa: E402
from shipman.io.trial import read_trial  # noqa: E402
from shipman.models import IPSI, IX, IY, N_STATES, get_model  # noqa: E402
from shipman.replay import initial_state  # noqa: E402

PARAMS = ["YT", "NT", "m33", "Yurz", "Nurz", "Yccd", "Nuvz", "Xccbd", "Nccd",
          "Nccbbd", "Yccbbd", "d33", "Nuv", "Yuv"]


def load():
    ship = load_ship(ROOT / "ships" / "esso_190k.yaml")
    trials = [read_trial(ROOT / "trials" / "tran2014" / f) for f in ("turning.csv", "zigzag.csv")]
    return ship, trials


def naive_baseline(ship, trials, budget_s):
    """A scalar solve_ivp per evaluation, default finite differences, SLSQP."""
    from scipy.integrate import solve_ivp
    from scipy.optimize import minimize

    model = get_model(ship.model)
    P0 = model.parameters(ship)
    theta0 = np.array([ship.coefficients[p] for p in PARAMS])
    data = []
    for tr in trials:
        x0, _ = initial_state(tr)
        depth = (tr.meta.get("declared") or {}).get("depth_m")
        data.append((tr, x0, depth))
    count = {"sims": 0}
    t_start = time.perf_counter()

    class Budget(Exception):
        pass

    def simulate(tr, x0, depth, theta):
        P = dict(P0)
        P.update(dict(zip(PARAMS, theta)))
        if depth:
            P["depth"] = depth
        Q = model.prepare(P)
        t = tr.time - tr.time[0]

        def f(tt, s):
            if time.perf_counter() - t_start > budget_s:
                raise Budget
            X = s[None, :]
            d = np.interp(tt, t, tr.delta)
            n = np.interp(tt, t, tr.n)
            acc = model.accelerations(X, np.array([d]), np.array([n]), Q)[0]
            out = np.zeros(N_STATES)
            out[:3] = acc[:3]
            out[IX] = s[0] * np.cos(s[IPSI]) - s[1] * np.sin(s[IPSI])
            out[IY] = s[0] * np.sin(s[IPSI]) + s[1] * np.cos(s[IPSI])
            out[IPSI] = s[2]
            return out

        sol = solve_ivp(f, (0, t[-1]), x0, t_eval=t, rtol=1e-6, atol=1e-6)
        count["sims"] += 1
        if time.perf_counter() - t_start > budget_s:
            raise Budget
        return sol.y

    def objective(z):
        theta = theta0 * (1 + z)
        J = 0.0
        for tr, x0, depth in data:
            y = simulate(tr, x0, depth, theta)
            n = y.shape[1]
            J += np.mean((y[IX] - tr.x[:n]) ** 2 + (y[IY] - tr.y[:n]) ** 2) + \
                np.mean(np.degrees(y[IPSI] - tr.psi[:n]) ** 2)
        return J

    converged = False
    count["budget"] = budget_s
    try:
        res = minimize(objective, np.zeros(len(PARAMS)), method="SLSQP",
                       options={"maxiter": 50, "ftol": 1e-8})
        converged = bool(res.success)
    except Budget:
        pass
    return time.perf_counter() - t_start, count["sims"], converged


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="trf only, shorter baseline budget")
    ap.add_argument("--baseline-seconds", type=float, default=240.0)
    args = ap.parse_args(argv)
    ship, trials = load()
    methods = ["batch-lm", "trf"] if args.quick else ["batch-lm", "trf", "lm", "slsqp", "bfgs"]
    print(f"Tran et al. (2014) problem: {len(PARAMS)} coefficients, turning + zigzag "
          f"({sum(t.time.size for t in trials)} samples)")
    print(f"{'method':>8} {'iter':>5} {'batched':>8} {'ship sims':>10} {'wall s':>8} "
          f"{'pos RMSD m':>11} {'hdg RMSD deg':>13}")
    best = None
    results = {}
    for m in methods:
        problem = FitProblem(ship, trials, PARAMS)
        t = time.perf_counter()
        res = fit(problem, method=m, input_noise=False)
        wall = time.perf_counter() - t
        r = aggregate_rmsd(res.rmsd_final)
        results[m] = (res, wall)
        print(f"{m:>8} {res.iterations:>5} {res.evaluations:>8} {res.member_simulations:>10} "
              f"{wall:>8.1f} {r['position_m']:>11.2f} {r['heading_deg']:>13.3f}")
        best = wall if best is None else min(best, wall)
    if "batch-lm" in results and "trf" in results:
        a, b = results["batch-lm"][0], results["trf"][0]
        z = np.abs(a.x[:len(PARAMS)] - b.x[:len(PARAMS)]) / b.std[:len(PARAMS)]
        print(f"batch-lm vs scipy trf (same run): wall ratio trf/batch-lm "
              f"{results['trf'][1] / results['batch-lm'][1]:.2f}; coefficients differ by at most "
              f"{z.max():.2f} standard errors ({PARAMS[int(np.argmax(z))]})")
    budget = 60.0 if args.quick else args.baseline_seconds
    bt, bsims, conv = naive_baseline(ship, trials, budget)
    print(f"baseline (solve_ivp per evaluation, default FD, SLSQP): {bsims} simulations in "
          f"{bt:.1f} s, {'converged' if conv else 'stopped at the time budget, not converged'}")
    if not conv and bsims:
        per_iter = (len(PARAMS) + 1) * len(trials)      # one forward-difference gradient
        print(f"  measured {bt / bsims:.2f} s per baseline simulation; one SLSQP iteration needs "
              f"{per_iter} of them ({bt / bsims * per_iter:.0f} s), 15 iterations "
              f"{15 * bt / bsims * per_iter:.0f} s (projection, not a measurement)")
    ratio = bt / best
    print(f"speed-up of the fastest shipman method over the baseline: "
          f"{'>= ' if not conv else ''}{ratio:.1f}x (target >= 20x); fastest shipman fit "
          f"{best:.1f} s (target <= 15 s)")


if __name__ == "__main__":
    main()
