"""Fuzzy state of the role allocator (Sec. 4.2, decision 5).

:class:`CooperationFeatures` forms the paper's X = {f_h, f_h_dot, x, xdd}
from the robot's own signals, and :class:`FuzzyStateEncoder` covers each
signal with evenly spaced triangular membership functions and names the
crisp state: the combination of each signal's strongest set.
"""

from __future__ import annotations

import math
from typing import Sequence, Tuple

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from roledrake.config import FEATURE_NAMES


def triangular_memberships(value: float, low: float, high: float,
                           num_sets: int) -> np.ndarray:
    """Degrees of ``num_sets`` triangles centred evenly on [low, high].

    Neighbouring triangles cross at 0.5 and the degrees sum to 1; values
    outside the range belong fully to the outermost set.
    """
    lower, fraction = _between_sets(value, low, high, num_sets)
    degrees = np.zeros(num_sets)
    degrees[lower] = 1.0 - fraction
    degrees[lower + 1] = fraction
    return degrees


def strongest_set(value: float, low: float, high: float,
                  num_sets: int) -> int:
    """Index of the strongest of :func:`triangular_memberships` (the first
    one on a tie, as ``np.argmax``), without making the degrees."""
    lower, fraction = _between_sets(value, low, high, num_sets)
    return lower if 1.0 - fraction >= fraction else lower + 1


def _between_sets(value: float, low: float, high: float,
                  num_sets: int) -> Tuple[int, float]:
    """(the set at or below ``value``, how far towards the next, 0..1);
    raises ValueError for NaN."""
    spacing = (high - low) / (num_sets - 1)
    position = (min(max(value, low), high) - low) / spacing
    lower = min(math.floor(position), num_sets - 2)
    return lower, position - lower


def crisp_state(strongest: Sequence[int], num_sets: int) -> int:
    """Index of a combination of sets: signal 0 is the most significant."""
    index = 0
    for choice in strongest:
        index = index * num_sets + int(choice)
    return index


class FuzzyStateEncoder(LeafSystem):
    """Membership degrees and crisp state index of m signals.

    Input ports:
        signals: the m signals, in the units of their ranges.

    Output ports:
        memberships: m * num_sets degrees in [0, 1], signal by signal.
        state: crisp index in 0 .. num_sets^m - 1 (1), stored as a float.

    Args:
        ranges: (low, high) of each signal.
        num_sets: triangular sets per signal (the paper's 5).
    """

    def __init__(self, ranges: Sequence[Tuple[float, float]],
                 num_sets: int = 5):
        super().__init__()
        self._ranges = [(float(low), float(high)) for low, high in ranges]
        for low, high in self._ranges:
            if not low < high:
                raise ValueError(f"fuzzy range [{low}, {high}] is not ordered")
        self._num_sets = num_sets
        m = len(self._ranges)
        self.num_states = num_sets ** m
        self._signals = self.DeclareVectorInputPort("signals", m)
        # Functions of the input alone (not of time): out of date only
        # when the signals change.
        depends = {self.input_port_ticket(self._signals.get_index())}
        self.DeclareVectorOutputPort("memberships", m * num_sets,
                                     self._calc_memberships,
                                     prerequisites_of_calc=depends)
        self.DeclareVectorOutputPort("state", 1, self._calc_state,
                                     prerequisites_of_calc=depends)

    def memberships(self, signals: np.ndarray) -> np.ndarray:
        """Degrees of every set of every signal, shape (m, num_sets)."""
        return np.reshape(self._degrees(np.asarray(signals, dtype=float)),
                          (-1, self._num_sets))

    def _degrees(self, signals: np.ndarray) -> list:
        """:meth:`memberships` flat, in floats (those of
        :func:`triangular_memberships`)."""
        num_sets = self._num_sets
        degrees = [0.0] * (len(self._ranges) * num_sets)
        for offset, value, (low, high) in zip(
                range(0, len(degrees), num_sets), signals.tolist(),
                self._ranges):
            lower, fraction = _between_sets(value, low, high, num_sets)
            degrees[offset + lower] = 1.0 - fraction
            degrees[offset + lower + 1] = fraction
        return degrees

    def state_index(self, signals: np.ndarray) -> int:
        """Crisp state: the strongest set of each signal, combined."""
        num_sets = self._num_sets
        return crisp_state([
            strongest_set(value, low, high, num_sets)
            for value, (low, high) in zip(signals.tolist(), self._ranges)],
            num_sets)

    def _calc_memberships(self, context, output: BasicVector):
        output.SetFromVector(self._degrees(self._signals.Eval(context)))

    def _calc_state(self, context, output: BasicVector):
        output.SetAtIndex(0, self.state_index(self._signals.Eval(context)))


def path_to_target(position, waypoints) -> float:
    """Length (m) of the polyline ``waypoints`` (start, ..., target) left
    beyond the point nearest ``position`` on it."""
    return _path_left([float(v) for v in position], path_segments(waypoints))


def path_segments(waypoints) -> list:
    """The polyline's segments from the target back, each (start a,
    b - a, length, length^2, path length after it), in floats, for
    :func:`path_to_target`."""
    segments, remaining = [], 0.0
    for a, b in reversed(list(zip(waypoints[:-1], waypoints[1:]))):
        a = [float(v) for v in a]
        segment = [float(end) - start for start, end in zip(a, b)]
        length = _norm(segment)
        segments.append((a, segment, length, length ** 2, remaining))
        remaining += length
    return segments


def _norm(vector) -> float:
    """Euclidean norm of a list of floats, summed in order (the value of
    ``np.linalg.norm`` for up to 3 entries, several times faster here)."""
    squares = 0.0
    for value in vector:
        squares += value * value
    return math.sqrt(squares)


def _path_left(position: list, segments) -> float:
    """:func:`path_to_target` of ``position`` (floats) on
    :func:`path_segments`; NaN when ``position`` is not finite."""
    if not all(map(math.isfinite, position)):
        return math.nan  # let the non-finite watch see it
    best, left = math.inf, 0.0
    for a, segment, length, length_squared, remaining in segments:
        along = 0.0
        if length > 0:
            dot = 0.0
            for p, start, step in zip(position, a, segment):
                dot += (p - start) * step
            along = min(max(dot / length_squared, 0.0), 1.0)
        gap = _norm([start + along * step - p
                     for p, start, step in zip(position, a, segment)])
        if gap < best:
            best, left = gap, remaining + (1.0 - along) * length
    return left


class CooperationFeatures(LeafSystem):
    """The paper's X from the robot's signals, sampled every ``period``.

    Signals (in this order): |f_h| (N); d|f_h|/dt over the last period
    (N/s); the position feature (m): by default the path left to the
    target along ``waypoints`` (:func:`path_to_target`), or with
    ``waypoints=None`` the distance of the panel from where it started;
    |xdd_d| of the commanded motion (m/s^2). On one axis the norms are
    absolute values.

    Input ports:
        f_h: human force (n) N.
        panel_state: [p (n) m, v (n) m/s].
        acceleration: commanded acceleration (n) m/s^2.

    Output ports:
        signals: the four signals (4).
    """

    def __init__(self, dim: int, start, period: float, waypoints=None):
        super().__init__()
        self._start = [float(v) for v in start]
        self._segments = (None if waypoints is None
                          else path_segments(waypoints))
        self._dim = dim
        self._period = period
        self._f_h = self.DeclareVectorInputPort("f_h", dim)
        self._panel = self.DeclareVectorInputPort("panel_state", 2 * dim)
        self._acceleration = self.DeclareVectorInputPort("acceleration", dim)
        # |f_h| at the previous sample (N).
        self._last_force = self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        # The inputs and |f_h| at the previous sample, not time.
        self.DeclareVectorOutputPort(
            "signals", len(FEATURE_NAMES), self._calc_signals,
            prerequisites_of_calc={self.discrete_state_ticket(
                self._last_force)} | {
                self.input_port_ticket(port.get_index())
                for port in (self._f_h, self._panel, self._acceleration)})

    def _update(self, context, discrete_state):
        discrete_state.set_value(
            self._last_force, [_norm(self._f_h.Eval(context).tolist())])

    def _calc_signals(self, context, output: BasicVector):
        force = _norm(self._f_h.Eval(context).tolist())
        last = context.get_discrete_state(self._last_force).GetAtIndex(0)
        position = self._panel.Eval(context)[:self._dim].tolist()
        output.SetFromVector([
            force, (force - last) / self._period,
            (_norm([p - s for p, s in zip(position, self._start)])
             if self._segments is None
             else _path_left(position, self._segments)),
            _norm(self._acceleration.Eval(context).tolist())])
