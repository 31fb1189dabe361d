"""Microseconds per 1 kHz tick of (a) the bare station, (b) the full
diagram, (c) (b) with Meshcat recording and (b) built from the plain
reference systems (see ``benchmarks/run.py``)."""

from __future__ import annotations

import time
from typing import Dict

from pydrake.trajectories import PiecewisePolynomial

from roledrake.config import Scenario
from roledrake.runner import EpisodeRunner
from roledrake.testing import REFERENCE_SYSTEMS
from roledrake.output.visualization import start_meshcat

from replay import replay_duration
from station import time_station


def episode_tick_us(runner: EpisodeRunner, record: bool = False) -> float:
    """Microseconds per tick of episode 0 on ``runner``."""
    started = time.perf_counter()
    result = runner.run_episode(0, record=record)
    return (time.perf_counter() - started) / result.ticks * 1e6


def tick_costs(scenario: Scenario, motion: PiecewisePolynomial,
               repeat: int) -> Dict[str, float]:
    """(a), (b), (c) and (b) built from the plain reference systems, in
    microseconds per tick, each the best of ``repeat`` runs taken in turn
    (the least disturbed by other jobs)."""
    runners = {"full": EpisodeRunner(scenario),
               "recorded": EpisodeRunner(scenario, meshcat=start_meshcat()),
               "plain": EpisodeRunner(scenario, systems=REFERENCE_SYSTEMS)}
    times = {"bare": [], **{name: [] for name in runners}}
    for _ in range(repeat):
        times["bare"].append(time_station(
            scenario.task, scenario.time_step,
            duration=replay_duration(motion, scenario), motion=motion))
        for name, runner in runners.items():
            times[name].append(episode_tick_us(
                runner, record=name == "recorded"))
    return {name: min(values) for name, values in times.items()}


