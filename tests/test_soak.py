"""The soak harness counts episodes, failures and memory."""

import pytest

from roledrake.config import load_scenario
from roledrake.soak import rss_mb, soak


def test_soak_runs_consecutive_episodes_and_reports_memory():
    scenario = load_scenario(task="one_dof", overrides=[
        "task.time_limit=0.05", "visualization.record=false"])
    seen = []
    result = soak(scenario, 12, progress=lambda r: seen.append(r.episode))
    assert seen == list(range(12))
    assert result.episodes == 12 and result.failures == 0
    assert result.statuses == {"time limit": 12}
    assert 10 < result.rss_start_mb <= rss_mb() + 1
    assert result.rss_growth_mb == pytest.approx(
        result.rss_end_mb - result.rss_start_mb)
    assert result.wall_time > 0


def test_a_failing_episode_is_counted():
    scenario = load_scenario(task="one_dof", overrides=[
        "task.time_limit=0.3", "visualization.record=false",
        "admittance.max_force=0.5", "admittance.max_saturation_time=0.05"])
    result = soak(scenario, 2)
    assert result.failures == 2
    assert all(status.startswith("diverged") for status in result.statuses)
