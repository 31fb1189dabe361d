"""Role allocation by fuzzy Q-learning (Glorennec & Jouffe 1997).

The crisp allocator (:mod:`roledrake.systems.allocator`) keeps one Q row per
combination of each signal's strongest set and picks one of six roles. Here
every rule whose sets all fire takes part, weighted by its firing strength
phi_i, the product of its sets' membership degrees (normalised to sum to 1):

* each active rule i picks its own action a_i from its row q[i, .] (greedy,
  ties broken at random, or epsilon-greedy, as the crisp allocator);
* the role is continuous: alpha_1 = sum_i phi_i A[a_i];
* Q(x, a) = sum_i phi_i q[i, a_i]; the value of the next state is
  V(x') = sum_j phi'_j q[j, a'_j] (SARSA form) or sum_j phi'_j max q[j, .];
* the TD error delta = r + gamma V(x') - Q(x, a) (Q from the current table)
  is shared out by firing strength: q[i, a_i] += lr phi_i delta.

The rule table has the crisp allocator's shape (625 x 6 in the paper), so
the runner carries it over between episodes in the same way.

Glorennec, P. Y., Jouffe, L. (1997). Fuzzy Q-learning. Proc. 6th IEEE Int.
Conf. on Fuzzy Systems, 659-662.
"""

from __future__ import annotations

import itertools
import math
from typing import Tuple

import numpy as np

from roledrake.config import LearningConfig, UpdateRule
from roledrake.systems.allocator import (_LAST_COST, _OWN, _ROLE, _STARTED,
                                         TabularRoleAllocator, choose_action)


def active_rules(memberships: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Rules that fire and their normalised strengths.

    Args:
        memberships: degrees, shape (signals, sets).

    Returns:
        (rule indices as in
        :func:`~roledrake.systems.fuzzy.crisp_state`, strengths summing to 1),
        only rules with a strength above zero.
    """
    num_sets = memberships.shape[1]
    # Plain floats: the strength of a rule is its degrees multiplied in
    # signal order, as np.prod does.
    firing = [[(chosen, degree) for chosen, degree in enumerate(row)
               if degree > 0] for row in memberships.tolist()]
    rules, strengths = [], []
    for combination in itertools.product(*firing):
        rule, strength = 0, 1.0
        for chosen, degree in combination:
            rule = rule * num_sets + chosen
            strength *= degree
        rules.append(rule)
        strengths.append(strength)
    strengths = np.asarray(strengths)
    return np.asarray(rules, dtype=int), strengths / strengths.sum()


class FuzzyQLearningRoleAllocator(TabularRoleAllocator):
    """The human's role alpha_1 from all firing rules of the fuzzy state.

    Input ports:
        memberships: signals * sets membership degrees (the
            ``FuzzyStateEncoder``'s output), signal by signal.
        cost: the running episode cost (OES so far) (1); the reward of a
            step is minus its increase since the previous step.
        uniform: two uniform samples in [0, 1) per possible active rule
            (2 * 2^signals), for exploration and for breaking ties.

    Output ports:
        alpha: the human's role alpha_1 (1), continuous in [min A, max A].

    Args:
        config: actions, learning rate, discount, rules and ``frozen``.
        num_signals: signals of the fuzzy state (the paper's 4).
        num_sets: triangular sets per signal (the paper's 5).
    """

    def __init__(self, config: LearningConfig, num_signals: int,
                 num_sets: int):
        super().__init__(config, num_sets ** num_signals)
        self._num_signals, self._num_sets = num_signals, num_sets
        # With triangular sets at most two sets of each signal fire.
        self.max_rules = 2 ** num_signals
        # Q . 0 is NaN exactly when an entry of Q is NaN or infinite.
        self._zeros = np.zeros(self.num_states * self._actions.size)

        self._memberships_in = self.DeclareVectorInputPort(
            "memberships", num_signals * num_sets)
        self._cost_in = self.DeclareVectorInputPort("cost", 1)
        self._uniform_in = self.DeclareVectorInputPort("uniform",
                                                       2 * self.max_rules)
        # After the shared entries: rules (R), strengths (R), actions (R).
        self._declare_episode(np.zeros(3 * self.max_rules))

    def _unpack(self, episode: np.ndarray):
        r = self.max_rules
        rules = episode[_OWN:_OWN + r].astype(int)
        strengths = episode[_OWN + r:_OWN + 2 * r]
        actions = episode[_OWN + 2 * r:].astype(int)
        return rules, strengths, actions

    def _pack(self, episode: np.ndarray, rules, strengths, actions) -> None:
        r, n = self.max_rules, len(rules)
        episode[_OWN:] = 0.0
        episode[_OWN:_OWN + n] = rules
        episode[_OWN + r:_OWN + r + n] = strengths
        episode[_OWN + 2 * r:_OWN + 2 * r + n] = actions

    def _step(self, context, discrete_state):
        memberships = self._memberships_in.Eval(context).reshape(
            self._num_signals, self._num_sets)
        cost = self._cost_in.Eval(context)[0]
        uniform = self._uniform_in.Eval(context)
        for port, value in (("memberships", memberships.sum()),
                            ("cost", cost), ("uniform", uniform.sum())):
            if not np.isfinite(value):
                return self._refuse(context, f"non-finite: role_allocator."
                                             f"{port}")
        rules, strengths = active_rules(memberships)
        # Drake fills discrete_state with the current state: Q and the
        # episode entries are read there and written in place, after the
        # last refusal.
        episode = discrete_state.get_mutable_value(self._episode)
        q = discrete_state.get_mutable_value(self._q).reshape(
            self.num_states, self._actions.size)
        if episode[_STARTED] < 0.5:
            # First step: x0 observed, the initial role acts in every rule.
            actions = np.full(rules.size, self._initial_action)
        else:
            uniform = uniform.tolist()
            actions = np.array([
                choose_action(q[rule], uniform[2 * k], uniform[2 * k + 1],
                              self._epsilon)
                for k, rule in enumerate(rules.tolist())], dtype=int)
            if self._learns:
                refused = self._update(context, q, episode, cost, rules,
                                       strengths, actions)
                if refused is not None:
                    return refused
            episode[_ROLE] = float(strengths @ self._actions[actions])
        episode[_STARTED], episode[_LAST_COST] = 1.0, cost
        self._pack(episode, rules, strengths, actions)
        return None

    def _update(self, context, q: np.ndarray, episode: np.ndarray,
                cost: float, rules: np.ndarray, strengths: np.ndarray,
                actions: np.ndarray):
        """The TD update of the previous step's rules, in ``q``; a Q-table
        that would not be finite is refused instead (the returned status,
        ``q`` unchanged), else None."""
        last_rules, last_strengths, last_actions = self._unpack(episode)
        reward = -(cost - episode[_LAST_COST])
        if self._update_rule is UpdateRule.SARSA:
            next_value = strengths @ q[rules, actions]
        else:
            next_value = strengths @ q[rules].max(axis=1)
        q_taken = last_strengths @ q[last_rules, last_actions]
        delta = reward + self._config.discount * next_value - q_taken
        steps = self._config.learning_rate * last_strengths * delta
        # Only the rules that fired move (padding entries have strength 0
        # and would add nothing); they are distinct.
        moved = [(rule, action, q[rule, action] + step) for rule, action,
                 step, strength in zip(last_rules.tolist(),
                                       last_actions.tolist(), steps.tolist(),
                                       last_strengths.tolist())
                 if strength != 0.0]
        if not (all(math.isfinite(value) for _, _, value in moved)
                and math.isfinite(q.ravel() @ self._zeros)):
            return self._refuse(context, "non-finite: role_allocator Q "
                                         "update")
        for rule, action, value in moved:
            q[rule, action] = value
        return None
