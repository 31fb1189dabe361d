"""A saved run's learned policy scored frozen (greedy, no learning) on new
seeds: the same runs as the reproduction's greedy evaluation of a learned
Q-table (``learning.mode: frozen``), so the run's own seed gives back that
evaluation's scores bit for bit. And the best fixed role of a scenario, the
reference line of the learning curve."""

from __future__ import annotations

import csv
import io
import math
from concurrent.futures import Executor
from typing import Callable, Dict, Optional, Sequence, Tuple

import numpy as np

from roledrake.config import LearningMode, Scenario, load_scenario
from roledrake.results import (EPISODE_COLUMNS, EPISODE_FIELDS, RunResult,
                               SavedRun)
from roledrake.sweep import run_sweep


def evaluation_scenario(scenario: Scenario, seed: int,
                        episodes: int) -> Scenario:
    """``scenario`` greedy on a fixed Q-table for ``episodes``
    installations of ``seed``, without recording."""
    return load_scenario(base=scenario, overrides=[
        f"seed={seed}", f"episodes={episodes}",
        f"learning.mode={LearningMode.FROZEN}",
        "visualization.record=false"])


def evaluate(run: SavedRun, seeds: Sequence[int], episodes: int,
             executor: Optional[Executor] = None, workers: int = 2,
             on_done: Optional[Callable[[int], None]] = None
             ) -> Dict[int, RunResult]:
    """Scores ``run``'s Q-table frozen on each seed, one run per seed (on
    ``executor``, or a pool of ``workers`` processes); results by seed.
    ``on_done(index)`` is called as each seed's run finishes."""
    scenarios = [evaluation_scenario(run.scenario, seed, episodes)
                 for seed in seeds]
    results = run_sweep(scenarios, executor=executor, workers=workers,
                        q_tables=[run.q_table] * len(scenarios),
                        on_done=on_done)
    return dict(zip(seeds, results))


def evaluation_csv(results: Dict[int, RunResult]) -> str:
    """One row per seed and episode (1-based): the seed, then the columns
    of episodes.csv."""
    stream = io.StringIO()
    writer = csv.writer(stream)
    writer.writerow(("seed", *EPISODE_COLUMNS))
    for seed, result in results.items():
        for index, episode in enumerate(result.episodes):
            row = {**episode, "episode": index + 1,
                   "reached": int(episode["reached"])}
            writer.writerow([seed, *(row[name] for name in EPISODE_FIELDS)])
    return stream.getvalue()


def best_fixed_role(scenario: Scenario, episodes: int, workers: int = 2,
                    on_done: Optional[Callable[[int], None]] = None
                    ) -> Tuple[float, Dict[str, float]]:
    """Runs each of ``learning.actions`` as a fixed role for ``episodes``
    installations of the scenario's seed; returns the role (alpha_1) of
    the lowest mean OES and its means of OES, THF (``thf_integral``, N s),
    TJerk (``tjerk_integral``, m/s^2) and completion time (s, reached
    installations only; NaN if none)."""
    roles = list(scenario.learning.actions)
    scenarios = [load_scenario(base=scenario, overrides=[
        f"episodes={episodes}", f"learning.mode={LearningMode.FIXED}",
        f"learning.fixed_role={role!r}", "visualization.record=false"])
        for role in roles]
    results = run_sweep(scenarios, workers=workers, on_done=on_done)
    oes = [np.mean([e["oes"] for e in r.episodes]) for r in results]
    best = int(np.argmin(oes))
    means = {}
    for name in ("oes", "thf_integral", "tjerk_integral", "completion_time"):
        values = np.array([e[name] for e in results[best].episodes], float)
        finite = values[np.isfinite(values)]
        means[name] = float(finite.mean()) if finite.size else math.nan
    return roles[best], means
