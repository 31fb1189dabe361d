import dataclasses

import numpy as np
import pytest

from roledrake.config import LearningConfig
from roledrake.systems import QLearningRoleAllocator
from roledrake.systems.allocator import choose_action

from conftest import step_discrete


def _allocator(**changes):
    config = dataclasses.replace(LearningConfig(), **changes)
    allocator = QLearningRoleAllocator(config, num_states=4)
    context = allocator.CreateDefaultContext()
    return allocator, context


def _fix(allocator, context, state, cost, uniform=(0.5, 0.0)):
    allocator.GetInputPort("fuzzy_state").FixValue(context, [state])
    allocator.GetInputPort("cost").FixValue(context, [cost])
    allocator.GetInputPort("uniform").FixValue(context, list(uniform))


def _alpha(allocator, context):
    return allocator.GetOutputPort("alpha").Eval(context)[0]


def test_first_step_keeps_the_initial_role():
    allocator, context = _allocator()
    _fix(allocator, context, state=2, cost=0.0)
    step_discrete(allocator, context)
    assert _alpha(allocator, context) == 0.4
    assert not allocator.get_learned_state(context).any()


def test_one_q_update_by_hand():
    allocator, context = _allocator()
    q = np.zeros((4, 6))
    q[3] = [-1.0, -0.5, -2.0, -3.0, -0.7, -0.9]   # best action in s'=3: 1
    q[2, 2] = -4.0
    allocator.set_learned_state(context, q)
    _fix(allocator, context, state=2, cost=10.0)
    step_discrete(allocator, context)   # s = 2, a = index of 0.4 = 2
    _fix(allocator, context, state=3, cost=16.0)
    step_discrete(allocator, context)
    # r = -(16 - 10) = -6; a' = argmax Q(3, .) = 1 (alpha 0.2)
    # Q(2, 2) = -4 + 0.95 * (-6 + 0.9 * (-0.5) - (-4)) = -6.3275
    updated = allocator.get_learned_state(context)
    assert updated[2, 2] == pytest.approx(-6.3275)
    q[2, 2] = updated[2, 2]
    np.testing.assert_array_equal(updated, q)   # nothing else changed
    assert _alpha(allocator, context) == 0.2


def test_ties_are_broken_by_the_uniform_sample():
    row = np.array([0.0, -1.0, 0.0, 0.0, -2.0, 0.0])  # ties: 0, 2, 3, 5
    assert choose_action(row, 0.5, 0.0, 0.0) == 0
    assert choose_action(row, 0.5, 0.3, 0.0) == 2
    assert choose_action(row, 0.5, 0.6, 0.0) == 3
    assert choose_action(row, 0.5, 0.99, 0.0) == 5
    # epsilon-greedy: u_explore below epsilon picks uniformly over all.
    assert choose_action(row, 0.05, 0.7, 0.1) == 4


@pytest.mark.parametrize("rule, expected", [
    # a' explored = 5 (Q = -3); greedy max over s' = -0.5
    ("sarsa", -4 + 0.95 * (-6 + 0.9 * (-3.0) + 4)),
    ("q_learning", -4 + 0.95 * (-6 + 0.9 * (-0.5) + 4)),
])
def test_update_rules_differ_under_exploration(rule, expected):
    allocator, context = _allocator(update_rule=rule,
                                    exploration="epsilon_greedy", epsilon=1.0)
    q = np.zeros((4, 6))
    q[3] = [-1.0, -0.5, -2.0, -3.0, -0.7, -3.0]
    q[2, 2] = -4.0
    allocator.set_learned_state(context, q)
    _fix(allocator, context, state=2, cost=10.0)
    step_discrete(allocator, context)
    _fix(allocator, context, state=3, cost=16.0, uniform=(0.0, 0.99))
    step_discrete(allocator, context)
    assert allocator.get_learned_state(context)[2, 2] == pytest.approx(expected)
    assert _alpha(allocator, context) == 1.0


def test_frozen_acts_greedily_without_learning():
    allocator, context = _allocator(frozen=True)
    q = np.zeros((4, 6))
    q[1] = -1.0
    q[1, 4] = -0.1
    allocator.set_learned_state(context, q)
    _fix(allocator, context, state=0, cost=0.0)
    step_discrete(allocator, context)
    _fix(allocator, context, state=1, cost=5.0)
    step_discrete(allocator, context)
    np.testing.assert_array_equal(allocator.get_learned_state(context), q)
    assert _alpha(allocator, context) == 0.8


def test_q_table_shape_is_checked():
    allocator, context = _allocator()
    with pytest.raises(ValueError, match="shape"):
        allocator.set_learned_state(context, np.zeros((3, 6)))
