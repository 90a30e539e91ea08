"""Plain-text renderings of summaries: Markdown for run directories, a table for terminals.

Also the text building blocks the other renderings (:mod:`.identify_md`,
:mod:`.report`) share: :func:`fmt_number` (a number to ``nd`` significant
digits or decimals, ``—`` for a missing one), :func:`fmt_cell` (a table cell:
floats to ``nd`` decimals, anything else as it is), :func:`fmt_measure` (a
measure's value: counts as whole numbers), :func:`md_table`, :func:`label_unit`,
and the coefficients a fit left at their bound (:func:`at_bound_names`,
:func:`fmt_at_bound`).
"""

from __future__ import annotations

import math
import re

DASH = "—"
#: what an at-bound coefficient's cell says after its value
#: a coefficient whose standard error is infinite (null in JSON): the trials do not
#: determine it (shipman.analysis.least_squares.undetermined)
NOT_DETERMINED = "not determined"
AT_BOUND = "at bound"
#: the note under a coefficient table holding an at-bound coefficient
AT_BOUND_NOTE = ("*at bound*: the data push the coefficient past zero (its sign would flip); the "
                 "fit holds it at that bound: it is not identified and has no standard error.")
#: how the fit's warnings and the diagnosis flags name an at-bound coefficient
#: (shipman.analysis.least_squares.finish, shipman.analysis.diagnosis._flags)
_AT_BOUND_TEXT = re.compile(r"^(?P<name>[^\s:]+): (?:stopped )?at its bound\b")


def fmt_number(v, nd: int = 4, spec: str = "g") -> str:
    """``f"{v:.{nd}{spec}}"`` for a number (``spec`` ``"g"``: significant digits,
    ``"f"``: decimals); ``—`` for None or a non-finite float; ``yes``/``no`` for
    a bool; any other value as text."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return DASH
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, (int, float)):
        return f"{v:.{nd}{spec}}"
    return str(v)


def fmt_cell(v, nd=2):
    """A table cell: a float to ``nd`` decimals, None as ``—``, a bool as yes/no,
    anything else (ints too) as it is."""
    if v is None:
        return DASH
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.{nd}f}"
    return str(v)


#: a heading change in a measure's key (``time_to_90_s``): labelled with a degree sign
_HEADING_LEVEL = re.compile(r"\bto (\d+)$")


def label_unit(key: str) -> tuple[str, str]:
    """``'tactical_diameter_m'`` -> ``('tactical diameter', 'm')`` (unit from the suffix);
    ``'time_to_90_s'`` -> ``('time to 90°', 's')``."""
    units = {"_m": "m", "_s": "s", "_deg": "deg", "_degps": "deg/s", "_mps": "m/s", "_pct": "%",
             "_L": "L", "_kn": "kn"}
    for suffix, unit in units.items():
        if key.endswith(suffix):
            name = key[: -len(suffix)].replace("_", " ")
            if unit == "s" and name.startswith("time to "):
                name = _HEADING_LEVEL.sub(r"to \1°", name)
            return name, unit
    return key.replace("_", " "), ""


def is_count(key: str) -> bool:
    """Whether a measure counts something (``n_reversals``): shown as a whole number."""
    return key.startswith("n_") or key.endswith("_count")


def fmt_measure(key: str, v, fmt=fmt_cell) -> str:
    """A measure's value: a count that is a whole number as an integer (``5``, not
    ``5.00``; the measures store counts as floats), anything else by ``fmt``."""
    if is_count(key) and isinstance(v, (int, float)) and not isinstance(v, bool) \
            and math.isfinite(v) and float(v).is_integer():
        return str(int(v))
    return fmt(v)


def measures_rows(measures: dict) -> list[tuple[str, str, str]]:
    rows = []
    for k, v in measures.items():
        if isinstance(v, (list, dict)):
            continue
        name, unit = label_unit(k)
        rows.append((name, fmt_measure(k, v), unit))
    return rows


def compared_rows(meas: dict, sim: dict, fmt=fmt_cell, L: float | None = None) -> list[tuple]:
    """(measure, recorded, simulated, unit) for the scalar measures of a replay; with
    the ship length ``L`` [m], two more cells: recorded and simulated lengths in ship
    lengths (empty for other units)."""
    rows = []
    for k in meas:
        if not isinstance(meas[k], (list, dict)):
            name, unit = label_unit(k)
            row = (name, fmt_measure(k, meas.get(k), fmt), fmt_measure(k, sim.get(k), fmt), unit)
            if L:
                row += tuple(fmt(v / L, 2) if unit == "m" and isinstance(v, (int, float))
                             and not isinstance(v, bool) else "" for v in (meas.get(k), sim.get(k)))
            rows.append(row)
    return rows


# ----------------------------------------------------------------------------- coefficients at a bound

def at_bound_names(summary: dict) -> list[str]:
    """Coefficients of ``summary['fit']`` that the fit left at their bound, in the
    fit's order.

    A structured ``fit.at_bound`` list is used when the summary has one; else the
    names are read from what identify runs record: the diagnosis ``flags``
    (``"Nv: at its bound (its sign would flip); not identified"``) and the fit's
    ``warnings`` (``"Nv: stopped at its bound (its sign would flip): ..."``).
    """
    fit = summary.get("fit") or {}
    coefs = fit.get("coefficients") or {}
    listed = fit.get("at_bound")
    if isinstance(listed, (list, tuple)):
        names = {str(n) for n in listed}
    else:
        texts = list(fit.get("warnings") or []) + list((summary.get("diagnosis") or {}).get("flags") or [])
        names = {m["name"] for m in map(_AT_BOUND_TEXT.match, map(str, texts)) if m}
    return [n for n in coefs if n in names]


def identify_warnings(summary: dict) -> list[str]:
    """The warnings of an identify run: each trial log's (units that look wrong, gaps,
    jumps), named by trial, first (they may explain the rest), then its fit's."""
    logs = [f"{t.get('name')}: {w}" for t in summary.get("trials") or [] if isinstance(t, dict)
            for w in t.get("warnings") or []]
    return logs + list((summary.get("fit") or {}).get("warnings") or [])


def bound_value(c: dict) -> float | None:
    """The bound an at-bound coefficient sits at.  Coefficients are bounded by
    their sign (:func:`shipman.analysis.problem.physical_bounds`), mostly at 0; a
    value clearly off zero (the end of a physical range: a wake fraction near 1) is shown
    as it is."""
    v, ini = c.get("identified"), c.get("initial")
    if not isinstance(v, (int, float)) or not math.isfinite(v):
        return 0.0
    scale = abs(ini) if isinstance(ini, (int, float)) and math.isfinite(ini) and ini else 1.0
    return 0.0 if abs(v) <= 1e-9 * scale else float(v)


def fmt_at_bound(c: dict, nd: int = 4) -> str:
    """An at-bound coefficient's value: ``0 (at bound)``."""
    return f"{fmt_number(bound_value(c) + 0.0, nd)} ({AT_BOUND})"


def imo_rows(imo: list[dict]) -> list[tuple[str, ...]]:
    out = []
    for row in imo:
        verdict = "—" if row.get("passed") is None else ("PASS" if row["passed"] else "FAIL")
        out.append((row["criterion"], fmt_cell(row.get("value")), row.get("unit", ""),
                    f"≤ {fmt_cell(row.get('limit'))} {row.get('limit_unit', '')}".strip(), verdict))
    return out


def md_table(header, rows) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


def simulation_markdown(summary: dict) -> str:
    m = summary["manoeuvre"]
    a = summary["approach"]
    parts = [f"# {summary['ship']['name']}: {m['kind'].replace('_', ' ')}", "",
             f"Model `{summary['ship']['model']}`; approach {a['speed_kn']:.2f} kn "
             f"({a['speed_mps']:.3f} m/s) at {a['rpm']:.1f} rpm; "
             + ("deep water" if a.get("depth_m") is None else f"depth {a['depth_m']:g} m")
             + f"; RK4, dt = {summary['integrator']['dt_s']:g} s.", ""]
    env = (summary.get("environment") or {}).get("text")
    if env:
        parts += [f"Environment: {env}.", ""]
    if summary["failures"]:
        f = summary["failures"][0]
        parts += [f"**The simulation diverged at t = {f['t_s']:.1f} s: {f['reason']}.**", ""]
    parts += ["## Measures", "", md_table(("measure", "value", "unit"), measures_rows(summary["measures"])), ""]
    if summary.get("imo"):
        parts += ["## IMO MSC.137(76)", "",
                  md_table(("criterion", "value", "unit", "limit", "verdict"), imo_rows(summary["imo"])),
                  "", summary.get("imo_note", ""), ""]
    return "\n".join(parts)


def initial_state_text(init: dict) -> str:
    """The replay's initial state with its uncertainty, and how it was found."""
    def pm(key, unit, fmt):
        v, sd = init.get(f"{key}_{unit}"), init.get(f"{key}_std_{unit}")
        if v is None:
            return None
        shown = {"mps": "m/s", "degps": "deg/s"}.get(unit, unit)
        return f"{key} {v:{fmt}}" + (f" ± {sd:.2g}" if sd is not None else "") + f" {shown}"
    bits = [b for b in (pm("x", "m", ".2f"), pm("y", "m", ".2f"), pm("heading", "deg", ".2f"),
                        pm("u", "mps", ".3f"), pm("v", "mps", ".3f"), pm("r", "degps", ".3f"))
            if b]
    how = init.get("method", "the logged state")
    return (", ".join(bits) + f" ({how})") if bits else f"({how})"


#: what the phase-lag table says
PHASE_LAG_TEXT = ("When the recorded turn completes each circle, and when the simulated one "
                  "does (time after the execute); the lag is simulated − recorded, positive "
                  "when the model turns slower.")


def phase_lag_table(summary: dict) -> str:
    """The replay's ``phase_lag`` (per circle of a turn) as a Markdown table."""
    rows = [(str(c["circle"]), fmt_cell(c["heading_change_deg"], 0), fmt_cell(c["recorded_s"], 1),
             fmt_cell(c["simulated_s"], 1), fmt_cell(c["lag_s"], 1))
            for c in summary.get("phase_lag") or []]
    return md_table(("circle", "heading change [deg]", "recorded [s]", "simulated [s]", "lag [s]"),
                    rows)


def replay_sentence(summary: dict) -> str:
    """What a replay ran: the log, the part of it replayed, what it was recognised
    as, the model, its inputs and initial state, the integrator and the environment."""
    tr, m = summary.get("trial") or {}, summary.get("manoeuvre") or {}
    seg = summary.get("segments")
    execute = (f" (execute at {m['t_execute_s']:.1f} s)"
               if isinstance(m.get("t_execute_s"), (int, float)) else "")
    dt = (summary.get("integrator") or {}).get("dt_s")
    env = summary.get("environment") or {}
    return (f"Log `{tr.get('file', '?')}`: {tr.get('samples', '?')} samples over "
            f"{fmt_cell(tr.get('duration_s'), 1)} s"
            + (" (from a few seconds before the execute: the approach left out)"
               if summary.get("from_execute") else "")
            + (f", replayed in {seg['windows']} windows of {seg['length_s']:g} s, each from its "
               f"own start (the RMSD is the prediction error over that horizon)" if seg else "")
            + f"; recognised as **{m.get('kind', '?')}**{execute}. "
            f"Model `{(summary.get('ship') or {}).get('model', '?')}` driven by the logged rudder "
            f"and propeller from the initial state {initial_state_text(summary.get('initial_state') or {})}"
            + (f"; RK4, dt = {dt:g} s." if isinstance(dt, (int, float)) else ".")
            + (f" Environment: {env['text']}." if env.get("effects") else ""))


def replay_markdown(summary: dict) -> str:
    tr = summary["trial"]
    r = summary["rmsd"]
    parts = [f"# Replay of {tr['name']} through {summary['ship']['name']}", "",
             replay_sentence(summary), "",
             "## Agreement", "",
             md_table(("channel", "RMSD", "unit"),
                       [("position", fmt_cell(r.get("position_m")), "m"),
                        ("heading", fmt_cell(r.get("heading_deg")), "deg"),
                        ("speed over ground", fmt_cell(r.get("speed_mps"), 3), "m/s")]), ""]
    meas, sim = summary["measures"]["measured"], summary["measures"]["simulated"]
    rows = compared_rows(meas, sim)
    if rows:
        parts += ["## Manoeuvre measures", "", md_table(("measure", "recorded", "simulated", "unit"), rows), ""]
    if summary.get("phase_lag"):
        parts += ["## Phase lag per circle", "", PHASE_LAG_TEXT, "", phase_lag_table(summary), ""]
    if summary["failures"]:
        f = summary["failures"][0]
        parts += [f"**The replay diverged at t = {f['t_s']:.1f} s: {f['reason']}.**", ""]
    if tr.get("warnings"):
        parts += ["## Log warnings", ""] + [f"- {w}" for w in tr["warnings"]] + [""]
    if tr.get("ignored_columns"):
        parts += ["Columns of the log kept but not used: "
                  + ", ".join(f"`{c}`" for c in tr["ignored_columns"]) + ".", ""]
    return "\n".join(parts)


def replay_terminal(summary: dict) -> str:
    r = summary["rmsd"]
    lines = [f"{summary['ship']['name']} — replay of {summary['trial']['name']} "
             f"({summary['manoeuvre']['kind']}"
             + (", from the execute" if summary.get("from_execute") else "")
             + (f", in {summary['segments']['windows']} windows of "
                f"{summary['segments']['length_s']:g} s" if summary.get("segments") else "")
             + ")",
             f"  RMSD position  {fmt_cell(r.get('position_m')):>10} m",
             f"  RMSD heading   {fmt_cell(r.get('heading_deg')):>10} deg",
             f"  RMSD speed     {fmt_cell(r.get('speed_mps'), 3):>10} m/s"]
    for f in summary.get("failures", []):
        lines.append(f"DIVERGED at t = {f['t_s']:.1f} s: {f['reason']}")
    for w in summary["trial"].get("warnings") or []:     # as identify prints a log's
        lines.append(f"  warning: {w}")
    return "\n".join(lines)


def terminal_table(summary: dict) -> str:
    rows = measures_rows(summary.get("measures", {}))
    imo = imo_rows(summary.get("imo") or [])
    w = max([len(r[0]) for r in rows] + [len(r[0]) for r in imo] + [10])
    lines = [f"{summary['ship']['name']} — {summary['manoeuvre']['kind'].replace('_', ' ')}"]
    if (summary.get("environment") or {}).get("effects"):
        lines.append(f"  environment: {summary['environment']['text']}")
    for name, val, unit in rows:
        lines.append(f"  {name:<{w}}  {val:>10} {unit}")
    if imo:
        lines.append("IMO MSC.137(76):")
        for crit, val, unit, lim, verdict in imo:
            lines.append(f"  {crit:<{w}}  {val:>10} {unit:<4} {lim:<14} {verdict}")
    for f in summary.get("failures", []):
        lines.append(f"DIVERGED at t = {f['t_s']:.1f} s: {f['reason']}")
    return "\n".join(lines)
