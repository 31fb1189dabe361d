"""FuzzyQLearningRoleAllocator against hand-computed values."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator, SimulatorStatus

from roledrake.config import LearningConfig, load_scenario
from roledrake.runner import EpisodeRunner
from roledrake.systems import FuzzyQLearningRoleAllocator
from roledrake.systems.fuzzy_allocator import active_rules

# Two signals with three sets each: 9 rules, three roles.
FIRST = [0.25, 0.75, 0.0, 0.0, 1.0, 0.0]  # rules 1 (0.25) and 4 (0.75)
SECOND = [0.0, 0.5, 0.5, 0.0, 1.0, 0.0]  # rules 4 (0.5) and 7 (0.5)


def test_active_rules_are_products_of_memberships():
    rules, strengths = active_rules(np.array([[0.25, 0.75, 0.0],
                                              [0.0, 0.4, 0.6]]))
    # Rule index = set of signal 0 * 3 + set of signal 1.
    assert rules.tolist() == [1, 2, 4, 5]
    np.testing.assert_allclose(strengths, [0.1, 0.15, 0.3, 0.45])


def _allocator(frozen=False, update_rule="sarsa"):
    config = LearningConfig(actions=[0.2, 0.6, 1.0], initial_role=0.6,
                            learning_rate=0.5, discount=0.9, frozen=frozen,
                            update_rule=update_rule)
    allocator = FuzzyQLearningRoleAllocator(config, num_signals=2,
                                            num_sets=3)
    context = allocator.CreateDefaultContext()
    allocator.GetInputPort("uniform").FixValue(context, np.zeros(8))
    q = np.zeros((9, 3))
    q[4] = [-1.0, -0.5, -2.0]
    q[7] = [-0.2, -0.4, -0.1]
    allocator.set_learned_state(context, q)
    return allocator, context


def _step(allocator, context, memberships, cost):
    allocator.GetInputPort("memberships").FixValue(context, memberships)
    allocator.GetInputPort("cost").FixValue(context, [cost])
    context.SetDiscreteState(
        allocator.EvalUniquePeriodicDiscreteUpdate(context))
    return allocator.GetOutputPort("alpha").Eval(context)[0]


@pytest.mark.parametrize("update_rule", ["sarsa", "q_learning"])
def test_td_error_is_shared_by_firing_strength(update_rule):
    allocator, context = _allocator(update_rule=update_rule)
    # First step: x0 seen, the initial role acts in rules 1 and 4.
    assert _step(allocator, context, FIRST, 0.0) == pytest.approx(0.6)
    # Second step: rule 4 picks 0.6 (q = -0.5), rule 7 picks 1.0 (-0.1).
    alpha = _step(allocator, context, SECOND, 2.0)
    assert alpha == pytest.approx(0.5 * 0.6 + 0.5 * 1.0)
    # delta = r + gamma V(x') - Q(x0, a0)
    #       = -2 + 0.9 (0.5 (-0.5) + 0.5 (-0.1)) - 0.75 (-0.5) = -1.895;
    # both rules are greedy here, so SARSA and Q-learning agree.
    q = allocator.get_learned_state(context)
    assert q[1, 1] == pytest.approx(0.5 * 0.25 * -1.895)
    assert q[4, 1] == pytest.approx(-0.5 + 0.5 * 0.75 * -1.895)
    np.testing.assert_array_equal(q[7], [-0.2, -0.4, -0.1])
    # Only q[1, 1] changed outside the two rows set up front.
    assert np.count_nonzero(q) == 1 + 3 + 3


def test_frozen_acts_without_learning():
    allocator, context = _allocator(frozen=True)
    before = allocator.get_learned_state(context)
    _step(allocator, context, FIRST, 0.0)
    assert _step(allocator, context, SECOND, 2.0) == pytest.approx(0.8)
    np.testing.assert_array_equal(allocator.get_learned_state(context), before)


def test_ties_are_broken_by_the_uniform_samples():
    allocator, context = _allocator()
    _step(allocator, context, FIRST, 0.0)
    # Rule 1 has an all-zero row: u_pick = 0.9 picks the last tied role.
    allocator.GetInputPort("uniform").FixValue(
        context, [0.0, 0.9, 0.0, 0.0, 0, 0, 0, 0])
    alpha = _step(allocator, context, FIRST, 1.0)
    assert alpha == pytest.approx(0.25 * 1.0 + 0.75 * 0.6)


def test_fuzzy_allocator_in_the_loop_gives_continuous_roles():
    scenario = load_scenario(task="one_dof", overrides=[
        "episodes=1", "task.time_limit=0.6", "allocator.kind=fuzzy_q",
        "visualization.record=false"])
    runner = EpisodeRunner(scenario)
    result = runner.run()[0]
    alpha = result.series["alpha"]
    assert np.all((alpha >= 0.1 - 1e-12) & (alpha <= 1.0 + 1e-12))
    off_grid = ~np.isclose(alpha[:, None], scenario.learning.actions).any(1)
    assert off_grid.any()
    assert np.count_nonzero(runner.q_table) > 0


@pytest.mark.parametrize("port", ["memberships", "cost", "uniform"])
def test_non_finite_input_stops_and_keeps_q(port):
    allocator, context = _allocator()
    q_before = allocator.get_learned_state(context)
    values = {"memberships": np.array(SECOND), "cost": np.array([1.0]),
              "uniform": np.zeros(8)}
    values[port][-1] = np.inf if port == "cost" else np.nan
    for name, value in values.items():
        allocator.GetInputPort(name).FixValue(context, value)
    simulator = Simulator(allocator, context)
    status = simulator.AdvanceTo(0.05)
    assert status.reason() == (
        SimulatorStatus.ReturnReason.kReachedTerminationCondition)
    assert f"non-finite: role_allocator.{port}" in status.message()
    assert context.get_time() == 0.0
    np.testing.assert_array_equal(allocator.get_learned_state(context), q_before)
