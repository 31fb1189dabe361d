"""roledrake's own role learner, designed against the measured causes of
the paper learner's chattering (DESIGN.md: the crisp state changed at 72 %
of learning steps, and any state change could jump alpha_1 anywhere).

* the current role is part of the state, and an action moves it one step
  through the sorted roles, keeps it, or moves it one step the other way
  (Delta-alpha actions), so alpha_1 cannot jump;
* the reward charges ``switch_cost`` per role step moved;
* the features are filtered (first order, ``feature_time_constant``)
  before the fuzzy encoding, on fewer sets (``sets_per_signal``);
* the discount is given per second and raised to the learning period, so
  the horizon does not shrink with a shorter period;
* Q starts at ``initial_value`` (0 is optimistic, every reward being
  negative) with ``keep_prior`` added to "keep".
"""

from __future__ import annotations

import math

import numpy as np

from roledrake.config import (FEATURE_NAMES, FuzzyConfig, LearningConfig,
                              RoleLearnerConfig)
from roledrake.systems.allocator import (_LAST_COST, _OWN, _ROLE, _STARTED,
                                         TabularRoleAllocator, choose_action)
from roledrake.systems.fuzzy import FuzzyStateEncoder

# Actions: the role index moves by MOVES[a].
MOVES = (-1, 0, 1)
_KEEP = MOVES.index(0)
# Own episode entries: last state, last action, role index (in the sorted
# roles), then the filtered features.
_LAST_STATE, _LAST_ACTION, _ROLE_INDEX, _FEATURES = range(_OWN, _OWN + 4)


class RoleLearner(TabularRoleAllocator):
    """alpha_1 moved by at most one role step per learning period, learned.

    Input ports:
        signals: the four features (4), see ``CooperationFeatures``.
        cost: the running episode cost (OES so far) (1).
        uniform: two uniform samples in [0, 1) per step.

    Output ports:
        alpha: the human's role alpha_1 (1), one of ``learning.actions``.

    Args:
        config: this learner's settings.
        learning: actions, initial role, period, ``frozen``, update rule and
            exploration.
        fuzzy: the ranges of the features.
    """

    def __init__(self, config: RoleLearnerConfig, learning: LearningConfig,
                 fuzzy: FuzzyConfig):
        self._roles = np.sort(np.asarray(learning.actions, dtype=float))
        self._coder = FuzzyStateEncoder(
            [fuzzy.force_range, fuzzy.force_rate_range, fuzzy.position_range,
             fuzzy.acceleration_range], config.sets_per_signal)
        num_states = self._coder.num_states * self._roles.size
        initial_q = np.full((num_states, len(MOVES)), config.initial_value)
        initial_q[:, _KEEP] += config.keep_prior
        super().__init__(learning, num_states, num_columns=len(MOVES),
                         initial_q=initial_q)
        self._learner = config
        self._smoothing = 1.0 - math.exp(-learning.period
                                         / config.feature_time_constant)
        self._discount = config.discount_per_second ** learning.period
        self._signals_in = self.DeclareVectorInputPort("signals",
                                                       len(FEATURE_NAMES))
        self._cost_in = self.DeclareVectorInputPort("cost", 1)
        self._uniform_in = self.DeclareVectorInputPort("uniform", 2)
        start = int(np.flatnonzero(np.isclose(self._roles,
                                              self._initial_role))[0])
        self._declare_episode(np.concatenate([
            [0.0, _KEEP, start], np.zeros(len(FEATURE_NAMES))]))

    def _step(self, context, discrete_state):
        signals = self._signals_in.Eval(context)
        cost = self._cost_in.Eval(context)[0]
        u_explore, u_pick = self._uniform_in.Eval(context).tolist()
        for port, value in (("signals", signals.sum()), ("cost", cost),
                            ("uniform", u_explore + u_pick)):
            if not math.isfinite(value):
                return self._refuse(context, f"non-finite: role_allocator."
                                             f"{port}")
        # Drake fills discrete_state with the current state: the episode
        # entries are read there and written in place after the last
        # refusal.
        episode = discrete_state.get_mutable_value(self._episode)
        started = episode[_STARTED] > 0.5
        last = episode[_FEATURES:]
        features = last + (self._smoothing * (signals - last) if started
                           else signals - last)
        role_index = int(episode[_ROLE_INDEX])
        s_next = (self._coder.state_index(features) * self._roles.size
                  + role_index)
        columns = len(MOVES)
        if started:
            q = discrete_state.get_mutable_value(self._q)
            q_next = q[s_next * columns:(s_next + 1) * columns]
            a_next = choose_action(q_next, u_explore, u_pick, self._epsilon)
            if self._learns:
                s, a = int(episode[_LAST_STATE]), int(episode[_LAST_ACTION])
                moved = abs(role_index - (s % self._roles.size))
                reward = (-(cost - episode[_LAST_COST])
                          - self._learner.switch_cost * moved)
                refused = self._learn_entry(
                    context, q, s * columns + a, reward, self._discount,
                    self._learner.learning_rate, q_next, a_next)
                if refused is not None:
                    return refused
            role_index = min(max(role_index + MOVES[a_next], 0),
                             self._roles.size - 1)
        else:
            a_next = _KEEP  # s0 observed; the initial role acts
        episode[_STARTED], episode[_LAST_COST] = 1.0, cost
        episode[_LAST_STATE], episode[_LAST_ACTION] = s_next, a_next
        episode[_ROLE_INDEX] = role_index
        episode[_ROLE] = self._roles[role_index]
        episode[_FEATURES:] = features
        return None
