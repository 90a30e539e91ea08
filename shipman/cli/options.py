"""Option definitions shared by the commands, so flags are spelled the same everywhere."""

from pathlib import Path
from typing import List, Optional

import typer

TrialsArg = typer.Argument(..., metavar="TRIAL...", help="Trial logs (CSV).")
ColumnsOpt = typer.Option(None, "--columns", help="Column map YAML for the trial logs.")
OutOpt = typer.Option(None, "--out", help="Run directory (must not exist or be empty).")
JsonOpt = typer.Option(False, "--json", help="Print summary.json instead of the table.")
