"""The diagnosis part of an identify section (see :mod:`shipman.analysis.diagnosis`):
verdict, effects before/after, mismatch windows, candidates and the figure that
shows the evidence (for a current: the drift of the turn centres)."""

from __future__ import annotations

import numpy as np

from ...analysis.current_estimate import current_velocity, drift_removed
from ...analysis.report_data import turn_record
from .. import figures as F
from ..load import Run, fit_variants, trial_records
from ..series import residual_rms_series
from ..summary_md import label_unit, md_table
from .common import Section, f, g, slug, trial_events


def mismatch_spans(diag, windows=None) -> dict:
    """Per trial the ``(start_s, end_s, channel)`` windows where the residual left the
    noise; ``windows``: ``{window: log}`` of a segmented run, whose windows are
    shaded on their log's figures (the times are log times)."""
    windows = windows or {}
    out: dict = {}
    for mm in (diag or {}).get("mismatch") or []:
        try:
            a, b = float(mm["start_s"]), float(mm["end_s"])
        except (KeyError, TypeError, ValueError):
            continue
        name = str(mm.get("trial"))
        out.setdefault(windows.get(name, name), []).append((a, b, str(mm.get("channel", "all"))))
    return out


def _params_text(eff: dict) -> str:
    p, sd = eff.get("parameters") or {}, eff.get("std") or {}
    bits = []
    for k, v in p.items():
        name, unit = label_unit(k)
        e = sd.get(k)
        val = f"{g(v)}" + (f" ± {g(e, 2)}" if e is not None else "")
        bits.append(f"{name} {val}{(' ' + unit) if unit else ''}")
    return ", ".join(bits) or "—"


def _rmsd_pair(eff: dict, key: str, nd=2) -> str:
    a = (eff.get("rmsd_before") or {}).get(key)
    b = (eff.get("rmsd_after") or {}).get(key)
    if a is None and b is None:
        return "—"
    return f"{f(a, nd)} → {f(b, nd)}"


def _bold_if(name, verdict) -> str:
    return f"**{name}**" if name == verdict else str(name)


def _tables(sec: Section, diag: dict, verdict: str) -> None:
    effects = diag.get("effects") or []
    for eff in effects:
        sec.add(f"- **{eff.get('name')}** ({_params_text(eff)}): {eff.get('evidence') or 'no evidence text'}")
    if effects:
        sec.add("", "Before / after modelling each effect (RMSD over all trials):", "",
                md_table(("effect", "estimate ± s.e.", "position RMSD [m]", "heading RMSD [deg]",
                          "speed RMSD [m/s]"),
                         [(_bold_if(e.get("name"), verdict), _params_text(e), _rmsd_pair(e, "position_m"),
                           _rmsd_pair(e, "heading_deg"), _rmsd_pair(e, "speed_mps", 3)) for e in effects]), "")
    mism = diag.get("mismatch") or []
    if mism:
        sec.add("Where the residual leaves the noise band:", "",
                md_table(("trial", "channel", "from [s]", "to [s]", "signature"),
                         [(m.get("trial"), m.get("channel"), f(m.get("start_s"), 0), f(m.get("end_s"), 0),
                           m.get("signature", "")) for m in mism]), "")
    cands = diag.get("candidates") or []
    if cands:
        rows = [(_bold_if(c.get("name"), verdict), g(c.get("parameters")), "yes" if c.get("fitted") else "no",
                 g(c.get("predicted_chi2_drop"), 3), g(c.get("delta_bic"), 3),
                 f((c.get("rmsd_after") or {}).get("position_m")),
                 f((c.get("rmsd_after") or {}).get("heading_deg"))) for c in cands]
        sec.add("Candidate effects considered (ΔBIC > 0 favours the effect; only plausible ones are fitted):", "",
                md_table(("effect", "parameters", "fitted", "predicted χ² drop", "ΔBIC",
                          "position RMSD after [m]", "heading RMSD after [deg]"), rows), "")


def _turn_of(run: Run, name: str, frame, current: dict) -> tuple[dict | None, bool]:
    """The trial's recorded turn centres, or (older runs) the same computed from
    fit.csv; the flag says whether they were recorded."""
    rec = trial_records(run).get(name, {})
    if "turn" in rec or "manoeuvre" in rec:
        return rec.get("turn"), True
    return turn_record(frame["time_s"], frame["x_m"], frame["y_m"], np.radians(frame["heading_deg"]),
                       current=current), False


def _current_figures(sec: Section, run: Run, pre: str, frames: dict, cur: dict) -> bool:
    """The drift of the turn centres with the estimated current, per turning trial."""
    p, sd = cur.get("parameters") or {}, cur.get("std") or {}
    if p.get("speed_mps") is None or p.get("set_deg") is None:
        return False
    current = {"speed_mps": p["speed_mps"], "set_deg": p["set_deg"],
               "speed_std": sd.get("speed_mps"), "set_std": sd.get("set_deg")}
    vx, vy = current_velocity(current["speed_mps"], current["set_deg"])
    shown = False
    for name, fr in frames.items():
        turn, recorded = _turn_of(run, name, fr, {"speed_mps": p["speed_mps"], "set_deg": p["set_deg"]})
        if not turn:
            continue
        cen = turn["centres"]
        predicted = [{"t_s": c["t_s"], "x_m": cen[0]["x_m"] + vx * (c["t_s"] - cen[0]["t_s"]),
                      "y_m": cen[0]["y_m"] + vy * (c["t_s"] - cen[0]["t_s"])} for c in cen]
        water = drift_removed(fr["time_s"], fr["x_m"], fr["y_m"], current["speed_mps"], current["set_deg"])
        msc = turn.get("msc_estimate") or {}
        sec.figure(f"{pre}-{slug(name)}-current.png",
                   F.current_drift_figure(fr["time_s"], fr["x_m"], fr["y_m"], centres=cen, current=current,
                                          predicted=predicted, water_track=water,
                                          water_centres=turn.get("through_water_centres") or [], trial=name,
                                          note="" if recorded else "; computed by the report from fit.csv",
                                          title=f"{run.ship} — {name}: turning-circle centres drift "
                                                "with the current"),
                   f"`{name}`: the centre of each full turn of the measured track drifts; the arrow is "
                   "the displacement the estimated current causes over the same time, and with that "
                   "drift taken out the track closes into one circle."
                   + ("" if recorded else " (This run predates recorded turn centres: the report "
                      "computed them from fit.csv with the job's own analysis code.)"))
        if msc.get("speed_mps") is not None:
            sec.add(f"`{name}`: the turn alone (MSC/Circ.1053 §3.4.2.5, positions 360° of heading "
                    f"apart, {msc.get('n_pairs')} pairs) gives {f(msc['speed_mps'])} ± "
                    f"{f(msc.get('uncertainty_speed_mps'))} m/s towards {f(msc.get('set_deg'), 0)}° ± "
                    f"{g(msc.get('uncertainty_set_deg'), 2)}°.", "")
        shown = True
    return shown


def diagnosis_block(sec: Section, run: Run, pre: str, diag: dict, frames: dict, spans: dict) -> None:
    sec.add("### Diagnosis", "")
    if diag.get("not_made"):        # no verdict on a fit whose replay diverged
        sec.add(f"**No verdict**: the diagnosis was {diag['not_made']}.", "")
        return
    verdict = diag.get("verdict") or "none"
    effects = diag.get("effects") or []
    if verdict == "none":
        sec.add("**Verdict: none.** The identified coefficients alone explain the trials; "
                "no missing physics is claimed.", "")
    else:
        sec.add(f"**Verdict: {verdict}.**", "")
    _tables(sec, diag, verdict)
    cur = next((e for e in effects if e.get("name") == "current"), None)
    shown = verdict == "current" and cur is not None and _current_figures(sec, run, pre, frames, cur)
    if shown or not (diag.get("mismatch") or effects):
        return
    vs = fit_variants(next(iter(frames.values())).columns)
    tags = [v for v in vs if v in ("coefficients_only", "final")] if "coefficients_only" in vs else None
    records = trial_records(run)
    sec.figure(f"{pre}-diagnosis.png",
               F.residual_time_figure(residual_rms_series(frames, tags), spans=spans,
                                      sigma={n: r.get("noise_sigma") or {} for n, r in records.items()},
                                      events={n: trial_events(records.get(n, {})) for n in frames},
                                      title=f"{run.ship}: diagnosis ({verdict}): residuals with the "
                                            "mismatch windows"),
               "Residuals against time before and after modelling the effect; shaded: where the "
               "residual left the noise band.")
