"""roledrake's zone bandit: one role per position zone, learned from the
cost accrued in that zone (docs/guide/allocators.md, "zone_bandit").

The paper's learner credits each 10 ms learning step with that step's
cost and must propagate it over 625 fuzzy states; a role held in one
place of the task pays off, or not, over seconds. This learner assigns
credit where the role acted:

* **zone**: the fuzzy set of the position feature with the largest
  membership (the position block of the ``memberships`` input:
  ``fuzzy.sets_per_signal`` zones over ``fuzzy.position_range``). It is a
  published signal of the paper's state, not the task phase, and the
  learner is told nothing of the geometry.
* in one installation each zone holds one role, chosen when the panel
  first enters the zone; the cost (OES) accrued while the panel is in the
  zone is that role's outcome there.
* after the installation, the outcome of each zone visited updates that
  zone's mean cost of the role (the learned state: mean cost and count
  per zone and role).
* learning (``learning.frozen: false``): in every zone every role is tried
  ``zone_bandit.tries`` times, least tried first, the zones in orders
  shifted against each other so that their tries do not pair up; after
  that, the role of the lowest mean cost, whose mean goes on being
  updated. Frozen: the role of the lowest mean cost (the initial role in a
  zone where nothing was tried).
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from roledrake.config import (FEATURE_NAMES, FuzzyConfig, LearningConfig,
                              ZoneBanditConfig)

# Episode state: started (0/1), cost at the last step, the current role,
# the current zone, then per zone the action index chosen (-1: none yet)
# and the cost accrued in it.
_STARTED, _LAST_COST, _ROLE, _ZONE, _OWN = range(5)
_POSITION = FEATURE_NAMES.index("position")


class ZoneBandit(LeafSystem):
    """alpha_1 held per position zone, learned per zone from its cost.

    Input ports:
        memberships: fuzzy membership degrees, signal by signal (4 x
            ``fuzzy.sets_per_signal``).
        cost: the running episode cost, OES so far (1).

    Output ports:
        alpha: the human's role alpha_1 (1), one of ``learning.actions``.

    Args:
        config: the number of tries of each role in each zone.
        learning: actions, initial role, period and ``frozen``.
        fuzzy: the number of sets per signal (the zones).
    """

    def __init__(self, config: ZoneBanditConfig, learning: LearningConfig,
                 fuzzy: FuzzyConfig):
        super().__init__()
        self._learns = not learning.frozen
        self._actions = np.asarray(learning.actions, dtype=float)
        self._zones = fuzzy.sets_per_signal
        self._tries = config.tries
        self._initial = int(np.flatnonzero(np.isclose(
            self._actions, learning.initial_role))[0])
        shape = self._zones * self._actions.size
        # Mean cost per (zone, action), then the count of its outcomes.
        self._table = self.DeclareDiscreteState(np.zeros(2 * shape))
        self._episode = self.DeclareDiscreteState(np.concatenate([
            [0.0, 0.0, learning.initial_role, -1.0],
            np.full(self._zones, -1.0), np.zeros(self._zones)]))
        self._memberships_in = self.DeclareVectorInputPort(
            "memberships", len(FEATURE_NAMES) * self._zones)
        self._cost_in = self.DeclareVectorInputPort("cost", 1)
        self.DeclarePeriodicDiscreteUpdateEvent(learning.period, 0.0,
                                                self._step)
        self.DeclareVectorOutputPort(
            "alpha", 1, self._calc_alpha,
            prerequisites_of_calc={self.discrete_state_ticket(self._episode)})

    @property
    def learned_state_index(self):
        """Index of the discrete state group that holds the learned table;
        the learner never writes a non-finite value into it."""
        return self._table

    def get_learned_state(self, context) -> np.ndarray:
        """The table, shape (2 zones, actions): mean cost per zone and
        action, then the count of outcomes, with the installation so far
        folded in when learning (the runner reads it when an installation
        ends)."""
        table = context.get_discrete_state(self._table).get_value().reshape(
            2 * self._zones, self._actions.size).copy()
        if not self._learns:
            return table
        episode = context.get_discrete_state(self._episode).get_value()
        means, counts = table[:self._zones], table[self._zones:]
        chosen = episode[_OWN:_OWN + self._zones]
        accrued = episode[_OWN + self._zones:]
        for zone in np.flatnonzero(chosen >= 0):
            action = int(chosen[zone])
            counts[zone, action] += 1.0
            means[zone, action] += ((accrued[zone] - means[zone, action])
                                    / counts[zone, action])
        return table

    def set_learned_state(self, context, table: np.ndarray) -> None:
        """Writes the table, shape (2 zones, actions), into ``context``."""
        table = np.asarray(table, dtype=float)
        expected = (2 * self._zones, self._actions.size)
        if table.shape != expected:
            raise ValueError(f"zone_bandit table shape {table.shape} != "
                             f"{expected}")
        if not np.isfinite(table).all() or (table[self._zones:] < 0).any():
            raise ValueError("zone_bandit table: non-finite values or "
                             "negative counts")
        context.get_mutable_discrete_state(self._table).SetFromVector(
            table.ravel())

    def _calc_alpha(self, context, output: BasicVector):
        output.SetAtIndex(0, context.get_discrete_state(
            self._episode).GetAtIndex(_ROLE))

    def _choose(self, context, zone: int) -> int:
        """The action for ``zone`` on entering it."""
        table = context.get_discrete_state(self._table).get_value().reshape(
            2 * self._zones, self._actions.size)
        means, counts = table[zone], table[self._zones + zone]
        size = self._actions.size
        if self._learns and counts.min() < self._tries:
            # Least tried first; among those, zone z starts its order at
            # action 2 z, so that neighbouring zones do not pair up.
            order = [(counts[a], (a - 2 * zone) % size) for a in range(size)]
            return min(range(size), key=order.__getitem__)
        tried = np.flatnonzero(counts > 0)
        if tried.size == 0:
            return self._initial
        return int(tried[np.argmin(means[tried])])

    def _step(self, context, discrete_state):
        episode = context.get_discrete_state(self._episode).get_value().copy()
        memberships = self._memberships_in.Eval(context)
        cost = self._cost_in.Eval(context)[0]
        if not (math.isfinite(cost) and np.isfinite(memberships).all()):
            return EventStatus.ReachedTermination(
                self, f"non-finite: role_allocator input at t = "
                      f"{context.get_time():.3f} s")
        position = memberships[_POSITION * self._zones:
                               (_POSITION + 1) * self._zones]
        zone = int(np.argmax(position))
        chosen = episode[_OWN:_OWN + self._zones]
        accrued = episode[_OWN + self._zones:]
        if episode[_STARTED] > 0.5:
            accrued[int(episode[_ZONE])] += cost - episode[_LAST_COST]
        if chosen[zone] < 0:
            chosen[zone] = self._choose(context, zone)
        episode[_STARTED], episode[_LAST_COST] = 1.0, cost
        episode[_ZONE], episode[_ROLE] = zone, self._actions[int(
            chosen[zone])]
        discrete_state.set_value(self._episode, episode)
        return None
