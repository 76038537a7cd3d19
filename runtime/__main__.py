"""The ``cableswing`` command and ``python -m cableswing``: the CLI, with Ctrl-C while it starts an interruption too.

Importing the CLI loads CasADi, SciPy and matplotlib: 1.5 to 4 s here before :func:`cableswing.cli.main`
can catch anything, so a Ctrl-C in that time gave a traceback and exit status -2. The import is made here,
inside the same handling.
"""

from __future__ import annotations

import sys

INTERRUPTED = "cableswing: interrupted; nothing was written"


def main(argv=None) -> int:
    """Run the command line ``argv`` (default: ``sys.argv[1:]``); the exit status."""
    try:
        from .cli import main as cli_main
    except KeyboardInterrupt:
        print(INTERRUPTED, file=sys.stderr)
        return 130
    return cli_main(argv)


if __name__ == "__main__":
    sys.exit(main())
