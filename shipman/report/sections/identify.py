"""The section of an identify run: agreement, diagnosis, figures, coefficients, convergence."""

from __future__ import annotations

from .. import figures as F
from ..load import Run, fit_frames, window_logs
from ..summary_md import AT_BOUND_NOTE, NOT_DETERMINED, at_bound_names, fmt_at_bound, identify_warnings, md_table
from .common import Section, f, fit_figures, g, run_header
from .diagnosis import diagnosis_block, mismatch_spans
from .sensitivity import sensitivity_block

STAGE_NAMES = {"initial": "initial", "coefficients_only": "coefficients only", "final": "final"}


def _fit_line(fit: dict) -> str:
    return (f"Method `{fit.get('method')}` (loss `{fit.get('loss')}`, objective `{fit.get('objective')}`): "
            f"{fit.get('iterations')} iterations, {fit.get('evaluations')} batched simulations, "
            f"{f(fit.get('wall_s'), 1)} s; {'converged' if fit.get('success') else '**not converged**'}: "
            f"{fit.get('message', '')}")


def _agreement(sec: Section, s: dict) -> None:
    rm = s.get("rmsd") or {}
    tags = [t for t in STAGE_NAMES if rm.get(t)]
    if tags:
        sec.add("### Agreement (all trials)", "",
                md_table(("model", "position RMSD [m]", "heading RMSD [deg]", "speed RMSD [m/s]"),
                         [(F.STYLE[t]["label"], f(rm[t].get("position_m")), f(rm[t].get("heading_deg")),
                           f(rm[t].get("speed_mps"), 3)) for t in tags]), "")
    trials = [t for t in s.get("trials") or [] if isinstance(t, dict)]
    if not trials:
        return
    stages = [st for st in STAGE_NAMES if any(t.get(f"rmsd_{st}") for t in trials)]
    rows = [(t.get("name"), (t.get("manoeuvre") or {}).get("kind", "—"),
             *[f((t.get(f"rmsd_{st}") or {}).get("position_m")) for st in stages],
             *[f((t.get(f"rmsd_{st}") or {}).get("heading_deg")) for st in stages]) for t in trials]
    sec.add("### Per trial", "",
            md_table(("trial", "recognised as", *[f"position {STAGE_NAMES[st]} [m]" for st in stages],
                      *[f"heading {STAGE_NAMES[st]} [deg]" for st in stages]), rows), "")


def _coefficients(sec: Section, s: dict) -> None:
    """The coefficient table of ``s['fit']``; one the fit held at its bound is shown
    as ``0 (at bound)``, without a standard error."""
    fit = s.get("fit") or {}
    bound = set(at_bound_names(s))
    rows = []
    for n, c in (fit.get("coefficients") or {}).items():
        ini, idv, sd = c.get("initial"), c.get("identified"), c.get("std")
        if n in bound:
            rows.append((n, g(ini), fmt_at_bound(c), "—", "—"))
            continue
        if sd is None:      # the trials do not determine it (infinite standard error)
            rows.append((n, g(ini), f"{g(idv)} ({NOT_DETERMINED})", "—", "—"))
            continue
        rel = (100 * sd / abs(idv)) if (sd is not None and idv) else None
        shift = ((idv - ini) / sd) if (sd and ini is not None and idv is not None) else None
        rows.append((n, g(ini), f"{g(idv)} ± {g(sd, 2)}", g(rel, 2), "—" if shift is None else f"{shift:+.1f}"))
    if rows:
        sec.add("### Coefficients (± 1 standard error)", "",
                md_table(("coefficient", "initial", "identified ± s.e.", "s.e. [%]", "change / s.e."), rows), "")
        if bound:
            sec.add(AT_BOUND_NOTE, "")


def convergence_stages(s: dict) -> list[dict]:
    """The fit stages the console printed, in order: the coefficients-only fit
    (when a diagnosed effect was then fitted) and the final fit."""
    fit, first = s.get("fit") or {}, s.get("coefficients_only_fit")
    verdict = (s.get("diagnosis") or {}).get("verdict")
    out = []
    if first and first.get("history"):
        out.append({"label": "coefficients only", "history": first["history"],
                    "max_iterations": first.get("max_iterations")})
    if fit.get("history"):
        label = (f"final fit with the {verdict} (console: candidate fits {verdict})"
                 if first and verdict not in (None, "none") else "fit")
        out.append({"label": label, "history": fit["history"], "max_iterations": fit.get("max_iterations")})
    return out


def _figures_after(sec: Section, run: Run, pre: str, fit: dict) -> None:
    s = run.summary
    if "sensitivity" in run.tables:
        sec.add("### Sensitivity", "")
        sensitivity_block(sec, run, pre, (run.manifest.get("options") or {}).get("threshold", 0.1), "gradient")
        if (s.get("sensitivity") or {}).get("auto"):
            sec.add(f"Fitted (from the sensitivity step): {', '.join(s['sensitivity']['auto'])}.", "")
    _coefficients(sec, s)
    corr = fit.get("correlation") or {}
    if corr.get("names") and len(corr["names"]) >= 2:
        sec.figure(f"{pre}-correlation.png",
                   F.correlation_figure(corr["names"], corr["matrix"],
                                        title=f"{run.ship}: correlation of the identified coefficients"),
                   "Correlation matrix of the identified coefficients; |ρ| near 1 means the trials "
                   "cannot separate the two.")
    stages = convergence_stages(s)
    if stages:
        sec.figure(f"{pre}-convergence.png",
                   F.convergence_figure(stages, objective=fit.get("objective", "weighted"),
                                        title=f"{run.ship}: convergence of the fit"),
                   "Objective (half the sum of squared weighted residuals) at each iteration, numbered "
                   "as the console prints them (`iteration i/limit`; 0 is the start)"
                   + ("; the final fit starts from the coefficients-only fit's state and the effect."
                      if len(stages) > 1 else "."))


def identify_section(run: Run, index: int) -> Section:
    s = run.summary
    sec = Section()
    pre = f"{index:02d}-identify"
    fit = s.get("fit") or {}
    nt = len(s.get("trials") or [])
    sec.add(*run_header(run, index, f"{run.ship}: identification from {nt} trial{'s' if nt != 1 else ''}"))
    if fit:
        sec.add(_fit_line(fit), "")
    _agreement(sec, s)
    diag = s.get("diagnosis")
    spans = mismatch_spans(diag, window_logs(run))
    if diag:
        diagnosis_block(sec, run, pre, diag, fit_frames(run), spans)
    sec.add("### Measured vs simulated", "")
    fit_figures(sec, run, pre, spans=spans,
                words={"measured": "measured", "section": "Residuals",
                       "which": "measured track, heading and speed against the model before and after "
                                "the fit"})
    _figures_after(sec, run, pre, fit)
    warns = identify_warnings(s)
    if warns:
        sec.add("### Warnings", "", *[f"- {w}" for w in warns], "")
    return sec
