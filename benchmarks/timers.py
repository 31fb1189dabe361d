"""Exclusive wall time of roledrake's Python callbacks, per system.

Every Python callback of every roledrake LeafSystem constructed inside
:meth:`CallbackTimers.patched` is wrapped in a timer that keeps its
exclusive time: time spent evaluating another timed callback upstream
counts for that one. A timer costs about 1 µs per call.
"""

from __future__ import annotations

import contextlib
import inspect
import time
from collections import defaultdict
from typing import Callable, Dict, List

from pydrake.systems.framework import LeafSystem

# Prefixes of the methods that roledrake systems hand to Drake as callbacks.
CALLBACK_PREFIXES = ("_calc", "_update", "_step", "_publish", "_aim")


def roledrake_leaf_classes() -> List[type]:
    """Every LeafSystem subclass defined in roledrake."""
    import roledrake.diagram  # noqa: F401  (imports every system module)
    found, pending = [], list(LeafSystem.__subclasses__())
    while pending:
        cls = pending.pop()
        pending.extend(cls.__subclasses__())
        if cls.__module__.startswith("roledrake."):
            found.append(cls)
    return found


class CallbackTimers:
    """Exclusive wall time (s) and calls of every roledrake callback, per
    system name."""

    def __init__(self):
        self.seconds: Dict[str, float] = defaultdict(float)
        self.calls: Dict[str, int] = defaultdict(int)
        self._children = [0.0]

    def wrap(self, function: Callable, label: Callable) -> Callable:
        """``function`` timed under ``label(self_argument)``."""
        children, seconds, calls = self._children, self.seconds, self.calls

        def timed(owner, *args):
            children.append(0.0)
            started = time.perf_counter()
            try:
                return function(owner, *args)
            finally:
                elapsed = time.perf_counter() - started
                key = label(owner)
                seconds[key] += elapsed - children.pop()
                calls[key] += 1
                children[-1] += elapsed
        return timed

    def clear(self) -> None:
        """Forgets what was timed so far."""
        self.seconds.clear()
        self.calls.clear()

    @contextlib.contextmanager
    def patched(self):
        """Systems constructed inside this block are timed."""
        originals = []
        names = {}

        def system_name(system):
            key = id(system)
            if key not in names:
                names[key] = system.get_name()
            return names[key]

        for cls in roledrake_leaf_classes():
            for name, member in list(vars(cls).items()):
                if inspect.isfunction(member) and name.startswith(
                        CALLBACK_PREFIXES):
                    originals.append((cls, name, member))
                    setattr(cls, name, self.wrap(member, system_name))
        try:
            yield
        finally:
            for cls, name, member in originals:
                setattr(cls, name, member)
