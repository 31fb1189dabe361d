"""Room to win: the best phase schedule beside the best fixed role.

A schedule holds one alpha_1 per task phase (transport, approach,
insertion; ``allocator.kind: schedule``,
:mod:`roledrake.systems.phase_schedule`). The oracle is the schedule with
the lowest mean OES over its training units (operators x seeds, each with
``episodes`` installations); the best fixed role is the constant schedule
of the lowest training OES, chosen on the same units. Both are then scored
on held-out units. The oracle is told the phase, which no allocator is: it
bounds what switching the role by phase could gain on this bench, it is
not a method.

Search: ``exhaustive`` tries every schedule of the actions (6^3 = 216 for
the paper's); ``coordinate`` starts from the best fixed role and, phase by
phase, tries every action with the other two phases held, keeping a
strictly better schedule, until a pass over the three phases changes
nothing (:func:`coordinate_on_table` runs it on an exhaustive search's
table, to show whether it finds the exhaustive optimum). Every schedule
runs as one (a constant one gives the fixed role's bits:
``tests/test_phase_schedule.py``), and schedules that hold the same role in
the starting phase share their runs' beginnings
(:mod:`roledrake.experiments.branching`).

A search is kept in a result file (:mod:`roledrake.experiments.oracle_cache`)
keyed by the hash of its training scenarios and of roledrake's code; a
search whose key has a file is read back instead of run again, and so are
its held-out scores.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from concurrent.futures import Executor
from typing import Callable, Dict, List, Sequence, Tuple

import numpy as np

from roledrake.config import (TASK_PHASES, AllocatorKind, Scenario,
                              dump_scenario, load_scenario)
from roledrake.experiments import oracle_cache
from roledrake.experiments.branching import run_schedules, schedule_allocator
from roledrake.experiments.presets import (TASK_NAMES, OracleSearch,
                                           OracleSize, Overrides)
from roledrake.experiments.stats import Estimate, bootstrap_ci, ratio_ci
from roledrake.sweep import pool_size
from roledrake.task import TaskGeometry

Schedule = Tuple[float, ...]  # alpha_1 per phase, TASK_PHASES order
Unit = Tuple[Overrides, int]  # (operator overrides, seed)


@dataclasses.dataclass
class OracleResult:
    """The oracle on one task.

    Attributes:
        task: "arm" or "one_dof".
        size: how it was searched.
        train: mean training OES of every schedule tried (over units).
        best_fixed: the fixed role with the lowest training OES.
        oracle: the schedule with the lowest training OES.
        fixed_test, oracle_test: mean OES per held-out unit (empty when
            the size has no held-out unit).
        compute_time: summed wall time of its runs in the workers (s), as
            measured when they ran (also when read back from its file).
        reused: the search was read from its result file, not run.
        run_time: summed wall time (s) of the runs this call made (0 when
            everything was read back).
        search_time: the part of ``compute_time`` (s) the search took,
            without the held-out scoring.
    """

    task: str
    size: OracleSize
    train: Dict[Schedule, float]
    best_fixed: float
    oracle: Schedule
    fixed_test: np.ndarray
    oracle_test: np.ndarray
    compute_time: float
    reused: bool = False
    run_time: float = 0.0
    search_time: float = 0.0

    @property
    def fixed(self) -> Estimate:
        """Held-out OES of the best fixed role (mean, 95 % BCa CI)."""
        return bootstrap_ci(self.fixed_test)

    @property
    def scheduled(self) -> Estimate:
        """Held-out OES of the oracle schedule (mean, 95 % BCa CI)."""
        return bootstrap_ci(self.oracle_test)

    @property
    def ratio(self) -> Estimate:
        """Held-out OES(oracle) / OES(best fixed): the geometric mean of
        the paired ratios over the held-out units, with the 95 % t
        interval of the log ratios
        (:func:`roledrake.experiments.stats.ratio_ci`)."""
        return ratio_ci(self.oracle_test, self.fixed_test)

    @property
    def training_room(self) -> float:
        """Training OES(oracle) / OES(best fixed)."""
        return (self.train[self.oracle]
                / self.train[(self.best_fixed,) * len(TASK_PHASES)])


def schedule_overrides(schedule: Schedule) -> Tuple[str, ...]:
    """The overrides that run ``schedule``: a constant one as the fixed
    role."""
    if len(set(schedule)) == 1:
        return (f"allocator.kind={AllocatorKind.FIXED}",
                f"learning.fixed_role={schedule[0]:g}")
    return schedule_allocator(schedule)


def schedule_text(schedule: Schedule) -> str:
    """``(0.2, 0.4, 0.6)`` for a schedule."""
    return "(" + ", ".join(f"{role:g}" for role in schedule) + ")"


class _Scores:
    """Mean OES per unit of schedules on one task, each run once."""

    def __init__(self, task: str, size: OracleSize, extra: Sequence[str],
                 executor: Executor):
        self._task, self._size, self._extra = task, size, tuple(extra)
        self._executor = executor
        geometry = TaskGeometry(load_scenario(task=task,
                                              overrides=self._extra).task)
        self._first = geometry.phase(geometry.start)
        self._oes: Dict[Tuple[Schedule, Unit], float] = {}
        # Mean training OES of every schedule tried, in the order tried.
        self.tried: Dict[Schedule, float] = {}
        self.compute_time = 0.0

    def scenario(self, schedule: Schedule, unit: Unit) -> Scenario:
        return unit_scenario(self._task, self._size, self._extra, schedule,
                             unit)

    def per_unit(self, schedules: Sequence[Schedule],
                 units: Sequence[Unit]) -> Dict[Schedule, np.ndarray]:
        """OES per unit of each schedule (runs the missing ones at once:
        per unit and starting role, in as many jobs as the executor has
        workers, each sharing its schedules' beginnings)."""
        missing = list(dict.fromkeys(
            (schedule, unit) for schedule in schedules for unit in units
            if (schedule, unit) not in self._oes))
        groups: Dict[Tuple[Unit, float], List[Schedule]] = {}
        for schedule, unit in missing:
            groups.setdefault((unit, schedule[self._first]), []).append(
                schedule)
        jobs = [(unit, chunk) for (unit, _), group in groups.items()
                for chunk in _chunks(group, math.ceil(
                    pool_size(self._executor) * len(group) / len(missing)))]
        futures = [self._executor.submit(
            run_schedules, dump_scenario(self.scenario(chunk[0], unit)),
            chunk) for unit, chunk in jobs]
        for (unit, chunk), future in zip(jobs, futures):
            runs = future.result()
            self.compute_time += runs.wall_time
            for schedule in chunk:
                self._oes[schedule, unit] = float(np.mean(
                    [episode["oes"] for episode in runs.episodes[schedule]]))
        return {schedule: np.array([self._oes[schedule, unit]
                                    for unit in units])
                for schedule in schedules}

    def train(self, schedules: Sequence[Schedule]) -> Dict[Schedule, float]:
        """Mean training OES of each schedule (inf if not finite, so a
        failed run is never chosen)."""
        means = {schedule: float(np.mean(values)) for schedule, values in
                 self.per_unit(schedules, self._size.train_units()).items()}
        self.tried.update(means)
        return _finite(means)


class _Table:
    """The scores of an earlier search, looked up instead of run."""

    def __init__(self, table: Dict[Schedule, float]):
        self._table = table

    def train(self, schedules: Sequence[Schedule]) -> Dict[Schedule, float]:
        return _finite({schedule: self._table[schedule]
                        for schedule in schedules})


def _finite(means: Dict[Schedule, float]) -> Dict[Schedule, float]:
    return {schedule: value if math.isfinite(value) else math.inf
            for schedule, value in means.items()}


def _chunks(items: list, parts: int) -> List[list]:
    """``items`` in ``parts`` (at most one per item) runs of consecutive
    items, their sizes differing by at most one."""
    parts = min(max(parts, 1), len(items))
    size, extra = divmod(len(items), parts)
    bounds = [part * size + min(part, extra) for part in range(parts + 1)]
    return [items[start:end] for start, end in zip(bounds, bounds[1:])]


def _coordinate_descent(scores, start: Schedule,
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


def coordinate_on_table(result: OracleResult) -> Schedule:
    """The schedule coordinate descent finds from the best fixed role when
    it reads ``result``'s exhaustive training table instead of running:
    whether the search used on the arm finds the exhaustive optimum."""
    return _coordinate_descent(
        _Table(result.train), (result.best_fixed,) * len(TASK_PHASES),
        result.size.actions)


def search_size(size: OracleSize) -> int:
    """Schedules the search tries at most (coordinate descent: the
    constants and two passes over the phases; it stops after one pass
    without change)."""
    actions, phases = len(size.actions), len(TASK_PHASES)
    if OracleSearch.parse(size.search, "oracle.search") is (
            OracleSearch.EXHAUSTIVE):
        return actions ** phases
    return actions + 2 * phases * (actions - 1)


def oracle_installations(size: OracleSize) -> int:
    """Installations of :func:`run_oracle`'s search and held-out scoring,
    when nothing is read back: exact for the exhaustive search, but for
    one run fewer per held-out unit when the oracle is the best fixed
    role; an upper bound for coordinate descent."""
    return size.episodes * (search_size(size) * len(size.train_units())
                            + 2 * len(size.test_units()))


def installations_left(task: str, size: OracleSize,
                       extra: Sequence[str] = ()) -> int:
    """:func:`oracle_installations` less the parts a result file already
    holds (for a progress bar's total)."""
    stored = oracle_cache.read(_search_key(task, size, extra))
    if stored is None:
        return oracle_installations(size)
    held_out = _test_key(task, size, extra) in stored["held_out"]
    return 0 if held_out else 2 * size.episodes * len(size.test_units())


def unit_scenario(task: str, size: OracleSize, extra: Sequence[str],
                  schedule: Schedule, unit: Unit) -> Scenario:
    """The scenario of ``schedule`` on ``unit``: its operator and seed,
    ``size.episodes`` installations, no recording."""
    operator, seed = unit
    return load_scenario(task=task, overrides=[
        f"seed={seed}", f"episodes={size.episodes}",
        "visualization.record=false", *extra, *operator,
        *schedule_allocator(schedule)])


def _unit_scenarios(task: str, size: OracleSize, extra: Sequence[str],
                    units: Sequence[Unit]) -> List[str]:
    placeholder = (size.actions[0],) * len(TASK_PHASES)
    return [dump_scenario(unit_scenario(task, size, extra, placeholder,
                                        unit)) for unit in units]


def _search_key(task: str, size: OracleSize, extra: Sequence[str]) -> str:
    return oracle_cache.key(
        "search", task, size.search, list(size.actions),
        _unit_scenarios(task, size, extra, size.train_units()))


def _test_key(task: str, size: OracleSize, extra: Sequence[str]) -> str:
    return oracle_cache.key(
        "held-out", _unit_scenarios(task, size, extra, size.test_units()))


def run_oracle(task: str, size: OracleSize, executor: Executor,
               extra: Sequence[str] = (),
               on_reused: Callable[[str], None] = lambda path: None
               ) -> OracleResult:
    """Chooses the best fixed role and the best schedule on the training
    units and scores both on the held-out units, reading either part from
    its result file when one was kept (then calling ``on_reused`` with the
    file's path) and keeping what it ran.

    Args:
        task: "arm" or "one_dof".
        size: units, installations, actions and search.
        executor: where the runs go.
        extra: overrides of every run (e.g. a time limit).
    """
    search_key = _search_key(task, size, extra)
    test_key = _test_key(task, size, extra)
    stored = oracle_cache.read(search_key)
    reused = stored is not None
    scores = _Scores(task, size, extra, executor)
    actions = tuple(size.actions)
    constants = [(role,) * len(TASK_PHASES) for role in actions]
    if reused:
        on_reused(str(oracle_cache.path(search_key)))
        train = {tuple(schedule): value for schedule, value in
                 stored["train"]}
        fixed = tuple(stored["best_fixed"])
        oracle = tuple(stored["oracle"])
        search_time = stored["compute_time"]
    else:
        if OracleSearch.parse(size.search, "oracle.search") is (
                OracleSearch.EXHAUSTIVE):
            candidates = list(itertools.product(actions,
                                                repeat=len(TASK_PHASES)))
            means = scores.train(candidates)
            fixed = min(constants, key=means.get)
            oracle = min(candidates, key=means.get)
        else:
            means = scores.train(constants)
            fixed = min(constants, key=means.get)
            oracle = _coordinate_descent(scores, fixed, actions)
        train, search_time = scores.tried, scores.compute_time
        stored = {"task": task, "search": size.search,
                  "train": [[list(s), v] for s, v in train.items()],
                  "best_fixed": list(fixed), "oracle": list(oracle),
                  "compute_time": search_time, "held_out": {}}
    held_out = stored["held_out"].get(test_key)
    if held_out is None:
        searched = scores.compute_time
        test = scores.per_unit([fixed, oracle], size.test_units())
        held_out = {"fixed": test[fixed].tolist(),
                    "oracle": test[oracle].tolist(),
                    "compute_time": scores.compute_time - searched}
        stored["held_out"][test_key] = held_out
        oracle_cache.write(search_key, stored)
    return OracleResult(
        task=task, size=size, train=train, best_fixed=fixed[0],
        oracle=oracle, fixed_test=np.array(held_out["fixed"], dtype=float),
        oracle_test=np.array(held_out["oracle"], dtype=float),
        compute_time=search_time + held_out["compute_time"], reused=reused,
        run_time=scores.compute_time, search_time=search_time)


def oracle_table(results: Sequence[OracleResult]) -> List[Dict[str, str]]:
    """One row per task: the best fixed role and the oracle, each chosen
    on the training units, with their held-out OES (mean [95 % CI]) and
    the paired ratio (geometric mean [95 % CI])."""
    return [{
        "task": TASK_NAMES[r.task],
        "search (training units)": f"{r.size.search}: {len(r.train)} "
                                   f"schedules ({len(r.size.train_units())}"
                                   f" x {r.size.episodes})",
        "held-out units": len(r.size.test_units()),
        "best fixed alpha_1": f"{r.best_fixed:g}",
        "OES best fixed": r.fixed.text(),
        "oracle (" + ", ".join(TASK_PHASES) + ")": schedule_text(r.oracle),
        "OES oracle": r.scheduled.text(),
        "oracle / best fixed": r.ratio.text(),
        "compute (s)": f"{r.compute_time:.0f}"} for r in results]
