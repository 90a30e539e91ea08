"""Pond to full scale: the Esso Osaka 3 m model, identified on FRT-DS-ESSO runs, Froude-scaled.

Run:  python studies/esso_osaka_full_scale.py [--out DIR] [--identified PATH]

1. The pond data themselves: run 14-Sep-2020 14:16:04 (-35 deg, 10 rps) Froude-scaled
   (times x sqrt(108.3), normalised to the trial's 7.7 kn) against the 1979 trial.
   Beside it every 35-deg pond turn from an approach (:func:`pond_turns`), scaled alike,
   with the identified model's replay of each and its turn from a steady approach.
2. Identification on the pond runs as ``studies/frt_ds_esso.py`` does (its training
   runs, parameters and multiple-shooting windows), unless ``--identified``
   gives a ``ship.identified.yaml``.  The identified model and the particulars-only
   model at model scale against the pond run itself (replayed from its execute).
3. Full scale, 35 deg port turn from 7.7 kn, times to 90/180/270/360 deg against the
   1979 trial (262/512/820/1150 s; Mikelis & Taylor c. 1984, Fig. 7) and Mikelis &
   Taylor's simulation (258/515/829/1155 s): the identified model and the
   particulars-only model Froude-scaled (``shipman.scaling.froude_scale``) with each
   scale-effect correction alone and combined, evaluated at 7.7 kn.
4. Diagnostics (not corrections): the rudder held at model-scale effectiveness (kappa
   chosen so that u_R/u at the approach equals the model's), the ITTC-78 wake formula
   applied to the rudder's own wake, friction at the design speed, gamma_R +-20 %.
5. Particulars-only full scale (ships/esso_osaka.yaml): as is, and with R'_0 at the
   approach speed with the roughness allowance.
6. The 10-kn starboard turn (Mikelis & Taylor Figs. 8-9): predicted only -- the
   extracted figure gives no readable times to heading change.

Findings (identification of commit 002d4ce, ``tests/studies/data/esso_osaka_identified.yaml``:
the training logs fitted whole, R'_0 0.0137, k0 0.321; the recommended corrections are
``shipman.scaling.IDENTIFIED_CORRECTIONS``, chosen on physical grounds, not against the
trial):

- The pond run scaled: 263/540/847/1180 s (0/+6/+3/+3 %).  The run is 10 rps from
  0.345 m/s, still accelerating (its approach would settle near 0.41 m/s): a heavier
  propeller loading than a steady approach at that speed.
- The pond's other 35-deg turns are to starboard, and scale slower: 14-Sep 13:39:32 (10 rps,
  0.357 m/s) 317/643/962/1285 s (+21/+26/+17/+12 %), 14-Oct 14:17:39 (8 rps, 0.292 m/s)
  346/680/1086 s (+32/+33/+32 %; it stops short of 360 deg).  All three approaches are
  accelerating.  The identified model replays the port run within -4/+1 % and the
  starboard ones 6-19 % fast; from a steady approach at the same u_0 it turns 16-21 %
  slower than it replays each (port, starboard 10 rps, starboard 8 rps: 1.16-1.21,
  1.02-1.14 and 0.95-0.96 of the logs against 0.96-1.01, 0.87-0.94 and 0.81-0.84).  So
  the one pond run that matches the trial is a port turn on an overloaded propeller; by
  the model the same turn from a steady approach would be about 20 % slower, and the
  pond's starboard turns, from similar approaches, scale 12-33 % slower than the trial.
  The pond does not pin one full-scale turn to 10 %.
- Identified model at model scale: it replays the pond run from its execute at
  28.2/55.3/86.7/119.7 s (log 27.9/57.2/89.6/124.9 s), but from a steady approach at the
  Froude speed of 7.7 kn (0.381 m/s, 8.5 rps) it turns at 319/628/1003/1403 s (+22 %),
  which Froude scaling alone reproduces.
- Recommended corrections: 351/701/1166/1691 s (+34/+37/+42/+47 %), outside the 10 %
  target.  The identified R'_0 is below the model's friction line: the ITTC-78
  subtraction refuses it.  The change from Froude only is the lighter full-scale loading
  over the rudder (u_R/u 0.95 -> 0.83); with the model's u_R/u (kappa) the scaled ship
  starts its turn as the model (+22/+22 %) but loses more speed later.  The rudder's wake
  alone, without a friction correction, gives +13/+16/+17/+18 %: the friction's lighter
  loading is what costs.  Friction at the design speed +34/+36/+41/+46 %, a rougher hull
  (k_s 300 um) +32/+35/+40/+44 %, gamma_R x 0.8 / x 1.2 +27..+44 % / +42..+51 %.
- The identification of commit 9bd017f (without Nvrr; R'_0 0.0206) gave +32/+36/+38/+42 %
  through the same corrections and +36/+40/+44/+49 % through ITTC-78.
- An earlier identification (commit 9f8f47f, the runs fitted from their execute, R'_0
  0.0254) gave +25/+20/+11/+4 % through ITTC-78; later ones from the execute put R'_0
  below the friction line (0.0093), and +42/+50/+55/+59 % through the ratio.
- Particulars-only model, same corrections: +55/+66/+69/+70 %; the full-scale particulars
  file with R'_0 at 7.7 kn and the roughness allowance +62/+72/+74/+75 % (as is +67..+82 %).

Prints Markdown tables; writes the identify run and the scaled ship files under --out.
Data: Osaka University FRT-DS-ESSO (CC BY-NC-SA 4.0; Wakita et al. 2022,
doi:10.1007/s00773-021-00867-1; Miyauchi et al. 2022, doi:10.1007/s00773-022-00889-3).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from shipman.analysis.measures import turning_measures  # noqa: E402
from shipman.io.rundir import script_out_dir  # noqa: E402
from shipman.io.ship import load_ship, write_new_ship  # noqa: E402
from shipman.manoeuvres import Manoeuvre, approach_condition, run_manoeuvre  # noqa: E402
from shipman.units import KNOT as KN  # noqa: E402
from shipman.models import get_model  # noqa: E402
from shipman.physics import estimation as est  # noqa: E402
from shipman.physics import propeller, rudder  # noqa: E402
from shipman.physics.hull import G  # noqa: E402
from shipman.errors import InputError  # noqa: E402
from shipman.scaling import IDENTIFIED_CORRECTIONS, froude_scale, reynolds_conditions  # noqa: E402

DATA = ROOT.parent / "shared" / "data" / "frt-ds-esso" / "data"
COLUMNS = ROOT / "trials" / "frt-ds-esso" / "columns.yaml"
MODEL_SHIP = ROOT / "ships" / "esso_osaka_model.yaml"
FULL_SHIP = ROOT / "ships" / "esso_osaka.yaml"
POND_RUN = "turning/turn_14-Sep-2020_14_16_04.csv"
LAMBDA = 108.3
SPEED_KN = 7.7
ANGLES = (90, 180, 270, 360)
#: 1979 trial, 35 deg port from 7.7 kn (Mikelis & Taylor c. 1984, Fig. 7) [s]
TRIAL = np.array([262.0, 512.0, 820.0, 1150.0])
#: Mikelis & Taylor's own (partly tuned) simulation of the same turn [s]
MIKELIS = np.array([258.0, 515.0, 829.0, 1155.0])
#: correction sets measured: label -> names (shipman.scaling.CORRECTIONS)
SETS = {
    "none (Froude only)": (),
    "friction": ("friction",),
    "roughness": ("roughness",),
    "friction + roughness": ("friction", "roughness"),
    "wake (propeller only)": ("wake",),
    "rudder_wake": ("rudder_wake",),
    "wake + rudder_wake": ("wake", "rudder_wake"),
    "friction + roughness + wake": ("friction", "roughness", "wake"),
    "friction + roughness + rudder_wake": ("friction", "roughness", "rudder_wake"),
    "all (ITTC-78, epsilon kept)": ("friction", "roughness", "wake", "rudder_wake"),
    "friction_ratio": ("friction_ratio",),
    "friction_ratio + roughness": ("friction_ratio", "roughness"),
    "all, friction as a ratio": IDENTIFIED_CORRECTIONS,
}
#: friction as a ratio: an identified R'_0 balances the model's thrust model and carries its
#: error (shipman.scaling); for the particulars' R'_0 (all viscous) the same as ITTC-78
RECOMMENDED = "all, friction as a ratio"
#: the sets of a --quick run
QUICK = ("none (Froude only)", "friction + roughness", "friction_ratio + roughness", RECOMMENDED)


# --- the pond data -----------------------------------------------------------------
def execute_index(delta_rad):
    """Index of the execute: the last sample with |delta| < 2 deg before |delta| first exceeds 15."""
    d = np.degrees(np.abs(np.asarray(delta_rad)))
    k = int(np.argmax(d > 15.0))
    return k - int(np.argmax(d[k::-1] < 2.0))


def pond_run_scaled(path=DATA / POND_RUN, scale=LAMBDA, speed_kn=SPEED_KN, log=None):
    """Times to heading change of a logged pond turn, Froude-scaled and normalised.

    The log's times from the execute are multiplied by sqrt(scale) (Froude time)
    and by U_0,s / V (V = ``speed_kn``), U_0,s = u_0 sqrt(scale) the Froude-scaled
    approach speed of the run: at Froude numbers this low a turn's times scale
    as 1/U_0.  ``log``: the log at ``path`` already read (its rows without gaps), if
    the caller has it.  Returns (model times [s], full-scale times [s], u_0 [m/s]).
    """
    if log is None:
        import pandas as pd
        log = pd.read_csv(path).dropna()
    t = log["t [s]"].to_numpy()
    k = execute_index(log["delta_rudder [rad]"].to_numpy())
    m = turning_measures(t[k:], log["x_position_mid [m]"].to_numpy()[k:],
                         log["y_position_mid [m]"].to_numpy()[k:],
                         log["psi_hat [rad]"].to_numpy()[k:], log["u_velo [m/s]"].to_numpy()[k:],
                         log["vm_velo [m/s]"].to_numpy()[k:], log["r_angvelo [rad/s]"].to_numpy()[k:],
                         t_execute=t[k])
    times = np.array([m[f"time_to_{a}_s"] for a in ANGLES])
    u0 = float(log["u_velo [m/s]"].to_numpy()[k])
    sq = math.sqrt(scale)
    return times, times * sq * (u0 * sq) / (speed_kn * KN), u0


def pond_replay_times(ship, path=DATA / POND_RUN):
    """Times to heading change of ``ship`` replaying the pond run from its execute (logged
    rudder and propeller speed, no wind), the execute found as in :func:`pond_run_scaled`."""
    from shipman.identification import prepare_trials
    from shipman.io.trial import read_trial
    from shipman.replay import replay

    tr = prepare_trials([read_trial(path, columns=COLUMNS)], from_execute=True)[0]
    k = execute_index(tr.delta)
    f = replay(ship, tr).frame()
    m = turning_measures(f["time_s"].to_numpy()[k:], f["x_sim_m"].to_numpy()[k:],
                         f["y_sim_m"].to_numpy()[k:], np.radians(f["heading_sim_deg"].to_numpy()[k:]),
                         f["u_sim_mps"].to_numpy()[k:], f["v_sim_mps"].to_numpy()[k:],
                         np.radians(f["r_sim_degps"].to_numpy()[k:]), t_execute=tr.time[k])
    return np.array([m.get(f"time_to_{a}_s", np.nan) for a in ANGLES])


# --- identification ------------------------------------------------------------------
def identify(out: Path, segment_s=None):
    """The identification of ``studies/frt_ds_esso.py`` (its training runs, parameters
    and windows; ``segment_s`` overrides the windows); returns the identified ship file."""
    sys.path.insert(0, str(ROOT / "studies"))
    import frt_ds_esso

    _summary, path = frt_ds_esso.identify(
        out, frt_ds_esso.SEGMENT_S if segment_s is None else segment_s,
        progress=lambda i, c: print(f"  it {i} {c:.4g}", file=sys.stderr))
    return path / "ship.identified.yaml"


def pond_turns(ship, data=DATA, min_rudder_deg=30.0, min_froude=0.035):
    """Every 35-deg pond turn from an approach, Froude-scaled, beside ``ship``'s readings of it.

    For each turning log whose rudder, after the execute (:func:`execute_index`), is
    held beyond ``min_rudder_deg`` and whose Froude number at the execute is at least
    ``min_froude`` (the others put the rudder over from rest): the side (``port`` for
    delta < 0), the propeller's rps and u_0 at the execute, the log's times to heading
    change Froude-scaled and normalised to 7.7 kn (:func:`pond_run_scaled`), and the
    ratios to the log's times of ``ship``'s replay of the log from its execute
    (:func:`pond_replay_times`) and of its turn from a *steady* approach at u_0 (the rps
    that holds u_0, the same rudder angle).  The runs differ in side and loading; the
    spread of their scaled times is what the pond can say about one full-scale turn.
    """
    import pandas as pd

    rows = []
    for path in sorted((data / "turning").glob("turn_*.csv")):
        if path.name.startswith("turn_cut"):       # a part of another recording
            continue
        log = pd.read_csv(path).dropna()
        delta = log["delta_rudder [rad]"].to_numpy()
        k = execute_index(delta)
        over = delta[k:][np.abs(delta[k:]) > np.radians(15.0)]
        held = float(np.round(np.degrees(np.median(over)))) if over.size else 0.0  # whole deg
        if abs(held) < min_rudder_deg:
            continue
        tm, ts, u0 = pond_run_scaled(path, log=log)
        if u0 < min_froude * math.sqrt(G * ship.L):
            continue
        steady = turn(ship, speed_kn=u0 / KN, rudder_deg=held, duration_s=3.0 * np.nanmax(tm))
        rows.append({"run": path.name, "side": "port" if held < 0 else "starboard",
                     "rudder_deg": held, "rps": float(log["n_prop [rps]"].to_numpy()[k]),
                     "u0": u0, "scaled": ts, "replay_over_log": pond_replay_times(ship, path) / tm,
                     "steady_over_log": steady["times"] / tm})
    return rows


# --- predictions ---------------------------------------------------------------------
def approach_loading(ship, speed_kn):
    """Propeller and rudder-inflow state of steady straight running at ``speed_kn``."""
    model = get_model(ship.model)
    P = model.parameters(ship)
    n, u = approach_condition(ship, model, P, speed_kn=speed_kn)
    c = model.prepare(P)
    uP = u * (1.0 - c["wP0"])
    J = uP / (n * c["DP"])
    T = propeller.thrust(n, uP, c["DP"], c["rho"], c["k0"], c["k1"], c["k2"])
    uR = rudder.inflow_mmg2015(uP, T, c["DP"], c["rho"], c["DP"] / c["HR"], c["kappa"],
                               c["epsilon"])
    return {"rpm": 60.0 * n, "J": float(J), "KT": float(c["k0"] + c["k1"] * J + c["k2"] * J * J),
            "uR_over_u": float(uR / u)}


def turn(ship, speed_kn=SPEED_KN, rudder_deg=-35.0, duration_s=2600.0):
    """35-deg turn from steady ``speed_kn``: times to 90..360 deg, final speed ratio, r'."""
    run = run_manoeuvre(ship, Manoeuvre("turning", rudder_deg=rudder_deg, speed_kn=speed_kn,
                                        duration_s=duration_s))
    d = run.result.member(0)
    U = np.hypot(d["u"], d["v"])

    def measure(key):                # a measure the turn did not reach is None
        value = run.measures.get(key)
        return np.nan if value is None else float(value)

    out = {"times": np.array([measure(f"time_to_{a}_s") for a in ANGLES]),
           "U_end_over_U0": float(U[-1] / U[0]), "r_end": float(abs(d["r"][-1]) * ship.L / U[-1]),
           "tactical_diameter_L": measure("tactical_diameter_m") / ship.L}
    out.update(approach_loading(ship, speed_kn))
    return out


def with_model_rudder(full, model_ship, speed_kn=SPEED_KN):
    """``full`` with kappa chosen so that u_R/u at the approach equals the model's at the
    Froude-equivalent speed: the rudder at model-scale effectiveness (a diagnostic)."""
    from scipy.optimize import brentq

    target = approach_loading(model_ship, speed_kn / math.sqrt(LAMBDA))["uR_over_u"]

    def f(kappa):
        return approach_loading(full.with_coefficients({"kappa": kappa}), speed_kn)["uR_over_u"] - target
    return full.with_coefficients({"kappa": brentq(f, 0.0, 5.0, xtol=1e-6)})


def with_rudder_wake_ittc(model_ship, corrections, speed_kn=SPEED_KN):
    """Scaled with ``corrections`` but the rudder's wake w_R = 1 - eps (1 - w_P0) scaled by the
    ITTC-78 wake formula itself (potential part t_P + 0.04 kept): the weaker alternative."""
    from shipman.scaling import full_scale_wake

    full = froude_scale(model_ship, LAMBDA, corrections=corrections, speed_kn=speed_kn)
    cond = reynolds_conditions(model_ship, LAMBDA, speed_kn)
    c = model_ship.coefficients
    wR = 1.0 - c["epsilon"] * (1.0 - c["wP0"])
    dcf = cond["dC_F"] if "roughness" in corrections else 0.0
    wRs = full_scale_wake(wR, c["tP"], cond["C_F_model"], cond["C_F_ship"], cond["form_factor"], dcf)
    return full.with_coefficients({"epsilon": (1.0 - wRs) / (1.0 - full.coefficients["wP0"])})


def particulars_at_approach(model_ship, speed_kn=SPEED_KN):
    """The particulars-only model with R'_0 estimated at the model speed equivalent to
    ``speed_kn`` (its file estimates it at the design speed)."""
    cond = reynolds_conditions(model_ship, LAMBDA, speed_kn)
    p = model_ship.particulars
    R0 = est.resistance_coefficient(model_ship.L, float(p["B_m"]), float(p["T_m"]), float(p["CB"]),
                                    model_ship.mass_kg / model_ship.rho, cond["speed_model_mps"],
                                    est.NU_FRESH if model_ship.rho < 1010 else est.NU_SEA)
    return model_ship.with_coefficients({"R0": R0})


def full_scale_particulars_fixed(full_ship, speed_kn=SPEED_KN):
    """ships/esso_osaka.yaml with R'_0 = ((1 + k) C_F + dC_F) S/(L d) at ``speed_kn`` (ITTC-57
    line, Holtrop-Mennen form factor, ITTC-78 roughness allowance) instead of at the design
    speed without roughness."""
    from shipman.scaling import roughness_allowance

    p = full_ship.particulars
    L, B, d, CB = full_ship.L, float(p["B_m"]), float(p["T_m"]), float(p["CB"])
    vol = full_ship.mass_kg / full_ship.rho
    R0 = est.resistance_coefficient(L, B, d, CB, vol, speed_kn * KN, est.NU_SEA)
    R0 += roughness_allowance(L) * est.wetted_surface(L, d, vol) / (L * d)
    return full_ship.with_coefficients({"R0": R0})


# --- tables ------------------------------------------------------------------------------
def pct(t, ref):
    return f"{t:.0f} ({100 * (t / ref - 1):+.0f} %)"


def _ratio_range(ratios):
    r = np.asarray(ratios)[np.isfinite(ratios)]
    return f"{r.min():.2f}-{r.max():.2f}"


def times_row(label, r, extra=()):
    return [label, *extra, *(pct(t, ref) for t, ref in zip(r["times"], TRIAL)),
            f"{r['U_end_over_U0']:.2f}", f"{r['r_end']:.2f}"]


def print_table(title, header, rows):
    print(f"\n### {title}\n")
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for r in rows:
        print("| " + " | ".join(str(v) for v in r) + " |")


TIME_HEADER = ["90 deg [s]", "180 deg [s]", "270 deg [s]", "360 deg [s]", "U_end/U_0", "r'_end"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=None,
                    help="output directory (default: a new runs/esso-osaka-full-scale-<UTC time>-<hex>)")
    ap.add_argument("--identified", default=None,
                    help="ship.identified.yaml of an earlier identification (skips it)")
    ap.add_argument("--segment", type=float, default=None,
                    help="multiple-shooting window [s] (default: that of studies/frt_ds_esso.py)")
    ap.add_argument("--no-starboard", action="store_true", help="skip the 10-kn starboard turn")
    ap.add_argument("--quick", action="store_true",
                    help="three correction sets, one diagnostic, no starboard turn (for tests)")
    args = ap.parse_args(argv)
    out = script_out_dir(args.out, "esso-osaka-full-scale", ROOT / "runs")
    results = {}

    print("## Esso Osaka: pond to full scale, 35 deg port turn from 7.7 kn\n")
    print(f"1979 trial: {'/'.join(f'{t:.0f}' for t in TRIAL)} s; Mikelis & Taylor's simulation "
          f"{'/'.join(f'{t:.0f}' for t in MIKELIS)} s (times to 90/180/270/360 deg).")
    have_data = (DATA / POND_RUN).exists()
    if have_data:
        tm, ts, u0 = pond_run_scaled()
        results["pond_scaled"] = ts
        print_table(f"The pond run {Path(POND_RUN).name} itself, Froude-scaled (u_0 {u0:.3f} m/s "
                    f"= {u0 * math.sqrt(LAMBDA) / KN:.2f} kn full scale, times normalised to 7.7 kn)",
                    ["", *(f"{a} deg [s]" for a in ANGLES)],
                    [["log (model) [s]", *(f"{t:.1f}" for t in tm)],
                     ["Froude-scaled, 7.7 kn", *(pct(t, ref) for t, ref in zip(ts, TRIAL))],
                     ["trial 1979", *(f"{t:.0f}" for t in TRIAL)],
                     ["Mikelis & Taylor", *(pct(t, ref) for t, ref in zip(MIKELIS, TRIAL))]])

    if args.identified:
        ident_path = Path(args.identified)
    else:
        if not have_data:
            sys.exit(f"no data at {DATA}; give --identified")
        ident_path = identify(out / "identify", args.segment)
        print(f"\nidentify run: {ident_path.parent}")
    ident = load_ship(ident_path)
    part = load_ship(MODEL_SHIP)
    part_a = particulars_at_approach(part)
    print(f"\nidentified model: {ident_path}; coefficients "
          + ", ".join(f"{k} {ident.coefficients[k]:.4g}" for k in ("R0", "Yv", "Yr", "Nv", "Nr",
                                                                  "Yvvv", "Nvvr")))
    print(f"particulars-only model: R'_0 {part.coefficients['R0']:.5f} at the design speed, "
          f"{part_a.coefficients['R0']:.5f} at the model speed of 7.7 kn (used below)")

    # model scale: the models against the pond run
    um = SPEED_KN * KN / math.sqrt(LAMBDA)
    rows = []
    for label, s in (("identified", ident), ("particulars only", part_a)):
        r = turn(s, speed_kn=um / KN, duration_s=2600.0 / math.sqrt(LAMBDA))
        r["times"] = r["times"] * math.sqrt(LAMBDA)
        results[f"model_scale_{label}"] = r
        rep = pond_replay_times(s) if have_data else np.full(4, np.nan)
        rows.append([label, *(f"{t:.1f}" for t in rep), *(pct(t, ref) for t, ref in zip(r["times"], TRIAL)),
                     f"{r['U_end_over_U0']:.2f}", f"{r['r_end']:.2f}"])
    if have_data:
        rows.insert(0, ["pond log", *(f"{t:.1f}" for t in tm), *(pct(t, ref) for t, ref in zip(ts, TRIAL)),
                        "", ""])
    print_table("Model scale: replay of the pond run from its execute [s], and the steady-approach "
                "turn at the 7.7-kn Froude speed (0.381 m/s), times x sqrt(108.3)",
                ["", *(f"replay {a}" for a in ANGLES), *(f"{a} deg [s]" for a in ANGLES),
                 "U_end/U_0", "r'_end"], rows)

    if have_data:
        results["pond_turns"] = pond_turns(ident)
        print_table("The pond's 35-deg turns from an approach, Froude-scaled and normalised to 7.7 kn "
                    "(against the port trial), and the identified model's replay of each from its "
                    "execute and its turn from a steady approach at the same u_0, as ratios to the log",
                    ["run", "side", "rps", "u_0 [m/s]", *(f"{a} deg [s]" for a in ANGLES),
                     "replay / log", "steady approach / log"],
                    [[r["run"], r["side"], f"{r['rps']:g}", f"{r['u0']:.3f}",
                      *(pct(t, ref) if np.isfinite(t) else "-" for t, ref in zip(r["scaled"], TRIAL)),
                      _ratio_range(r["replay_over_log"]), _ratio_range(r["steady_over_log"])]
                     for r in results["pond_turns"]])

    # full scale: each correction set
    for label, s in (("identified", ident), ("particulars only", part_a)):
        rows, refused = [], set()
        for name, cs in SETS.items():
            if args.quick and name not in QUICK:
                continue
            try:
                full = froude_scale(s, LAMBDA, corrections=cs, speed_kn=SPEED_KN)
            except InputError as err:      # an identified R'_0 below the model's friction line
                results[(label, name)] = {"refused": str(err)}
                refused.add(str(err))
                rows.append([name, "refused", *[""] * (len(TIME_HEADER) + 5)])
                continue
            r = turn(full)
            results[(label, name)] = r
            c = full.coefficients
            rows.append(times_row(name, r, (f"{c['R0']:.4f}", f"{c['wP0']:.3f}", f"{c['epsilon']:.3f}",
                                            f"{r['rpm']:.1f}", f"{r['J']:.3f}", f"{r['uR_over_u']:.2f}")))
        print_table(f"Full scale, {label} model Froude-scaled 1:{LAMBDA:g} (corrections at 7.7 kn); "
                    "times against the trial",
                    ["corrections", "R'_0", "w_P0", "epsilon", "n [rpm]", "J_P", "u_R/u",
                     *TIME_HEADER], rows)
        for w in sorted(refused):
            print(f"\nrefused: {w}")

    # diagnostics
    rec = SETS[RECOMMENDED]
    rows = []
    for label, s in (("identified", ident), ("particulars only", part_a)):
        full = froude_scale(s, LAMBDA, corrections=rec, speed_kn=SPEED_KN)
        variants = {
            "recommended": full,
            "rudder at model effectiveness (kappa)": with_model_rudder(full, s),
            "rudder's wake by the ITTC-78 formula": with_rudder_wake_ittc(s, rec),
            "friction at the design speed (16 kn)": froude_scale(s, LAMBDA, corrections=rec),
            "hull roughness k_s 300 um (a hull in service)":
                froude_scale(s, LAMBDA, corrections=rec, speed_kn=SPEED_KN, ks_m=300e-6),
            "gamma_R x 0.8": full.with_coefficients({k: 0.8 * full.coefficients[k]
                                                     for k in ("gammaR_minus", "gammaR_plus")}),
            "gamma_R x 1.2": full.with_coefficients({k: 1.2 * full.coefficients[k]
                                                     for k in ("gammaR_minus", "gammaR_plus")}),
        }
        for name, v in variants.items():
            if args.quick and name not in ("recommended", "rudder at model effectiveness (kappa)"):
                continue
            r = turn(v)
            results[(label, "diag", name)] = r
            rows.append(times_row(f"{label}: {name}", r, (f"{r['uR_over_u']:.2f}",)))
    print_table("Diagnostics around the recommended set (not corrections)",
                ["variant", "u_R/u", *TIME_HEADER], rows)

    # particulars-only full-scale ship file
    fs = load_ship(FULL_SHIP)
    fixed = full_scale_particulars_fixed(fs)
    rows = []
    for name, s in (("ships/esso_osaka.yaml as is (R'_0 at 16 kn, no roughness)", fs),
                    ("R'_0 at 7.7 kn with roughness allowance", fixed)):
        r = turn(s)
        results[("full_particulars", name)] = r
        rows.append(times_row(name, r, (f"{s.coefficients['R0']:.5f}", f"{r['rpm']:.1f}")))
    print_table("Particulars-only full-scale ship file", ["", "R'_0", "n [rpm]", *TIME_HEADER], rows)

    # summary against the trial and Mikelis & Taylor
    ri = results[("identified", RECOMMENDED)]["times"]
    rp = results[("particulars only", RECOMMENDED)]["times"]
    rows = [["trial 1979", *(f"{t:.0f}" for t in TRIAL)],
            ["Mikelis & Taylor (simulation)", *(pct(t, ref) for t, ref in zip(MIKELIS, TRIAL))]]
    if "pond_scaled" in results:
        rows.append(["pond run, Froude-scaled", *(pct(t, ref) for t, ref in
                                                  zip(results["pond_scaled"], TRIAL))])
    rows += [["identified, scaled (recommended)", *(pct(t, ref) for t, ref in zip(ri, TRIAL))],
             ["identified, Froude only", *(pct(t, ref) for t, ref in
                                           zip(results[("identified", "none (Froude only)")]["times"], TRIAL))],
             ["particulars only, scaled (recommended)", *(pct(t, ref) for t, ref in zip(rp, TRIAL))],
             ["ships/esso_osaka.yaml, R'_0 fixed", *(pct(t, ref) for t, ref in
                                                    zip(results[("full_particulars", "R'_0 at 7.7 kn with roughness allowance")]["times"], TRIAL))]]
    print_table("Summary: times to heading change [s] (relative to the 1979 trial)",
                ["", *(f"{a} deg" for a in ANGLES)], rows)
    worst = float(np.max(np.abs(ri / TRIAL - 1)))
    print(f"\nidentified model, recommended corrections: largest deviation from the trial "
          f"{100 * worst:.0f} % ({'within' if worst <= 0.10 else 'outside'} the 10 % target)")

    if not (args.no_starboard or args.quick):
        rows = []
        for label, s in (("identified", ident), ("particulars only", part_a)):
            r = turn(froude_scale(s, LAMBDA, corrections=rec, speed_kn=10.0), speed_kn=10.0,
                     rudder_deg=35.0, duration_s=2000.0)
            results[(label, "starboard_10kn")] = r
            rows.append([label, *(f"{t:.0f}" for t in r["times"]), f"{r['U_end_over_U0']:.2f}",
                         f"{r['tactical_diameter_L']:.2f}"])
        print_table("35 deg starboard from 10 kn (recommended corrections at 10 kn): predicted "
                    "times [s]; the seed's Fig. 9 gives no readable times to heading change",
                    ["", *(f"{a} deg" for a in ANGLES), "U_end/U_0", "tactical diameter [L]"], rows)

    out.mkdir(parents=True, exist_ok=True)
    for label, s in (("identified", ident), ("particulars", part_a)):
        path = out / f"esso_osaka_{label}_full_scale.yaml"
        if not path.exists():
            write_new_ship(froude_scale(s, LAMBDA, corrections=rec, speed_kn=SPEED_KN,
                                        source=str(ident_path if label == "identified" else MODEL_SHIP)),
                           path)
    print(f"\nscaled ship files in {out}")
    return results


if __name__ == "__main__":
    main()
