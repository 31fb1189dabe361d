"""A phase-scheduled role: one alpha_1 per task phase (issue 10, item 7).

A reference, not a method: it is told where the panel is in the task (the
phases of :meth:`roledrake.task.TaskGeometry.phase`), which no real
allocator is. Every learning ``period`` it reads the panel position,
advances the phase (phases only move forward: transport -> approach ->
insertion, so a panel wobbling at a boundary does not switch back) and
holds ``learning.schedule``'s role for it. The best such schedule bounds
what an allocator that switches the role by phase could gain
(:mod:`roledrake.experiments.oracle`).

The schedule is a numeric parameter of the context, so one paused episode
can go on under several schedules (:mod:`roledrake.experiments.branching`).
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector

from roledrake.config import TASK_PHASES, LearningConfig
from roledrake.systems.allocator import _OWN, _ROLE, TabularRoleAllocator
from roledrake.task import TaskGeometry

# The scheduled allocator's own episode entry: the current phase index.
_PHASE = _OWN


class PhaseScheduledRoleAllocator(TabularRoleAllocator):
    """The human's role alpha_1 from the task phase the panel is in.

    It holds the Q-table of the scenario's shape unchanged, as the fixed
    role does, so runs, results and checkpoints keep one layout; it neither
    learns nor reads the cost.

    Input ports:
        panel_state: [p (n) m, v (n) m/s] of the panel reference point.

    Output ports:
        alpha: the human's role alpha_1 (1).
        phase: the current phase, an index into TASK_PHASES (1).

    Parameters:
        schedule: alpha_1 per phase, TASK_PHASES order (3); the default
            is ``config.schedule``. A change takes effect at the next
            learning instant.

    Args:
        config: ``schedule`` (one role per phase) and ``period`` (s).
        num_states: rows of the (unused) Q-table.
        geometry: the task, which defines the phases.
    """

    def __init__(self, config: LearningConfig, num_states: int,
                 geometry: TaskGeometry):
        super().__init__(config, num_states)
        schedule = self._checked(config.schedule)
        self._schedule = self.DeclareNumericParameter(BasicVector(schedule))
        self._geometry = geometry
        self._dim = geometry.dim
        self._panel_in = self.DeclareVectorInputPort("panel_state",
                                                     2 * self._dim)
        first = geometry.phase(geometry.start)
        self._initial_role = schedule[first]
        self._declare_episode(np.array([float(first)]))
        self.DeclareVectorOutputPort(
            "phase", 1, self._calc_phase,
            prerequisites_of_calc={self.discrete_state_ticket(self._episode)})

    @staticmethod
    def _checked(schedule) -> list:
        schedule = [float(role) for role in schedule]
        if len(schedule) != len(TASK_PHASES):
            raise ValueError(f"learning.schedule: one role per phase "
                             f"{TASK_PHASES} (got {schedule})")
        return schedule

    def set_schedule(self, context, schedule) -> None:
        """Holds ``schedule`` (alpha_1 per phase) from the next learning
        instant on (``context``: this system's)."""
        context.get_mutable_numeric_parameter(self._schedule).SetFromVector(
            self._checked(schedule))

    def phase(self, context) -> int:
        """The phase of the last learning instant, an index into
        TASK_PHASES (``context``: this system's)."""
        return int(context.get_discrete_state(self._episode)
                   .GetAtIndex(_PHASE))

    def _calc_phase(self, context, output: BasicVector):
        output.SetAtIndex(0, self.phase(context))

    def _step(self, context, discrete_state):
        position = self._panel_in.Eval(context)[:self._dim]
        if not np.isfinite(position).all():
            return self._refuse(context, "non-finite: role_allocator."
                                         "panel_state")
        episode = context.get_discrete_state(self._episode).get_value().copy()
        phase = max(int(episode[_PHASE]), self._geometry.phase(position))
        episode[_PHASE] = phase
        episode[_ROLE] = context.get_numeric_parameter(
            self._schedule).GetAtIndex(phase)
        discrete_state.set_value(self._episode, episode)
        return None
