"""Room to win (issue 10, item 7): the best phase schedule beside the best
fixed role.

A schedule holds one alpha_1 per task phase (transport, approach,
insertion; ``learning.mode: schedule``,
:mod:`roledrake.systems.phase_schedule`). The oracle is the schedule with
the lowest mean OES on training seeds; it is scored on held-out seeds beside
the best fixed role, chosen on the same training seeds (the scenario's
defaults otherwise: the nominal operator). It is told the
phase, which no allocator is: it bounds what switching the role by phase
could gain on this bench, it is not a method.

Search: ``exhaustive`` tries every schedule of the actions (6^3 = 216 for
the paper's); ``coordinate`` starts from the best fixed role and, phase by
phase, tries every action with the other two phases held, keeping a
strictly better schedule, until a pass over the three phases changes
nothing. Every schedule runs as one (a constant one gives the fixed
role's bits: ``tests/test_phase_schedule.py``), and schedules that hold the
same role in the starting phase share their runs' beginnings
(:mod:`roledrake.experiments.branching`): the same bits as a run each.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from concurrent.futures import Executor
from typing import Dict, List, Sequence, Tuple

import numpy as np

from roledrake.config import (TASK_PHASES, LearningMode, Scenario,
                              dump_scenario, load_scenario)
from roledrake.experiments.branching import run_schedules, schedule_mode
from roledrake.experiments.presets import (TASK_NAMES, OracleSearch,
                                           OracleSize)
from roledrake.stats import Estimate, mean_ci, paired_difference
from roledrake.sweep import pool_size
from roledrake.task import TaskGeometry

Schedule = Tuple[float, ...]  # alpha_1 per phase, TASK_PHASES order


@dataclasses.dataclass
class OracleResult:
    """The oracle on one task.

    Attributes:
        task: "arm" or "one_dof".
        size: how it was searched.
        train: mean training OES of every schedule tried.
        best_fixed: the fixed role with the lowest training OES.
        oracle: the schedule with the lowest training OES.
        fixed_test, oracle_test: mean OES per held-out seed.
        compute_time: summed wall time of its runs in the workers (s).
    """

    task: str
    size: OracleSize
    train: Dict[Schedule, float]
    best_fixed: float
    oracle: Schedule
    fixed_test: np.ndarray
    oracle_test: np.ndarray
    compute_time: float

    @property
    def fixed(self) -> Estimate:
        """Held-out OES of the best fixed role (mean, 95 % CI)."""
        return mean_ci(self.fixed_test)

    @property
    def scheduled(self) -> Estimate:
        """Held-out OES of the oracle schedule (mean, 95 % CI)."""
        return mean_ci(self.oracle_test)

    @property
    def difference(self) -> Estimate:
        """Paired OES(oracle) - OES(best fixed) over the held-out seeds."""
        return paired_difference(self.oracle_test, self.fixed_test)

    @property
    def relative(self) -> Estimate:
        """Paired OES(oracle) / OES(best fixed) - 1 over the held-out
        seeds."""
        return mean_ci(self.oracle_test / self.fixed_test - 1.0)


def schedule_overrides(schedule: Schedule) -> Tuple[str, ...]:
    """The overrides that run ``schedule``: a constant one as the fixed
    role."""
    if len(set(schedule)) == 1:
        return (f"learning.mode={LearningMode.FIXED}",
                f"learning.fixed_role={schedule[0]:g}")
    return schedule_mode(schedule)


def schedule_text(schedule: Schedule) -> str:
    """``(0.2, 0.4, 0.6)`` for a schedule."""
    return "(" + ", ".join(f"{role:g}" for role in schedule) + ")"


class _Scores:
    """Mean OES per seed of schedules on one task, each run once."""

    def __init__(self, task: str, size: OracleSize, extra: Sequence[str],
                 executor: Executor):
        self._task, self._size, self._extra = task, size, tuple(extra)
        self._executor = executor
        geometry = TaskGeometry(load_scenario(task=task,
                                              overrides=self._extra).task)
        self._first = geometry.phase(geometry.start)
        self._oes: Dict[Tuple[Schedule, int], float] = {}
        # Mean training OES of every schedule tried, in the order tried.
        self.tried: Dict[Schedule, float] = {}
        self.compute_time = 0.0

    def _scenario(self, schedule: Schedule, seed: int) -> Scenario:
        return load_scenario(task=self._task, overrides=[
            f"seed={seed}", f"episodes={self._size.episodes}",
            "visualization.record=false", *self._extra,
            *schedule_mode(schedule)])

    def per_seed(self, schedules: Sequence[Schedule],
                 seeds: Sequence[int]) -> Dict[Schedule, np.ndarray]:
        """OES per seed of each schedule (runs the missing ones at once:
        per seed and starting role, in as many jobs as the executor has
        workers, each sharing its schedules' beginnings)."""
        missing = list(dict.fromkeys(
            (schedule, seed) for schedule in schedules for seed in seeds
            if (schedule, seed) not in self._oes))
        groups: Dict[Tuple[int, float], List[Schedule]] = {}
        for schedule, seed in missing:
            groups.setdefault((seed, schedule[self._first]), []).append(
                schedule)
        jobs = [(seed, chunk) for (seed, _), group in groups.items()
                for chunk in _chunks(group, math.ceil(
                    pool_size(self._executor) * len(group) / len(missing)))]
        futures = [self._executor.submit(
            run_schedules, dump_scenario(self._scenario(chunk[0], seed)),
            chunk) for seed, chunk in jobs]
        for (seed, chunk), future in zip(jobs, futures):
            runs = future.result()
            self.compute_time += runs.wall_time
            for schedule in chunk:
                self._oes[schedule, seed] = float(np.mean(
                    [episode["oes"] for episode in runs.episodes[schedule]]))
        return {schedule: np.array([self._oes[schedule, seed]
                                    for seed in seeds])
                for schedule in schedules}

    def train(self, schedules: Sequence[Schedule]) -> Dict[Schedule, float]:
        """Mean training OES of each schedule (inf if not finite, so a
        failed run is never chosen)."""
        means = {schedule: float(np.mean(values)) for schedule, values in
                 self.per_seed(schedules, self._size.train_seeds).items()}
        self.tried.update(means)
        return {schedule: value if math.isfinite(value) else math.inf
                for schedule, value in means.items()}


def _chunks(items: list, parts: int) -> List[list]:
    """``items`` in ``parts`` (at most one per item) runs of consecutive
    items, their sizes differing by at most one."""
    parts = min(max(parts, 1), len(items))
    size, extra = divmod(len(items), parts)
    bounds = [part * size + min(part, extra) for part in range(parts + 1)]
    return [items[start:end] for start, end in zip(bounds, bounds[1:])]


def _coordinate_descent(scores: _Scores, start: Schedule,
                        actions: Sequence[float]) -> Schedule:
    current = start
    changed = True
    while changed:
        changed = False
        for phase in range(len(TASK_PHASES)):
            candidates = [current[:phase] + (role,) + current[phase + 1:]
                          for role in actions]
            train = scores.train(candidates)
            best = min(candidates, key=train.get)
            if train[best] < train[current]:
                current, changed = best, True
    return current


def oracle_installations(size: OracleSize) -> int:
    """Installations of :func:`run_oracle`'s search and held-out scoring:
    exact for the exhaustive search, but for one run fewer per held-out
    seed when the oracle is the best fixed role; for coordinate descent,
    the constant schedules and two passes over the phases (it stops after
    one pass without change)."""
    actions, phases = len(size.actions), len(TASK_PHASES)
    schedules = (actions ** phases if size.search == OracleSearch.EXHAUSTIVE
                 else actions + 2 * phases * (actions - 1))
    return size.episodes * (schedules * len(size.train_seeds)
                            + 2 * len(size.test_seeds))


def run_oracle(task: str, size: OracleSize, executor: Executor,
               extra: Sequence[str] = ()) -> OracleResult:
    """Chooses the best fixed role and the best schedule on the training
    seeds and scores both on the held-out seeds.

    Args:
        task: "arm" or "one_dof".
        size: seeds, episodes, actions and search.
        executor: where the runs go (through ``run_sweep``).
        extra: overrides of every run (e.g. a time limit).
    """
    scores = _Scores(task, size, extra, executor)
    actions = tuple(size.actions)
    constants = [(role,) * len(TASK_PHASES) for role in actions]
    if OracleSearch.parse(size.search, "oracle.search") is (
            OracleSearch.EXHAUSTIVE):
        candidates = list(itertools.product(actions,
                                            repeat=len(TASK_PHASES)))
        train = scores.train(candidates)
        fixed = min(constants, key=train.get)
        oracle = min(candidates, key=train.get)
    else:
        train = scores.train(constants)
        fixed = min(constants, key=train.get)
        oracle = _coordinate_descent(scores, fixed, actions)
    test = scores.per_seed([fixed, oracle], size.test_seeds)
    return OracleResult(
        task=task, size=size, train=scores.tried, best_fixed=fixed[0],
        oracle=oracle,
        fixed_test=test[fixed], oracle_test=test[oracle],
        compute_time=scores.compute_time)


def oracle_table(results: Sequence[OracleResult]) -> List[Dict[str, str]]:
    """One row per task: the best fixed role and the oracle, each chosen
    on the training seeds, with their held-out OES (mean [95 % CI])."""
    return [{
        "task": TASK_NAMES[r.task],
        "search (training seeds)": f"{r.size.search}: {len(r.train)} "
                                   f"schedules ({len(r.size.train_seeds)})",
        "held-out seeds": len(r.size.test_seeds),
        "best fixed alpha_1": f"{r.best_fixed:g}",
        "OES best fixed": r.fixed.text(),
        "oracle (" + ", ".join(TASK_PHASES) + ")": schedule_text(r.oracle),
        "OES oracle": r.scheduled.text(),
        "oracle − best fixed": r.difference.text(),
        "oracle / best fixed − 1": r.relative.text(2),
        "compute (s)": f"{r.compute_time:.0f}"} for r in results]
