"""The operator's plan: which movement it makes next, and when.

Minimum-jerk movements (Flash & Hogan 1985) from where the operator
perceives the panel to a sub-goal: fast to the opening's entrance, then
slowly into the opening to the target; corrective sub-movements when a
movement ends off its goal, timed by Fitts' law (Fitts 1954), with endpoint
scatter proportional to movement length (``docs/reference/operator.md``).

The plan is a vector ``[p_a (n), p_b (n), t_a, duration, goal, phase]``:
the movement runs from ``p_a`` to ``p_b`` over ``duration`` s from ``t_a``
(on the plan's clock: the time itself unless the pace adapts).
:class:`OperatorPlanner` decides once per planning period (the learning
period): a movement that has run its course is followed by the next one
at the first planning instant after, up to one period late.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from roledrake.config import OperatorConfig
from roledrake.task import TaskGeometry

# Goals of the operator's plan, in order.
GOAL_ENTRANCE, GOAL_TARGET = 0, 1
# No planned movement, nor a hold at the goal, is shorter than this (s).
MIN_MOVEMENT_DURATION = 0.3


def plan_size(dim: int) -> int:
    """Length of the plan vector for ``dim`` axes."""
    return 2 * dim + 4


def planned_duration(distance: float, mean_speed: float) -> float:
    """Duration (s) of a movement over ``distance`` m at ``mean_speed``."""
    return max(distance / mean_speed, MIN_MOVEMENT_DURATION)


def first_plan(operator: OperatorConfig, geometry: TaskGeometry
               ) -> np.ndarray:
    """The transport from the start to the entrance, not yet scattered."""
    start = geometry.start
    transport = float(np.linalg.norm(geometry.entrance - start))
    return np.concatenate([start, geometry.entrance, [
        0.0, planned_duration(transport, operator.transport_speed),
        GOAL_ENTRANCE, 0.0]])


def aim(operator: OperatorConfig, goal: np.ndarray, origin: np.ndarray,
        noise: np.ndarray) -> np.ndarray:
    """The scattered endpoint (m) of a movement from ``origin`` to
    ``goal``, from standard normal ``noise`` (n)."""
    distance = float(np.linalg.norm(goal - origin))
    return goal + operator.aim_error * distance * noise


def fitts_duration(operator: OperatorConfig, geometry: TaskGeometry,
                   distance: float) -> float:
    """Duration (s) of a corrective sub-movement over ``distance`` m."""
    width = 2.0 * geometry.tolerance
    bits = np.log2(max(2.0 * distance / width, 1.0))
    return operator.fitts_intercept + operator.fitts_slope * bits


def next_plan(operator: OperatorConfig, geometry: TaskGeometry,
              plan: np.ndarray, now: float, perceived: np.ndarray,
              aim_noise: np.ndarray) -> np.ndarray:
    """The movement after ``plan``, starting at ``now`` (plan clock, s)
    from the ``perceived`` panel position (m)."""
    n = geometry.dim
    goal_index = int(plan[2 * n + 2])
    phase = plan[2 * n + 3]
    if goal_index == GOAL_ENTRANCE:
        error = float(np.linalg.norm(geometry.entrance - perceived))
        if error <= operator.alignment_tolerance:
            goal_index, phase = GOAL_TARGET, 1.0
            goal = geometry.target
            distance = float(np.linalg.norm(goal - perceived))
            duration = planned_duration(distance, operator.insertion_speed)
        else:
            goal = geometry.entrance
            duration = fitts_duration(operator, geometry, error)
    else:
        goal = geometry.target
        error = float(np.linalg.norm(goal - perceived))
        if error <= geometry.tolerance:
            return np.concatenate([goal, goal, [
                now, MIN_MOVEMENT_DURATION, goal_index, phase]])
        duration = fitts_duration(operator, geometry, error)
    return np.concatenate([perceived,
                           aim(operator, goal, perceived, aim_noise),
                           [now, duration, goal_index, phase]])


def has_run_its_course(plan: np.ndarray, now: float, dim: int) -> bool:
    """True once ``now`` (plan clock, s) is at or past the movement's
    end."""
    return now - plan[2 * dim] >= plan[2 * dim + 1]


class OperatorPlanner(LeafSystem):
    """The operator's plan, updated once per ``period``.

    Input ports:
        perceived: the panel position ``feedback_delay`` s ago, less the
            start (n) m.
        aim_noise: standard normal samples (n), the scatter of a newly
            planned endpoint.
        clock: (pace adaptation only) the plan's clock (s).

    Output ports:
        plan: the current movement (see the module docstring).
        phase: 0 while transporting, 1 in the precision phase.

    Args:
        operator: the operator (its variant applied).
        geometry: the task the operator has in mind.
        period: planning period (s), the learning period.
        paced: read the plan's clock from ``clock`` instead of the time.
    """

    def __init__(self, operator: OperatorConfig, geometry: TaskGeometry,
                 period: float, paced: bool):
        super().__init__()
        n = geometry.dim
        self._operator, self._geometry, self._n = operator, geometry, n
        self._perceived = self.DeclareVectorInputPort("perceived", n)
        self._aim_noise = self.DeclareVectorInputPort("aim_noise", n)
        self._clock = (self.DeclareVectorInputPort("clock", 1) if paced
                       else None)
        self._plan = self.DeclareDiscreteState(first_plan(operator,
                                                          geometry))
        self._phase = self.DeclareDiscreteState(1)
        self.DeclareInitializationDiscreteUpdateEvent(self._aim_first)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareStateOutputPort("plan", self._plan)
        self.DeclareStateOutputPort("phase", self._phase)

    def plan(self, context) -> np.ndarray:
        """The current plan (``context``: this system's)."""
        return context.get_discrete_state(self._plan).get_value()

    def set_plan(self, context, plan) -> None:
        """Replaces the current plan and its phase."""
        context.SetDiscreteState(self._plan, plan)
        context.SetDiscreteState(self._phase, [plan[2 * self._n + 3]])

    def _aim_first(self, context, discrete_state):
        """At initialization, scatters the first movement's endpoint."""
        n = self._n
        plan = self.plan(context).copy()
        plan[n:2 * n] = aim(self._operator, self._geometry.entrance,
                            plan[:n], self._aim_noise.Eval(context))
        discrete_state.set_value(self._plan, plan)

    def _update(self, context, discrete_state):
        n = self._n
        now = (self._clock.Eval(context)[0] if self._clock is not None
               else context.get_time())
        plan = self.plan(context)
        if not has_run_its_course(plan, now, n):
            return
        perceived = self._perceived.Eval(context) + self._geometry.start
        plan = next_plan(self._operator, self._geometry, plan, now,
                         perceived, self._aim_noise.Eval(context))
        discrete_state.set_value(self._plan, plan)
        discrete_state.set_value(self._phase, [plan[2 * n + 3]])

