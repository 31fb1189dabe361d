"""One line on stderr and exit status 2 for every failure of a command.

:func:`guarded` runs a command with SIGINT and SIGTERM turned into
exceptions, so that an interrupted or terminated run unwinds like a failed
one (a
checkpoint being written keeps its previous version, see
:mod:`roledrake.output.io`), and turns whatever it raises into one line.
:func:`held_signals` holds signals back while the command line is
imported (:mod:`roledrake.app.program`). This module imports nothing of
roledrake's.
"""

from __future__ import annotations

import contextlib
import signal
import sys
from typing import Callable

EXIT_FAILURE = 2
_LINE = 300  # characters of a message shown at most
# What an interrupted command leaves, true of every command: results are
# replaced only by a complete set (roledrake.output.io.ResultSet), so the
# output folder holds the previous set, whole. (The commands that keep
# their completed work catch the interrupt themselves: `roledrake run`
# writes its completed episodes, marked partial; `bench`, `reproduce` and
# `evaluate` keep their completed runs in a partial folder,
# roledrake.partial.)
_KEPT = ("the results already in the output folder are kept as they were "
         "(a command replaces them only with a complete set)")


class Terminated(BaseException):
    """The process received SIGTERM (raised where it was running)."""


# The signal received while a guarded command ran, if any: an import of a
# C extension interrupted by it raises ImportError, not the signal's own.
_received = []


def _on_signal(signum, frame):
    _received.append(signum)
    raise KeyboardInterrupt() if signum == signal.SIGINT else Terminated()


def _first_line(text: str) -> str:
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    line = lines[0] if lines else ""
    return line if len(line) <= _LINE else line[:_LINE - 3] + "..."


def interruption(error: BaseException) -> str:
    """What stopped a command: "interrupted (Ctrl-C)" or "terminated
    (SIGTERM)"."""
    if isinstance(error, Terminated):
        return "terminated (SIGTERM)"
    return "interrupted (Ctrl-C)"


def describe(error: BaseException) -> str:
    """The one line that reports ``error`` to the user."""
    if isinstance(error, KeyboardInterrupt) or signal.SIGINT in _received:
        return f"{interruption(KeyboardInterrupt())}; {_KEPT}"
    if isinstance(error, Terminated) or signal.SIGTERM in _received:
        return f"{interruption(Terminated())}; {_KEPT}"
    if isinstance(error, MemoryError):
        return ("out of memory: lower fuzzy.sets_per_signal, the number of "
                "learning.actions or episodes")
    if isinstance(error, RecursionError):
        return "input nested too deeply"
    if isinstance(error, OSError):
        where = f" {str(error.filename)!r}" if error.filename else ""
        reason = error.strerror or _first_line(str(error))
        return f"cannot use{where}: {reason}"
    message = _first_line(str(error)) or type(error).__name__
    if isinstance(error, ValueError):   # the user's errors (ConfigError, ...)
        return message
    return f"internal error ({type(error).__name__}): {message}"


def guarded(command: Callable[[], int]) -> int:
    """Runs ``command``; its return value, or :data:`EXIT_FAILURE` after
    printing ``roledrake: error: <one line>`` for anything it raises but
    SystemExit (``--help``)."""
    _received.clear()
    previous = {signum: signal.signal(signum, _on_signal)
                for signum in (signal.SIGINT, signal.SIGTERM)}
    try:
        return command()
    except SystemExit:
        raise
    except BaseException as error:   # every failure is one line
        print(f"roledrake: error: {describe(error)}", file=sys.stderr,
              flush=True)
        return EXIT_FAILURE
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)


@contextlib.contextmanager
def held_signals():
    """SIGINT and SIGTERM held back inside the block (pydrake's module
    initialisation, interrupted, logs its own stack trace to stderr); a
    signal received meanwhile is raised once the block is done."""
    def hold(signum, frame):
        _received.append(signum)

    handlers = {signum: signal.signal(signum, hold)
                for signum in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for signum, handler in handlers.items():
            signal.signal(signum, handler)
    if _received:
        _on_signal(_received[0], None)
