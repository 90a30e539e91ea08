"""Comparison of several identify runs of one ship (e.g. monthly re-fits).

Coefficient trends with error bars, the RMSD trend, and a flag for each
coefficient that moved beyond its uncertainty between successive runs,
``|Δ| > 2·sqrt(σ₁² + σ₂²)`` (two standard errors of the difference of two
independent estimates), with the physical reasons that could explain it.
Runs are compared in the order given.
"""

from __future__ import annotations

import math

import numpy as np

from . import figures as F
from .load import Run
from .sections.common import Section, g, slug
from .summary_md import at_bound_names, bound_value, fmt_at_bound, md_table

SIGMA_LIMIT = 2.0       # a move beyond SIGMA_LIMIT * sqrt(s1^2 + s2^2) is flagged

#: what can move a coefficient between re-fits of one ship (table key -> explanation)
REASONS = {
    "hull fouling": "hull fouling or propeller roughness: more resistance and less thrust for the same "
                    "rpm; moves the surge and propulsion terms first",
    "damage": "hull, rudder or propeller damage, or a changed appendage; moves the sway and yaw "
              "(steering) terms",
    "loading": "a different displacement or trim, or shallower water than declared; moves the inertia "
               "and hull terms",
    "sensor change": "a re-calibrated rudder indicator, a new gyro or GPS antenna position; moves several "
                     "coefficients at once, often with a change in the logs' noise level",
}


def possible_reasons(coefficient: str) -> list[str]:
    """Keys of :data:`REASONS` that can move ``coefficient``, the likeliest first."""
    c = coefficient
    if c.startswith("X") or c in ("R0", "t", "w", "wP", "tP") or c.startswith("T"):
        return ["hull fouling", "damage", "loading", "sensor change"]
    if c.startswith(("Y", "N", "K")):
        return ["damage", "loading", "sensor change", "hull fouling"]
    if c.startswith(("m", "I", "J", "d")):
        return ["loading", "damage", "sensor change", "hull fouling"]
    return ["damage", "hull fouling", "loading", "sensor change"]


def identify_table(run: Run) -> dict:
    """name -> (value, std) of the identified coefficients of one run; a coefficient
    the fit held at its bound has the bound's value and no standard error (NaN: not
    flagged, no error bar)."""
    coefs = ((run.summary.get("fit") or {}).get("coefficients")) or {}
    bound = set(at_bound_names(run.summary))
    out = {}
    for n, c in coefs.items():
        if n in bound:
            out[n] = (bound_value(c), math.nan)
            continue
        v, s = c.get("identified"), c.get("std")
        out[n] = (float(v) if v is not None else math.nan, float(s) if s is not None else math.nan)
    return out


def _cell(run: Run, table: dict, n: str, bound: set) -> str:
    """One run's cell of the comparison table."""
    if n in bound:
        return fmt_at_bound(((run.summary.get("fit") or {}).get("coefficients") or {})[n])
    if not math.isfinite(table.get(n, (math.nan,))[0]):
        return "—"
    return f"{g(table[n][0])} ± {g(table[n][1], 2)}"


def noise_level(run: Run) -> dict:
    """Median over the trials of the noise sigmas the fit used (position [m], heading [deg])."""
    ns = (run.summary.get("fit") or {}).get("noise_sigma") or {}
    out = {}
    for key in ("position_m", "heading_deg"):
        vals = [v.get(key) for v in ns.values() if isinstance(v, dict) and v.get(key)]
        if vals:
            out[key] = float(np.median(vals))
    return out


def _trial_hashes(run: Run) -> dict:
    ins = run.manifest.get("inputs") or {}
    return {k: v for k, v in ins.items() if k.lower().endswith(".csv")}


def compare_identify(runs: list[Run]) -> list[dict]:
    """Flags: each coefficient that moved beyond 2·sqrt(σ₁² + σ₂²) between successive runs."""
    flags = []
    tables = [identify_table(r) for r in runs]
    for k in range(1, len(runs)):
        a, b = tables[k - 1], tables[k]
        for n in a:
            if n not in b:
                continue
            (v1, s1), (v2, s2) = a[n], b[n]
            if not all(math.isfinite(q) for q in (v1, v2, s1, s2)):
                continue
            comb = math.sqrt(s1 * s1 + s2 * s2)
            d = v2 - v1
            if comb > 0 and abs(d) > SIGMA_LIMIT * comb:
                flags.append({"coefficient": n, "from_run": str(runs[k - 1].path), "to_run": str(runs[k].path),
                              "from_index": k - 1, "to_index": k, "from": v1, "to": v2,
                              "from_std": s1, "to_std": s2, "delta": d, "combined_std": comb,
                              "sigmas": abs(d) / comb, "possible_reasons": possible_reasons(n),
                              "reasons_text": [REASONS[r] for r in possible_reasons(n)]})
    return flags


def _short(run: Run, k: int) -> str:
    return f"#{k + 1} {run.name[:26]}"


def _notes(ids: list[Run], labels: list[str], flags: list[dict], n_names: int) -> list[str]:
    """Hints between successive runs with flagged moves: same logs, noise change,
    many coefficients at once, a worse fit."""
    notes = []
    for k in range(1, len(ids)):
        moved = [fl["coefficient"] for fl in flags if fl["to_index"] == k]
        if not moved:
            continue
        a, b = ids[k - 1], ids[k]
        pair = f"{labels[k - 1]} → {labels[k]}"
        ha, hb = _trial_hashes(a), _trial_hashes(b)
        if ha and ha == hb:
            notes.append(f"{pair}: both runs fitted the *same* trial logs, so the change comes from the "
                         "fit settings (parameters, method, start values), not the ship.")
        na, nb = noise_level(a), noise_level(b)
        for key, unit in (("position_m", "m"), ("heading_deg", "deg")):
            if key in na and key in nb and max(na[key], nb[key]) > 1.5 * min(na[key], nb[key]):
                notes.append(f"{pair}: the logs' {key.split('_')[0]} noise changed ({na[key]:.3g} → "
                             f"{nb[key]:.3g} {unit}), which points to a sensor change.")
        if len(moved) >= max(3, n_names // 2 + 1):
            notes.append(f"{pair}: {len(moved)} coefficients moved at once ({', '.join(moved)}); a sensor "
                         "or loading change is more likely than wear.")
        ra = (a.summary.get("rmsd") or {}).get("final") or {}
        rb = (b.summary.get("rmsd") or {}).get("final") or {}
        if ra.get("position_m") and rb.get("position_m") and rb["position_m"] > 2 * ra["position_m"]:
            notes.append(f"{pair}: the final position RMSD grew ({ra['position_m']:.3g} → "
                         f"{rb['position_m']:.3g} m): the model fits the new trials less well; look for "
                         "unmodelled physics (diagnosis).")
    return notes


def _flag_block(sec: Section, ids, labels, flags, n_names) -> None:
    sec.add("### Changes beyond the uncertainty", "")
    if not flags:
        sec.add(f"No coefficient moved by more than {SIGMA_LIMIT:g}·sqrt(σ₁² + σ₂²) between successive runs: "
                "the re-fits agree within their uncertainty.", "")
        return
    sec.add(md_table(("coefficient", "from", "to", "Δ", "Δ / sqrt(σ₁²+σ₂²)", "possible physical reasons"),
                     [(f"**{fl['coefficient']}**", f"{g(fl['from'])} ± {g(fl['from_std'], 2)} ({fl['from_label']})",
                       f"{g(fl['to'])} ± {g(fl['to_std'], 2)} ({fl['to_label']})", f"{fl['delta']:+.3g}",
                       f"{fl['sigmas']:.1f}", ", ".join(fl["possible_reasons"])) for fl in flags]), "",
            "Possible physical reasons, likeliest first for each coefficient:", "",
            *[f"- **{k}**: {v}." for k, v in REASONS.items()
              if any(k in fl["possible_reasons"] for fl in flags)], "")
    notes = _notes(ids, labels, flags, n_names)
    if notes:
        sec.add(*[f"- {n}" for n in notes], "")


def comparison_section(runs: list[Run], index: int) -> Section | None:
    """Comparison of several identify runs of one ship (None if fewer than two)."""
    ids = [r for r in runs if r.kind == "identify" and (r.summary.get("fit") or {}).get("coefficients")]
    if len(ids) < 2:
        return None
    sec = Section()
    ship = ids[0].ship
    pre = f"{index:02d}-compare-{slug(ship)[:20]}"
    labels = [_short(r, k) for k, r in enumerate(ids)]
    sec.add(f"## {index}. {ship}: comparison of {len(ids)} identifications", "",
            "Runs in the order given: " + "; ".join(f"{lab} = `{r.path}`" + (f" ({r.started})" if r.started else "")
                                                 for lab, r in zip(labels, ids)) + ".", "")
    tables = [identify_table(r) for r in ids]
    names = list(dict.fromkeys(n for t in tables for n in t))
    bounds = [set(at_bound_names(r.summary)) for r in ids]
    rows = [(n, *[_cell(r, t, n, b) for r, t, b in zip(ids, tables, bounds)]) for n in names]
    sec.add("### Identified coefficients (± 1 standard error)", "", md_table(("coefficient", *labels), rows), "")
    flags = compare_identify(ids)
    for fl in flags:
        fl["from_label"], fl["to_label"] = labels[fl["from_index"]], labels[fl["to_index"]]
    sec.flags = flags
    common = [n for n in names if sum(math.isfinite(t.get(n, (math.nan,))[0]) for t in tables) >= 2]
    if common:
        sec.figure(f"{pre}-coefficients.png",
                   F.coefficient_trend_figure(labels, {n: [t.get(n, (math.nan, math.nan))[0] for t in tables]
                                                       for n in common},
                                              {n: [t.get(n, (math.nan, math.nan))[1] for t in tables]
                                               for n in common}, flags=flags,
                                              title=f"{ship}: identified coefficients across runs (± 1 s.e.)"),
                   "Identified value of each coefficient fitted in two or more runs, with ± 1 standard "
                   f"error; dashed: a move beyond {SIGMA_LIMIT:g}·sqrt(σ₁² + σ₂²) between successive runs.")
    else:
        sec.add("No coefficient was identified in two or more of these runs: no trend to plot.", "")
    sec.figure(f"{pre}-rmsd.png",
               F.rmsd_trend_figure(labels, [r.summary.get("rmsd") or {} for r in ids],
                                   title=f"{ship}: fit quality (RMSD) across runs"),
               "Position and heading RMSD of the initial and the fitted model in each run.")
    _flag_block(sec, ids, labels, flags, len(names))
    return sec
