"""A sweep gives the same results whichever executor runs it, and the
learning log a run returns is what a logged rerun of it sees."""

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from roledrake.config import dump_scenario, load_scenario
from roledrake.sweep import run_scenario, run_sweep


def _scenarios():
    return [load_scenario(task="one_dof", overrides=[
        f"seed={seed}", "episodes=2", "task.time_limit=1.0",
        "visualization.record=false"]) for seed in (0, 1)]


def _same(a, b):
    np.testing.assert_equal(a.episodes, b.episodes)  # NaN == NaN here
    np.testing.assert_array_equal(a.q_table, b.q_table)


@pytest.mark.slow
def test_process_pool_and_dask_match_serial():
    from distributed import Client, LocalCluster
    scenarios = _scenarios()
    serial = [run_scenario(dump_scenario(s), keep_series=1)
              for s in scenarios]
    pooled = run_sweep(scenarios, workers=2, keep_series=1)
    assert len(run_scenario(dump_scenario(scenarios[0]),
                            keep_series=5).series) == 2
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, \
            Client(cluster) as client:
        on_dask = run_sweep(scenarios, executor=client.get_executor(),
                            keep_series=1)
    for a, b, c in zip(serial, pooled, on_dask):
        for other in (b, c):
            _same(a, other)
            np.testing.assert_array_equal(a.series[0]["alpha"],
                                          other.series[0]["alpha"])
    assert serial[0].episodes[0]["oes"] != serial[1].episodes[0]["oes"]


@pytest.mark.slow
def test_any_executor_and_starting_q_table():
    scenarios = _scenarios()[:1]
    learned = run_sweep(scenarios, workers=1)[0]
    with ThreadPoolExecutor(1) as pool:
        again = run_sweep(scenarios, executor=pool)[0]
    _same(learned, again)
    frozen = load_scenario(task="one_dof", overrides=[
        "episodes=1", "task.time_limit=1.0", "learning.frozen=true",
        "visualization.record=false"])
    evaluated = run_sweep([frozen], workers=1,
                          q_tables=[learned.q_table])[0]
    np.testing.assert_array_equal(evaluated.q_table, learned.q_table)


@pytest.mark.slow
def test_learning_log_is_what_a_logged_rerun_sees():
    """The learning log a run returns through a process pool is the
    features log and alpha_1 series that validity.run reads after each
    episode of the same scenario, so the trace is the same."""
    from roledrake.experiments import validity
    from roledrake.experiments.mechanism import learning_trace
    scenario = _scenarios()[0]
    [logged, plain] = run_sweep([scenario, scenario], workers=2,
                                learning_logs=[True, False])
    assert plain.learning_log is None
    _same(logged, plain)
    signals = []
    rerun = validity.run(scenario, scenario.episodes, signals)
    assert len(logged.learning_log) == scenario.episodes == 2
    for episode, result, features in zip(logged.learning_log, rerun,
                                         signals):
        assert episode["signals"].shape == (features.shape[0], 4)
        assert features.shape[0] > 50
        np.testing.assert_array_equal(episode["signals"], features)
        np.testing.assert_array_equal(episode["alpha"],
                                      result.series["alpha"])
    traced = learning_trace(scenario, logged.learning_log)
    expected = learning_trace(scenario, [
        {"signals": features, "alpha": result.series["alpha"]}
        for result, features in zip(rerun, signals)])
    for name in ("state_change_rate", "switch_rate", "untried_share"):
        np.testing.assert_array_equal(getattr(traced, name),
                                      getattr(expected, name))


def test_learning_log_of_a_run_without_features_is_refused():
    fixed = load_scenario(task="one_dof", overrides=[
        "episodes=1", "task.time_limit=0.1", "allocator.kind=fixed",
        "visualization.record=false"])
    with pytest.raises(ValueError, match="learning_log"):
        run_scenario(dump_scenario(fixed), learning_log=True)
    with pytest.raises(ValueError, match="learning_logs: 2 given"):
        run_sweep([fixed], workers=1, learning_logs=[True, False])
