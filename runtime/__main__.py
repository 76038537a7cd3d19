"""The ``cableswing`` command and ``python -m cableswing``: the CLI, with every Ctrl-C an interruption.

Importing the CLI loads CasADi, SciPy and matplotlib: 1.5 to 4 s here before :func:`cableswing.cli.main`
can catch anything, so a Ctrl-C in that time gave a traceback and exit status -2. The import is made here,
inside the same handling.

A Ctrl-C is noted by :mod:`cableswing.interrupts` before it is raised. Whatever the libraries did with
the KeyboardInterrupt (swallowed it, turned it into another error, left it set), the command then ends
with status 130 and one message: the exit handlers run (worker pools, semaphores, logging), the output
is flushed, and ``os._exit`` ends the process. The interpreter's own exit had, once in CI, turned a handled
interrupt into status -2.
"""

from __future__ import annotations

import atexit
import os
import sys

from . import interrupts


def main(argv=None) -> int:
    """Run the command line ``argv`` (default: ``sys.argv[1:]``); the exit status."""
    interrupts.install()
    status = None
    try:
        from .cli import main as cli_main

        status = cli_main(argv)
    except KeyboardInterrupt:
        _exit_interrupted(told=False)
    except BaseException:
        if not interrupts.pressed():
            raise
    if interrupts.pressed():
        _exit_interrupted(told=status == 130)
    return status


def _exit_interrupted(told: bool) -> None:
    if not told:
        print(interrupts.MESSAGE, file=sys.stderr)
    atexit._run_exitfuncs()  # what the interpreter's exit would do first: worker pools, semaphores, logging
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    os._exit(130)


if __name__ == "__main__":
    sys.exit(main())
