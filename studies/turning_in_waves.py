"""Turning in regular waves as Seo & Kim (2011) study it: the S-175, 35 deg rudder at Fn 0.15.

Run:  python studies/turning_in_waves.py [--out DIR] [--lambda 0.7,1.0,1.2] [--from 0,90,180,270]

The 4-DOF S-175 (ships/s175.yaml, Son & Nomoto 1982) turns to starboard with
35 deg rudder from straight running at Fn 0.15, heading north, in regular
waves of height H = L/50 and length lambda/L = 0.7, 1.0, 1.2 coming from
000 (ahead at the execute, the condition of Seo & Kim and of Yasukawa's
free-running tests), 090, 180 and 270 deg, plus calm water.  The mean wave
drift is the Waves effect's default: surge from the Liu & Papanikolaou (2020)
added resistance at the ship's speed, sway and yaw from the short-wave
asymptotic formula; for comparison the same turns with the old, purely
asymptotic drift (``--no-compare`` skips them).

Per condition: drift distance per turn [L] and its direction, from the centres
of successive 360-deg windows of heading change (the mean position over each
full turn, :func:`shipman.analysis.current_estimate.turn_centres`, windows from 180 deg);
its direction relative to *downwave* (the direction the waves travel towards,
from + 180 deg), clockwise positive; heel (peak over the run, and the mean and
half-range over the steady turns after 360 deg; phi < 0 is to port, outward in
a starboard turn); speed loss 100 (1 - mean steady speed / approach speed);
advance and tactical diameter [L] at 90 / 180 deg of heading change.

Prints Markdown tables (also written to DIR/summary.md) and writes PNG
figures to DIR (default a new runs/turning_in_waves-<UTC time>-<hex>, git-ignored).

Published numbers: the copy of Seo & Kim (2011) ends before its
turning-in-waves results, and Yasukawa (2006, J. JASNAOE 4) was not available
here, so no published drift distances or directions are compared (see
summary.md).
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402

from shipman.analysis.measures import turning_measures  # noqa: E402
from shipman.engine import Actuators, default_dt, simulate  # noqa: E402
from shipman.environment import Environment  # noqa: E402
from shipman.io.rundir import script_out_dir  # noqa: E402
from shipman.environment.waves import Waves, added_resistance_hull  # noqa: E402
from shipman.io.ship import load_ship  # noqa: E402
from shipman.manoeuvres import approach_condition  # noqa: E402
from shipman.units import KNOT as KN  # noqa: E402
from shipman.models import IN, IU, N_STATES, get_model  # noqa: E402
from shipman.physics import added_resistance as aw  # noqa: E402
from shipman.programs import Constant  # noqa: E402
from shipman.analysis.current_estimate import turn_centres  # noqa: E402

SHIP = ROOT / "ships" / "s175.yaml"
G = 9.81
FN = 0.15
RUDDER_DEG = 35.0
H_OVER_L = 1.0 / 50.0
LAMBDAS = (0.7, 1.0, 1.2)
FROMS = (0.0, 90.0, 180.0, 270.0)
#: head-sea C_AW peaks of the S-175 from the ShipX (VERES) strip-theory data in Fossen's
#: MSS toolbox (HYDRO/vessels_shipx/s175; T 9.5 m, C_B 0.570)
STRIP_THEORY_PEAKS = {0.0: 2.5, 0.124: 5.1, 0.186: 8.3, 0.248: 11.3}


def _wrap(a):
    return (a + 180.0) % 360.0 - 180.0


@dataclass
class Turn:
    """One simulated turn and its measures (SI unless named)."""

    lam_L: float | None          # None: calm water
    from_deg: float | None
    method: str
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    psi_deg: np.ndarray
    u: np.ndarray
    phi_deg: np.ndarray
    measures: dict
    centres: list = field(default_factory=list)
    drift_per_turn_L: float = math.nan
    drift_dir_deg: float = math.nan          # towards, clockwise from north
    drift_rel_downwave_deg: float = math.nan
    heel_peak_deg: float = math.nan
    heel_steady_deg: float = math.nan
    heel_steady_range_deg: float = math.nan
    u_min_over_u0: float = math.nan

    @property
    def label(self):
        if self.lam_L is None:
            return "calm"
        return f"lambda/L {self.lam_L:g}, from {self.from_deg:03.0f}"


def drift_of_centres(centres, L):
    """Drift per turn [L] and direction [deg, towards] from successive turn centres (LSQ slope)."""
    if len(centres) < 2:
        return math.nan, math.nan
    k = np.arange(len(centres), dtype=float)
    cx = np.polyfit(k, [c["x_m"] for c in centres], 1)[0]
    cy = np.polyfit(k, [c["y_m"] for c in centres], 1)[0]
    return math.hypot(cx, cy) / L, math.degrees(math.atan2(cy, cx)) % 360.0


def simulate_turns(ship, lam_L, froms, heights, method=None, turns=4.0):
    """A batch of 35-deg starboard turns at Fn 0.15, one member per (from, height).

    Each member stops after ``180 + 360 turns`` deg of heading change.
    Returns the list of :class:`Turn` (lam_L None for members with H = 0).
    """
    model = get_model(ship.model)
    P = dict(model.parameters(ship))
    L = ship.L
    U0 = FN * math.sqrt(G * L)
    n0, u0 = approach_condition(ship, model, P, speed_kn=U0 / KN)
    froms = np.asarray(froms, dtype=float)
    heights = np.asarray(heights, dtype=float)
    B = froms.size
    waves = Waves(heights, froms, wavelength_m=(lam_L or 1.0) * L, method=method)
    env = Environment.for_ship(ship, [waves])
    x0 = np.zeros((B, N_STATES))
    x0[:, IU] = u0
    x0[:, IN] = n0
    stop = math.radians(180.0 + 360.0 * turns + 5.0)
    dt = default_dt(L, u0)
    res = simulate(model, P, x0, Constant(math.radians(RUDDER_DEG), n0, stop_heading_change=stop),
                   400.0 * L / u0, dt, Actuators.from_ship(ship), environment=env)
    out = []
    for i in range(B):
        if not res.status[i].ok:
            raise RuntimeError(f"member {i} failed: {res.status[i]}")
        m = res.member(i)
        calm = heights[i] == 0.0
        meas = turning_measures(m["time"], m["x"], m["y"], m["psi"], u=m["u"], v=m["v"], r=m["r"])
        tr = Turn(lam_L=None if calm else lam_L, from_deg=None if calm else float(froms[i]),
                  method=env["waves"].method_used, t=m["time"], x=m["x"], y=m["y"],
                  psi_deg=np.degrees(m["psi"]), u=m["u"], phi_deg=np.degrees(m["phi"]),
                  measures=meas)
        measure(tr, L, u0)
        out.append(tr)
    return out


def measure(tr: Turn, L, u0):
    """Drift of the turn centres, heel and speed of one turn (fills ``tr``)."""
    tr.centres = turn_centres(tr.t, tr.x, tr.y, np.radians(tr.psi_deg), skip_deg=180.0, step_deg=360.0)
    tr.drift_per_turn_L, tr.drift_dir_deg = drift_of_centres(tr.centres, L)
    if tr.from_deg is not None:
        tr.drift_rel_downwave_deg = _wrap(tr.drift_dir_deg - (tr.from_deg + 180.0))
    h = tr.psi_deg - tr.psi_deg[0]
    k = int(np.argmax(np.abs(tr.phi_deg)))
    tr.heel_peak_deg = float(tr.phi_deg[k])
    steady = h >= 360.0
    if steady.any():
        ph = tr.phi_deg[steady]
        tr.heel_steady_deg = float(np.mean(ph))
        tr.heel_steady_range_deg = float(0.5 * np.ptp(ph))
    tr.u_min_over_u0 = float(np.min(tr.u) / u0)


def head_sea_coefficients(ship, lam_L=None):
    """C_AW (Liu & Papanikolaou) and the asymptotic -C_XW in head seas at the four Fn."""
    hull = added_resistance_hull(ship)
    L = ship.L
    lam_L = np.linspace(0.3, 2.0, 341) if lam_L is None else np.asarray(lam_L, float)
    w = np.sqrt(2.0 * np.pi * G / (lam_L * L))
    curves = {Fn: aw.added_resistance_coefficient(w, math.pi, Fn * math.sqrt(G * L), hull)
              for Fn in STRIP_THEORY_PEAKS}
    B = float(ship.particulars["B_m"])
    asym = []
    for ll in lam_L:
        wv = Waves(2.0, 0.0, wavelength_m=ll * L, method="asymptotic").bind(ship)
        asym.append(-wv.drift_force(math.pi, 2.0)[0] / (ship.rho * G * B * B / L))
    return lam_L, curves, np.array(asym), hull


# ---------------------------------------------------------------------------
# tables
# ---------------------------------------------------------------------------

def _f(v, fmt):
    return "—" if v is None or (isinstance(v, float) and not math.isfinite(v)) else fmt.format(v)


def turn_table(turns, L, compare=None):
    """Markdown table, one row per turn (``compare``: {(lam_L, from): Turn} of the old drift)."""
    head = ["condition", "drift per turn [L]", "drift towards [deg]", "rel. downwave [deg]",
            "heel peak [deg]", "heel steady [deg] (± half-range)", "speed loss [%]",
            "min u/U0", "advance [L]", "tactical diam. [L]"]
    if compare:
        head += ["asymptotic-only drift [L] / rel. downwave [deg]"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for tr in turns:
        m = tr.measures
        row = [tr.label, _f(tr.drift_per_turn_L, "{:.2f}"),
               _f(tr.drift_dir_deg, "{:.0f}") if tr.drift_per_turn_L > 0.01 else "—",
               _f(tr.drift_rel_downwave_deg, "{:+.0f}"),
               _f(tr.heel_peak_deg, "{:+.2f}"),
               f"{_f(tr.heel_steady_deg, '{:+.2f}')} (± {_f(tr.heel_steady_range_deg, '{:.2f}')})",
               _f(m.get("speed_loss_pct"), "{:.1f}"), _f(tr.u_min_over_u0, "{:.2f}"),
               _f(m.get("advance_m", math.nan) / L, "{:.2f}"),
               _f(m.get("tactical_diameter_m", math.nan) / L, "{:.2f}")]
        if compare:
            c = compare.get((tr.lam_L, tr.from_deg))
            row.append("—" if c is None else
                       f"{c.drift_per_turn_L:.2f} / {_f(c.drift_rel_downwave_deg, '{:+.0f}')}")
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def coefficient_table(ship):
    lam_L, curves, asym, hull = head_sea_coefficients(ship)
    lines = ["| Fn | C_AW peak (this model) | at lambda/L | MSS ShipX (VERES) | difference | "
             "motion part at peak | asymptotic -C_XW at that lambda/L |", "|---|---|---|---|---|---|---|"]
    L = ship.L
    for Fn, c in curves.items():
        i = int(np.argmax(c))
        w = math.sqrt(2 * math.pi * G / (lam_L[i] * L))
        mpart = float(aw.motion_part(w, math.pi, Fn * math.sqrt(G * L), hull))
        ref = STRIP_THEORY_PEAKS[Fn]
        lines.append(f"| {Fn:g} | {c[i]:.2f} | {lam_L[i]:.2f} | {ref:.1f} | {100 * (c[i] / ref - 1):+.0f} % "
                     f"| {mpart:.2f} | {asym[i]:.2f} |")
    note = (f"S-175 of {SHIP.name}: L {hull.L:g} m, B {hull.B:g} m, T {hull.T:g} m, C_B {hull.CB:.3f}, "
            f"trim {hull.trim_m:g} m, k_yy {hull.kyy:.2f} L, entrance/run half angles "
            f"{math.degrees(hull.E1):.1f}/{math.degrees(hull.E2):.1f} deg (generated waterline).")
    return "\n".join(lines), note


# ---------------------------------------------------------------------------
# figures
# ---------------------------------------------------------------------------

COLOURS = {0.0: "#1f77b4", 90.0: "#d62728", 180.0: "#2ca02c", 270.0: "#9467bd"}


def _colour(frm):
    return COLOURS.get(frm, "#ff7f0e")


def fig_tracks(results, calm, L):
    """Tracks (east, north in L) per lambda/L and wave direction, calm track in grey."""
    lams = sorted(results)
    froms = sorted({tr.from_deg for tr in results[lams[0]]})
    fig = Figure(figsize=(3.0 * len(froms) + 1, 3.1 * len(lams) + 0.6), layout="constrained")
    axs = fig.subplots(len(lams), len(froms), squeeze=False, sharex=True, sharey=True)
    for i, lam in enumerate(lams):
        for j, tr in enumerate(sorted(results[lam], key=lambda t: t.from_deg)):
            ax = axs[i, j]
            ax.plot(calm.y / L, calm.x / L, color="#b0b0b0", lw=0.8)
            ax.plot(tr.y / L, tr.x / L, color=_colour(tr.from_deg), lw=1.0)
            if tr.centres:
                ax.plot([c["y_m"] / L for c in tr.centres], [c["x_m"] / L for c in tr.centres],
                        "o-", color="black", ms=3.5, mfc="white", lw=0.8)
            d = math.radians(tr.from_deg + 180.0)           # downwave
            c, a = (0.86, 0.86), 0.09                      # arrow in axes fraction
            ax.annotate("", xy=(c[0] + a * math.sin(d), c[1] + a * math.cos(d)),
                        xytext=(c[0] - a * math.sin(d), c[1] - a * math.cos(d)),
                        xycoords="axes fraction", textcoords="axes fraction",
                        arrowprops=dict(arrowstyle="-|>", color="0.25", lw=1.5))
            ax.set_aspect("equal")
            ax.set_title(f"λ/L {lam:g}, waves from {tr.from_deg:03.0f}°\n"
                         f"drift {tr.drift_per_turn_L:.2f} L/turn, {tr.drift_rel_downwave_deg:+.0f}° "
                         "from downwave", fontsize=8)
            ax.grid(alpha=0.3)
            if i == len(lams) - 1:
                ax.set_xlabel("east [L]")
            if j == 0:
                ax.set_ylabel("north [L]")
    fig.suptitle(f"S-175, 35° starboard turn at Fn {FN}, H/L 1/50\ntracks (grey: calm), "
                 "centres of successive full turns (○), arrow: wave travel direction", fontsize=9)
    return fig


def fig_drift_vectors(results, L):
    """Drift per turn as vectors (earth frame, in L) with the downwave directions dashed."""
    fig = Figure(figsize=(4.0 * len(results), 4.3), layout="constrained")
    axs = fig.subplots(1, len(results), squeeze=False)[0]
    for ax, lam in zip(axs, sorted(results)):
        rmax = max([tr.drift_per_turn_L for tr in results[lam]] + [0.1]) * 1.15
        for tr in results[lam]:
            d = math.radians(tr.from_deg + 180.0)
            ax.plot([0, rmax * math.sin(d)], [0, rmax * math.cos(d)], "--", color=_colour(tr.from_deg),
                    lw=0.8, alpha=0.6)
            a = math.radians(tr.drift_dir_deg)
            ax.annotate("", xy=(tr.drift_per_turn_L * math.sin(a), tr.drift_per_turn_L * math.cos(a)),
                        xytext=(0, 0), arrowprops=dict(arrowstyle="-|>", color=_colour(tr.from_deg), lw=1.6))
            ax.plot([], [], color=_colour(tr.from_deg),
                    label=f"from {tr.from_deg:03.0f}°: {tr.drift_per_turn_L:.2f} L, "
                          f"{tr.drift_rel_downwave_deg:+.0f}°")
        ax.set_xlim(-rmax, rmax)
        ax.set_ylim(-rmax, rmax)
        ax.set_aspect("equal")
        ax.axhline(0, color="0.8", lw=0.5)
        ax.axvline(0, color="0.8", lw=0.5)
        ax.set_xlabel("east [L per turn]")
        ax.set_ylabel("north [L per turn]")
        ax.set_title(f"λ/L {lam:g}: drift per turn (arrows), downwave (dashed)", fontsize=9)
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2)
    return fig


def fig_speed_heel(turns, calm, u0, lam):
    """Surge speed and heel against heading change for one wave length."""
    fig = Figure(figsize=(10, 6), layout="constrained")
    a1, a2 = fig.subplots(2, 1, sharex=True)
    for tr in [calm] + sorted(turns, key=lambda t: t.from_deg):
        h = tr.psi_deg - tr.psi_deg[0]
        col = "#808080" if tr.from_deg is None else _colour(tr.from_deg)
        lab = "calm" if tr.from_deg is None else f"waves from {tr.from_deg:03.0f}°"
        a1.plot(h, tr.u / u0, color=col, lw=1.0, label=lab)
        a2.plot(h, tr.phi_deg, color=col, lw=1.0, label=lab)
    a1.set_ylabel("u / U0")
    a2.set_ylabel("heel φ [deg] (< 0: to port)")
    a2.set_xlabel("heading change [deg]")
    hmax = max(float(np.max(tr.psi_deg - tr.psi_deg[0])) for tr in [calm] + list(turns))
    for a in (a1, a2):
        a.grid(alpha=0.3)
        a.set_xticks(np.arange(0, hmax + 1, 180))
        a.set_xlim(0, hmax)
    a1.legend(fontsize=8, ncol=5)
    a1.set_title(f"S-175, 35° starboard turn at Fn {FN}, λ/L {lam:g}, H/L 1/50", fontsize=9)
    return fig


def fig_added_resistance(ship):
    lam_L, curves, asym, hull = head_sea_coefficients(ship)
    fig = Figure(figsize=(8, 5), layout="constrained")
    ax = fig.subplots()
    for (Fn, c), col in zip(curves.items(), ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728")):
        ax.plot(lam_L, c, color=col, label=f"Liu & Papanikolaou, Fn {Fn:g}")
        i = int(np.argmax(c))
        ref = STRIP_THEORY_PEAKS[Fn]
        ax.plot([0.6, 1.1], [ref, ref], color=col, ls=":", lw=2)
        ax.errorbar([lam_L[i]], [ref], yerr=[[0.3 * ref], [0.3 * ref]], color=col, fmt="s", ms=4,
                    capsize=3)
    ax.plot(lam_L, asym, color="black", ls="--", label="short-wave asymptotic −C_XW (any Fn)")
    ax.set_xlabel("λ / L")
    ax.set_ylabel("C_AW = R_AW / (ρ g ζ² B²/L)")
    ax.set_title("S-175 head seas: added resistance; squares ±30 %: MSS ShipX (VERES) strip-theory peaks "
                 "(dotted over λ/L 0.6–1.1)", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


# ---------------------------------------------------------------------------
# the study
# ---------------------------------------------------------------------------

def run(lambdas=LAMBDAS, froms=FROMS, turns=4.0, compare=True, ship=None):
    """All turns: ``(results {lam_L: [Turn]}, calm Turn, compare {(lam_L, from): Turn}, u0)``."""
    ship = ship or load_ship(SHIP)
    L = ship.L
    H = H_OVER_L * L
    results, old = {}, {}
    calm = None
    for lam in lambdas:
        fr = [0.0] + list(froms) if calm is None else list(froms)
        hs = [0.0] + [H] * len(froms) if calm is None else [H] * len(froms)
        tr = simulate_turns(ship, lam, fr, hs, turns=turns)
        if calm is None:
            calm, tr = tr[0], tr[1:]
        results[lam] = tr
        if compare:
            for c in simulate_turns(ship, lam, list(froms), [H] * len(froms), method="asymptotic",
                                    turns=turns):
                old[(lam, c.from_deg)] = c
        print(f"  lambda/L {lam:g}: done", file=sys.stderr, flush=True)
    model = get_model(ship.model)
    _, u0 = approach_condition(ship, model, dict(model.parameters(ship)),
                               speed_kn=FN * math.sqrt(G * L) / KN)
    return results, calm, old, u0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=None,
                    help="output directory (default: a new runs/turning_in_waves-<UTC time>-<hex>)")
    ap.add_argument("--lambda", dest="lambdas", default=",".join(map(str, LAMBDAS)),
                    help="wave lengths lambda/L, comma separated")
    ap.add_argument("--from", dest="froms", default=",".join(f"{f:g}" for f in FROMS),
                    help="wave directions (from) [deg], comma separated")
    ap.add_argument("--turns", type=float, default=4.0, help="full turns after the first 180 deg")
    ap.add_argument("--no-compare", action="store_true", help="skip the asymptotic-only runs")
    args = ap.parse_args(argv)
    lambdas = [float(v) for v in args.lambdas.split(",")]
    froms = [float(v) for v in args.froms.split(",")]
    out = script_out_dir(args.out, "turning_in_waves", ROOT / "runs")
    out.mkdir(parents=True, exist_ok=True)      # new, or empty
    ship = load_ship(SHIP)
    L = ship.L
    results, calm, old, u0 = run(lambdas, froms, args.turns, not args.no_compare, ship)

    md = [f"# Turning in waves: S-175, 35° starboard, Fn {FN} (U0 {u0:.2f} m/s), H/L 1/50",
          "", "Initial heading 000; waves *from* the direction given (000: head seas at the execute). "
          "Drift per turn and its direction from the centres of successive full turns "
          "(windows of 360° of heading from 180°); 'rel. downwave' is clockwise from the direction "
          "the waves travel towards.  Heel < 0 is to port (outward).  Speed loss from the mean "
          "speed after 360°.", ""]
    md.append("## Head-sea added resistance of the S-175 (the model used for the surge drift)\n")
    tab, note = coefficient_table(ship)
    md += [tab, "", note, ""]
    for lam in lambdas:
        md.append(f"## λ/L = {lam:g}\n")
        md.append(turn_table([calm] + results[lam], L, old or None))
        md.append("")
    md += ["## Comparison with published data", "",
           "None was available: the copy of Seo & Kim (2011) at hand ends in §3.3, before its "
           "turning-in-waves figures, and Yasukawa (2006), 'Simulations of ship maneuvering in waves "
           "(1st report: turning motion)', J. JASNAOE 4, and its free-running test data could not be "
           "found in the sources searched.  What can be compared: Seo & Kim's Table 1 S-175 (T 9.5 m, "
           "C_B 0.572) differs from the Son & Nomoto condition simulated here (T 8.5 m, trim 1 m, "
           "C_B 0.562); the ShipX (VERES) strip-theory C_AW peaks of the S-175 (MSS toolbox, HYDRO/vessels_shipx/s175) are compared above.", ""]
    text = "\n".join(md)
    print(text)
    (out / "summary.md").write_text(text + "\n", encoding="utf-8")

    figs = {"tracks.png": fig_tracks(results, calm, L),
            "drift_vectors.png": fig_drift_vectors(results, L),
            "added_resistance_head_seas.png": fig_added_resistance(ship)}
    for lam in lambdas:
        figs[f"speed_heel_lambda_{lam:g}.png"] = fig_speed_heel(results[lam], calm, u0, lam)
    for name, fig in figs.items():
        fig.savefig(out / name, dpi=110)
    print(f"\nfigures and summary.md in {out}", file=sys.stderr)
    return results, calm, old


if __name__ == "__main__":
    main()
