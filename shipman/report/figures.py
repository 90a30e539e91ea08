"""Report figures: pure drawing, from arrays and numbers to matplotlib Figures.

Every function takes plain data (arrays, DataFrames, the numbers and marks a
run directory records) and returns a :class:`matplotlib.figure.Figure`;
nothing here reads files, keeps global state or computes anything physical:
residuals and their moving RMS come from :mod:`shipman.report.series`, the
points of a manoeuvre (execute, 90/180 deg of heading change, overshoots, turn
centres) from the job that made the run (:mod:`shipman.analysis.report_data`).
Figures are built without ``pyplot``, so they need no closing and never reach a
display; :func:`save_figure` writes one as PNG.

Conventions
-----------
- Earth frame: x north plotted **up**, y east plotted **right**, metres, equal
  aspect; headings in degrees clockwise from north.
- Every figure has axis labels with units in square brackets (``[-]`` for
  dimensionless), a legend (or a colour bar) and a title that says what it
  shows.
- Series differ by line style and marker as well as colour (Okabe–Ito
  palette), so figures survive greyscale print: the measurement is a thick
  solid black line, models are thinner dashed / dotted / dash-dotted lines
  drawn on top of it.
- Under every measured-vs-simulated figure runs the logged rudder; the
  execute of the recognised manoeuvre is a dashed vertical line (a square on
  the track), GNSS position jumps dotted lines (crosses on the track).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping, Sequence

import matplotlib

matplotlib.use("Agg")          # headless, before anything imports pyplot

import numpy as np                                   # noqa: E402
from matplotlib.figure import Figure                 # noqa: E402
from matplotlib.patches import Patch, Polygon        # noqa: E402

# ----------------------------------------------------------------------------- styles

#: Okabe–Ito colours (distinguishable with colour-blindness) and distinct line styles.
STYLE = {
    "measured": dict(color="black", ls="-", lw=2.6, label="measured (trial log)", zorder=2),
    "initial": dict(color="#0072B2", ls=":", lw=1.8, label="initial coefficients", zorder=3),
    "coefficients_only": dict(color="#009E73", ls="-.", lw=1.5,
                              label="coefficients only (no effect modelled)", zorder=4),
    "sim": dict(color="#D55E00", ls="--", lw=1.5, label="simulated (ship file)", zorder=5),
    "final": dict(color="#D55E00", ls="--", lw=1.5, label="final fit", zorder=5),
}
_OTHER = [dict(color="#CC79A7", ls=(0, (5, 1, 1, 1)), lw=1.5), dict(color="#56B4E9", ls=(0, (1, 2)), lw=1.5)]
SIM_COLOR = "#0072B2"
GREY = "#7f7f7f"
MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")

WIDTH = 10.0          # figure width [in] (fits an A4 page at 120 dpi readable)


def variant_style(tag: str, k: int = 0) -> dict:
    """Line style of a model variant (``initial``, ``final``, ...)."""
    if tag in STYLE:
        return dict(STYLE[tag])
    s = dict(_OTHER[k % len(_OTHER)])
    s["label"] = tag.replace("_", " ")
    return s


def save_figure(fig: Figure, path, dpi: int = 120) -> Path:
    """Write ``fig`` as PNG to ``path`` (parents created)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi, format="png", bbox_inches="tight",
                metadata={"Software": "shipman report (matplotlib)"})
    return path


def _fig(w=WIDTH, h=6.0, **kw) -> Figure:
    return Figure(figsize=(w, h), layout="constrained", **kw)


def _track_size(east, north, margin: float = 0.0) -> tuple[float, float]:
    """Figure size [in] for an equal-aspect track: tall tracks get a narrower figure."""
    east, north = np.asarray(east, dtype=float), np.asarray(north, dtype=float)
    ok = np.isfinite(east) & np.isfinite(north)
    if not ok.any():
        return WIDTH, 8.0
    we = float(np.ptp(east[ok])) + margin
    hn = float(np.ptp(north[ok])) + margin
    r = hn / max(we, 1e-9)
    if r > 1.2:
        return max(6.5, min(WIDTH, 8.5 / r + 4.0)), 8.5
    return WIDTH, max(5.5, min(8.5, WIDTH * r + 1.0))


def _finite(*arrays):
    ok = np.ones(len(arrays[0]), dtype=bool)
    for a in arrays:
        ok &= np.isfinite(np.asarray(a, dtype=float))
    return ok


# ----------------------------------------------------------------------------- ship outline

def hull_outline(L: float, B: float) -> tuple[np.ndarray, np.ndarray]:
    """A plain waterline polygon of length ``L`` and beam ``B`` [m] in body axes.

    Returns ``(xb, yb)``: forward and starboard coordinates [m] about midship;
    transom stern, parallel middle body, pointed bow.
    """
    b = B / 2.0
    xb = np.array([-0.50, -0.47, 0.22, 0.38, 0.50, 0.38, 0.22, -0.47, -0.50]) * L
    yb = np.array([-0.80, -1.00, -1.00, -0.72, 0.00, 0.72, 1.00, 1.00, 0.80]) * b
    return xb, yb


def outline_at(x: float, y: float, psi_deg: float, L: float, B: float) -> np.ndarray:
    """The hull polygon placed at midship ``(x north, y east)`` heading ``psi``.

    Returns an ``(n, 2)`` array of (east, north) plot coordinates [m].
    """
    xb, yb = hull_outline(L, B)
    c, s = math.cos(math.radians(psi_deg)), math.sin(math.radians(psi_deg))
    north = x + xb * c - yb * s
    east = y + xb * s + yb * c
    return np.column_stack([east, north])


NICE_STEPS = (5, 10, 15, 20, 30, 45, 60, 90, 120, 180, 240, 300, 600, 900, 1200, 1800, 3600)


def nice_interval(duration_s: float, target: int = 14, min_s: float = 0.0) -> float:
    """A round interval [s]: at most about ``target`` over ``duration_s``, at least ``min_s``."""
    for step in NICE_STEPS:
        if duration_s / step <= target and step >= min_s:
            return float(step)
    return float(3600 * math.ceil(max(duration_s / target, min_s) / 3600))


def outline_interval(duration_s: float, L: float, speed_mps: float | None = None,
                     max_outlines: int = 20, min_outlines: int = 5) -> float:
    """Outline interval [s]: a round number of seconds that puts outlines about
    1.2 L apart at ``speed_mps`` (so they rarely overlap), with between
    ``min_outlines`` and ``max_outlines`` outlines over ``duration_s``."""
    dur = float(duration_s) if duration_s > 0 else 1.0
    want = 1.2 * L / speed_mps if speed_mps and speed_mps > 0 else dur / min_outlines
    want = max(min(want, dur / min_outlines), dur / max_outlines)
    up = [s for s in NICE_STEPS if s >= want]
    if up and up[0] <= dur / min_outlines:
        return float(up[0])
    down = [s for s in NICE_STEPS if s <= dur / min_outlines]
    return float(down[-1]) if down else max(want, 1.0)


# ----------------------------------------------------------------------------- dimension lines

def _ne_to_plot(p):
    """(north, east) -> (east, north) plot coordinates."""
    return np.array([p[1], p[0]])


def _dimension(ax, a_ne, b_ne, text, *, color="black", text_offset=(0, 0), ha="center"):
    """A dimension line with arrows at both ends between two (north, east) points."""
    a, b = _ne_to_plot(a_ne), _ne_to_plot(b_ne)
    ax.annotate("", xy=b, xytext=a, zorder=8,
                arrowprops=dict(arrowstyle="<|-|>", color=color, lw=1.3, shrinkA=0, shrinkB=0,
                                mutation_scale=12))
    mid = (a + b) / 2.0
    ax.annotate(text, xy=mid, xytext=text_offset, textcoords="offset points", ha=ha, va="center",
                fontsize=9, zorder=9, color=color,
                bbox=dict(boxstyle="round,pad=0.25", fc="white", ec=color, lw=0.6, alpha=0.9))


def _extension(ax, a_ne, b_ne):
    a, b = _ne_to_plot(a_ne), _ne_to_plot(b_ne)
    ax.plot([a[0], b[0]], [a[1], b[1]], color=GREY, lw=0.8, ls=(0, (2, 2)), zorder=1)


def _ne(point) -> np.ndarray | None:
    """A recorded mark ``{x_m, y_m}`` as a (north, east) point, or None."""
    if not point or point.get("x_m") is None or point.get("y_m") is None:
        return None
    return np.array([float(point["x_m"]), float(point["y_m"])])


def _approach_axes(execute: Mapping) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors along and to starboard of the heading at the execute."""
    psi0 = math.radians(float(execute.get("heading_deg") or 0.0))
    return np.array([math.cos(psi0), math.sin(psi0)]), np.array([-math.sin(psi0), math.cos(psi0)])


# ----------------------------------------------------------------------------- simulate runs

def track_figure(t, x, y, psi_deg, *, L: float, B: float, title: str, kind: str = "",
                 measures: Mapping | None = None, marks: Mapping | None = None,
                 speed_mps: float | None = None, outline_every_s: float | None = None,
                 beam_note: str = "", label: str = "track of midship") -> Figure:
    """Track plot with the ship's outline every N seconds and the measures dimensioned.

    Parameters
    ----------
    t, x, y, psi_deg : array_like
        Time [s], north and east position of midship [m], heading [deg].
    L, B : float
        Length between perpendiculars and beam [m] of the outline.
    kind : str
        Manoeuvre kind; ``turning`` dimensions advance, transfer and tactical
        diameter, ``stopping`` head reach and lateral deviation: values from
        ``measures``, points from ``marks`` (``summary.json['marks']``, see
        :func:`shipman.analysis.report_data.simulate_marks`).
    speed_mps : float, optional
        Typical speed [m/s], for outlines about 1.2 L apart.
    outline_every_s : float, optional
        Interval of the outlines [s] (default: from ``speed_mps``).
    """
    t, x, y, psi = (np.asarray(a, dtype=float) for a in (t, x, y, psi_deg))
    ok = _finite(t, x, y, psi)
    t, x, y, psi = t[ok], x[ok], y[ok], psi[ok]
    measures, marks = dict(measures or {}), dict(marks or {})
    fig = _fig(*_track_size(y, x, margin=0.5 * L))
    ax = fig.add_subplot()
    dur = float(t[-1] - t[0]) if t.size > 1 else 1.0
    step = outline_every_s or outline_interval(dur, L, speed_mps)
    times = np.arange(t[0], t[-1] + 1e-9, step) if t.size else []
    for tk in times:
        xs, ys, ps = (float(np.interp(tk, t, a)) for a in (x, y, np.unwrap(psi, period=360)))
        ax.add_patch(Polygon(outline_at(xs, ys, ps, L, B), closed=True, fc="#e3e3e3", ec="#505050",
                             lw=0.8, alpha=0.85, zorder=2))
    ax.plot(y, x, color="black", lw=1.4, zorder=4, label=label)
    execute = marks.get("execute") or {}
    if execute.get("t_s") is not None and execute["t_s"] > t[0] + 1e-9:
        ax.plot(y[0], x[0], marker="o", ms=8, mfc="white", mec="black", ls="none", zorder=6,
                label="start of record")
    if kind == "turning" and _ne(execute) is not None:
        _dimension_turning(ax, x, y, measures, marks, at_start=execute["t_s"] <= t[0] + 1e-9)
    elif kind == "stopping" and _ne(execute) is not None:
        _dimension_stopping(ax, measures, marks, at_start=execute["t_s"] <= t[0] + 1e-9)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("y, east [m]")
    ax.set_ylabel("x, north [m]")
    ax.grid(True, color="#e0e0e0", lw=0.6)
    handles, labels = ax.get_legend_handles_labels()
    handles.append(Patch(fc="#d9d9d9", ec="#404040", label=f"hull outline every {step:g} s "
                         f"({L:.0f} m × {B:.1f} m{'; ' + beam_note if beam_note else ''})"))
    fig.legend(handles=handles, loc="outside lower center", ncols=2, fontsize=9)
    ax.set_title(title)
    return fig


def _dimension_turning(ax, x, y, measures, marks, at_start: bool):
    p0 = _ne(marks["execute"])
    e0, n0 = _approach_axes(marks["execute"])
    s = float(marks.get("turn_sign") or 1.0)
    p90, p180 = _ne(marks.get("heading_change_90")), _ne(marks.get("heading_change_180"))
    ax.plot(p0[1], p0[0], marker="s", ms=7, color="black", ls="none", zorder=7,
            label="rudder execute (start)" if at_start else "rudder execute")
    td = measures.get("tactical_diameter_m")
    scale = float(td) if td else float(np.ptp(y) + np.ptp(x)) / 2 or 1.0
    adv = measures.get("advance_m")
    tra = measures.get("transfer_m")
    if p90 is not None:
        along = float((p90 - p0) @ e0)
        foot = p0 + along * e0
        _extension(ax, p0 - 0.1 * scale * e0, p0 + (along + 0.15 * scale) * e0)   # approach line
        ax.plot(p90[1], p90[0], marker="^", ms=8, color="black", mfc="white", ls="none", zorder=7,
                label="90° heading change")
        # advance: along the approach heading, drawn outside the turn
        off = -s * 0.12 * scale * n0
        _extension(ax, p0, p0 + off)
        _extension(ax, p90, foot + off)
        if adv is not None:
            _dimension(ax, p0 + off, foot + off, f"advance\n{adv:.0f} m", ha="center")
        if tra is not None:
            _dimension(ax, foot, p90, f"transfer\n{tra:.0f} m")
    if p180 is not None:
        ax.plot(p180[1], p180[0], marker="v", ms=8, color="black", mfc="white", ls="none", zorder=7,
                label="180° heading change")
        foot = p0 + float((p180 - p0) @ e0) * e0
        if td is not None:
            _dimension(ax, foot, p180, f"tactical diameter\n{td:.0f} m")


def _dimension_stopping(ax, measures, marks, at_start: bool):
    p0 = _ne(marks["execute"])
    e0, n0 = _approach_axes(marks["execute"])
    ax.plot(p0[1], p0[0], marker="s", ms=7, color="black", ls="none", zorder=7,
            label="engine astern (execute)" + (" = start" if at_start else ""))
    stop = marks.get("stop") or {}
    pe = _ne(stop)
    if pe is None:
        return
    ax.plot(pe[1], pe[0], marker="X", ms=9, color="black", ls="none", zorder=7,
            label="dead in water" if stop.get("dead_in_water") else "end of record")
    along = float((pe - p0) @ e0)
    lat = float((pe - p0) @ n0)
    foot = p0 + along * e0
    scale = max(abs(along), abs(lat), 1.0)
    side = -1.0 if lat >= 0 else 1.0
    off = side * 0.08 * scale * n0
    _extension(ax, p0, p0 + off)
    _extension(ax, foot, foot + off)
    _extension(ax, p0, foot)
    hr = measures.get("head_reach_m")
    if hr is not None:
        _dimension(ax, p0 + off, foot + off, f"head reach\n{hr:.0f} m")
    ld = measures.get("lateral_deviation_m")
    if ld is not None and abs(lat) > 1e-3 * scale:
        _dimension(ax, foot, pe, f"lateral deviation\n{abs(ld):.0f} m", text_offset=(0, -22))
    tr = measures.get("track_reach_m")
    if tr is not None:
        ax.plot([], [], ls="none", label=f"track reach (distance along the track) {tr:.0f} m")


TIMESERIES_CHANNELS = (
    ("heading_deg", "heading ψ (unwrapped)", "ψ", "deg"),
    ("r_degps", "yaw rate r (+ = to starboard)", "r", "deg/s"),
    ("speed_mps", "speed through the water U", "U", "m/s"),
    ("drift_deg", "drift angle β", "β", "deg"),
    ("rudder_deg", "rudder angle δ (+ = starboard)", "δ", "deg"),
    ("rpm", "propeller speed n", "n", "rpm"),
    ("roll_deg", "roll angle φ", "φ", "deg"),
    ("sog_mps", "speed over ground", "SOG", "m/s"),
)


def timeseries_figure(frame, *, title: str, label: str = "simulation") -> Figure:
    """Heading, yaw rate, speed, drift, rudder and rpm (and roll, for 4-DOF) against time."""
    chans = [c for c in TIMESERIES_CHANNELS if c[0] in frame.columns]
    n = len(chans)
    rows = math.ceil(n / 2)
    fig = _fig(WIDTH, 2.2 * rows + 0.8)
    axes = fig.subplots(rows, 2, sharex=True, squeeze=False)
    t = frame["time_s"].to_numpy(float)
    for k, (col, name, sym, unit) in enumerate(chans):
        ax = axes[k // 2][k % 2]
        v = frame[col].to_numpy(float)
        if col == "heading_deg":
            v = np.unwrap(v, period=360.0)
        ax.plot(t, v, color=SIM_COLOR, lw=1.5, label=label if k == 0 else None)
        ax.set_ylabel(f"{sym} [{unit}]")
        ax.set_title(name, fontsize=10)
        ax.grid(True, color="#e0e0e0", lw=0.6)
        if k // 2 == rows - 1 or (k + 2 >= n):
            ax.set_xlabel("time after execute [s]")
            ax.xaxis.set_tick_params(labelbottom=True)
    for k in range(n, rows * 2):
        axes[k // 2][k % 2].set_visible(False)
    fig.legend(loc="outside lower center", ncols=2, fontsize=9)
    fig.suptitle(title)
    return fig


def zigzag_figure(t, heading_deg, rudder_deg, *, title: str, marks: Mapping | None = None,
                  switching_deg: float | None = None) -> Figure:
    """Zigzag: heading change and rudder angle against time, overshoots marked.

    ``marks``: ``execute``, ``rudder_reversals`` and ``overshoots`` as
    :func:`shipman.analysis.report_data.simulate_marks` records them;
    ``switching_deg``: the switching heading change [deg]."""
    t, h, d = (np.asarray(a, dtype=float) for a in (t, heading_deg, rudder_deg))
    marks = dict(marks or {})
    h = np.unwrap(h, period=360.0)
    t_exec = float((marks.get("execute") or {}).get("t_s") or t[0])
    dev = h - float(np.interp(t_exec, t, h))
    fig = _fig(WIDTH, 5.5)
    ax = fig.add_subplot()
    ax.plot(t, dev, color="black", lw=2.0, label="heading change ψ − ψ₀")
    ax.plot(t, d, color="#D55E00", lw=1.5, ls="--", label="rudder angle δ")
    if switching_deg:
        for sgn in (1, -1):
            ax.axhline(sgn * switching_deg, color=GREY, lw=0.9, ls=":", zorder=1,
                       label=f"switching heading ±{switching_deg:.1f}°" if sgn > 0 else None)
    ax.axhline(0, color="#bbbbbb", lw=0.6, zorder=0)
    for k, ov in enumerate(marks.get("overshoots") or []):
        tp, hp, base = ov["t_s"], ov["heading_change_deg"], ov["from_deg"]
        up = hp >= base
        ax.plot([tp, tp], [base, hp], color="black", lw=1.0, zorder=5)
        ax.plot(tp, hp, marker="v" if up else "^", ms=8, color="black", mfc="white", ls="none",
                zorder=6, label="overshoot (heading extreme)" if k == 0 else None)
        i = int(ov.get("index") or k + 1)
        ordinal = {1: "1st", 2: "2nd", 3: "3rd"}.get(i, f"{i}th")
        ax.annotate(f"{ordinal} {ov['overshoot_deg']:.1f}°", xy=(tp, hp), xytext=(0, 13 if up else -13),
                    textcoords="offset points", ha="center", va="center", fontsize=9,
                    bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="none", alpha=0.85))
    ax.set_xlabel("time after execute [s]")
    ax.set_ylabel("angle [deg]")
    ax.grid(True, color="#e0e0e0", lw=0.6)
    fig.legend(loc="outside lower center", ncols=4, fontsize=9)
    lim = max(np.nanmax(np.abs(dev)), np.nanmax(np.abs(d))) * 1.3
    ax.set_ylim(-lim, lim)
    ax.set_title(title)
    return fig


def spiral_figure(steady_points: Sequence[Mapping], *, title: str,
                  measures: Mapping | None = None, reverse: bool = False) -> Figure:
    """Spiral: steady yaw rate against rudder angle.

    Direct (Dieudonné) spiral: the rudder sweeps distinguished, so a hysteresis
    loop shows.  Reverse (Bech) spiral (``reverse``): the yaw rate is the held
    quantity, the points are joined in order of yaw rate (an S-shape means
    course instability; no loop)."""
    measures = dict(measures or {})
    d = np.array([p.get("rudder_deg", np.nan) for p in steady_points], dtype=float)
    r = np.array([p.get("r_degps", np.nan) for p in steady_points], dtype=float)
    fig = _fig(WIDTH * 0.8, 6.0)
    ax = fig.add_subplot()
    if reverse:
        o = np.argsort(r)
        ax.plot(d[o], r[o], color="black", marker="o", ms=6, lw=1.3,
                label="mean rudder angle at each held yaw rate")
        _finish_spiral(ax, title, measures.get("course_stable"), "course unstable (δ(r) not monotonic)")
        return fig
    styles = [dict(color="black", marker="o", ls="-", mfc="black"),
              dict(color="#D55E00", marker="s", ls="--", mfc="white"),
              dict(color="#0072B2", marker="^", ls=":", mfc="white")]
    cuts = _sweep_cuts(d)
    for k, (a, b) in enumerate(zip(cuts[:-1], cuts[1:])):
        if b <= a:
            continue
        direction = "starboard → port" if d[b] < d[a] else "port → starboard"
        ax.plot(d[a:b + 1], r[a:b + 1], ms=6, lw=1.3, label=f"sweep {k + 1} ({direction})",
                **styles[k % len(styles)])
    lw = measures.get("loop_width_deg")
    lo, hi = measures.get("down_sweep_zero_rudder_deg"), measures.get("up_sweep_zero_rudder_deg")
    if lw is not None and lw > 0 and lo is not None and hi is not None:
        ax.annotate("", xy=(hi, 0), xytext=(lo, 0), arrowprops=dict(arrowstyle="<|-|>", color="black", lw=1.2))
        ax.annotate(f"loop {lw:.2f}°", xy=((lo + hi) / 2, 0), xytext=(0, -14),
                    textcoords="offset points", ha="center", fontsize=9,
                    bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="none", alpha=0.85))
        ax.plot([], [], ls="none", label=f"hysteresis loop width {lw:.2f}°")
    _finish_spiral(ax, title, measures.get("course_stable"), "course unstable (loop)")
    return fig


def _sweep_cuts(d) -> list[int]:
    """Indices where the rudder steps of a spiral change direction (sweep ends)."""
    cuts, last = [0], 0.0
    for i, s in enumerate(np.sign(np.diff(d))):
        if s != 0 and last != 0 and s != last:
            cuts.append(i)
        if s != 0:
            last = s
    return cuts + [len(d) - 1]


def _finish_spiral(ax, title, stable, unstable_text):
    ax.axhline(0, color=GREY, lw=0.7)
    ax.axvline(0, color=GREY, lw=0.7)
    if stable is not None:
        ax.plot([], [], ls="none", label="course stable" if stable else unstable_text)
    ax.set_xlabel("rudder angle δ [deg] (+ = starboard)")
    ax.set_ylabel("steady yaw rate r [deg/s] (+ = to starboard)")
    ax.grid(True, color="#e0e0e0", lw=0.6)
    ax.legend(loc="upper left", fontsize=9)
    ax.set_title(title)


# ----------------------------------------------------------------------------- measured vs simulated

def _style_args(st):
    return {k: st[k] for k in ("color", "ls", "lw", "zorder", "label") if k in st}


def _measured_style(st, lw):
    # the measurement is drawn thick and solid: models dashed over it remain visible
    return dict(color=st["color"], ls="-", lw=lw, zorder=2, label=st["label"])


#: how the log's events are drawn: the execute, GNSS position jumps, heading jumps
EXECUTE = dict(color="black", ls=(0, (6, 3)), lw=1.0)
GLITCH = dict(color="#CC79A7", ls=(0, (1, 1.5)), lw=1.4)
HEADING_GLITCH = dict(color="#56B4E9", ls=(0, (3, 1, 1, 1)), lw=1.4)


def _events(axes, t_execute=None, position_jumps=(), heading_jumps=(), heading_axes=()):
    """Vertical lines at the execute and at the log's glitches on time axes."""
    for ax in axes:
        if t_execute is not None:
            ax.axvline(t_execute, zorder=1, **EXECUTE)
        for j in position_jumps:
            ax.axvline(j["t_s"], zorder=1, **GLITCH)
    for ax in heading_axes:
        for j in heading_jumps:
            ax.axvline(j["t_s"], zorder=1, **HEADING_GLITCH)


def _event_handles(t_execute=None, position_jumps=(), heading_jumps=(), manoeuvre: str = "",
                   counted: bool = True):
    """Legend entries of :func:`_events` (only those drawn); ``counted``: with the
    execute time and the number of glitches (one trial's figure)."""
    from matplotlib.lines import Line2D
    out = []
    if t_execute is not None:
        what = f"execute{' of the ' + manoeuvre if manoeuvre else ''}"
        out.append(Line2D([], [], marker="s", ms=7, mfc="white", mec="black",
                          label=f"{what} (t = {t_execute:.0f} s)" if counted else what, **EXECUTE))
    if position_jumps:
        n = f", {len(position_jumps)}" if counted else ""
        out.append(Line2D([], [], marker="X", ms=8, mec="#CC79A7", mfc="#CC79A7",
                          label=f"GNSS position jump{n} (trial reader warning)", **GLITCH))
    if heading_jumps:
        n = f", {len(heading_jumps)}" if counted else ""
        out.append(Line2D([], [], label=f"heading jump{n} (trial reader warning)", **HEADING_GLITCH))
    return out


def _rudder_panel(ax, t, rudder_deg):
    """The logged rudder angle under a figure's time axes."""
    if rudder_deg is not None:
        ax.plot(t, rudder_deg, color="#555555", lw=1.2)
    ax.axhline(0, color="#bbbbbb", lw=0.6, zorder=0)
    ax.set_ylabel("rudder δ [deg]")
    ax.set_title("rudder angle (logged; + = starboard)", fontsize=9)
    ax.grid(True, color="#e0e0e0", lw=0.6)


def _unwrap_deg(a: np.ndarray) -> np.ndarray:
    """Headings [deg] unwrapped over their finite samples; NaN (the gap between the
    windows of a segmented log) stays NaN instead of spreading to the rest."""
    a = np.asarray(a, float).copy()
    ok = np.isfinite(a)
    a[ok] = np.unwrap(a[ok], period=360.0)
    return a


def fit_track_figure(frame, *, title: str, variants: Sequence[str],
                     spans: Sequence[tuple[float, float]] = (), t_execute: float | None = None,
                     manoeuvre: str = "", position_jumps: Sequence[Mapping] = (),
                     heading_jumps: Sequence[Mapping] = ()) -> Figure:
    """Measured vs simulated track (left); heading, speed and the rudder against
    time (right), with the execute and the log's glitches marked.

    ``variants``: the model tags of the fit table (``x_T_m`` ...);
    ``position_jumps`` / ``heading_jumps``: ``[{t_s, x_m, y_m}]`` / ``[{t_s}]``
    as the job recorded them; ``spans``: diagnosis windows to shade."""
    t = frame["time_s"].to_numpy(float)
    fig = _fig(WIDTH + 2, 7.5)
    gs = fig.add_gridspec(3, 2, width_ratios=(1.15, 1.0), height_ratios=(1.0, 1.0, 0.6))
    axt = fig.add_subplot(gs[:, 0])
    axh = fig.add_subplot(gs[0, 1])
    axs = fig.add_subplot(gs[1, 1], sharex=axh)
    axr = fig.add_subplot(gs[2, 1], sharex=axh)
    ms = STYLE["measured"]
    xm, ym = frame["x_m"].to_numpy(float), frame["y_m"].to_numpy(float)
    axt.plot(ym, xm, **_measured_style(ms, 2.6))
    axt.plot(ym[0], xm[0], marker="o", mfc="white", mec="black", ms=8, ls="none", zorder=7,
             label="start")
    hm = _unwrap_deg(frame["heading_deg"].to_numpy(float))
    h0 = float(hm[np.flatnonzero(np.isfinite(hm))[0]]) if np.isfinite(hm).any() else 0.0
    axh.plot(t, hm - h0, **_measured_style(ms, 2.6))
    if "speed_mps" in frame:
        axs.plot(t, frame["speed_mps"], **_measured_style(ms, 2.6))
    for k, tag in enumerate(variants):
        st = _style_args(variant_style(tag, k))
        axt.plot(frame[f"y_{tag}_m"], frame[f"x_{tag}_m"], **st)
        if f"heading_{tag}_deg" in frame:
            hv = _unwrap_deg(frame[f"heading_{tag}_deg"].to_numpy(float))
            first = np.flatnonzero(np.isfinite(hv))
            if first.size:          # the same turn as measured
                hv = hv - 360.0 * np.round((hv[first[0]] - h0) / 360.0)
            axh.plot(t, hv - h0, **st)
        if f"speed_{tag}_mps" in frame:
            axs.plot(t, frame[f"speed_{tag}_mps"], **st)
    _rudder_panel(axr, t, frame["rudder_deg"].to_numpy(float) if "rudder_deg" in frame else None)
    for a, b in spans:
        for ax in (axh, axs, axr):
            ax.axvspan(a, b, color="#f0e442", alpha=0.25, lw=0, zorder=0)
    _events((axh, axs, axr), t_execute, position_jumps, heading_jumps, heading_axes=(axh,))
    if t_execute is not None and t.size:
        axt.plot(np.interp(t_execute, t, ym), np.interp(t_execute, t, xm), marker="s", ms=7,
                 mfc="white", mec="black", ls="none", zorder=8)
    for j in position_jumps:
        if j.get("x_m") is not None:
            axt.plot(j["y_m"], j["x_m"], marker="X", ms=8, color=GLITCH["color"], ls="none", zorder=9)
    axt.set_aspect("equal", adjustable="datalim")
    axt.set_xlabel("y, east [m]")
    axt.set_ylabel("x, north [m]")
    axt.set_title("track", fontsize=10)
    axh.set_ylabel("ψ − ψ(t₀) [deg]")
    axh.set_title(f"heading change from the first measured heading, {round(h0) % 360:03d}° "
                  "(+ = to starboard)", fontsize=10)
    axs.set_ylabel("speed over ground [m/s]")
    axs.set_title("speed", fontsize=10)
    axr.set_xlabel("time [s]")
    for ax in (axh, axs):
        ax.tick_params(labelbottom=False)
    for ax in (axt, axh, axs):
        ax.grid(True, color="#e0e0e0", lw=0.6)
    handles, _ = axt.get_legend_handles_labels()
    handles += _event_handles(t_execute, position_jumps, heading_jumps, manoeuvre)
    if spans:
        handles.append(Patch(fc="#f0e442", alpha=0.4, label="mismatch window (diagnosis)"))
    fig.legend(handles=handles, loc="outside lower center", ncols=min(3, len(handles)), fontsize=8.5)
    fig.suptitle(title)
    return fig


def _trial_grid(fig, n: int, heights: Sequence[float], max_cols: int):
    """Per trial a column of ``len(heights)`` axes sharing the x axis; trials
    side by side, at most ``max_cols`` in a row."""
    ncol = max(1, min(n, max_cols))
    nblk = math.ceil(n / ncol) if n else 1
    gs = fig.add_gridspec(nblk * len(heights), ncol, height_ratios=list(heights) * nblk)
    out = []
    for i in range(n):
        b, c = divmod(i, ncol)
        col = []
        for r in range(len(heights)):
            col.append(fig.add_subplot(gs[b * len(heights) + r, c], sharex=col[0] if col else None))
        for ax in col[:-1]:
            ax.tick_params(labelbottom=False)
        out.append(col)
    return out


def residual_time_figure(series: Mapping, *, title: str, sigma: Mapping[str, Mapping] | None = None,
                         spans: Mapping[str, Sequence[tuple[float, float, str]]] | None = None,
                         events: Mapping[str, Mapping] | None = None) -> Figure:
    """Position and heading residuals (model − measured) against time, per trial,
    with the rudder underneath: the moving RMS of
    :func:`shipman.report.series.residual_rms_series` on a log scale, so a
    model error of hundreds of metres and the noise floor of a good fit both
    stay readable.

    ``sigma``: per trial the noise sigmas ``{"position_m", "heading_deg"}`` drawn
    as horizontal lines (a residual down at them is noise; for the position,
    the expected RMS of two noisy coordinates is sqrt(2)·σ).  ``spans``: per
    trial ``(start_s, end_s, channel)`` windows to highlight.  ``events``: per
    trial ``{"t_execute", "manoeuvre", "position_jumps", "heading_jumps"}``.
    """
    trials, window_s = series["trials"], series["window_s"]
    names = list(trials)
    sigma, spans, events = dict(sigma or {}), dict(spans or {}), dict(events or {})
    ncol = min(len(names), 2) or 1
    fig = _fig(WIDTH + 1, 6.5 * math.ceil(len(names) / ncol) + 1.0)
    grid = _trial_grid(fig, len(names), (1.0, 1.0, 0.5), max_cols=2)
    chans = (("position_m", "m", "position"), ("heading_deg", "deg", "heading"))
    handles = {}
    for name, axes in zip(names, grid):
        s = trials[name]
        t, sg = s["t"], sigma.get(name) or {}
        for ax, (key, unit, lab) in zip(axes, chans):
            lo, hi = [], []
            for k, (tag, per) in enumerate(s["variants"].items()):
                if key not in per:
                    continue
                m = per[key]
                ln, = ax.plot(t, m, **_style_args(variant_style(tag, k)))
                handles.setdefault(ln.get_label(), ln)
                good = m[np.isfinite(m) & (m > 0)]
                if good.size:
                    lo.append(np.percentile(good, 2))
                    hi.append(good.max())
            s_line = sg.get(key)
            if s_line:
                s_line = s_line * (math.sqrt(2.0) if key == "position_m" else 1.0)
                ln = ax.axhline(s_line, color=GREY, lw=1.0, ls="-", label="noise level of the log")
                handles.setdefault(ln.get_label(), ln)
                lo.append(s_line)
            ax.set_yscale("log")
            if lo and hi:
                ax.set_ylim(min(lo) / 2.0, max(hi) * 2.0)
            ax.set_ylabel(f"{lab} error [{unit}]")
            ax.set_title(f"{name}: {lab} residual, RMS over {window_s:g} s", fontsize=10)
            ax.grid(True, which="both", color="#ececec", lw=0.5)
        _rudder_panel(axes[2], t, s.get("rudder_deg"))
        axes[2].set_xlabel("time [s]")
        for a, b, ch in spans.get(name, ()):
            for ax, (key, _, lab) in zip(axes, chans):
                if lab in ch or ch in ("all", "track", "x", "y") and key == "position_m":
                    p = ax.axvspan(a, b, color="#f0e442", alpha=0.3, lw=0, zorder=0,
                                   label="mismatch window (diagnosis)")
                    handles.setdefault(p.get_label(), p)
        ev = events.get(name) or {}
        _events(axes, ev.get("t_execute"), ev.get("position_jumps") or (), ev.get("heading_jumps") or (),
                heading_axes=(axes[1],))
        for h in _event_handles(ev.get("t_execute"), ev.get("position_jumps") or (),
                                ev.get("heading_jumps") or (), counted=False):
            handles.setdefault(h.get_label(), h)
    fig.legend(list(handles.values()), [h.get_label() for h in handles.values()],
               loc="outside lower center", ncols=min(3, len(handles)), fontsize=8.5)
    fig.suptitle(title)
    return fig


def heading_range(h_deg) -> tuple[float, float]:
    """The arc of headings [deg] a record covers, as ``(start, length)``: the
    complement of the largest gap between the sorted headings; ``(0, 360)`` when
    the gap is under 60 deg (the record goes round)."""
    h = np.sort(np.asarray(h_deg, dtype=float)[np.isfinite(h_deg)] % 360.0)
    if h.size < 2:
        return 0.0, 360.0
    gaps = np.diff(np.r_[h, h[0] + 360.0])
    k = int(np.argmax(gaps))
    if gaps[k] < 60.0:
        return 0.0, 360.0
    return float(h[(k + 1) % h.size]), float(360.0 - gaps[k])


def residual_heading_figure(series: Mapping, *, title: str,
                            sectors: Sequence[tuple[float, float]] = ()) -> Figure:
    """Signed residuals (model − measured) against the measured heading, one
    column per trial over the headings that trial covers: a force periodic in
    heading shows as a wave, a port/starboard asymmetry as an offset.

    ``series``: :func:`shipman.report.series.residual_heading_series`."""
    from matplotlib.ticker import FuncFormatter

    names = list(series)
    ncol = min(len(names), 3) or 1
    fig = _fig(WIDTH + 1, 7.0 * math.ceil(len(names) / ncol))
    grid = _trial_grid(fig, len(names), (1.0, 1.0, 1.0), max_cols=3)
    keys = (("north_m", "north error", "m"), ("east_m", "east error", "m"),
            ("heading_deg", "heading error", "deg"))
    colours = ("black", "#D55E00", "#0072B2", "#009E73", "#CC79A7")
    for i, (name, axes) in enumerate(zip(names, grid)):
        s = series[name]
        start, length = heading_range(s["heading_deg"])
        hdg = start + (s["heading_deg"] - start) % 360.0 if length < 360 else s["heading_deg"]
        vs = list(s["variants"])
        for k, tag in enumerate(vs):
            st = variant_style(tag, k)
            colour = colours[i % len(colours)] if len(vs) == 1 else st["color"]
            filled = len(vs) == 1 or k == len(vs) - 1
            for ax, (key, lab, unit) in zip(axes, keys):
                if key in s["variants"][tag]:
                    ax.plot(hdg, s["variants"][tag][key], ls="none", marker=MARKERS[i % len(MARKERS)],
                            ms=3, mec=colour, mfc=colour if filled else "none", mew=0.6, alpha=0.7,
                            label=f"{name}: {st['label']}" if ax is axes[0] else None)
        pad = 0.0 if length >= 360 else max(2.0, 0.03 * length)
        for ax, (key, lab, unit) in zip(axes, keys):
            for a, b in sectors:
                ax.axvspan(a, b, color="#f0e442", alpha=0.3, lw=0, zorder=0)
            ax.axhline(0, color=GREY, lw=0.7)
            ax.set_ylabel(f"{lab} [{unit}]")
            ax.set_title(f"{name}: {lab.split()[0]} residual", fontsize=10)
            ax.grid(True, color="#e0e0e0", lw=0.6)
        axes[-1].set_xlabel("measured heading [deg from north]")
        axes[-1].set_xlim(start - pad, start + length + pad)
        axes[-1].xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v % 360:.0f}"))
        if length >= 360:
            axes[-1].set_xticks(np.arange(0, 361, 45))
        axes[0].legend(fontsize=8, loc="best", markerscale=2.5)
    fig.suptitle(title)
    return fig


# ----------------------------------------------------------------------------- identification

def sensitivity_figure(table, *, title: str, threshold: float, measure: str = "gradient") -> Figure:
    """Horizontal bars of the combined normalised sensitivity, per-trial markers,
    the threshold line; selected coefficients dark, the others light and hatched."""
    col = f"{measure}_combined"
    t = table.sort_values(col, ascending=True)
    per_trial = [c for c in table.columns if c.startswith(f"{measure}_") and c != col]
    n = len(t)
    fig = _fig(WIDTH * 0.8, max(3.5, 0.28 * n + 1.5))
    ax = fig.add_subplot()
    ypos = np.arange(n)
    sel = t["selected"].astype(bool).to_numpy() if "selected" in t else t[col].to_numpy() >= threshold
    vals = t[col].to_numpy(float)
    ax.barh(ypos[sel], vals[sel], color="#555555", ec="black", lw=0.6, label="selected (≥ threshold)")
    ax.barh(ypos[~sel], vals[~sel], color="#e6e6e6", ec="#555555", lw=0.6, hatch="///",
            label="not selected")
    for k, c in enumerate(per_trial):
        ax.plot(t[c].to_numpy(float), ypos, ls="none", marker=MARKERS[k % len(MARKERS)], ms=5,
                mfc="white", mec=("#D55E00", "#0072B2", "#009E73", "#CC79A7")[k % 4],
                label=f"trial {c[len(measure) + 1:]} alone")
    ax.axvline(threshold, color="black", ls="--", lw=1.2, label=f"threshold η = {threshold:g}")
    ax.set_yticks(ypos, t["coefficient"].tolist(), fontsize=8)
    ax.set_ylim(-0.7, n - 0.3)
    ax.set_ylabel("coefficient")
    ax.set_xlabel(f"normalised {measure} sensitivity [-] (1 = most sensitive)")
    ax.grid(True, axis="x", color="#e0e0e0", lw=0.6)
    ax.legend(loc="lower right", fontsize=8.5)
    ax.set_title(title)
    return fig


def correlation_figure(names: Sequence[str], matrix, *, title: str) -> Figure:
    """Heat map of the coefficient correlation matrix, values written in the cells."""
    M = np.asarray(matrix, dtype=float)
    n = len(names)
    size = min(max(4.5, 0.7 * n + 2.5), WIDTH)
    fig = _fig(size + 1.2, size)
    ax = fig.add_subplot()
    im = ax.imshow(M, cmap="RdBu_r", vmin=-1, vmax=1)
    for i in range(n):
        for j in range(n):
            v = M[i, j]
            if np.isfinite(v):
                ax.text(j, i, f"{v:+.2f}", ha="center", va="center", fontsize=8 if n < 12 else 6,
                        color="white" if abs(v) > 0.6 else "black",
                        fontweight="bold" if abs(v) >= 0.9 and i != j else "normal")
    ax.set_xticks(range(n), names, rotation=45, ha="right")
    ax.set_yticks(range(n), names)
    ax.set_xlabel("coefficient")
    ax.set_ylabel("coefficient")
    cb = fig.colorbar(im, ax=ax, shrink=0.85)
    cb.set_label("correlation coefficient [-] (bold: |ρ| ≥ 0.9)")
    ax.set_title(title)
    return fig


def objective_unit(objective: str) -> str:
    return {"weighted": "-", "position": "m²", "heading": "deg²"}.get(objective, "-")


def convergence_figure(stages: Sequence[Mapping], *, title: str, objective: str = "weighted") -> Figure:
    """Objective against iteration (log scale), one line per fit stage.

    ``stages``: ``[{"label", "history", "max_iterations"}]`` with ``history``
    the fit's ``[{"iteration", "cost"}]``; the x axis carries the iteration
    numbers exactly as recorded, which are the ones the console prints
    (``iteration i/limit``; 0 is the start)."""
    from matplotlib.ticker import MaxNLocator

    fig = _fig(WIDTH * 0.75, 4.5)
    ax = fig.add_subplot()
    styles = (dict(color="#009E73", ls="-.", marker="s", mfc="white"),
              dict(color="black", ls="-", marker="o", mfc="black"))
    top = 0
    last = None
    for k, st in enumerate(stages):
        hist = st.get("history") or []
        it = np.array([h.get("iteration", j) for j, h in enumerate(hist)], dtype=float)
        cost = np.array([h.get("cost", np.nan) for h in hist], dtype=float)
        if not it.size:
            continue
        limit = st.get("max_iterations")
        sty = styles[-1] if k == len(stages) - 1 else styles[k % (len(styles) - 1)]
        ax.semilogy(it, cost, ms=5, lw=1.4, label=f"{st['label']} (iteration i/{limit})" if limit
                    else st["label"], **sty)
        top = max(top, int(np.nanmax(it)))
        last = cost[-1]
    if last is not None and np.isfinite(last):
        ax.axhline(last, color=GREY, ls=":", lw=1.0, label=f"final {last:.4g}")
    if top <= 25:
        ax.set_xticks(np.arange(0, top + 1))
    else:
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlim(-0.3, top + 0.3)
    ax.set_xlabel("iteration, numbered as the console prints it (0 = start) [-]")
    ax.set_ylabel(f"objective ½Σr² [{objective_unit(objective)}]")
    ax.grid(True, which="both", color="#ececec", lw=0.5)
    ax.legend(fontsize=9)
    ax.set_title(title)
    return fig


# ----------------------------------------------------------------------------- diagnosis: current

def current_drift_figure(t, x, y, *, title: str, centres: Sequence[Mapping],
                         current: Mapping | None = None, predicted: Sequence[Mapping] = (),
                         water_track: tuple | None = None, water_centres: Sequence[Mapping] = (),
                         trial: str = "", note: str = "") -> Figure:
    """Measured turning track, the drift of its successive turn centres, and the
    estimated current (``{"speed_mps", "set_deg", "speed_std", "set_std"}``, set =
    towards) as the displacement it causes between the first and last centre.

    ``centres``, ``water_centres``: ``[{t_s, x_m, y_m}]`` of the measured track
    and of the track through the water (``water_track`` = ``(x, y)``, the
    current's drift removed); ``predicted``: where the current alone carries the
    first centre at the later centres' times."""
    t, x, y = (np.asarray(a, dtype=float) for a in (t, x, y))
    fig = _fig(WIDTH, 8.0)
    ax = fig.add_subplot()
    ax.plot(y, x, color="#b0b0b0", lw=1.2, zorder=1, label=f"measured track{f' ({trial})' if trial else ''}")
    cx = np.array([c["x_m"] for c in centres])
    cy = np.array([c["y_m"] for c in centres])
    ax.plot(cy, cx, color="black", marker="o", ms=7, mfc="white", lw=1.0, zorder=5,
            label="centre of each full turn (mean position over 360° of heading)" + note)
    for c in centres:
        ax.annotate(f"t = {c['t_s']:.0f} s", xy=(c["y_m"], c["x_m"]), xytext=(8, 8),
                    textcoords="offset points", fontsize=8, color="#333333", zorder=9,
                    bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.8))
    if current and predicted:
        p = predicted[-1]
        dt = p["t_s"] - predicted[0]["t_s"]
        ax.annotate("", xy=(p["y_m"], p["x_m"]), xytext=(cy[0], cx[0]), zorder=7,
                    arrowprops=dict(arrowstyle="-|>", color="#D55E00", lw=2.6, mutation_scale=20))
        su, ss = current.get("speed_std"), current.get("set_std")
        unc = f" ± {su:.2g}" if su is not None else ""
        sunc = f" ± {ss:.2g}°" if ss is not None else ""
        ax.plot([], [], color="#D55E00", lw=2.6,
                label=f"estimated current {current['speed_mps']:.2f}{unc} m/s towards "
                      f"{current['set_deg']:03.0f}°{sunc} (arrow: how far it carries the first "
                      f"centre in {dt:.0f} s)")
        ax.plot([c["y_m"] for c in predicted], [c["x_m"] for c in predicted], ls="none", marker="x",
                ms=9, mew=2.0, color="#D55E00", zorder=8,
                label="centre positions the estimated current predicts at the same times")
    if water_track is not None:
        ax.plot(water_track[1], water_track[0], color="black", lw=1.0, zorder=3,
                label="measured track minus the estimated current's drift (track through the water)")
    if water_centres:
        ax.plot([c["y_m"] for c in water_centres], [c["x_m"] for c in water_centres], ls="none",
                marker="s", ms=7, color="black", zorder=6,
                label="centres of that track: they stay put if the current explains the drift")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("y, east [m]")
    ax.set_ylabel("x, north [m]")
    ax.grid(True, color="#e0e0e0", lw=0.6)
    fig.legend(loc="outside lower center", ncols=1, fontsize=8.5)
    ax.set_title(title)
    return fig


# ----------------------------------------------------------------------------- comparisons across runs

def coefficient_trend_figure(labels: Sequence[str], values: Mapping[str, Sequence[float]],
                             stds: Mapping[str, Sequence[float]], *, title: str,
                             flags: Sequence[Mapping] = ()) -> Figure:
    """One panel per coefficient: identified value ± 1 standard error in each run,
    the moves beyond 2·sqrt(σ₁² + σ₂²) between successive runs marked."""
    names = list(values)
    ncol = min(3, len(names)) or 1
    nrow = math.ceil(len(names) / ncol) or 1
    fig = _fig(WIDTH + 1, 2.7 * nrow + 1.2)
    axes = fig.subplots(nrow, ncol, squeeze=False)
    xpos = np.arange(len(labels))
    for k, n in enumerate(names):
        ax = axes[k // ncol][k % ncol]
        v = np.asarray(values[n], dtype=float)
        s = np.asarray(stds[n], dtype=float)
        ax.errorbar(xpos, v, yerr=np.where(np.isfinite(s), s, 0), color="black", marker="o", ms=5,
                    capsize=4, lw=1.2, label="identified ± 1 s.e.")
        mine = [f for f in flags if f["coefficient"] == n]
        for j, f in enumerate(mine):
            a, b = f["from_index"], f["to_index"]
            ax.plot([a, b], [v[a], v[b]], color="#D55E00", lw=2.4, ls="--", zorder=0,
                    label="moved beyond 2σ combined" if j == 0 else None)
            ax.annotate(f"{f['sigmas']:.1f}σ", xy=((a + b) / 2, (v[a] + v[b]) / 2),
                        xytext=(4, 4), textcoords="offset points", color="#D55E00", fontsize=8)
        ax.set_xticks(xpos, labels, rotation=30, ha="right", fontsize=8)
        ax.set_xlim(-0.5, len(labels) - 0.5)
        ax.set_ylabel(f"{n} [ship-file units]")
        ax.set_xlabel("run")
        ax.set_title(n, fontsize=10)
        ax.grid(True, color="#e0e0e0", lw=0.6)
        ax.legend(fontsize=7.5, loc="best")
    for k in range(len(names), nrow * ncol):
        axes[k // ncol][k % ncol].set_visible(False)
    fig.suptitle(title)
    return fig


def rmsd_trend_figure(labels: Sequence[str], rmsd: Sequence[Mapping], *, title: str) -> Figure:
    """Position and heading RMSD of each run (initial and final model)."""
    fig = _fig(WIDTH, 4.2)
    axes = fig.subplots(1, 2)
    xpos = np.arange(len(labels))
    for ax, (key, lab, unit) in zip(axes, (("position_m", "position RMSD", "m"),
                                           ("heading_deg", "heading RMSD", "deg"))):
        for k, (tag, st) in enumerate((("initial", STYLE["initial"]),
                                       ("coefficients_only", STYLE["coefficients_only"]),
                                       ("final", STYLE["final"]))):
            v = np.array([((r or {}).get(tag) or {}).get(key, np.nan) for r in rmsd], dtype=float)
            if np.all(~np.isfinite(v)):
                continue
            ax.plot(xpos, v, marker=MARKERS[k], ms=6, color=st["color"], ls=st["ls"], lw=1.4,
                    label=st["label"], mfc="white" if tag != "final" else st["color"])
        ax.set_yscale("log")
        ax.set_xticks(xpos, labels, rotation=30, ha="right", fontsize=8)
        ax.set_xlim(-0.5, len(labels) - 0.5)
        ax.set_xlabel("run")
        ax.set_ylabel(f"{lab} [{unit}]")
        ax.set_title(lab, fontsize=10)
        ax.grid(True, which="both", color="#ececec", lw=0.5)
        ax.legend(fontsize=8)
    fig.suptitle(title)
    return fig
