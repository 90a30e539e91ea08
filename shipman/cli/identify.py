"""``shipman identify`` and ``shipman diagnose``: fit coefficients to trial logs."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import List, Optional

import typer

from ..errors import EXIT_CHECK_FAILED, ShipmanError
from ..jobs import identify as job
from ..jobs import COMMAND_OPTIONS
from . import Command, app, fail, print_result
from .options import (ColumnsOpt, JsonOpt, OutOpt, options_of, ship_argument, trials_argument,
                      with_options)
from .study import require, run_from_cli, study_parameters, wants_study

QuietOpt = typer.Option(False, "--quiet", help="No progress lines on stderr.")
SHIP = "Ship definition YAML (the starting coefficients)."


@app.command(cls=Command)
@with_options(*COMMAND_OPTIONS["identify"], extra=study_parameters("config", "workers", "scheduler", "since"))
def identify(
    ship: Optional[Path] = ship_argument(SHIP),
    trials: Optional[List[Path]] = trials_argument("Trial logs (CSV), fitted jointly."),
    columns: Optional[Path] = ColumnsOpt,
    out: Optional[Path] = OutOpt,
    as_json: bool = JsonOpt,
    quiet: bool = QuietOpt,
    ctx: typer.Context = None,
    **options,
):
    """Identify hydrodynamic coefficients from trial logs (least squares with uncertainty)."""
    if wants_study(options):
        return run_from_cli(ctx, "identify")
    require(ctx, ship=ship, trials=trials)
    _run(ship, trials, options_of(job.IdentifyOptions, options), columns, out, as_json, quiet)


@app.command(cls=Command)
@with_options(*COMMAND_OPTIONS["diagnose"])
def diagnose(
    ship: Optional[Path] = ship_argument(SHIP),
    trials: Optional[List[Path]] = trials_argument(),
    columns: Optional[Path] = ColumnsOpt,
    out: Optional[Path] = OutOpt,
    as_json: bool = JsonOpt,
    quiet: bool = QuietOpt,
    ctx: typer.Context = None,
    **options,
):
    """Fit the coefficients, then find, name and model what they leave unexplained."""
    require(ctx, ship=ship, trials=trials)
    _run(ship, trials, job.as_identify(options_of(job.DiagnoseOptions, options)), columns, out,
         as_json, quiet)


def _run(ship, trials, options, columns, out, as_json, quiet):
    from ..progress import Progress
    from ..report.identify_md import identify_terminal
    progress = Progress(None if quiet else (lambda line: typer.echo(line, err=True)))
    try:
        summary, path = job.run(ship, trials, options, columns=columns, out=out,
                                argv=["shipman"] + sys.argv[1:], progress=progress)
    except ShipmanError as err:
        fail(err)
    timing = json.loads((path / "manifest.json").read_text()).get("timing")
    print_result(summary, lambda: identify_terminal(summary, timing), path, as_json)
    if summary["status"] != "ok":
        raise typer.Exit(EXIT_CHECK_FAILED)
