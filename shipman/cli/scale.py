"""``shipman scale``: Froude-scale a model-scale ship file to full scale, corrections recorded."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from ..errors import InputError, ShipmanError
from . import Command, app, fail
from .study import require


@app.command(cls=Command)
def scale(
    ship: Optional[Path] = typer.Argument(None, metavar="MODEL_SHIP", help="Model-scale ship file (YAML, model mmg)."),
    factor: float = typer.Option(..., "--factor", help="Scale factor lambda > 1 (model to ship)."),
    out: Path = typer.Option(..., "--out", help="Full-scale ship file to write (must not exist)."),
    rho: float = typer.Option(1025.0, "--rho", help="Water density of the ship [kg/m3]."),
    corrections: str = typer.Option(
        "all", "--corrections",
        help="Scale-effect corrections, comma-separated: friction (ITTC-78) or friction_ratio "
             "(for an identified R'_0), roughness, wake, rudder_wake; or all (default: ITTC-78, "
             "friction) or none (Froude scaling only)."),
    speed_kn: Optional[float] = typer.Option(
        None, "--speed-kn",
        help="Ship speed [kn] at which the Reynolds-number corrections are evaluated "
             "(default: the scaled design speed)."),
    name: Optional[str] = typer.Option(None, "--name", help="Name of the scaled ship."),
    ctx: typer.Context = None,
):
    """Write a full-scale ship file from a model-scale one (Froude scaling, ITTC-78 corrections)."""
    require(ctx, ship=ship)
    from ..io.rundir import check_out_dir
    from ..io.ship import load_ship, write_new_ship
    from ..scaling import froude_scale, parse_corrections

    try:
        _finite(("--factor", factor), ("--rho", rho), ("--speed-kn", speed_kn))
        check_out_dir(out, file=True)
        names = parse_corrections(corrections)
        model_ship = load_ship(ship)
        full = froude_scale(model_ship, factor, rho_ship=rho, corrections=names, speed_kn=speed_kn,
                            name=name, source=str(ship))
        write_new_ship(full, out)
    except ShipmanError as err:
        fail(err)
    rec = full.metadata["scaling"]
    re = rec["reynolds"]
    typer.echo(f"Froude scale 1:{factor:g}; Reynolds numbers at {re['speed_ship_kn']:g} kn: "
               f"model {re['Re_model']:.3g} (C_F {re['C_F_model']:.5f}), "
               f"ship {re['Re_ship']:.3g} (C_F {re['C_F_ship']:.5f})")
    for c in rec["corrections"]:
        typer.echo(f"  {c['correction']:12s} {c['coefficient']:8s} {c['before']:.5g} -> {c['after']:.5g}")
    if not rec["corrections"]:
        typer.echo("  no scale-effect corrections (Froude scaling only)")
    typer.echo(str(out))


def _finite(*flags) -> None:
    """The numbers given finite (the ranges are the scaling's), by the rule every
    command's number flags are checked with (:func:`shipman.cli.options.checked`)."""
    from ..study.config import check_value
    problems: list[str] = []
    for flag, value in flags:
        check_value("real", value, flag, problems)
    if problems:
        raise InputError(problems=problems)
