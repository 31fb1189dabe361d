"""Role allocation by tabular Q-learning (Algorithm 1, decision 4).

Every ``period`` (the paper's 100 Hz, k = 10 control ticks) the allocator
observes the crisp fuzzy state s' and the reward of Eq. 10, the negative of
the cost accumulated since its last step, updates Q(s, a) and picks the next
role alpha_1 = A[a']. The Q-table is Drake state: it survives between
episodes when the runner carries it over (the learned state of
:mod:`roledrake.systems.contract`).
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from roledrake.config import (MIN_HUMAN_ROLE, ActionForm, Exploration,
                              LearningConfig, UpdateRule)

# The episode bookkeeping both allocators share, at the head of their
# episode state: whether a first step has been taken, the cost at the last
# step, the current role; each allocator's own entries follow from _OWN.
_STARTED, _LAST_COST, _ROLE, _OWN = range(4)
# The crisp allocator's own entries (with Delta-alpha actions, then the
# index of the current role in the sorted roles).
_LAST_STATE, _LAST_ACTION, _ROLE_INDEX = range(_OWN, _OWN + 3)
# Delta-alpha actions: the role index moves by MOVES[a].
MOVES = (-1, 0, 1)
_KEEP = MOVES.index(0)


def choose_action(q_row: np.ndarray, u_explore: float, u_pick: float,
                  epsilon: float) -> int:
    """Greedy action with ties broken at random; epsilon-greedy if > 0.

    Args:
        q_row: Q(s, .) for the state.
        u_explore, u_pick: two uniform samples in [0, 1).
        epsilon: probability of a uniformly random action.
    """
    values = q_row.tolist()  # a handful of floats: lists beat numpy here
    if u_explore < epsilon:
        return min(int(u_pick * len(values)), len(values) - 1)
    top = max(values)
    best = [action for action, value in enumerate(values) if value == top]
    return best[min(int(u_pick * len(best)), len(best) - 1)]


def td_target(reward: float, discount: float, q_next: np.ndarray,
              next_action: int, rule: UpdateRule) -> float:
    """r + gamma Q(s', a') (SARSA form) or r + gamma max Q(s', .); a
    ``rule`` that is not an :class:`UpdateRule` raises ValueError."""
    bootstrap = (q_next[next_action] if UpdateRule(rule) is UpdateRule.SARSA
                 else max(q_next.tolist()))
    return reward + discount * bootstrap


class TabularRoleAllocator(LeafSystem):
    """What the role allocators share: the role values, the policy settings
    and the Q-table (num_states x columns), held as Drake state.

    Args:
        config: actions, exploration and ``frozen``.
        num_states: rows of the Q-table.
        num_columns: its columns (default: one per action).
        initial_q: Q before learning, num_states x columns (default: 0).
    """

    def __init__(self, config: LearningConfig, num_states: int,
                 num_columns: Optional[int] = None,
                 initial_q: Optional[np.ndarray] = None):
        super().__init__()
        self._learns = not config.frozen
        self._update_rule = UpdateRule.parse(config.update_rule,
                                             "learning.update_rule")
        exploration = Exploration.parse(config.exploration,
                                        "learning.exploration")
        self._actions = np.asarray(config.actions, dtype=float)
        if not np.all((self._actions >= MIN_HUMAN_ROLE)
                      & (self._actions <= 1.0)):
            raise ValueError(f"learning.actions: every role alpha_1 must lie "
                             f"in [{MIN_HUMAN_ROLE}, 1] (got {self._actions})")
        self._config = config
        self.num_states = num_states
        self._initial_action = int(np.flatnonzero(
            np.isclose(self._actions, config.initial_role))[0])
        self._epsilon = (config.epsilon
                         if exploration is Exploration.EPSILON_GREEDY else 0.0)
        self._initial_role = config.initial_role
        self._columns = (self._actions.size if num_columns is None
                         else num_columns)
        self._q = self.DeclareDiscreteState(
            np.zeros(num_states * self._columns) if initial_q is None
            else np.asarray(initial_q, dtype=float).ravel())

    @property
    def actions(self) -> np.ndarray:
        """The role values alpha_1 the allocator chooses from."""
        return self._actions.copy()

    @property
    def learned_state_index(self):
        """Index of the discrete state group that holds Q (num_states x
        columns, row-major); the allocator never writes a non-finite value
        into it."""
        return self._q

    def get_learned_state(self, context) -> np.ndarray:
        """Copy of Q, shape (num_states, columns)."""
        return context.get_discrete_state(self._q).get_value().reshape(
            self.num_states, self._columns).copy()

    def set_learned_state(self, context, q_table: np.ndarray) -> None:
        """Writes Q, shape (num_states, columns), into ``context``."""
        q_table = np.asarray(q_table, dtype=float)
        expected = (self.num_states, self._columns)
        if q_table.shape != expected:
            raise ValueError(f"Q-table shape {q_table.shape} != {expected}")
        context.get_mutable_discrete_state(self._q).SetFromVector(
            q_table.ravel())

    def _declare_episode(self, own: np.ndarray) -> None:
        """Declares the episode state (the shared entries, then the
        subclass's ``own`` initial values), the subclass's periodic
        ``_step`` (unless the role is fixed) and the ``alpha`` output."""
        shared = np.zeros(_OWN)
        shared[_ROLE] = self._initial_role
        self._episode = self.DeclareDiscreteState(np.append(shared, own))
        self.DeclarePeriodicDiscreteUpdateEvent(self._config.period, 0.0,
                                                self._step)
        self.DeclareVectorOutputPort(
            "alpha", 1, self._calc_alpha,
            prerequisites_of_calc={self.discrete_state_ticket(self._episode)})

    def _calc_alpha(self, context, output: BasicVector):
        output.SetAtIndex(0, context.get_discrete_state(
            self._episode).GetAtIndex(_ROLE))

    def _learn_entry(self, context, q: np.ndarray, index: int,
                     reward: float, discount: float, learning_rate: float,
                     q_next: np.ndarray, a_next: int
                     ) -> Optional[EventStatus]:
        """Moves ``q[index]`` one TD step (this allocator's update rule) in
        ``q``, the Q-table of the update's ``discrete_state`` (which Drake
        fills with the current state before an update); a non-finite value
        is refused instead (the returned status), else None."""
        target = td_target(reward, discount, q_next, a_next,
                           self._update_rule)
        value = q[index] + learning_rate * (target - q[index])
        if not math.isfinite(value):
            return self._refuse(context, "non-finite: role_allocator Q "
                                         "update")
        q[index] = value
        return None

    def _refuse(self, context, reason: str) -> EventStatus:
        """Stops the episode with Q and the role unchanged."""
        return EventStatus.ReachedTermination(
            self, f"{reason} at t = {context.get_time():.3f} s")


class QLearningRoleAllocator(TabularRoleAllocator):
    """The human's role alpha_1 chosen by Q-learning over fuzzy states.

    Input ports:
        fuzzy_state: crisp fuzzy state index (1).
        cost: the running episode cost (OES so far) (1); the reward of a
            step is minus its increase since the previous step.
        uniform: two uniform samples in [0, 1) per step (a RandomSource),
            for exploration and for breaking ties.

    Output ports:
        alpha: the human's role alpha_1 (1).

    With ``learning.action_form: delta`` an action moves alpha_1 one
    step down the sorted actions, keeps it or moves it one step up, and
    the Q-table has one row per fuzzy state and current role (row
    s x roles + role index) and three columns; the default ``absolute``
    is the paper's.

    Args:
        config: actions, learning rate, discount, rules, action form and
            ``frozen``.
        num_states: size of the fuzzy state space (625 in the paper).
    """

    def __init__(self, config: LearningConfig, num_states: int):
        self._delta = (ActionForm.parse(config.action_form,
                                        "learning.action_form")
                       is ActionForm.DELTA)
        self._fuzzy_states = num_states
        self._roles = np.sort(np.asarray(config.actions, dtype=float))
        if self._delta:
            # One row per fuzzy state and current role (row s * roles +
            # role index), one column per move.
            super().__init__(config, num_states * self._roles.size,
                             num_columns=len(MOVES))
        else:
            super().__init__(config, num_states)
        self._state_in = self.DeclareVectorInputPort("fuzzy_state", 1)
        self._cost_in = self.DeclareVectorInputPort("cost", 1)
        self._uniform_in = self.DeclareVectorInputPort("uniform", 2)
        if self._delta:
            # After the shared entries: last state, last action (keep),
            # the current role's index in the sorted roles.
            start = int(np.flatnonzero(np.isclose(self._roles,
                                                  self._initial_role))[0])
            self._declare_episode(np.array([0.0, _KEEP, start]))
        else:
            # After the shared entries: last state, last action.
            self._declare_episode(np.array([0.0, self._initial_action]))

    def _step(self, context, discrete_state):
        # A few pydrake calls and plain floats: each call into Drake costs
        # about 2 us, numpy on a handful of values about 1 us.
        observed = self._state_in.Eval(context)[0]
        cost = self._cost_in.Eval(context)[0]
        u_explore, u_pick = self._uniform_in.Eval(context).tolist()
        for port, value in (("fuzzy_state", observed), ("cost", cost),
                            ("uniform", u_explore + u_pick)):
            if not math.isfinite(value):
                return self._refuse(context, f"non-finite: role_allocator."
                                             f"{port}")
        s_next = int(round(observed))
        if not 0 <= s_next < self._fuzzy_states:
            return self._refuse(context, f"invalid: role_allocator."
                                         f"fuzzy_state = "
                                         f"{observed} outside 0..."
                                         f"{self._fuzzy_states - 1}")
        # Drake fills discrete_state with the current state: the episode
        # entries are read and written in place, after the last refusal.
        episode = discrete_state.get_mutable_value(self._episode)
        columns = self._columns
        if self._delta:
            # Delta-alpha: the state is (fuzzy state, current role), an
            # action moves the role index by MOVES[a] (clipped to the
            # sorted roles); reward and update as the paper's.
            role_index = int(episode[_ROLE_INDEX])
            s_next = s_next * self._roles.size + role_index
        if episode[_STARTED] < 0.5:
            # First step: s0 observed, the initial role a0 already acts.
            episode[_LAST_STATE], episode[_STARTED] = s_next, 1.0
            episode[_LAST_COST] = cost
            return None
        q = discrete_state.get_mutable_value(self._q)
        q_next = q[s_next * columns:(s_next + 1) * columns]
        a_next = choose_action(q_next, u_explore, u_pick, self._epsilon)
        assert 0 <= a_next < columns, a_next  # alpha_1 stays an action
        if self._learns:
            reward = -(cost - episode[_LAST_COST])
            s, a = int(episode[_LAST_STATE]), int(episode[_LAST_ACTION])
            refused = self._learn_entry(
                context, q, s * columns + a, reward, self._config.discount,
                self._config.learning_rate, q_next, a_next)
            if refused is not None:
                return refused
        if self._delta:
            role_index = min(max(role_index + MOVES[a_next], 0),
                             self._roles.size - 1)
            episode[_ROLE_INDEX] = role_index
            role = self._roles[role_index]
        else:
            role = self._actions[a_next]
        episode[_LAST_STATE], episode[_LAST_ACTION] = s_next, a_next
        episode[_LAST_COST], episode[_ROLE] = cost, role
        return None
