"""The same seed gives bit-identical trajectories and Q-tables in one
process, across processes and across executors; different seeds differ.
Print the figures with ``python -m pytest -s tests/test_reproducibility.py``.
"""

import itertools
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest

from roledrake.config import dump_scenario, load_scenario
from roledrake.runner import EpisodeRunner
from roledrake.sweep import run_scenario, run_sweep

SEEDS = (0, 1, 2, 3)


def _scenario(seed):
    return load_scenario(task="one_dof", overrides=[
        f"seed={seed}", "episodes=2", "task.time_limit=0.5",
        "learning.exploration=epsilon_greedy",   # uses the random source
        "visualization.record=false"])


def _assert_identical(a, b):
    np.testing.assert_equal(a.episodes, b.episodes)   # NaN == NaN here
    np.testing.assert_array_equal(a.q_table, b.q_table)
    assert len(a.series) == len(b.series) == 2
    for first, second in zip(a.series, b.series):
        assert first.keys() == second.keys()
        for name in first:
            np.testing.assert_array_equal(first[name], second[name])


def test_same_seed_same_bits_in_one_process_and_runner():
    scenario = _scenario(5)
    first, second = EpisodeRunner(scenario), EpisodeRunner(scenario)
    for episode in range(2):
        a, b = first.run_episode(episode), second.run_episode(episode)
        np.testing.assert_equal(a.summary(), b.summary())
        for name in a.series:
            np.testing.assert_array_equal(a.series[name], b.series[name])
    np.testing.assert_array_equal(first.q_table, second.q_table)
    assert (first.q_table != 0).any()


@pytest.mark.slow
def test_same_seed_same_bits_across_processes_and_executors():
    scenarios = [_scenario(seed) for seed in SEEDS]
    serial = [run_scenario(dump_scenario(s), keep_series=2)
              for s in scenarios]
    with ProcessPoolExecutor(2) as pool:
        processes = run_sweep(scenarios, executor=pool, keep_series=2)
    with ThreadPoolExecutor(2) as pool:
        threads = run_sweep(scenarios, executor=pool, keep_series=2)
    for a, b, c in zip(serial, processes, threads):
        _assert_identical(a, b)
        _assert_identical(a, c)
    # Different seeds differ: trajectories and the Q-tables learned.
    for a, b in itertools.combinations(serial, 2):
        assert not np.array_equal(a.series[0]["f_h"], b.series[0]["f_h"])
        assert not np.array_equal(a.q_table, b.q_table)
    print(f"\nseeds compared: {len(SEEDS)} seeds x 3 places (this process, "
          f"a process pool, a thread pool): bit-identical per seed; "
          f"{len(SEEDS) * (len(SEEDS) - 1) // 2} seed pairs all differ")
