"""The ``simulate`` job as a library call: ship file in, run directory out."""

from __future__ import annotations

from pathlib import Path

from . import __version__
from .analysis.report_data import add_replay_record, add_simulate_record
from .analysis.measures import circle_phase_lag
from .analysis.summary import imo_verdicts, timeseries_frame
from .io.jsonfile import jsonable
from .errors import InputError
from .io.rundir import RunDir, check_out_dir
from .io.ship import load_ship
from .manoeuvres import Manoeuvre, run_manoeuvre
from .models import get_model
from .vocabulary import INITIAL_STATES


def environment_summary(environment) -> dict:
    """``summary.json['environment']``: the effects (``{}`` = calm) and one line of text."""
    if environment is None or not len(environment):
        return {"effects": {}, "text": "calm water, no current"}
    return {"effects": environment.to_dict(), "text": environment.describe()}


def simulation_summary(ship, run, ship_path=None, environment=None) -> dict:
    res = run.result
    fails = [{"member": i, "t_s": s.t, "reason": s.reason, "state": s.state}
             for i, s in res.failures()]
    imo = imo_verdicts(run, ship)
    summary = {
        "command": "simulate",
        "shipman_version": __version__,
        "ship": {"name": ship.name, "model": ship.model, "file": str(ship_path) if ship_path else None,
                 "Lpp_m": ship.L, "estimated_coefficients": list(ship.estimated)},
        "manoeuvre": run.manoeuvre.to_dict(),
        "approach": run.approach,
        "integrator": {"method": "rk4", "dt_s": res.dt},
        "status": "diverged" if fails else "ok",
        "failures": fails,
        "measures": run.measures,
        "imo": imo,
        "imo_note": ("MSC.137(76) criteria apply to full load, deep and calm water"
                     + ("" if run.manoeuvre.depth_m is None else
                        f"; this run is in {run.manoeuvre.depth_m:g} m of water, so the verdicts are indicative only")
                     + ("" if environment is None or not len(environment) else
                        "; this run has current, wind or waves, so the verdicts are indicative only")),
        "environment": environment_summary(environment),
        "notices": simulation_notices(run),
    }
    return jsonable(summary)


def simulation_notices(run) -> list[str]:
    """One-line notices about a simulation: a programme cut short by --duration."""
    m = run.manoeuvre
    if m.program is not None and m.duration_s < m.program.end_s - 1e-9:
        later = int((m.program.time > m.duration_s).sum())
        return [f"--duration {m.duration_s:g} s ends the run before the programme's last row "
                f"({m.program.end_s:g} s): {later} row(s) of {m.program.source} not run"]
    return []


def with_notices(markdown: str, summary: dict) -> str:
    """``markdown`` (a summary.md) with a ``## Notices`` section for ``summary['notices']``."""
    notes = summary.get("notices") or []
    if not notes:
        return markdown
    return "\n".join([markdown.rstrip("\n"), "", "## Notices", ""]
                     + [f"- {n[0].upper()}{n[1:]}." for n in notes] + [""])


#: the most rows an ``--as-trial`` log may have (a 17-digit CSV of about 200 MB)
MAX_TRIAL_ROWS = 1_000_000


def _check_sample_dt(sample_dt: float, duration_s: float) -> None:
    """Refuse a ``--sample-dt`` that leaves the exported log fewer than the two samples
    a trial needs, or more than :data:`MAX_TRIAL_ROWS` rows."""
    rows = int(duration_s / sample_dt + 1e-9) + 1
    if rows < 2:
        raise InputError(f"--sample-dt: {sample_dt:g} s is longer than the {duration_s:g}-s run: "
                         f"its log would have one row, and a trial needs at least two samples; "
                         f"give a shorter --sample-dt")
    if rows > MAX_TRIAL_ROWS:
        raise InputError(f"--sample-dt: {sample_dt:g} s makes {rows:,} rows over the "
                         f"{duration_s:g}-s run (at most {MAX_TRIAL_ROWS:,}); give a longer "
                         f"--sample-dt")


def simulate_to_run(ship_path, manoeuvre: Manoeuvre, out=None, argv=None, environment=None,
                    symmetric=False, as_trial=False, noise=None, seed=None, sample_dt=None):
    """Simulate a standard manoeuvre and write a run directory.

    Returns ``(summary, run_path)``.  Every input is validated before anything
    is written; the run directory appears only when complete.
    """
    ship = load_ship(ship_path)
    manoeuvre.validate(ship)
    if environment is not None:
        environment = environment.bind(ship)      # windage, waterline: validated here
    if out is not None:
        check_out_dir(out)
    run = run_manoeuvre(ship, manoeuvre, environment=environment, symmetric=symmetric,
                        record_half_steps=as_trial)
    if as_trial and sample_dt:
        _check_sample_dt(sample_dt, float(run.result.time[-1] - run.result.time[0]))
    summary = simulation_summary(ship, run, ship_path, environment=environment)
    add_simulate_record(summary, ship, run)
    model = get_model(ship.model)
    ts = timeseries_frame(run.result.member(0), dof=model.dof, environment=environment)
    from .report.summary_md import simulation_markdown
    inputs = [ship_path] + ([manoeuvre.program.source] if manoeuvre.program is not None else [])
    with RunDir(out, command="simulate", argv=argv, inputs=inputs,
                options=manoeuvre.to_dict()) as rd:
        rd.status = "complete" if summary["status"] == "ok" else summary["status"]
        summary["run_dir"] = str(rd.final_path)
        rd.write_csv("timeseries.csv", ts)
        if as_trial:
            from .synthetic import trial_frame
            frame = trial_frame(run.result.member(0), environment=environment, noise=noise,
                                seed=seed, sample_dt=sample_dt)
            rd.write_csv("trial.csv", frame, digits=17)   # full precision: exact replays
            summary["trial_export"] = {"file": "trial.csv", "noise": noise or {}, "seed": seed,
                                       "sample_dt_s": sample_dt}
        rd.write_json("summary.json", summary)
        rd.write_text("summary.md", with_notices(simulation_markdown(summary), summary))
    return summary, rd.final_path


def replay_notices(trial, environment) -> list[str]:
    """One-line notices about what a replay leaves out of the log: wind channels
    logged but not replayed (the suggestion: ``--wind logged``)."""
    from .environment.wind import wind_from_trial

    logged = wind_from_trial(trial)
    if logged is None:
        return []
    names = {e.name for e in (environment or ())}
    if names & {"wind_series", "relative_wind", "member_wind"}:
        return []
    cols = ("wind_speed_mps, wind_from_deg" if logged.name == "wind_series"
            else "wind_rel_speed_mps, wind_rel_deg")
    if names & {"wind"}:
        return [f"the log has wind channels ({cols}) but this replay uses the wind given by "
                f"--wind, not the logged one; replay with --wind logged to use the log's wind"]
    text = environment_summary(environment)["text"]
    return [f"the log has wind channels ({cols}) but this replay is in "
            + (text if not names else f"no wind ({text})")
            + ": the logged wind is not applied; replay with --wind logged to apply it"]


def replay_summary(ship, trial, rep, recognised, measured, simulated, ship_path=None,
                   environment=None) -> dict:
    fails = [{"member": i, "t_s": s.t, "reason": s.reason, "state": s.state}
             for i, s in rep.result.failures()]
    init = {k: v for k, v in rep.initial.items() if isinstance(v, (int, float, str))}
    return jsonable({
        "command": "simulate",
        "mode": "replay",
        "shipman_version": __version__,
        "ship": {"name": ship.name, "model": ship.model, "file": str(ship_path) if ship_path else None,
                 "Lpp_m": ship.L, "estimated_coefficients": list(ship.estimated)},
        "trial": {"file": trial.path, "name": trial.name, "samples": int(trial.time.size),
                  "duration_s": float(trial.time[-1] - trial.time[0]),
                  "sample_rate_hz": trial.meta.get("sample_rate_hz"),
                  "declared": trial.meta.get("declared", {}),
                  "ignored_columns": trial.meta.get("ignored_columns", []),
                  "warnings": trial.meta.get("warnings", [])},
        "manoeuvre": recognised,
        "initial_state": init,
        "integrator": {"method": "rk4", "dt_s": rep.result.dt},
        "status": "diverged" if fails else "ok",
        "failures": fails,
        "rmsd": rep.rmsd(0),
        "measures": {"measured": measured, "simulated": simulated},
        "environment": environment_summary(environment),
        "notices": replay_notices(trial, environment),
    })


def replay_phase_lag(rep, recognised: dict, member: int = 0) -> list[dict]:
    """The per-circle lag of a replayed turn (:func:`~shipman.analysis.measures.circle_phase_lag`
    over the samples the replay reached), from the execute ``recognised`` names; empty
    when the log is not a turning (or the replay hardly started)."""
    import numpy as np
    from .state import IPSI, IU
    S, tr = rep.states[member], rep.trial
    ok = np.isfinite(S[:, IU])
    if recognised.get("kind") != "turning" or ok.sum() <= 3:
        return []
    return circle_phase_lag(tr.time[ok], tr.psi[ok], S[ok, IPSI],
                            t_execute=recognised["t_execute_s"])


def replay_windows(ship, trial, length_s, environment=None, depth_m=None, initial="estimate",
                   every_s=None):
    """Replay each ``length_s`` window of ``trial`` (:meth:`Trial.windows`, one starting
    every ``every_s``, default back to back) from its own start: the state estimated
    over its first samples (``initial="log"``: its first sample as logged).  The
    prediction error over a horizon of ``length_s``, as ``identify --segment`` fits it.

    Returns ``(fit frame with a trial column, rmsd over all windows' samples, per-window
    rows {trial, start_s, rmsd}, failures)``.
    """
    import pandas as pd
    from .replay import replay, rms_of
    frames, rows, fails, errors = [], [], [], []
    for w in trial.windows(length_s, every_s=every_s):
        env = environment.for_trial(w).bind(ship) if environment is not None else None
        rep = replay(ship, w, environment=env, depth_m=depth_m,
                     initial="log" if initial == "log" else "estimate")
        fr = rep.frame(0)
        fr.insert(0, "trial", w.name)
        frames.append(fr)
        errors.append(rep.errors(0))
        rows.append({"trial": w.name, "start_s": float(w.time[0]), "rmsd": rms_of(errors[-1:])})
        fails += [{"trial": w.name, "member": i, "t_s": st.t, "reason": st.reason}
                  for i, st in rep.result.failures()]
    frame = pd.concat(frames, ignore_index=True)
    rmsd = rms_of(errors)          # over all windows' samples
    return frame, rmsd, rows, fails


def replay_to_run(ship_path, trial_path, columns=None, out=None, argv=None, environment=None,
                  depth_m=None, initial="fit", from_execute=False, segment_s=None):
    """Replay a trial log through the ship's model and write a run directory.

    Writes ``fit.csv`` (measured and simulated channels side by side),
    ``summary.json`` (with ``rmsd: {position_m, heading_deg, speed_mps}``, the
    recognised manoeuvre and its measures from the recording and from the
    replay, the initial state with its uncertainty) and ``summary.md``.
    ``initial``: ``fit`` (default) starts from the state fitted to the whole
    log (:func:`~shipman.analysis.least_squares.fitted_initial_state`);
    ``estimate`` from the state estimated over the log's first window; ``log``
    from the first sample as logged.  ``from_execute``: replay the log from a few
    seconds before its execute (:func:`~shipman.analysis.recognise.from_execute`),
    as ``identify --from-execute`` fits it.  ``segment_s``: replay each window of
    that length from its own start instead (:func:`replay_windows`); the summary's
    ``rmsd`` is then over all windows and ``segments`` lists each; None: the whole log
    (0 or a negative length raises InputError, a ValueError).
    """
    from .analysis.recognise import from_execute as trimmed, measured_measures, recognise
    from .io.trial import read_trial, segment_length
    from .replay import replay
    from .report.summary_md import replay_markdown

    segment_s = segment_length(segment_s)
    ship = load_ship(ship_path)
    trial = read_trial(trial_path, columns=columns)
    if from_execute:
        trial = trimmed(trial)
    if environment is not None:
        environment = environment.for_trial(trial).bind(ship)
    if out is not None:
        check_out_dir(out)
    if initial not in INITIAL_STATES:
        raise InputError(f"--initial: {initial!r} is not {', '.join(INITIAL_STATES[:-1])} or "
                         f"{INITIAL_STATES[-1]}")
    rec = recognise(trial)
    measured = measured_measures(trial, rec)
    if initial == "fit" and not segment_s:      # windows start from their own states
        from .analysis.least_squares import fitted_initial_state
        x0, record = fitted_initial_state(ship, trial, environment=environment, depth_m=depth_m)
        rep = replay(ship, trial, x0=x0, environment=environment, depth_m=depth_m)
        rep.initial = record
    else:
        rep = replay(ship, trial, environment=environment, depth_m=depth_m,
                     initial="estimate" if initial == "fit" else initial)
    from dataclasses import replace
    import numpy as np
    from .models import IPSI, IX, IY
    S = rep.states[0]
    ok = np.isfinite(S[:, 0])
    sim_trial = replace(trial, time=trial.time[ok], x=S[ok, IX], y=S[ok, IY], psi=S[ok, IPSI],
                        delta=trial.delta[ok], n=trial.n[ok],
                        channels={"u": S[ok, 0], "v": S[ok, 1], "r": S[ok, 2]})
    # windows do not run the whole manoeuvre: no simulated measures for them
    simulated = measured_measures(sim_trial, rec) if ok.sum() > 3 and not segment_s else {}
    summary = replay_summary(ship, trial, rep, rec, measured, simulated, ship_path,
                             environment=environment)
    summary["from_execute"] = bool(from_execute)
    summary["segments"] = None
    summary["phase_lag"] = replay_phase_lag(rep, rec) if not segment_s else []
    if not segment_s:
        frame = rep.frame(0)
    else:
        frame, rmsd, rows, fails = replay_windows(ship, trial, segment_s, environment=environment,
                                                  depth_m=depth_m, initial=initial)
        summary.update(jsonable({
            "rmsd": rmsd, "failures": fails, "status": "diverged" if fails else "ok",
            "initial_state": {"method": "each window from "
                              + ("its first sample as logged" if initial == "log" else
                                 "the state estimated over its first samples")},
            "segments": {"length_s": float(segment_s), "logs": 1, "windows": len(rows),
                         "window_of": {r["trial"]: trial.name for r in rows}, "each": rows}}))
    add_replay_record(summary, ship, trial)
    inputs = [ship_path, trial_path] + ([columns] if isinstance(columns, (str, Path)) else [])
    with RunDir(out, command="simulate", argv=argv, inputs=inputs,
                options={"trial": str(trial_path), "from_execute": bool(from_execute),
                         "segment_s": segment_s}) as rd:
        rd.status = "complete" if summary["status"] == "ok" else summary["status"]
        summary["run_dir"] = str(rd.final_path)
        rd.write_csv("fit.csv", frame)
        rd.write_json("summary.json", summary)
        rd.write_text("summary.md", with_notices(replay_markdown(summary), summary))
    return summary, rd.final_path
