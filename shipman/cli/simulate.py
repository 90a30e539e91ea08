"""``shipman simulate``: standard manoeuvres (and, with --trial, replay of a log)."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Optional

import typer

from ..errors import EXIT_CHECK_FAILED, InputError, ShipmanError
from ..jobs import replay, simulate as job
from ..jobs import COMMAND_OPTIONS
from . import Command, app, fail, print_result
from .options import JsonOpt, OutOpt, options_of, ship_argument, with_options
from .study import require, run_from_cli, study_parameters, wants_study


@app.command(cls=Command)
@with_options(*COMMAND_OPTIONS["simulate"], extra=study_parameters("config", "workers", "scheduler"))
def simulate(
    ship: Optional[Path] = ship_argument(),
    trial: Optional[Path] = typer.Option(None, "--trial", help="Replay this trial log (CSV) instead of a standard manoeuvre."),
    columns: Optional[Path] = typer.Option(None, "--columns", help="Column map YAML for the trial log."),
    out: Optional[Path] = OutOpt,
    as_json: bool = JsonOpt,
    ctx: typer.Context = None,
    **options,
):
    """Simulate a standard manoeuvre (or a rudder/rpm programme) and write a run directory."""
    if wants_study(options):
        return run_from_cli(ctx, "simulate")
    require(ctx, ship=ship)
    from ..report.summary_md import replay_terminal, terminal_table

    argv = ["shipman"] + sys.argv[1:]
    sim = options_of(job.SimulateOptions, options)
    try:
        if trial is not None:
            replay.refuse_simulate_only(sim)
            summary, path = replay.run(ship, trial, options_of(replay.ReplayOptions, options),
                                       columns=columns, out=out, argv=argv)
        else:
            rep = options_of(replay.ReplayOptions, options)
            only = ([] if columns is None else ["--columns"]) + \
                rep.flags_not_in(job.SimulateOptions)
            if only:
                raise InputError(f"{only[0]} applies to --trial logs only")
            job.refuse_needless(sim)
            summary, path = job.run(ship, sim, out=out, argv=argv)
    except ShipmanError as err:
        fail(err)
    for note in summary.get("notices") or []:
        typer.echo(f"shipman: note: {note}", err=True)
    print_result(summary, lambda: replay_terminal(summary) if trial is not None
                 else terminal_table(summary), path, as_json)
    if summary["status"] != "ok":
        raise typer.Exit(EXIT_CHECK_FAILED)
