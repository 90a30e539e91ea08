"""Diagnosis benchmark: what identify + diagnose costs, case by case and stage by stage.

Run:  python benchmarks/diagnose.py [--cases a,b] [--timeout S] [--baseline-rev REV] [--json FILE]

Cases: every concealed-effect case of ``trials/concealed/`` (each with the
coefficients its generator names, as the tests fit them, or with ``--auto`` as a
user runs it, ``--params auto``; the six the budget was first set on come
first), the README's main
job, and one real FRT-DS-ESSO turning run with the defaults and
``--from-execute`` (needs ``../shared/data``).  Each case runs the command
line in a fresh process (``python -m shipman identify ... --quiet``) and the
benchmark prints, per case: wall and CPU seconds of the whole process, batched
simulations and member simulations, the verdict and estimate, the RMSD
before/after, and the split by stage that the run records in
``manifest.json`` (``timing.stages``), then the ratio of the wall time to the
case's budget (identify + diagnose of one concealed trial <= 15 s, 15 s per trial
for a case of several trials fitted jointly, the
README's main job <= 10 s, the real run <= 30 s, on two cores).

The two turning-in-waves cases (``waves_turning``, ``waves_declared``; the S-175, 700 s
logged at 2 Hz) come in with the single-trial budget like every concealed case.  Measured
here (2 cores, generator-named coefficients, the compiled kernel with the waves' drift):
``waves_declared`` 8 s, ``waves_turning`` 8 s (the undeclared waves' three
parameters: height, direction and length; 24 s before the drift integrals were
evaluated from their pieces in the encounter angle and the race let a start from the
ship file's coefficients run its first iterations).

``--baseline-rev REV`` also runs every case with the code of git revision
``REV`` (a temporary worktree), alternating A/B, and prints the speed-up per
case: a baseline measured in the same run.  A case that exceeds
``--timeout`` seconds is stopped and reported as such (its ratio is then a
lower bound).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data" / "frt-ds-esso" / "data"

#: the six concealed-effect cases the budget was first set on (always run first)
FIRST_SIX = ("current_turning", "current_zigzag_latlon", "wind_logged", "shallow_water",
             "rudder_bias", "null")
SINGLE_TRIAL_BUDGET = 15.0      # identify + diagnose of one concealed trial, 2 cores [s]


def _concealed(auto=False):
    """Every case of trials/concealed/: ship, trials and the coefficients its generator
    names (the benchmark reads the truth files for these; shipman never does), or
    with ``auto`` the defaults' ``--params auto``."""
    import yaml
    out = {}
    names = sorted(p.stem for p in (ROOT / "trials" / "concealed" / "truth").glob("*.yaml"))
    for name in sorted(names, key=lambda n: (n not in FIRST_SIX, FIRST_SIX.index(n)
                                             if n in FIRST_SIX else 0, n)):
        t = yaml.safe_load((ROOT / "trials" / "concealed" / "truth" / f"{name}.yaml").read_text())
        files = [f"trials/concealed/{f}" for f in t.get("trials") or [f"{name}.csv"]]
        # several trials fitted jointly: the single-trial budget per trial
        params = [] if auto else ["--params", t["params"]]
        out[name] = ([f"ships/{t['ship']}", *files, *params],
                     SINGLE_TRIAL_BUDGET * len(files), t["verdict"])
    return out


def cases(auto=False) -> dict:
    """case -> (arguments after ``identify``, budget [s], truth verdict): every concealed
    case (the turning-in-waves ones too), the README's main job and the real run"""
    out = _concealed(auto)
    out["readme_main_job"] = (["ships/esso_190k.yaml", "trials/concealed/current_zigzag_latlon.csv",
                               "--params", "Yccd,Nccd,Nvr,Yuv"], 10.0, "current")
    real = DATA / "turning" / "turn_14-Sep-2020_14_16_04.csv"
    if real.exists():
        out["frt_turn_14-Sep_14_16_04"] = (["ships/esso_osaka_model.yaml", str(real), "--columns",
                                            "trials/frt-ds-esso/columns.yaml", "--from-execute"],
                                           30.0, None)
    return out


def _env(code_root: Path) -> dict:
    return dict(os.environ, PYTHONPATH=str(code_root))


def _inputs(args) -> list[str]:
    """The case's arguments with this checkout's input files as absolute paths: both
    sides of an A/B read the same ships and trials."""
    return [str(ROOT / a) if not a.startswith("-") and (ROOT / a).exists() else a for a in args]


def run_case(args, code_root: Path, timeout: float) -> dict:
    """One identify run in a fresh process; wall/CPU from outside, the rest from summary.json.

    ``python -m`` puts its working directory first on ``sys.path``, ahead of
    ``PYTHONPATH``: each side runs in its own code's root, or a baseline would run
    this checkout's code."""
    out = Path(tempfile.mkdtemp(prefix="shipman-bench-")) / "run"
    cmd = [sys.executable, "-m", "shipman", "identify", *_inputs(args), "--out", str(out),
           "--quiet"]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, cwd=code_root, env=_env(code_root), capture_output=True,
                              text=True, timeout=timeout)
        timed_out = False
    except subprocess.TimeoutExpired:
        proc, timed_out = None, True
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    row = {"wall_s": wall, "cpu_s": cpu, "timed_out": timed_out,
           "exit": None if proc is None else proc.returncode}
    summary_path = out / "summary.json"
    if summary_path.exists():
        s = json.loads(summary_path.read_text())
        manifest = json.loads((out / "manifest.json").read_text())
        s.setdefault("timing", manifest.get("timing"))     # where the timing lives now
        row.update(_from_summary(s))
    elif proc is not None:
        row["error"] = (proc.stderr.strip().splitlines() or ["(no output)"])[-1]
    return row


def _from_summary(s: dict) -> dict:
    fit = s.get("fit") or {}
    d = s.get("diagnosis") or {}
    timing = s.get("timing") or {}
    stages = timing.get("stages") or []
    row = {"verdict": d.get("verdict"), "rmsd": s.get("rmsd"),
           "simulations": sum(st["simulations"] for st in stages) or fit.get("evaluations"),
           "member_simulations": sum(st["member_simulations"] for st in stages)
           or fit.get("member_simulations"),
           "stages": stages, "effects": [{"name": e["name"], "parameters": e["parameters"],
                                          "std": e["std"]} for e in d.get("effects") or []],
           "coefficients": {k: (v["identified"], v["std"])
                            for k, v in (fit.get("coefficients") or {}).items()}}
    return row


def _fmt(v, nd=3):
    if v is None:
        return "—"
    if isinstance(v, float):
        return f"{v:.{nd}g}"
    return str(v)


def _estimate(row) -> str:
    parts = []
    for e in row.get("effects") or []:
        ps = ", ".join(f"{k} {_fmt(v, 4)} ± {_fmt(e['std'].get(k), 2)}"
                       for k, v in e["parameters"].items())
        parts.append(f"{e['name']}: {ps}")
    return "; ".join(parts) or "—"


def _rmsd(row) -> str:
    r = row.get("rmsd") or {}
    co = (r.get("coefficients_only") or {}).get("position_m")
    fi = (r.get("final") or {}).get("position_m")
    return f"{_fmt(co)} → {_fmt(fi)}"


def print_results(results: dict, budgets: dict, label: str, truth: dict) -> None:
    print(f"\n### {label}\n")
    print("| case | wall [s] | CPU [s] | batched sims | member sims | truth | verdict | estimate "
          "| position RMSD coef-only → final [m] | wall / budget |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, row in results.items():
        wall = f"> {row['wall_s']:.0f} (stopped)" if row.get("timed_out") else f"{row['wall_s']:.1f}"
        ratio = row["wall_s"] / budgets[name]
        print(f"| {name} | {wall} | {row['cpu_s']:.1f} | {_fmt(row.get('simulations'))} "
              f"| {_fmt(row.get('member_simulations'))} | {truth.get(name) or '—'} "
              f"| {row.get('verdict') or row.get('error', '—')} "
              f"| {_estimate(row)} | {_rmsd(row)} | {ratio:.2f}{'+' if row.get('timed_out') else ''} |")
    names = []
    for row in results.values():
        for st in row.get("stages") or []:
            if st["stage"] not in names:
                names.append(st["stage"])
    if not names:
        return
    print("\nSplit by stage (wall seconds / batched simulations):\n")
    print("| case | " + " | ".join(names) + " |")
    print("|---|" + "---|" * len(names))
    for name, row in results.items():
        by = {st["stage"]: st for st in row.get("stages") or []}
        cells = [f"{by[n]['wall_s']:.1f} / {by[n]['simulations']}" if n in by else "—" for n in names]
        print(f"| {name} | " + " | ".join(cells) + " |")


def warm_up(code_root: Path) -> float:
    """Compile the optional kernel into its on-disk cache (a replay in a fresh process)
    so that no case pays the one-off compilation a first use after install does;
    returns the seconds that took (near zero with a warm cache)."""
    out = Path(tempfile.mkdtemp(prefix="shipman-bench-warm-")) / "run"
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "shipman", "simulate",
                    *_inputs(["ships/kvlcc2.yaml", "--trial", "trials/concealed/current_turning.csv"]),
                    "--initial", "log", "--out", str(out)],
                   cwd=code_root, env=_env(code_root), capture_output=True)
    return time.perf_counter() - t0


def worktree(rev: str) -> Path:
    path = Path(tempfile.mkdtemp(prefix="shipman-baseline-"))
    subprocess.run(["git", "worktree", "add", "--detach", str(path), rev], cwd=ROOT, check=True,
                   capture_output=True)
    return path


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", help="comma-separated subset of the case names")
    ap.add_argument("--timeout", type=float, default=1800.0, help="per case and code version [s]")
    ap.add_argument("--baseline-rev", help="also run every case with this git revision")
    ap.add_argument("--json", help="write the raw results to this file")
    ap.add_argument("--auto", action="store_true",
                    help="concealed cases with --params auto (a user's defaults), not the "
                         "generator's coefficients")
    args = ap.parse_args(argv)
    all_cases = cases(args.auto)
    chosen = args.cases.split(",") if args.cases else list(all_cases)
    unknown = [c for c in chosen if c not in all_cases]
    if unknown:
        sys.exit(f"unknown case(s): {', '.join(unknown)} (known: {', '.join(all_cases)})")
    budgets = {c: all_cases[c][1] for c in chosen}
    truth = {c: all_cases[c][2] for c in chosen}
    base_root = worktree(args.baseline_rev) if args.baseline_rev else None
    results, baseline = {}, {}
    warm = warm_up(ROOT)
    if base_root is not None:
        warm_up(base_root)      # the baseline's own kernel cache, before its first case
    try:
        for name in chosen:
            case_args = all_cases[name][0]
            print(f"running {name} ...", file=sys.stderr, flush=True)
            results[name] = run_case(case_args, ROOT, args.timeout)
            if base_root is not None:
                print(f"running {name} with {args.baseline_rev} ...", file=sys.stderr, flush=True)
                baseline[name] = run_case(case_args, base_root, args.timeout)
    finally:
        if base_root is not None:
            subprocess.run(["git", "worktree", "remove", "--force", str(base_root)], cwd=ROOT,
                           capture_output=True)
    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                          text=True).stdout.strip()
    print(f"shipman diagnosis benchmark — {os.cpu_count()} cores, code at {head}, concealed "
          f"cases with {'--params auto' if args.auto else 'the generator-named coefficients'}; "
          f"kernel warm-up (a replay, compiling the kernel if its cache is cold) {warm:.1f} s")
    print_results(results, budgets, f"this checkout ({head})", truth)
    if baseline:
        print_results(baseline, budgets, f"baseline {args.baseline_rev}", truth)
        print(f"\n### speed-up against {args.baseline_rev} (same run)\n")
        print("| case | wall baseline / this | CPU baseline / this |")
        print("|---|---|---|")
        for name in chosen:
            a, b = results[name], baseline[name]
            lb = ">= " if b.get("timed_out") else ""
            print(f"| {name} | {lb}{b['wall_s'] / a['wall_s']:.1f} | {lb}{b['cpu_s'] / max(a['cpu_s'], 1e-9):.1f} |")
    if args.json:
        Path(args.json).write_text(json.dumps({"head": head, "results": results,
                                               "baseline": baseline}, indent=1, default=str))


if __name__ == "__main__":
    main()
