"""Whole runs: a learning run's wall and CPU time and a sweep's rate (see
``benchmarks/run.py``), and how long each measurement runs."""

from __future__ import annotations

import dataclasses
import time
from collections import Counter
from typing import Dict, Optional

from roledrake.config import dump_scenario, load_scenario
from roledrake.sweep import run_scenario, run_sweep

from replay import scenario_for


@dataclasses.dataclass
class Settings:
    """How long each measurement runs."""

    time_limit: Optional[float]  # s per timed episode (None: the task's)
    learning_episodes: Optional[int]  # None: the scenario's
    learning_time_limit: Optional[float]
    sweep_runs: int
    sweep_time_limit: float
    soak_episodes: int
    soak_time_limit: float  # s per soak episode
    repeat: int



def learning_run(task: str, settings: Settings) -> Dict[str, float]:
    """Wall and CPU time (s) and ticks of a whole learning run in this
    process (CPU time is less sensitive to other jobs than wall time)."""
    scenario = scenario_for(task, settings.learning_time_limit,
                            settings.learning_episodes)
    cpu = time.process_time()
    result = run_scenario(dump_scenario(scenario))
    statuses = Counter(e["status"] for e in result.episodes)
    return {"episodes": len(result.episodes),
            "wall": result.wall_time, "cpu": time.process_time() - cpu,
            "ticks": sum(e["ticks"] for e in result.episodes),
            "statuses": ", ".join(f"{count} {status}" for status, count
                                  in statuses.most_common())}


def sweep_rate(task: str, workers: int, settings: Settings) -> float:
    """Ticks per second of ``run_sweep`` over ``sweep_runs`` seeds (pool
    start and diagram builds included)."""
    scenarios = [load_scenario(task=task, overrides=[
        f"seed={seed}", "episodes=1",
        f"task.time_limit={settings.sweep_time_limit}",
        "visualization.record=false"])
        for seed in range(settings.sweep_runs)]
    started = time.perf_counter()
    results = run_sweep(scenarios, workers=workers)
    wall = time.perf_counter() - started
    return sum(e["ticks"] for r in results for e in r.episodes) / wall

