"""Geometry of the curtain-wall installation: the two areas and the opening.

The robot is told none of this. The simulated operator uses it as its intent
and the metrics use it to count boundary violations (the paper's
"collisions" of the laser point with the boundary of the restricted area).
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.symbolic import Formula, logical_and, logical_or, sqrt

from roledrake.config import TASK_PHASES, TaskConfig

# The approach phase begins when the panel reference point comes within
# this distance (m) of the opening's entrance (claims 3 and 4, and the
# phases of the scheduled role).
APPROACH_DISTANCE = 0.15
# Indices of the phases of :data:`roledrake.config.TASK_PHASES`.
TRANSPORT, APPROACH, INSERTION = range(3)


class TaskGeometry:
    """Start, entrance, target and the allowed region of one task.

    The allowed region is the union of the low-restricted area (an
    axis-aligned box) and the high-restricted area: a corridor of half-width
    ``opening_half_width`` around the entrance -> target axis, extending
    ``overshoot_allowance`` past the target. All lengths in metres.
    """

    def __init__(self, task: TaskConfig):
        self.start = np.array(task.start, dtype=float)
        self.entrance = np.array(task.entrance, dtype=float)
        self.target = np.array(task.target, dtype=float)
        self.low_min = np.array(task.low_area_min, dtype=float)
        self.low_max = np.array(task.low_area_max, dtype=float)
        self.half_width = float(task.opening_half_width)
        self.tolerance = float(task.target_tolerance)
        self.settle_time = float(task.settle_time)
        self.max_dwell = float(task.max_dwell)
        axis = self.target - self.entrance
        self.opening_length = float(np.linalg.norm(axis))
        self.axis = axis / self.opening_length
        self.corridor_end = self.opening_length + task.overshoot_allowance
        self._entrance, self._target = (self.entrance.tolist(),
                                        self.target.tolist())
        self._low_min, self._low_max = (self.low_min.tolist(),
                                        self.low_max.tolist())
        self._axis = self.axis.tolist()

    @property
    def dim(self) -> int:
        return self.start.size

    # The checks below run every control tick on n = 1 or 3 coordinates:
    # plain Python floats (math, zip), where numpy's per-call overhead
    # would dominate.

    def in_low_area(self, p) -> bool:
        return all(low <= x <= high for x, low, high in
                   zip(_floats(p), self._low_min, self._low_max))

    def in_opening(self, p) -> bool:
        """True inside the high-restricted corridor."""
        offset = [x - e for x, e in zip(_floats(p), self._entrance)]
        along = sum(o * a for o, a in zip(offset, self._axis))
        if along < 0.0 or along > self.corridor_end:
            return False
        return norm([o - along * a for o, a in zip(offset, self._axis)]
                    ) <= self.half_width

    def is_allowed(self, p) -> bool:
        """True if P at ``p`` touches no boundary."""
        return self.in_low_area(p) or self.in_opening(p)

    def phase(self, p) -> int:
        """Task phase of P at ``p``: INSERTION inside the opening's
        corridor, APPROACH within APPROACH_DISTANCE of the entrance,
        TRANSPORT otherwise."""
        if self.in_opening(p):
            return INSERTION
        if norm([x - e for x, e in zip(_floats(p), self._entrance)]
                ) < APPROACH_DISTANCE:
            return APPROACH
        return TRANSPORT

    def reached(self, p) -> bool:
        """True once P is within the target tolerance."""
        return norm([x - g for x, g in zip(_floats(p), self._target)]
                    ) <= self.tolerance

    # The same two checks as symbolic Formulas of P's coordinates (a list
    # of pydrake.symbolic Variables or Expressions), for C++ systems such
    # as SymbolicVectorSystem.

    def allowed_formula(self, p) -> Formula:
        """:meth:`is_allowed` as a Formula of ``p``."""
        in_low = logical_and(*[low <= x for x, low in zip(p, self._low_min)],
                             *[x <= high for x, high in
                               zip(p, self._low_max)])
        offset = [x - e for x, e in zip(p, self._entrance)]
        along = sum(o * a for o, a in zip(offset, self._axis))
        across = sqrt(sum((o - along * a) ** 2
                          for o, a in zip(offset, self._axis)))
        in_opening = logical_and(along >= 0.0, along <= self.corridor_end,
                                 across <= self.half_width)
        return logical_or(in_low, in_opening)

    def reached_formula(self, p) -> Formula:
        """:meth:`reached` as a Formula of ``p``."""
        return sqrt(sum((x - g) ** 2 for x, g in zip(p, self._target))
                    ) <= self.tolerance


# The start of an installation (claims 3 and 4, the last-episode plot):
# its first START_PHASE seconds; the later phases are TaskGeometry.phase.
START_PHASE = 0.5  # s


def phase_starts(geometry: TaskGeometry, time: np.ndarray,
                 position: np.ndarray) -> dict:
    """When each phase of one installation began (s): "transport"
    (START_PHASE), then "approach" and "insertion" when
    :meth:`TaskGeometry.phase` first reaches them (phases only advance, as
    for the scheduled role; a phase skipped starts with the next one); a
    phase never reached is left out. ``position`` is P's path, one row per
    sample of ``time``."""
    starts = {}
    if time.size and time[-1] > START_PHASE:
        starts["transport"] = START_PHASE
    reached = TRANSPORT
    for t, p in zip(time, position):
        phase = geometry.phase(p)
        while reached < phase:
            reached += 1
            starts[TASK_PHASES[reached]] = float(t)
    return starts


def norm(values) -> float:
    """Euclidean norm of a short list of floats."""
    return math.sqrt(sum(value * value for value in values))


def _floats(p):
    """``p`` (array or sequence) as a list of floats."""
    return p.tolist() if isinstance(p, np.ndarray) else list(p)
