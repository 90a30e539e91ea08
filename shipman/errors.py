"""Error hierarchy and exit codes.

Every error a user can cause derives from :class:`InputError` (exit code 2).
Errors subclass builtins so that callers may catch ``ValueError`` as well.
"""

from __future__ import annotations

EXIT_OK = 0
EXIT_CHECK_FAILED = 1
EXIT_BAD_INPUT = 2
#: exit code of an interrupted command (128 + SIGINT, as a shell reports it) and the one
#: line it prints
EXIT_INTERRUPTED = 130
INTERRUPTED = "shipman: interrupted; nothing written"


def interruption(exc: BaseException | None) -> KeyboardInterrupt | None:
    """The KeyboardInterrupt behind ``exc``, if it is one or ends one: typer turns one
    inside a command into ``Exit(130)``, click into ``Abort``, and a compiled extension
    whose import it lands in re-raises it as ``ImportError: initialization failed``
    (pybind11 chains the interrupt as the cause: scipy.optimize's HiGHS wrapper, imported
    by the first root-finding of a simulation)."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return exc
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None


class ShipmanError(Exception):
    """Base of all shipman errors."""

    exit_code = 1


class InputError(ShipmanError, ValueError):
    """Bad input or configuration: a file, row, column or key the user must fix.

    ``problems`` holds every problem found (each already a one-line message);
    ``str(err)`` joins them on one line so the CLI can print a single line.
    """

    exit_code = EXIT_BAD_INPUT

    def __init__(self, message: str | None = None, *, problems: list[str] | None = None,
                 source: str | None = None):
        self.problems = list(problems or ([message] if message else []))
        self.source = source
        text = "; ".join(self.problems) if self.problems else (message or "bad input")
        if source:
            text = f"{source}: {text}"
        super().__init__(text)


class SimulationError(ShipmanError, RuntimeError):
    """The integration failed for every member (or for one the caller required)."""


class CheckFailed(ShipmanError):
    """The run completed but a check the user asked for failed (exit code 1)."""

    exit_code = EXIT_CHECK_FAILED
