"""The ``shipman`` console script and ``python -m shipman``: the command line
(:func:`shipman.cli.main`), imported here so that a Ctrl-C that lands while it is
still loading is told as one line and exit code 130 too, like one during a command
(before, it printed the import's traceback and exited 1, or died of the signal)."""

import os
import sys

from .errors import EXIT_INTERRUPTED, INTERRUPTED, interruption


def main() -> None:
    try:
        from .cli import main as command_line
    except (KeyboardInterrupt, ImportError) as exc:
        if interruption(exc) is None:       # a broken install, not a Ctrl-C
            raise
        try:
            sys.stderr.write(INTERRUPTED + "\n")
            sys.stderr.flush()
        except (KeyboardInterrupt, OSError):
            pass
        os._exit(EXIT_INTERRUPTED)
    command_line()
