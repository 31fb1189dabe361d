"""The paper's learner with Delta-alpha actions (``learning.action_form:
delta``) and with the 1 s discount of its ablation, worked by hand
(docs/guide/allocators.md)."""

import pytest

from roledrake.config import q_table_shape
from roledrake.config import ConfigError, LearningConfig, load_scenario
from roledrake.systems.allocator import QLearningRoleAllocator

from conftest import step_discrete


def _feed(learner, context, state, cost, uniform=(0.5, 0.9)):
    learner.GetInputPort("fuzzy_state").FixValue(context, [state])
    learner.GetInputPort("cost").FixValue(context, [cost])
    learner.GetInputPort("uniform").FixValue(context, list(uniform))
    step_discrete(learner, context)
    return learner.GetOutputPort("alpha").Eval(context)[0]


def test_delta_actions_by_hand():
    # Roles sorted: [0.1, 0.4, 0.8]; the initial 0.4 is index 1. Five
    # fuzzy states x 3 roles = 15 rows (fuzzy state x 3 + role index).
    config = LearningConfig(actions=[0.4, 0.1, 0.8], initial_role=0.4,
                            action_form="delta")
    learner = QLearningRoleAllocator(config, 5)
    context = learner.CreateDefaultContext()
    assert learner.get_learned_state(context).shape == (15, 3)
    lr, gamma = 0.95, 0.9
    # s0 = 2 x 3 + 1 = 7 observed; the initial role acts.
    assert _feed(learner, context, 2, 0.0) == 0.4
    # Q(7) all 0: a three-way tie, the pick 0.9 takes "up" (index 2);
    # Q(7, keep) += 0.95 (-10 + 0.9 x 0).
    assert _feed(learner, context, 2, 10.0) == 0.8
    q = learner.get_learned_state(context)
    assert q[7, 1] == pytest.approx(lr * -10.0, rel=1e-12)
    # Now in row 2 x 3 + 2 = 8; "up" again is clipped at the top role.
    assert _feed(learner, context, 2, 14.0) == 0.8
    assert learner.get_learned_state(context)[7, 2] == pytest.approx(
        lr * -4.0, rel=1e-12)
    # Fuzzy state 0 at role 0.8: row 2; the pick 0.1 takes "down".
    assert _feed(learner, context, 0, 15.0, uniform=(0.5, 0.1)) == 0.4
    assert learner.get_learned_state(context)[8, 2] == pytest.approx(
        lr * -1.0, rel=1e-12)
    # A bootstrap: Q(7) = [-1, -9.5, -3.8], greedy "down" (no tie);
    # Q(2, down) = 0.95 (-2 + 0.9 x -1); alpha_1 one step down to 0.1.
    q = learner.get_learned_state(context)
    q[7, 0] = -1.0
    learner.set_learned_state(context, q)
    assert _feed(learner, context, 2, 17.0) == 0.1
    assert learner.get_learned_state(context)[2, 0] == pytest.approx(
        lr * (-2.0 + gamma * -1.0), rel=1e-12)


def test_delta_actions_move_one_step_at_most():
    config = LearningConfig(action_form="delta")   # the paper's 6 roles
    learner = QLearningRoleAllocator(config, 4)
    context = learner.CreateDefaultContext()
    roles = sorted(config.actions)
    last, cost = 0.4, 0.0
    for step in range(60):
        cost += (step * 7919) % 13
        alpha = _feed(learner, context, step % 4, cost,
                      uniform=(0.5, (step * 0.37) % 1.0))
        assert abs(roles.index(alpha) - roles.index(last)) <= 1
        last = alpha


def test_frozen_delta_actions_learn_nothing():
    config = LearningConfig(action_form="delta", frozen=True)
    learner = QLearningRoleAllocator(config, 5)
    context = learner.CreateDefaultContext()
    for cost in (0.0, 5.0, 9.0):
        _feed(learner, context, 1, cost)
    assert not learner.get_learned_state(context).any()


def test_the_discount_of_the_1_s_horizon_by_hand():
    # Absolute actions [0.2, 0.4], discount 0.99 per 10 ms period: a
    # horizon period / (1 - discount) of 1 s.
    config = LearningConfig(actions=[0.2, 0.4], initial_role=0.4,
                            discount=0.99, update_rule="q_learning")
    assert config.period / (1 - config.discount) == pytest.approx(1.0)
    learner = QLearningRoleAllocator(config, 3)
    context = learner.CreateDefaultContext()
    learner.set_learned_state(context, [[0, 0], [-2.0, -1.0], [0, 0]])
    _feed(learner, context, 0, 0.0)               # s0 = 0, a0 = 0.4
    # Q(0, 0.4) += 0.95 (-3 + 0.99 max Q(1, .) = -1).
    assert _feed(learner, context, 1, 3.0) == 0.4
    assert learner.get_learned_state(context)[0, 1] == pytest.approx(
        0.95 * (-3.0 + 0.99 * -1.0), rel=1e-12)


def test_action_form_is_checked_and_sizes_the_q_table():
    with pytest.raises(ConfigError, match=r"^learning\.action_form: must be "
                                          r"one of \['absolute', 'delta'\]"):
        load_scenario(task="one_dof", overrides=["learning.action_form=up"])
    paper = load_scenario(task="one_dof",
                          overrides=["allocator.kind=q_learning"])
    assert paper.learning.action_form == "absolute"
    assert q_table_shape(paper) == (625, 6)
    delta = load_scenario(task="one_dof", overrides=[
        "allocator.kind=q_learning", "learning.action_form=delta"])
    assert q_table_shape(delta) == (625 * 6, 3)
