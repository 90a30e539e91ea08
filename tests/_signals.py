"""Children that a test interrupts get Ctrl-C as a terminal's foreground job has it.

A shell that starts a job in the background (``cmd &`` in a script) makes it ignore
SIGINT, and every child inherits that: the CLI then, rightly, ignores Ctrl-C too.  The
interrupt tests restore the default in the child (``preexec_fn``) so that they test the
CLI, not how the test run was launched.
"""

import os
import signal


def sigint_default():
    """``preexec_fn`` for :class:`subprocess.Popen`: SIGINT back to its default."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


#: keyword arguments for :class:`subprocess.Popen` (none where there is no preexec_fn)
INTERRUPTIBLE = {"preexec_fn": sigint_default} if os.name == "posix" else {}
