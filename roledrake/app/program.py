"""The ``roledrake`` program: the command line imported and run inside the
guard (:mod:`roledrake.guard`), so even Ctrl-C during start-up gives one
line and exit status 2."""

import os
import sys

from roledrake.guard import EXIT_FAILURE, describe, guarded, held_signals


def _run() -> int:
    try:
        with held_signals():
            from roledrake.app.cli import run_command
    except BaseException as error:   # a signal or a failure at start-up
        # A partly initialised pydrake can abort the interpreter's teardown
        # (SIGABRT, seen when Ctrl-C came during its import): report and
        # leave without it.
        print(f"roledrake: error: {describe(error)}", file=sys.stderr,
              flush=True)
        os._exit(EXIT_FAILURE)
    return run_command(sys.argv[1:])


def entry_point() -> int:
    """The ``roledrake`` program (``python -m roledrake``)."""
    return guarded(_run)
