"""A person's intent in place of the simulated operator's plan.

``roledrake live`` lets a person drive the operator. The person does not
push a force: keys or a gamepad stick set the hand's desired speed along
the task path (``velocity``), and the operator's arm impedance, muscle
filter, noise and saturation (:mod:`roledrake.systems.human`) turn it into
f_h, so the loop stays as physical as with the simulated operator. For
experts, ``force`` reads the input as the force along the path instead.

Two systems, both Python and both once per learning period (never per
tick):

* :class:`IntentPlanner` writes the plan vector the operator's tick reads
  (the one :class:`~roledrake.systems.operator_planner.OperatorPlanner`
  writes for the simulated operator), so the 1 kHz path is unchanged;
* :class:`MeshcatIntent` reads the browser (buttons with key codes and the
  Gamepad API, through Meshcat) into its state, the ``intent`` the
  planner reads.

The path is the polyline start -> entrance -> target; the hand's reference
is the point at arc length ``s`` on it. With ``velocity``, ``s`` advances
by the desired speed each period, never beyond the target nor behind the
start, and never more than :data:`LEASH` ahead of (or behind) where the
person perceives the panel, so a stalled panel is not pulled at an
ever-growing force. Each period is one plan segment from the reference to
where it will be a period later.
"""

from __future__ import annotations

import dataclasses
import enum
from typing import Optional

import numpy as np
from pydrake.systems.framework import LeafSystem

from roledrake.config import OperatorConfig
from roledrake.systems.operator_planner import (GOAL_ENTRANCE, GOAL_TARGET,
                                                plan_size)
from roledrake.task import TaskGeometry

# How far (m) the hand's reference may run ahead of, or behind, the panel
# as the person perceives it.
LEASH = 0.1
# Keyboard steps and the gamepad's full stick: desired speed (m/s) or
# force (N) along the path.
SPEED_STEP = 0.1
MAX_SPEED = 0.8
FORCE_STEP = 5.0
# A plan segment that holds the reference (force mode) lasts this long (s):
# its minimum-jerk shape and rate are then zero to double precision.
HOLD = 1e9


class IntentMode(str, enum.Enum):
    """What the person's input sets."""

    VELOCITY = "velocity"  # desired speed along the path, m/s
    FORCE = "force"        # force along the path, N (experts)


class PathCoordinate:
    """The polyline start -> entrance -> target, by arc length (m)."""

    def __init__(self, geometry: TaskGeometry):
        self.points = [geometry.start, geometry.entrance, geometry.target]
        self.lengths = [float(np.linalg.norm(b - a)) for a, b in
                        zip(self.points, self.points[1:])]
        self.entrance_arc = self.lengths[0]
        self.total = sum(self.lengths)

    def point(self, s: float) -> np.ndarray:
        """The path's point at arc length ``s`` (clamped to the path)."""
        s = min(max(s, 0.0), self.total)
        if s <= self.entrance_arc:
            a, b, u = self.points[0], self.points[1], s / max(
                self.lengths[0], 1e-12)
        else:
            a, b, u = self.points[1], self.points[2], (
                s - self.entrance_arc) / max(self.lengths[1], 1e-12)
        return a + u * (b - a)

    def direction(self, s: float) -> np.ndarray:
        """The unit tangent (forward) at arc length ``s``."""
        index = 0 if s < self.entrance_arc else 1
        a, b = self.points[index], self.points[index + 1]
        return (b - a) / max(self.lengths[index], 1e-12)

    def project(self, p: np.ndarray) -> float:
        """Arc length of the path point nearest ``p``."""
        best, best_distance, offset = 0.0, np.inf, 0.0
        for a, b, length in zip(self.points, self.points[1:], self.lengths):
            u = float(np.clip(np.dot(p - a, b - a) / max(length ** 2, 1e-24),
                              0.0, 1.0))
            distance = float(np.linalg.norm(a + u * (b - a) - p))
            if distance < best_distance:
                best, best_distance = offset + u * length, distance
            offset += length
        return best


class IntentPlanner(LeafSystem):
    """The operator's plan from the person's intent, once per ``period``.

    Ports as :class:`~roledrake.systems.operator_planner.OperatorPlanner`
    (``perceived``, ``aim_noise`` unused, ``clock`` when paced; ``plan``,
    ``phase``), plus:

    Input ports:
        intent: desired speed along the path (1) m/s (``velocity``) or
            force along it (1) N (``force``).
        panel_state: [p (n) m, v (n) m/s] now (``force`` holds the arm's
            spring where it gives that force).

    State: the plan, the phase, and the reference's arc length s (m).

    Args:
        operator: the operator (its variant applied): ``max_force`` (N)
            saturates a force intent, the stiffnesses place the spring.
        geometry: the task.
        period: planning period (s), the learning period.
        paced: read the plan's clock from ``clock``.
        mode: :class:`IntentMode`.
    """

    def __init__(self, operator: OperatorConfig, geometry: TaskGeometry,
                 period: float, paced: bool,
                 mode: IntentMode = IntentMode.VELOCITY):
        super().__init__()
        n = geometry.dim
        self._operator, self._n, self._period = operator, n, period
        self._mode = IntentMode(mode)
        self._path = PathCoordinate(geometry)
        self._perceived = self.DeclareVectorInputPort("perceived", n)
        self.DeclareVectorInputPort("aim_noise", n)
        self._clock = (self.DeclareVectorInputPort("clock", 1) if paced
                       else None)
        self._intent = self.DeclareVectorInputPort("intent", 1)
        self._panel = self.DeclareVectorInputPort("panel_state", 2 * n)
        start = geometry.start
        self._plan = self.DeclareDiscreteState(np.concatenate(
            [start, start, [0.0, HOLD, GOAL_ENTRANCE, 0.0]]))
        self._phase = self.DeclareDiscreteState(1)
        self._arc = self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareStateOutputPort("plan", self._plan)
        self.DeclareStateOutputPort("phase", self._phase)
        assert plan_size(n) == 2 * n + 4

    def arc(self, context) -> float:
        """The reference's arc length along the path (m)."""
        return float(context.get_discrete_state(self._arc).get_value()[0])

    def _update(self, context, discrete_state):
        n, path, op = self._n, self._path, self._operator
        now = (self._clock.Eval(context)[0] if self._clock is not None
               else context.get_time())
        value = float(self._intent.Eval(context)[0])
        perceived = path.project(self._perceived.Eval(context)
                                 + path.points[0])
        s = self.arc(context)
        if self._mode is IntentMode.VELOCITY:
            speed = float(np.clip(value, -MAX_SPEED, MAX_SPEED))
            ahead = s + speed * self._period
            ahead = float(np.clip(ahead, perceived - LEASH,
                                  perceived + LEASH))
            ahead = min(max(ahead, 0.0), path.total)
            phase = 1.0 if ahead > path.entrance_arc else 0.0
            plan = np.concatenate([path.point(s), path.point(ahead), [
                now, self._period,
                GOAL_TARGET if phase else GOAL_ENTRANCE, phase]])
        else:
            # The spring's anchor where the impedance command is the
            # requested force at the panel's state now, ahead by the
            # half period the panel moves until the next re-anchoring.
            state = self._panel.Eval(context)
            p, v = state[:n], state[n:]
            ahead = path.project(p)
            phase = 1.0 if ahead > path.entrance_arc else 0.0
            stiffness = (op.stiffness_precision if phase
                         else op.stiffness_transport)
            force = float(np.clip(value, -op.max_force, op.max_force))
            anchor = (p + force * path.direction(ahead) / stiffness
                      + op.damping_to_stiffness * v + 0.5 * self._period * v)
            plan = np.concatenate([anchor, anchor, [
                now, HOLD, GOAL_TARGET if phase else GOAL_ENTRANCE, phase]])
        discrete_state.set_value(self._plan, plan)
        discrete_state.set_value(self._phase, [phase])
        discrete_state.set_value(self._arc, [ahead])


# Buttons of the live page: label -> key code (KeyboardEvent.code).
FASTER, SLOWER, HALT = "faster (→)", "slower (←)", "stop (space)"
INTENT_KEYS = {FASTER: "ArrowRight", SLOWER: "ArrowLeft", HALT: "Space"}


class MeshcatIntent(LeafSystem):
    """The person's intent, read from the browser once per ``period``.

    ``keyboard``: the keys of :data:`INTENT_KEYS` (Meshcat buttons) step
    the intent by ``step`` (m/s or N) up or down or set it to zero, like a
    cruise control. ``gamepad``: the left stick's horizontal axis (-1 to
    1, the browser's Gamepad API) times ``full`` sets it directly.

    Output ports:
        intent: (1) m/s or N, see :class:`IntentPlanner`.

    State: the intent and the click counts it has read.

    Args:
        meshcat: the live Meshcat (buttons are added here).
        period: polling period (s), the learning period.
        source: "keyboard" or "gamepad".
        step, full: the keyboard's step and the stick's full scale.
    """

    def __init__(self, meshcat, period: float, source: str = "keyboard",
                 step: float = SPEED_STEP, full: float = MAX_SPEED):
        super().__init__()
        self._meshcat, self._source = meshcat, source
        self._step, self._full = step, full
        self._buttons = list(INTENT_KEYS)
        for name in self._buttons:
            meshcat.AddButton(name, INTENT_KEYS[name])
        self._value = self.DeclareDiscreteState(1 + len(self._buttons))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareVectorOutputPort(
            "intent", 1, lambda context, output: output.SetFromVector(
                context.get_discrete_state(self._value).get_value()[:1]))

    def start(self, context) -> None:
        """At a trial's start (``context``: this system's): the intent is
        zero and the clicks so far are read (a context reset zeroes the
        counts, the browser's do not restart; re-adding a button would
        make the page count each key press twice)."""
        counts = [self._meshcat.GetButtonClicks(name)
                  for name in self._buttons]
        context.SetDiscreteState(0, np.array([0.0] + counts, float))

    def _update(self, context, discrete_state):
        state = context.get_discrete_state(self._value).get_value().copy()
        if self._source == "gamepad":
            pad = self._meshcat.GetGamepad()
            axes = list(pad.axes) if pad.index is not None else []
            state[0] = self._full * float(axes[0]) if axes else 0.0
        else:
            for index, name in enumerate(self._buttons, start=1):
                clicks = self._meshcat.GetButtonClicks(name)
                new = clicks - int(state[index])
                if new > 0:
                    if name == HALT:
                        state[0] = 0.0
                    else:
                        sign = 1.0 if name == FASTER else -1.0
                        state[0] = float(np.clip(
                            state[0] + sign * new * self._step,
                            -self._full, self._full))
                    state[index] = clicks
        discrete_state.set_value(self._value, state)


@dataclasses.dataclass(frozen=True)
class LiveInput:
    """A person drives the operator (``roledrake live``): give it to
    :func:`~roledrake.diagram.make_diagram` in place of the planner.

    Attributes:
        meshcat: the live Meshcat the input is read from.
        source: "keyboard" or "gamepad".
        mode: what the input sets (:class:`IntentMode` value).
    """

    meshcat: object
    source: str = "keyboard"
    mode: str = IntentMode.VELOCITY.value


def intent_scale(mode: IntentMode, operator: Optional[OperatorConfig]):
    """(keyboard step, full scale) of the intent in ``mode``: m/s for
    ``velocity``, N for ``force`` (full scale: the operator's
    ``max_force``)."""
    if IntentMode(mode) is IntentMode.FORCE:
        return FORCE_STEP, float(operator.max_force)
    return SPEED_STEP, MAX_SPEED
