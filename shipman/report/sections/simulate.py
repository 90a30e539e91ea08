"""The section of a simulate run: track, zigzag or spiral, time series, measures, IMO."""

from __future__ import annotations

import numpy as np

from ...analysis.report_data import simulate_marks
from .. import figures as F
from ..load import Run, column, ship_dimensions
from ..summary_md import fmt_measure, imo_rows, label_unit, md_table
from .common import Section, f, manoeuvre_title, run_header


def _description(s: dict, kind: str) -> str:
    m = s.get("manoeuvre") or {}
    a = s.get("approach") or {}
    desc = [f"Model `{(s.get('ship') or {}).get('model', '?')}`"]
    if a:
        desc.append(f"approach {f(a.get('speed_kn'))} kn ({f(a.get('speed_mps'), 3)} m/s) at "
                    f"{f(a.get('rpm'), 1)} rpm, heading {f(a.get('heading_deg'), 0)}°")
        desc.append("deep water" if a.get("depth_m") is None else f"depth {a['depth_m']:g} m")
    if m.get("rudder_deg") is not None and kind not in ("stopping",):
        desc.append(f"rudder {m['rudder_deg']:g}°" + (f", switching at {m['zigzag_deg']:g}°"
                                                     if m.get("zigzag_deg") is not None else ""))
    env = (s.get("environment") or {}).get("text")
    if env:
        desc.append(env)
    return "; ".join(desc) + "."


def marks_of(run: Run) -> tuple[dict, bool]:
    """The run's ``marks``, or (older runs) the same computed from timeseries.csv;
    the flag says whether they were recorded."""
    if "marks" in run.summary:
        return run.summary["marks"] or {}, True
    ts = run.tables["timeseries"]
    kind = (run.summary.get("manoeuvre") or {}).get("kind", "")
    rudder = column(ts, "rudder_deg")
    return simulate_marks(kind, ts["time_s"], ts["x_m"], ts["y_m"], np.radians(ts["heading_deg"]),
                          np.radians(rudder if rudder is not None else np.zeros(len(ts))),
                          run.summary.get("measures")), False


def measures_table(meas: dict, L: float | None) -> str:
    """Measures with their unit and, for lengths, in ship lengths (× L)."""
    rows = []
    for k, v in meas.items():
        if isinstance(v, (list, dict)):
            continue
        name, unit = label_unit(k)
        in_L = f(v / L, 2) if unit == "m" and L and isinstance(v, (int, float)) and \
            not isinstance(v, bool) else ""
        rows.append((name, fmt_measure(k, v), unit, in_L))
    if not rows:
        return ""
    head = ("measure", "value", "unit", f"in ship lengths (L = {L:g} m)" if L else "in ship lengths")
    return md_table(head, rows)


def _imo_block(sec: Section, s: dict) -> None:
    sec.add("### IMO MSC.137(76)", "",
            md_table(("criterion", "value", "unit", "limit", "verdict"), imo_rows(s["imo"])), "")
    passed = [r.get("passed") for r in s["imo"]]
    verdict = ("all criteria evaluated pass" if all(p is True for p in passed) else
               "**at least one criterion fails**" if any(p is False for p in passed) else
               "some criteria could not be evaluated")
    sec.add(f"Verdict: {verdict}. {s.get('imo_note', '')}".strip(), "")


def simulate_section(run: Run, index: int) -> Section:
    s = run.summary
    sec = Section()
    m = s.get("manoeuvre") or {}
    kind = m.get("kind", "")
    ship, mname = run.ship, manoeuvre_title(kind)
    ts = run.tables["timeseries"]
    pre = f"{index:02d}-simulate"
    sec.add(*run_header(run, index, f"{ship}: {mname} (simulation)"), _description(s, kind), "")
    for fl in s.get("failures") or []:
        sec.add(f"**The simulation diverged at t = {f(fl.get('t_s'), 1)} s: {fl.get('reason')}.**", "")
    meas = s.get("measures") or {}
    L, B, note = ship_dimensions(run)
    marks, recorded = marks_of(run)
    if not recorded:
        sec.add("*This run predates the marks in summary.json: the report found the execute and "
                "the heading-change points in timeseries.csv.*", "")
    t = ts["time_s"].to_numpy(float)
    sec.add("### Track", "")
    dims = {"turning": " with advance, transfer and tactical diameter",
            "stopping": " with head reach and lateral deviation"}.get(kind, "")
    speed = column(ts, "speed_mps")
    if L is None:
        sec.add("*No ship length recorded: no hull outlines.*", "")
    else:
        sec.figure(f"{pre}-track.png",
                   F.track_figure(t, ts["x_m"], ts["y_m"], ts["heading_deg"], L=L, B=B, kind=kind,
                                  measures=meas, marks=marks, beam_note=note,
                                  speed_mps=float(np.nanmedian(speed)) if speed is not None else None,
                                  title=f"{ship}: {mname} track{dims}"),
                   "Track of midship (north up, east right) with the hull outline at regular "
                   f"intervals{dims}.")
    if kind == "zigzag":
        sec.add("### Zigzag", "")
        sec.figure(f"{pre}-zigzag.png",
                   F.zigzag_figure(t, ts["heading_deg"], ts["rudder_deg"], marks=marks,
                                   switching_deg=meas.get("switching_heading_deg"),
                                   title=f"{ship}: {f(abs(m.get('rudder_deg', 0)), 0)}/"
                                         f"{f(m.get('zigzag_deg'), 0)} zigzag: heading and rudder, "
                                         "overshoots marked"),
                   "Heading change and rudder angle; the overshoot after each rudder reversal is marked.")
    if kind in ("spiral", "reverse_spiral") and meas.get("steady_points"):
        sec.add("### Spiral", "")
        sec.figure(f"{pre}-spiral.png",
                   F.spiral_figure(meas["steady_points"], measures=meas, reverse=kind == "reverse_spiral",
                                   title=f"{ship}: {mname}, steady yaw rate against rudder angle"),
                   "Steady yaw rate at each rudder step (r–δ curve); a loop means course instability.")
    sec.add("### Time series", "")
    sec.figure(f"{pre}-timeseries.png",
               F.timeseries_figure(ts, title=f"{ship}: {mname}, time series",
                                   label=f"simulation ({(s.get('ship') or {}).get('model', 'model')})"),
               "Heading, yaw rate, speed, drift angle, rudder angle and propeller speed"
               + (" and roll" if "roll_deg" in ts else "") + " against time.")
    table = measures_table(meas, L)
    if table:
        sec.add("### Measures", "", table, "")
    if s.get("imo"):
        _imo_block(sec, s)
    return sec
