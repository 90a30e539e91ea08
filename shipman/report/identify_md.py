"""Markdown and terminal renderings of sensitivity and identification summaries."""

from __future__ import annotations

import math

from .summary_md import AT_BOUND, AT_BOUND_NOTE, NOT_DETERMINED, at_bound_names, bound_value, fmt_at_bound, fmt_cell, \
    identify_warnings, \
    fmt_number as _g, md_table


def sensitivity_markdown(summary: dict, table) -> str:
    parts = [f"# Sensitivity of {summary['ship']['name']}", "",
             f"Trials: {', '.join(f'`{t}`' for t in summary['trials'])}. Normalised "
             f"{summary['measure']} (Tran et al. 2014, eqs. 14-15), threshold η = {summary['threshold']}.", "",
             f"**Selected** ({len(summary['selected'])}): {', '.join(summary['selected']) or '—'}", "",
             f"**Well-conditioned subset** (collinearity index ≤ 15): {', '.join(summary['suggested']) or '—'}", ""]
    if summary.get("confounded"):
        parts += ["**Indistinguishable from a higher-ranked coefficient in these trials**: "
                  + ", ".join(f"{a} (≈ {b})" for a, b in summary["confounded"].items()), ""]
    sel = summary["identifiability"].get("selected") or {}
    if sel:
        parts += [f"Selected set: condition number {_g(sel.get('condition_number'))}, collinearity "
                  f"index {_g(sel.get('collinearity_index'))}.", ""]
        if sel.get("strong_correlations"):
            parts += ["Predicted correlations beyond ±0.9:", "",
                      md_table(("a", "b", "correlation"),
                                [(p["a"], p["b"], f"{p['correlation']:+.3f}") for p in sel["strong_correlations"][:15]]), ""]
    if summary.get("warnings"):
        parts += ["## Warnings", ""] + [f"- {w}" for w in summary["warnings"]] + [""]
    t = table.sort_values("gradient_combined", ascending=False)
    parts += ["## Coefficients", "",
              md_table(("coefficient", "reference", "gradient", "output", "selected"),
                        [(r.coefficient, _g(r.reference), f"{r.gradient_combined:.3f}",
                          f"{r.output_combined:.3f}", "yes" if r.selected else "") for r in t.itertuples()]), ""]
    return "\n".join(parts)


def _determined(c: dict) -> bool:
    std = c.get("std")
    return isinstance(std, (int, float)) and math.isfinite(std)


def _iterations(f: dict) -> str:
    limit = f.get("max_iterations")
    return f"{f['iterations']} iterations" + (f" (limit {limit})" if limit else "")


def _run_cost(summary: dict, timing: dict | None = None) -> str:
    """The whole run's cost (every stage, not only the last fit): ``timing`` as the
    manifest records it, or the ``timing`` an in-memory summary carries."""
    t = timing or summary.get("timing")
    if not t:
        return ""
    sims = sum(st["simulations"] for st in t["stages"])
    members = sum(st["member_simulations"] for st in t["stages"])
    return (f"Whole run: {t['wall_s']:.1f} s ({t['cpu_s']:.1f} s CPU), {sims} batched "
            f"simulations of {members} ship simulations.")


def _added_text(d: dict, final: dict) -> str:
    """The coefficients the final fit holds beside the fitted set, and what they bought
    (the effects' sentences quote the fit before them)."""
    w = d.get("widened")
    if w:
        pos = (w.get("rmsd_coefficients_only") or {}).get("position_m")
        text = (f"The final fit also holds {', '.join(d['coefficients_added'])}, not in the "
                f"fitted set: {', '.join(w['fitted'])} alone left the position RMSD at "
                f"{fmt_cell(pos)} m with no effect standing out, the data asked for "
                f"{', '.join(w['coefficients'])} beside them, and the diagnosis ran again "
                f"with them")
        later = [n for n in d["coefficients_added"] if n not in w["coefficients"]]
        if later:
            text += f"; with the effects in the model they ask for {', '.join(later)} as well"
        return text
    text = (f"The final fit also holds {', '.join(d['coefficients_added'])}, not in the fitted "
            f"set: with the effects in the model the data still ask for them")
    b = d.get("rmsd_before_coefficients_added")
    if b:
        text += (f"; they take the position RMSD from {fmt_cell(b.get('position_m'))} to "
                 f"{fmt_cell(final.get('position_m'))} m and the heading RMSD from "
                 f"{fmt_cell(b.get('heading_deg'))} to {fmt_cell(final.get('heading_deg'))} deg")
    return text


def _rivals_text(d: dict) -> list[str]:
    """One sentence per round whose rivals were ranked beside the coefficients the data
    ask for (``--params auto``; docs/diagnosis.md, "Rivals beside the coefficients"):
    where the race left each and where those fits took it."""
    rounds: dict = {}
    for c in d.get("candidates") or []:
        if c.get("beside_coefficients"):
            rounds.setdefault(c["round"], []).append((c["name"], c["beside_coefficients"]))
    out = []
    for rnd, rows in rounds.items():
        race = ", ".join(f"{n} at {_g(b['race_chi2'])}"
                         for n, b in sorted(rows, key=lambda r: r[1]["race_chi2"]))
        beside = ", ".join(
            f"{n} {_g(b['chi2'])}" + (f" (with {', '.join(b['coefficients'])})"
                                      if b["coefficients"] else "")
            for n, b in sorted(rows, key=lambda r: r[1]["chi2"]))
        out.append(f"Round {rnd} was close: the race left {race} (χ²); beside the coefficients "
                   f"the data ask for, {beside}, and the round ranked them so")
    return out


def identify_markdown(summary: dict, timing: dict | None = None) -> str:
    f = summary["fit"]
    ri, rf = summary["rmsd"]["initial"], summary["rmsd"]["final"]
    parts = [f"# Identification of {summary['ship']['name']}", "",
             f"Method `{f['method']}` (loss `{f['loss']}`, objective `{f['objective']}`): "
             f"{_iterations(f)}; {f['message']}. {_run_cost(summary, timing)}", ""]
    if summary.get("environment_given"):
        parts += [_given_text(summary) + ".", ""]
    parts += ["## Agreement (all trials)", "",
             md_table(("", "position RMSD [m]", "heading RMSD [deg]", "speed RMSD [m/s]"),
                       [("initial", fmt_cell(ri.get("position_m")), fmt_cell(ri.get("heading_deg")), fmt_cell(ri.get("speed_mps"), 3)),
                        ("final", fmt_cell(rf.get("position_m")), fmt_cell(rf.get("heading_deg")), fmt_cell(rf.get("speed_mps"), 3))]), ""]
    rc = summary["rmsd"].get("coefficients_only")
    if rc and summary.get("diagnosis") and summary["diagnosis"]["verdict"] != "none":
        parts[-2] = md_table(("", "position RMSD [m]", "heading RMSD [deg]", "speed RMSD [m/s]"),
                              [("initial", fmt_cell(ri.get("position_m")), fmt_cell(ri.get("heading_deg")), fmt_cell(ri.get("speed_mps"), 3)),
                               ("coefficients only", fmt_cell(rc.get("position_m")), fmt_cell(rc.get("heading_deg")), fmt_cell(rc.get("speed_mps"), 3)),
                               ("final", fmt_cell(rf.get("position_m")), fmt_cell(rf.get("heading_deg")), fmt_cell(rf.get("speed_mps"), 3))])
    if summary.get("status") == "diverged":
        parts += [f"**{diverged_line(summary)}.**", ""]
    d = summary.get("diagnosis")
    if d is not None and d.get("verdict") is None:
        parts += ["## Diagnosis", "", f"**No verdict**: the diagnosis was {d.get('not_made')}.", ""]
    elif d is not None:
        parts += ["## Diagnosis", "", f"**Verdict: {d['verdict']}.**", ""]
        for e in d["effects"]:
            ps = ", ".join(f"{k} = {_g(v)} ± {_g(e['std'].get(k), 2)}" for k, v in e["parameters"].items())
            parts += [e["evidence"], "", f"Estimate: {ps}.", ""]
            wide = e.get("std_with_unfitted") or {}
            if wide and wide != e["std"]:
                ws = ", ".join(f"{k} ± {_g(wide.get(k), 2)}" for k in e["parameters"] if k in wide)
                parts += [f"Had every coefficient of the model been fitted with its prior (the "
                          f"others were held at the ship file's values): {ws}.", ""]
        for t in _rivals_text(d):
            parts += [t + " (`beside_coefficients` in the candidates; docs/diagnosis.md).", ""]
        if d.get("coefficients_added"):
            parts += [_added_text(d, summary["rmsd"]["final"])
                      + " (rows `coefficients` below; docs/diagnosis.md).", ""]
        if d["verdict"] == "none":
            parts += [d.get("unexplained") or "The fitted coefficients explain the recordings to the "
                      "noise level: no effect from the catalogue improves the fit enough to be claimed.", ""]
        elif d.get("unexplained"):      # what the chosen effects leave, whatever the verdict
            parts += [("" if d.get("complete") else "**Not a full explanation.** ")
                      + d["unexplained"], ""]
        if d.get("candidates"):
            rows = []
            for c in d["candidates"]:
                ra = c.get("rmsd_after") or {}
                name = c["name"]
                if c.get("instead_of"):
                    name = f"{name} instead of {c['instead_of']}"
                elif c.get("coefficients_instead"):
                    name = f"{', '.join(c['coefficients_instead'])} instead of {name}"
                elif c.get("coefficients_beside"):
                    name = f"{name} kept beside {', '.join(c['coefficients_beside'])}"
                rows.append((c["round"], name, _g(c.get("predicted_chi2_drop")), _g(c.get("delta_bic")),
                             fmt_cell(ra.get("position_m")), fmt_cell(ra.get("heading_deg"))))
            parts += ["Candidates (score test, then full fits of the plausible ones), by round:", "",
                      md_table(("round", "effect", "predicted χ² drop", "ΔBIC", "position RMSD [m]",
                                "heading RMSD [deg]"), rows), ""]
        if d.get("mismatch"):
            parts += ["Where simulation and recording disagreed (coefficients only):", "",
                      md_table(("trial", "channel", "from [s]", "to [s]", "signature"),
                                [(w["trial"], w["channel"], f"{w['start_s']:.0f}", f"{w['end_s']:.0f}", w["signature"])
                                 for w in d["mismatch"][:20]]), ""]
    rows = []
    for t in summary["trials"]:
        a, b = t["rmsd_initial"], t["rmsd_final"]
        rows.append((t["name"], fmt_cell(a.get("position_m")), fmt_cell(b.get("position_m")),
                     fmt_cell(a.get("heading_deg")), fmt_cell(b.get("heading_deg"))))
    parts += ["## Per trial", "", md_table(("trial", "position initial", "position final",
                                             "heading initial", "heading final"), rows), ""]
    bound = set(at_bound_names(summary))
    rows = []
    for n, c in f["coefficients"].items():
        if n in bound:      # held at its bound: not identified, no standard error
            rows.append((n, _g(c["initial"]), fmt_at_bound(c), "—", "—"))
            continue
        if not _determined(c):
            rows.append((n, _g(c["initial"]), _g(c["identified"]), NOT_DETERMINED, "—"))
            continue
        rows.append((n, _g(c["initial"]), _g(c["identified"]), _g(c["std"], 2),
                     _g(100 * c["std"] / abs(c["identified"]), 2) if c["identified"] else "—"))
    parts += ["## Coefficients (± 1 standard error)", "",
              md_table(("coefficient", "initial", "identified", "std", "std [%]"), rows), ""]
    if bound:
        parts += [AT_BOUND_NOTE, ""]
    if summary.get("per_trial_fits"):
        names = [n for n in f["coefficients"] if n in summary["per_trial_fits"][0]["coefficients"]]
        header = ("coefficient", "joint") + tuple(p["trial"] for p in summary["per_trial_fits"])
        rows = [(n, fmt_at_bound(f["coefficients"][n]) if n in bound else _g(f["coefficients"][n]["identified"]))
                + tuple(_g(p["coefficients"][n]) for p in summary["per_trial_fits"]) for n in names]
        parts += ["## Joint fit vs fits to each trial alone", "", md_table(header, rows), ""]
    warns = identify_warnings(summary)
    if warns:
        parts += ["## Warnings", ""] + [f"- {w}" for w in warns] + [""]
    return "\n".join(parts)


def diverged_line(summary: dict) -> str:
    """The one line of a fit whose replay diverged at its end point (status ``diverged``,
    docs/outputs.md): the fit's message, which names the trials."""
    return (f"fit failed, {summary['fit']['message']}; no ship.identified.yaml written "
            f"(its coefficients are no ship to use)")


def _given_text(summary: dict) -> str:
    """What the model had from the start (``identify --wind``)."""
    return "In the model from the start (not searched for): " + "; ".join(summary["environment_given"])


def _trials_text(summary: dict) -> str:
    """'2 trial(s)', or for a segmented run '1 log(s) in 13 windows of 30 s'."""
    seg = summary.get("segments")
    if seg:
        return f"{seg['logs']} log(s) in {seg['windows']} windows of {seg['length_s']:g} s"
    return f"{len(summary['trials'])} trial(s)"


def identify_terminal(summary: dict, timing: dict | None = None) -> str:
    f = summary["fit"]
    ri, rf = summary["rmsd"]["initial"], summary["rmsd"]["final"]
    lines = [f"{summary['ship']['name']}: identified {len(f['coefficients'])} coefficients from "
             f"{_trials_text(summary)} — {f['method']}, {_iterations(f)}",
             f"  {_run_cost(summary, timing)}",
             *([f"  {_given_text(summary)}"] if summary.get("environment_given") else []),
             f"  position RMSD  {fmt_cell(ri.get('position_m')):>9} -> {fmt_cell(rf.get('position_m')):>9} m",
             f"  heading RMSD   {fmt_cell(ri.get('heading_deg')):>9} -> {fmt_cell(rf.get('heading_deg')):>9} deg"]
    w = max(len(n) for n in f["coefficients"]) if f["coefficients"] else 5
    bound = set(at_bound_names(summary))
    for n, c in f["coefficients"].items():
        if n in bound:      # held at its bound: not identified, no standard error
            lines.append(f"  {n:<{w}} {c['initial']:>11.5g} -> {bound_value(c) + 0.0:>11.5g} ({AT_BOUND})")
            continue
        err = f"± {c['std']:.2g}" if _determined(c) else f"({NOT_DETERMINED})"
        lines.append(f"  {n:<{w}} {c['initial']:>11.5g} -> {c['identified']:>11.5g} {err}")
    if summary.get("status") == "diverged":
        lines.append(f"  {diverged_line(summary)}")
    d = summary.get("diagnosis")
    if d is not None and d.get("verdict") is None:
        lines.append(f"  diagnosis: {d.get('not_made')}")
    elif d is not None:
        lines.append(f"  diagnosis: {d['verdict']}")
        for e in d["effects"]:
            lines.append(f"    {e['evidence']}")
        lines += [f"    {t}." for t in _rivals_text(d)]
        if d.get("coefficients_added"):
            lines.append(f"    {_added_text(d, rf)}.")
        if d["verdict"] != "none" and d.get("unexplained"):
            lines.append("    " + ("" if d.get("complete") else "Not a full explanation. ")
                         + d["unexplained"])
    for wmsg in identify_warnings(summary):
        lines.append(f"  warning: {wmsg}")
    return "\n".join(lines)


def sensitivity_terminal(summary: dict) -> str:
    return (f"{summary['ship']['name']}: {len(summary['selected'])} sensitive coefficients "
            f"(η = {summary['threshold']}): {', '.join(summary['selected'])}\n"
            f"  well-conditioned subset: {', '.join(summary['suggested'])}"
            + "".join(f"\n  warning: {w}" for w in summary.get("warnings") or []))
