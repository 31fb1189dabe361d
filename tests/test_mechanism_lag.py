"""The learning trace: its action convention (the role that acted after
learning step k is the alpha_1 log's sample k + ACTION_LAG), checked on a
greedy run of a learned table, where the role must be the table's argmax
in the logged state wherever that argmax is unique; and its arithmetic on
a hand-made log."""

import numpy as np
import pytest

from roledrake.experiments import validity
from roledrake.experiments.mechanism import (ACTION_LAG, encoder_of,
                                             learning_trace)
from roledrake.runner import EpisodeRunner


def _agreement(lag, states, alpha, table, actions):
    steps = min(states.size, alpha.size - lag)
    rows = table[states[:steps]]
    ordered = np.sort(rows, axis=1)
    unique = ordered[:, -1] > ordered[:, -2]
    best = actions[np.argmax(rows, axis=1)]
    return float(np.mean(np.isclose(best, alpha[lag:lag + steps])[unique]))


@pytest.mark.slow
def test_the_role_after_a_step_is_the_next_alpha_sample():
    limit = ["task.time_limit=2.5"]
    learner = EpisodeRunner(validity.scenario_for("one_dof", [], limit))
    for episode in range(2):
        learner.run_episode(episode)
    greedy = validity.scenario_for("one_dof", [], [
        *limit, "learning.frozen=true"])
    runner = EpisodeRunner(greedy, q_table=learner.q_table)
    result = runner.run_episode(0)
    log = runner.system.logs["signals"].FindLog(
        runner.simulator.get_context())
    encoder = encoder_of(greedy)
    states = np.array([encoder.state_index(f) for f in log.data().T])
    actions = np.asarray(greedy.learning.actions, dtype=float)
    table = np.asarray(learner.q_table).reshape(encoder.num_states, -1)
    at_lag = _agreement(ACTION_LAG, states, result.series["alpha"], table,
                        actions)
    at_zero = _agreement(0, states, result.series["alpha"], table, actions)
    assert at_lag > 0.97
    assert at_lag > at_zero


def test_learning_trace_counts_states_switches_and_untried_actions():
    # Installation 1: 12 steps in one state, the role after step k the
    # k-th action in turn, so the state has an untried action until all 6
    # were taken (steps 0-5). Installation 2: two states alternating, the
    # role held at 0.4: the new state has untried actions at both visits.
    scenario = validity.scenario_for("one_dof", [])
    fuzzy = scenario.fuzzy
    ranges = [fuzzy.force_range, fuzzy.force_rate_range,
              fuzzy.position_range, fuzzy.acceleration_range]
    low = np.array([r[0] for r in ranges])
    high = np.array([r[1] for r in ranges])
    encoder = encoder_of(scenario)
    assert encoder.state_index(low) != encoder.state_index(high)
    actions = list(scenario.learning.actions)
    assert len(actions) == 6
    first = {"signals": np.tile(low, (12, 1)),
             "alpha": np.array([0.4] + [actions[k % 6] for k in range(12)])}
    second = {"signals": np.array([low, high, low, high]),
              "alpha": np.full(5, 0.4)}
    trace = learning_trace(scenario, [first, second])
    np.testing.assert_allclose(trace.state_change_rate, [0.0, 1.0])
    np.testing.assert_allclose(trace.switch_rate, [1.0, 0.0])
    np.testing.assert_allclose(trace.untried_share, [6 / 12, 2 / 4])
