"""The ``shipman`` command line: thin adapters over the library.

Exit codes: 0 done; 1 done but a requested check failed (or a simulation
diverged); 2 bad input (one line on stderr; ``--debug`` shows the traceback).
"""

from __future__ import annotations

import sys

import typer

from ..errors import EXIT_BAD_INPUT, InputError, ShipmanError

# plain help (rich_markup_mode=None): units in brackets, "[deg]", are text, not markup
app = typer.Typer(add_completion=True, no_args_is_help=True, pretty_exceptions_enable=False,
                  rich_markup_mode=None,
                  help="Ship manoeuvring simulation, sensitivity and identification from sea trials.")

_state = {"debug": False}


def _version(value: bool):
    if value:
        from .. import __version__
        typer.echo(f"shipman {__version__}")
        raise typer.Exit(0)


@app.callback()
def _root(debug: bool = typer.Option(False, "--debug", help="Show tracebacks of errors."),
          version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                       help="Print the version and exit.")):
    _state["debug"] = debug


def fail(err: Exception) -> None:
    """Print one line for a user error and exit with its code."""
    if _state["debug"]:
        raise err
    code = getattr(err, "exit_code", EXIT_BAD_INPUT)
    typer.echo(f"shipman: error: {err}", err=True)
    raise typer.Exit(code)


from . import simulate as _simulate  # noqa: E402,F401  (registers the commands)
from . import sensitivity as _sensitivity  # noqa: E402,F401
from . import identify as _identify  # noqa: E402,F401
from . import report as _report  # noqa: E402,F401
from . import scale as _scale  # noqa: E402,F401


def main(argv=None) -> None:
    args = sys.argv[1:] if argv is None else argv
    if "--debug" in args:
        _state["debug"] = True
    try:
        app(args=args, prog_name="shipman", standalone_mode=True)
    except (ShipmanError, InputError) as err:   # raised outside a command body
        if _state["debug"]:
            raise
        typer.echo(f"shipman: error: {err}", err=True)
        sys.exit(getattr(err, "exit_code", EXIT_BAD_INPUT))
