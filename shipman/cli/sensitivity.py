"""``shipman sensitivity``: which coefficients the trials can see."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import List, Optional

import typer

from ..errors import ShipmanError
from ..jobs import sensitivity as job
from ..jobs import COMMAND_OPTIONS
from . import Command, app, fail, print_result
from .options import (ColumnsOpt, JsonOpt, OutOpt, options_of, ship_argument, trials_argument,
                      with_options)
from .study import require, run_from_cli, study_parameters, wants_study


@app.command(cls=Command)
@with_options(*COMMAND_OPTIONS["sensitivity"], extra=study_parameters("config", "workers", "scheduler"))
def sensitivity(
    ship: Optional[Path] = ship_argument(),
    trials: Optional[List[Path]] = trials_argument(),
    columns: Optional[Path] = ColumnsOpt,
    out: Optional[Path] = OutOpt,
    as_json: bool = JsonOpt,
    ctx: typer.Context = None,
    **options,
):
    """Normalised sensitivities of every coefficient, and identifiability of the selection."""
    if wants_study(options):
        return run_from_cli(ctx, "sensitivity")
    require(ctx, ship=ship, trials=trials)
    from ..report.identify_md import sensitivity_terminal

    try:
        summary, path = job.run(ship, trials, options_of(job.SensitivityOptions, options),
                                columns=columns, out=out, argv=["shipman"] + sys.argv[1:])
    except ShipmanError as err:
        fail(err)
    print_result(summary, lambda: sensitivity_terminal(summary), path, as_json)
