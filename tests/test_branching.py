"""Schedules run from shared beginnings give, schedule by schedule, the
bits of a run of their own, and simulate less than those runs."""

import numpy as np
import pytest

from roledrake.config import dump_scenario, load_scenario
from roledrake.experiments.branching import run_schedules, schedule_allocator
from roledrake.sweep import run_scenario


def _scenario(task, schedule, *overrides):
    return load_scenario(task=task, overrides=[
        "seed=3", "episodes=1", "visualization.record=false",
        *schedule_allocator(schedule), *overrides])


@pytest.mark.slow
@pytest.mark.parametrize("task, schedules, overrides", [
    # Whole 1-DOF installations: parting in the approach and the insertion.
    ("one_dof", [(0.4, 0.2, 0.1), (0.4, 0.2, 1.0), (0.4, 1.0, 0.1),
                 (0.4, 1.0, 1.0), (0.4, 0.2, 0.1)], ()),
    # The arm up to the opening's entrance, where they part, and beyond.
    ("arm", [(0.6, 0.2, 0.6), (0.6, 1.0, 0.6)], ("task.time_limit=3.5",)),
])
def test_each_schedule_gets_the_bits_of_its_own_run(task, schedules,
                                                    overrides):
    runs = run_schedules(dump_scenario(_scenario(task, schedules[0],
                                                 *overrides)), schedules)
    assert runs.episodes.keys() == set(schedules)
    durations = 0.0
    for schedule in dict.fromkeys(schedules):
        own = run_scenario(dump_scenario(_scenario(task, schedule,
                                                   *overrides)))
        np.testing.assert_equal(runs.episodes[schedule], own.episodes)
        durations += own.episodes[0]["ticks"] * 1e-3
    assert len({runs.episodes[s][0]["oes"] for s in set(schedules)}) == len(
        set(schedules))            # they did part
    assert runs.simulated < 0.9 * durations


def test_it_refuses_another_allocator_or_another_starting_role():
    fixed = load_scenario(task="one_dof", overrides=["allocator.kind=fixed"])
    with pytest.raises(ValueError, match="allocator.kind"):
        run_schedules(dump_scenario(fixed), [(0.4, 0.4, 0.4)])
    scenario = dump_scenario(_scenario("one_dof", (0.4, 0.2, 0.1)))
    with pytest.raises(ValueError, match="learning.schedule"):
        run_schedules(scenario, [(0.4, 0.2, 0.1), (0.2, 0.2, 0.1)])
