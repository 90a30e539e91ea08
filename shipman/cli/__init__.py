"""The ``shipman`` command line: thin adapters over the library.

Exit codes: 0 done; 1 done but a requested check failed (or a simulation
diverged); 2 bad input (one line on stderr; ``--debug`` shows the traceback);
130 interrupted (Ctrl-C, or SIGTERM/SIGHUP while a run directory is written):
one line on stderr, ``shipman: interrupted; nothing written`` (``--debug`` adds
the traceback).  It is true because results are written atomically: a run
directory is built in a hidden temporary sibling that an interruption removes
(:class:`shipman.io.rundir.RunDir`), a new ship file is removed again
(:func:`shipman.io.ship.write_new_ship`), and a study keeps only its hidden
work area, for resuming (:mod:`shipman.study.runner`).
"""

from __future__ import annotations

import json
import os
import sys
import traceback

import typer

from ..errors import (EXIT_BAD_INPUT, EXIT_INTERRUPTED, INTERRUPTED, InputError, ShipmanError,
                      interruption)

try:                    # typer >= 0.2x carries its own copy of click
    from typer._click import exceptions as _click_exceptions
except ImportError:     # pragma: no cover
    from click import exceptions as _click_exceptions

_UsageError = _click_exceptions.UsageError
#: ``shipman`` alone prints the help (click raises it as a usage error)
_HelpInstead = getattr(_click_exceptions, "NoArgsIsHelpError", ())


class _UsageLine(_UsageError):
    """A usage error (a bad or missing flag or argument) told as every input error is,
    one line on stderr and exit code 2 (docs/outputs.md, exit codes), instead of
    click's usage block; the line ends with where the help is."""

    def __init__(self, err):
        message = err.format_message().rstrip().rstrip(".")
        given = _given_text(err)
        super().__init__(message if given is None else f"{message}, got {given!r}", ctx=err.ctx)
        self.exit_code = EXIT_BAD_INPUT

    def show(self, file=None) -> None:
        where = self.ctx.command_path if self.ctx is not None else "shipman"
        typer.echo(f"shipman: error: {self.format_message()} (see {where} --help)", err=True)


def _given_text(err) -> str | None:
    """The text a flag could not be converted from, when the conversion says it (typer's
    number conversion names the value only in the error it raised from)."""
    try:
        value = err.__cause__.errors()[0]["input"]
    except Exception:           # no such cause: the message says what is wrong
        return None
    return value if isinstance(value, str) else None


class _OneLine:
    """Turns the usage errors raised inside it into :class:`_UsageLine`."""

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if (isinstance(exc, _UsageError) and not isinstance(exc, (_UsageLine, _HelpInstead))):
            raise _UsageLine(exc) from exc
        return False


class Group(typer.core.TyperGroup):
    """The ``shipman`` group: a usage error of any command, found while the command
    line is parsed or by the command (a missing argument), is one line."""

    def make_context(self, *args, **kwargs):
        with _OneLine():
            return super().make_context(*args, **kwargs)

    def invoke(self, ctx):
        with _OneLine():
            return super().invoke(ctx)


# plain help (rich_markup_mode=None): units in brackets, "[deg]", are text, not markup
app = typer.Typer(cls=Group, add_completion=True, no_args_is_help=True,
                  pretty_exceptions_enable=False, rich_markup_mode=None,
                  help="Ship manoeuvring simulation, sensitivity and identification from sea trials.")


class Command(typer.core.TyperCommand):
    """A command whose help names arguments as a manual does: an argument that takes
    several values shows its metavar alone (``TRIAL...``), not a Python type."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        for p in self.params:
            if p.param_type_name == "argument" and p.nargs != 1:
                p.display_type_rich = lambda ctx: None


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


def print_result(summary: dict, table, path, as_json: bool) -> None:
    """A command's result on stdout: ``--json``, the summary as one JSON document (and
    the run directory on stderr, so that stdout parses as it is); else the ``table``
    (a callable giving the text) and, as the last line, the run directory."""
    if as_json:
        typer.echo(json.dumps(summary))
        typer.echo(str(path), err=True)
    else:
        typer.echo(table())
        typer.echo(str(path))


from . import simulate as _simulate  # noqa: E402,F401  (registers the commands)
from . import sensitivity as _sensitivity  # noqa: E402,F401
from . import identify as _identify  # noqa: E402,F401
from . import report as _report  # noqa: E402,F401
from . import scale as _scale  # noqa: E402,F401


def _interrupted(exc: KeyboardInterrupt, process: bool = False) -> None:
    """One line on stderr (the traceback first with ``--debug``) and exit 130.

    ``process``: shipman is the process (the console script).  Then it ends
    with ``os._exit``: an interrupt that lands inside code CPython ran with
    ``PyRun_String`` (some imports do) marks the interpreter, which then kills
    itself with SIGINT at exit whatever ``sys.exit`` asked for."""
    try:
        if _state["debug"]:
            traceback.print_exception(type(exc), exc, exc.__traceback__, file=sys.stderr)
        sys.stderr.write(INTERRUPTED + "\n")
        sys.stderr.flush()
        sys.stdout.flush()
    except (KeyboardInterrupt, OSError):    # a second Ctrl-C, or stderr gone
        pass
    if process:
        os._exit(EXIT_INTERRUPTED)
    sys.exit(EXIT_INTERRUPTED)


def main(argv=None) -> None:
    args = sys.argv[1:] if argv is None else argv
    if "--debug" in args:
        _state["debug"] = True
    try:
        try:
            app(args=args, prog_name="shipman", standalone_mode=True)
        except (ShipmanError, InputError) as err:   # raised outside a command body
            if _state["debug"]:
                raise
            typer.echo(f"shipman: error: {err}", err=True)
            sys.exit(getattr(err, "exit_code", EXIT_BAD_INPUT))
    except KeyboardInterrupt as exc:                # outside typer's own handling
        _interrupted(exc, process=argv is None)
    except SystemExit as exc:
        ki = interruption(exc.__context__)
        if ki is None or exc.code in (0, None):     # not an interruption, or one handled
            raise
        _interrupted(ki, process=argv is None)
    except Exception as exc:                        # an import the interrupt broke
        ki = interruption(exc)
        if ki is None:
            raise
        _interrupted(ki, process=argv is None)
