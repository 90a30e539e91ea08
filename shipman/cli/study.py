"""``--config study.yaml`` (and ``--workers``, ``--scheduler``, ``--since``) for
``identify``, ``sensitivity`` and ``simulate``: the adapter from a command's flags to
:mod:`shipman.study`.

With ``--config`` the command runs the study instead of one job; options given on
the command line (``--params``, ``--method``, ``--dt``, ...) override the study's
options for every job.  ``shipman identify SHIP TRIALS... --since PREVIOUS`` is a
one-ship study.
"""

from __future__ import annotations

import inspect
import sys
from pathlib import Path
from typing import Annotated, Optional

import typer

from ..errors import InputError, ShipmanError

_STUDY_FLAGS = {
    "config": (Path, "--config", "Study YAML: ships × trials × options, run as one study "
               "(SHIP/TRIALS then not given)."),
    "workers": (int, "--workers", "Study: local worker processes (default: the core count)."),
    "scheduler": (str, "--scheduler", "Study: run the jobs on a dask.distributed scheduler, "
                  "tcp://HOST:PORT (needs the optional 'dask' extra of shipman)."),
    "since": (Path, "--since", "Re-fit: only trials new since this study run directory (or its "
              "state.json, or an identify run), from its coefficients; exit 1 if the fit got "
              "worse or a coefficient moved."),
}


def study_parameters(*names: str) -> list[inspect.Parameter]:
    """The study flags (``config``, ``workers``, ``scheduler``, ``since``) as keyword
    parameters of a command (:func:`shipman.cli.options.with_options`)."""
    out = []
    for name in names:
        t, flag, text = _STUDY_FLAGS[name]
        out.append(inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY, default=None,
                                     annotation=Annotated[Optional[t], typer.Option(flag, help=text)]))
    return out


#: flags of the commands that are not options of a study's jobs
NOT_WITH_STUDY = {"simulate": ("trial",), "identify": (), "sensitivity": ()}


def wants_study(options: dict) -> bool:
    """Does the command line ask for a study (a study flag given)?"""
    return any(options.get(k) is not None for k in _STUDY_FLAGS)


def require(ctx, **values) -> None:
    """Without --config the positional arguments are required, as before (exit 2)."""
    if ctx is None:                     # called as a function: the caller passed them
        return
    for name, value in values.items():
        if value is None or (isinstance(value, (list, tuple)) and not value):
            shown = next((p.metavar for p in ctx.command.params if p.name == name and p.metavar),
                         name)
            ctx.fail(f"Missing argument '{shown}'.")


def _given(ctx, name: str) -> bool:
    """Was the flag given on the command line (not just its default)?"""
    src = ctx.get_parameter_source(name)
    return getattr(src, "name", None) == "COMMANDLINE"


def run_from_cli(ctx, command: str) -> None:
    """Run the current command's study (reads the flags from the command's context)."""
    from . import fail, print_result
    p = ctx.params
    try:
        summary, path, code = _run(command, ctx, p)
    except ShipmanError as err:
        fail(err)
    from ..study.runner import study_markdown
    print_result(summary, lambda: study_markdown(summary).rstrip("\n"), path, p.get("as_json"))
    raise typer.Exit(code)


def _run(command: str, ctx, p: dict):
    from ..study.config import load_study, study_from_dict
    from ..study.runner import run_study
    config, since = p.get("config"), p.get("since")
    workers, scheduler = p.get("workers"), p.get("scheduler")
    positional = [n for n in ("ship", "trials") if n in p and p[n] not in (None, [], ())]
    if p.get("out") is not None:        # (an existing complete study there is resumed)
        from ..io.rundir import check_out_place
        check_out_place(p["out"])
    if since is not None and command != "identify":
        raise InputError("--since: scheduled re-fits apply to identify")
    from ..study.config import OPTIONS
    spec = _job_options(command)
    for name in NOT_WITH_STUDY[command] + tuple(n for n in spec if n not in OPTIONS[command]):
        if name in p and _given(ctx, name):
            flag = spec[name].primary if name in spec else f"--{name.replace('_', '-')}"
            raise InputError(f"{flag}: not used with --config/--workers/--scheduler "
                             f"(give it to a single {command} run, or put it in the study file)")
    overrides = {name: p[name] for name in OPTIONS[command] if name in p and _given(ctx, name)}
    if config is not None:
        if positional:
            raise InputError(f"give either {'SHIP' if command == 'simulate' else 'SHIP TRIALS...'} "
                             f"or --config {config}, not both")
        study = load_study(config, command=command, overrides=overrides)
        if p.get("columns") is not None:
            study = _with_columns(study, p["columns"])
    else:
        if since is None:
            raise InputError("--workers/--scheduler run studies: give --config study.yaml "
                             "(or --since PREVIOUS for a re-fit)")
        require(ctx, ship=p.get("ship"), trials=p.get("trials"))
        data = {"ships": [str(p["ship"])], "trials": [str(t) for t in p["trials"]],
                "group": "joint"}
        if p.get("columns") is not None:
            data["columns"] = str(p["columns"])
        study = study_from_dict(data, base=".", source=None, command=command,
                                name=Path(p["ship"]).stem, overrides=overrides)
    progress = None if p.get("quiet") else _progress
    return run_study(study, out=p.get("out"), workers=workers, scheduler=scheduler,
                     since=since, argv=["shipman"] + sys.argv[1:], progress=progress)


def _job_options(command: str) -> dict:
    """``{option name: Spec}`` of every job option the command's flags set."""
    from ..jobs import COMMAND_OPTIONS
    return {f.name: s for cls in COMMAND_OPTIONS[command] for f, s in cls.specs()}


def _with_columns(study, columns):
    """--columns with --config: that column map for every job's trials."""
    import os
    from dataclasses import replace
    if not Path(columns).is_file():
        raise InputError(f"--columns {columns}: not found")
    absp = os.path.normpath(os.path.abspath(columns))
    study.jobs = [replace(j, columns=absp) if j.trials else j for j in study.jobs]
    study.config = {**study.config, "columns_override": absp}
    return study


def _progress(done: int, total: int, job_id: Optional[str], rec: dict) -> None:
    if job_id is None:
        typer.echo(f"  resumed: {rec.get('reused')} of {total} jobs already finished", err=True)
        return
    st = rec.get("status")
    what = "done" if st == "done" else f"FAILED: {rec.get('reason')}"
    wall = rec.get("wall_s")
    typer.echo(f"  [{done}/{total}] {job_id} {what}"
               + (f" ({wall:.1f} s)" if isinstance(wall, (int, float)) else ""), err=True)
