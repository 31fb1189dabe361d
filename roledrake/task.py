"""Geometry of the curtain-wall installation: the two areas and the opening.

The robot is told none of this. The simulated operator uses it as its intent
and the metrics use it to count boundary violations (the paper's
"collisions" of the laser point with the boundary of the restricted area).
"""

from __future__ import annotations

import numpy as np

from roledrake.config import TaskConfig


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
        axis = self.target - self.entrance
        self.opening_length = float(np.linalg.norm(axis))
        self.axis = axis / self.opening_length
        self.corridor_end = self.opening_length + task.overshoot_allowance

    @property
    def dim(self) -> int:
        return self.start.size

    def in_low_area(self, p: np.ndarray) -> bool:
        return bool(np.all(p >= self.low_min) and np.all(p <= self.low_max))

    def in_opening(self, p: np.ndarray) -> bool:
        """True inside the high-restricted corridor."""
        offset = p - self.entrance
        along = float(offset @ self.axis)
        if along < 0.0 or along > self.corridor_end:
            return False
        across = offset - along * self.axis
        return float(np.linalg.norm(across)) <= self.half_width

    def is_allowed(self, p: np.ndarray) -> bool:
        """True if P at ``p`` touches no boundary."""
        return self.in_low_area(p) or self.in_opening(p)

    def reached(self, p: np.ndarray) -> bool:
        """True once P is within the target tolerance."""
        return float(np.linalg.norm(p - self.target)) <= self.tolerance
