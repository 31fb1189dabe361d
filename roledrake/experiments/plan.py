"""Run specifications of a preset and their execution.

:class:`Plan` turns a :class:`~roledrake.experiments.presets.Preset` into
run specifications, :func:`run_study` runs them through
:func:`roledrake.sweep.run_sweep` (the learning and fixed-role runs first,
then the learned Q-tables evaluated greedily with ``learning.frozen:
true``, the preset's oracles searching beside them) and :class:`Study`
looks their results up. Identical scenarios run once.
"""

from __future__ import annotations

import dataclasses
import functools
from concurrent.futures import Executor, ThreadPoolExecutor
from typing import (Callable, Collection, Dict, List, Optional, Sequence,
                    Tuple)

import numpy as np

from roledrake.config import (TASKS, AllocatorKind, ConfigError,
                              OperatorVariant, Scenario,
                              dump_scenario, load_scenario,
                              load_scenario_text)
from roledrake.experiments.bench import PAPER_ABLATION
from roledrake.experiments.mechanism import (LearningTrace, learning_trace,
                                             switch_counterfactual)
from roledrake.experiments.oracle import (OracleResult, installations_left,
                                          run_oracle)
from roledrake.experiments.presets import FIXED_ROLES, SENSITIVITY, Preset
from roledrake.sweep import CountingExecutor, RunResult, run_sweep

# Series of the last five installations are averaged for Figs. 10 and 11.
SERIES_EPISODES = 5
# Rough cost of one simulated episode (s of compute), to start long runs
# first.
EPISODE_COST = {"arm": 5.0, "one_dof": 1.5}
# The amended variant of the paper's learner beside the literal one on
# claims 3 and 5: the last cumulative entry of the bench's ablation, the
# one that carries every change (chosen for that, not by its score).
AMENDED_NAME, AMENDED_OVERRIDES = PAPER_ABLATION[-1]
# The main study's learners, by the short name its tables give them.
STUDIED = {AllocatorKind.Q_LEARNING: "crisp", AllocatorKind.FUZZY_Q: "fuzzy"}


@dataclasses.dataclass(frozen=True)
class RunSpec:
    """One run: a task and the overrides on its defaults."""

    task: str
    overrides: Tuple[str, ...]

    @functools.cached_property
    def scenario(self) -> Scenario:
        """The validated scenario (recording off)."""
        return load_scenario(task=self.task, overrides=[
            *self.overrides, "visualization.record=false"])

    @property
    def cost(self) -> float:
        """Rough compute (s), to start the longest runs first."""
        return self.scenario.episodes * EPISODE_COST[self.task]


def _weights(w1: float) -> Tuple[str, ...]:
    return (f"metrics.w1={w1:g}", f"metrics.w2={1.0 - w1:.10g}")


@dataclasses.dataclass(frozen=True)
class Cell:
    """One operator and seed of a study, with the overrides of its
    setting (weights, sensitivity)."""

    task: str
    variant: str
    seed: int
    extra: Tuple[str, ...] = ()


class Plan:
    """The run specifications of a preset, by role in the claims."""

    def __init__(self, preset: Preset):
        self.preset = preset

    @property
    def time_limit(self) -> Tuple[str, ...]:
        """The preset's time-limit override, if it sets one."""
        return (() if self.preset.time_limit is None
                else (f"task.time_limit={self.preset.time_limit:g}",))

    def _base(self, cell: Cell) -> Tuple[str, ...]:
        return (f"seed={cell.seed}", f"operator.variant={cell.variant}",
                *self.time_limit, *cell.extra)

    def learn(self, cell: Cell,
              allocator: str = AllocatorKind.Q_LEARNING) -> RunSpec:
        """The learning run of a cell."""
        return RunSpec(cell.task, (*self._base(cell),
                                   f"episodes={self.preset.episodes}",
                                   f"allocator.kind={allocator}"))

    def frozen(self, cell: Cell,
               allocator: str = AllocatorKind.Q_LEARNING) -> RunSpec:
        """The greedy evaluation of the learning run's final Q-table."""
        return RunSpec(cell.task, (*self.learn(cell, allocator).overrides,
                                   "learning.frozen=true",
                                   f"episodes={self.preset.eval_episodes}"))

    def fixed(self, cell: Cell, role: float) -> RunSpec:
        """The cell's operator with alpha_1 held at ``role``."""
        return RunSpec(cell.task, (*self._base(cell),
                                   f"episodes={self.preset.eval_episodes}",
                                   f"allocator.kind={AllocatorKind.FIXED}",
                                   f"learning.fixed_role={role:g}"))

    def cells(self, task: str,
              allocator: str = AllocatorKind.Q_LEARNING) -> List[Cell]:
        """Operators x seeds of the main study on ``task``."""
        crisp = AllocatorKind.parse(allocator, "allocator") is (
            AllocatorKind.Q_LEARNING)
        seeds = (self.preset.seeds if crisp
                 else self.preset.fuzzy_seeds).get(task, ())
        return [Cell(task, variant, seed)
                for variant in self.preset.variants.get(task, ())
                for seed in seeds]

    def tasks(self,
              allocator: str = AllocatorKind.Q_LEARNING) -> List[str]:
        """Tasks the study runs with ``allocator``."""
        crisp = AllocatorKind.parse(allocator, "allocator") is (
            AllocatorKind.Q_LEARNING)
        seeds = (self.preset.seeds if crisp
                 else self.preset.fuzzy_seeds)
        return [task for task in TASKS if seeds.get(task)]

    def main_groups(self) -> List[Tuple[str, str]]:
        """(allocator, task) pairs of the main study, the crisp table
        first."""
        return [(allocator, task) for allocator in STUDIED
                for task in self.tasks(allocator)]

    def amended_cells(self, task: str) -> List[Cell]:
        """The crisp cells of ``task`` (same operators and seeds) with the
        amended learner's overrides (:data:`AMENDED_OVERRIDES`)."""
        return [dataclasses.replace(cell, extra=(*cell.extra,
                                                 *AMENDED_OVERRIDES))
                for cell in self.cells(task)]

    def amended(self) -> List[Cell]:
        """Every amended cell: those of each task the crisp learner runs
        on."""
        return [cell for task in self.tasks()
                for cell in self.amended_cells(task)]

    def w1_cells(self, w1: float) -> List[Cell]:
        """Cells of the weight sweep at ``w1``."""
        return [Cell(self.preset.w1_task, OperatorVariant.NOMINAL, seed, _weights(w1))
                for seed in self.preset.w1_seeds]

    def sensitivity_cells(self, setting: Optional[Tuple[str, int]]
                          ) -> List[Cell]:
        """Cells of one sensitivity setting (None: the baseline)."""
        extra = () if setting is None else SENSITIVITY[setting[0]][setting[1]]
        return [Cell(self.preset.sensitivity_task,
                     OperatorVariant.NOMINAL, seed, extra)
                for seed in self.preset.sensitivity_seeds]

    def refusal(self, setting: Tuple[str, int]) -> Optional[str]:
        """Why validation refuses a sensitivity setting (e.g. the coupled-
        stability bound on the hand's mass, docs/guide/reliability.md), or None
        when it can run."""
        cell = self.sensitivity_cells(setting)[0]
        try:
            self.learn(cell).scenario
        except ConfigError as error:
            return str(error)
        return None

    def claim5_groups(self) -> List[Tuple[str, List[Cell]]]:
        """(allocator, cells) evaluated against the fixed roles."""
        groups = [(allocator, self.cells(task, allocator))
                  for allocator, task in self.main_groups()]
        settings = [None, *(setting for setting in self.preset.sensitivity
                            if self.refusal(setting) is None)]
        groups += [(AllocatorKind.Q_LEARNING, self.sensitivity_cells(setting))
                   for setting in settings if self.preset.sensitivity]
        return groups

    def stage_one(self) -> List[RunSpec]:
        """Learning and fixed-role runs (independent of each other), the
        amended learner's included."""
        specs = []
        for allocator, cells in self.claim5_groups():
            for cell in cells:
                specs.append(self.learn(cell, allocator))
                specs += [self.fixed(cell, role) for role in FIXED_ROLES]
        for w1 in self.preset.w1_values:
            specs += [self.learn(cell) for cell in self.w1_cells(w1)]
        # Compared with the literal cells' fixed-role runs above.
        specs += [self.learn(cell) for cell in self.amended()]
        return specs

    def traced(self) -> List[Cell]:
        """Cells whose crisp learning run logs its features and roles at
        every learning step for its trace
        (:func:`~roledrake.experiments.mechanism.learning_trace`): the
        first of each task."""
        return [self.cells(task)[0] for task in self.tasks()]

    def replayed(self) -> List[Tuple[str, Cell]]:
        """(allocator, cell) of every greedy evaluation of the main study
        whose first installation is replayed with and without its role
        switches (:func:`~roledrake.experiments.mechanism.
        switch_counterfactual`)."""
        return [(allocator, cell) for allocator, task in self.main_groups()
                for cell in self.cells(task, allocator)]

    def stage_two(self) -> List[Tuple[RunSpec, RunSpec]]:
        """(frozen evaluation, the learning run whose Q-table it uses),
        the amended learner's included."""
        pairs = [(self.frozen(cell, allocator), self.learn(cell, allocator))
                 for allocator, cells in self.claim5_groups()
                 for cell in cells]
        return pairs + [(self.frozen(cell), self.learn(cell))
                        for cell in self.amended()]


class Study:
    """Results of a plan's runs, looked up by specification, and its
    oracles (one per task of ``preset.oracle``)."""

    def __init__(self, plan: Plan, results: Dict[str, RunResult],
                 oracles: Sequence[OracleResult] = (),
                 traces: Optional[Dict[Cell, LearningTrace]] = None,
                 replays: Optional[Dict[Tuple[str, Cell],
                                        Dict[str, float]]] = None):
        self.plan = plan
        self._results = results
        self.oracles = list(oracles)
        self.traces = dict(traces or {})
        self.replays = dict(replays or {})

    def __getitem__(self, spec: RunSpec) -> RunResult:
        return self._results[dump_scenario(spec.scenario)]

    @property
    def runs(self) -> int:
        """Number of distinct runs made."""
        return len(self._results)

    def items(self) -> List[Tuple[Scenario, RunResult]]:
        """Every distinct run made: its scenario and its result."""
        return [(load_scenario_text(key), result)
                for key, result in self._results.items()]

    def compute_time(self) -> Dict[str, float]:
        """Summed wall time (s) of the runs by task and allocator, as
        measured in the workers (for budgeting presets; a trace's logging
        is inside its learning run's)."""
        totals: Dict[str, float] = {}
        for scenario, result in self.items():
            name = (f"{type(scenario.task).__name__} "
                    f"{scenario.allocator.kind}"
                    f"{' frozen' if scenario.learning.frozen else ''}")
            totals[name] = totals.get(name, 0.0) + result.wall_time
        for oracle in self.oracles:
            totals[f"oracle {oracle.task}"] = oracle.compute_time
        if self.replays:
            totals["switch replays"] = float(sum(
                r["wall_time"] for r in self.replays.values()))
        return totals


def _unique(specs: Sequence[RunSpec]) -> Dict[str, RunSpec]:
    return {dump_scenario(spec.scenario): spec for spec in specs}


# Called with the estimated cost (s) of each run as it finishes.
Progress = Optional[Callable[[float], None]]


def _sweep(specs: Dict[str, RunSpec], executor: Executor,
           q_tables: Optional[Dict[str, np.ndarray]] = None,
           progress: Progress = None,
           logged: Collection[str] = ()) -> Dict[str, RunResult]:
    """Runs the specs, the most expensive first; results by scenario; the
    runs of the scenarios in ``logged`` return their learning log."""
    keys = sorted(specs, key=lambda key: -specs[key].cost)
    results = run_sweep(
        [specs[key].scenario for key in keys], executor=executor,
        keep_series=SERIES_EPISODES,
        q_tables=None if q_tables is None else [q_tables[k] for k in keys],
        on_done=None if progress is None else (
            lambda index: progress(specs[keys[index]].cost)),
        learning_logs=[key in logged for key in keys])
    return dict(zip(keys, results))


# A replay (switch_counterfactual) simulates two installations.
REPLAY_EPISODES = 2


def mechanism_cost(plan: Plan) -> float:
    """Estimated compute (s) of the plan's replays (its traces come from
    its learning runs)."""
    return sum(REPLAY_EPISODES * EPISODE_COST[cell.task]
               for _, cell in plan.replayed())


def oracle_cost(plan: Plan) -> float:
    """Estimated compute (s) of the plan's oracle searches, each
    installation costed like any run's (their shared beginnings make the
    exhaustive search cheaper than this); none for a search whose result
    file is kept."""
    return sum(installations_left(task, size, plan.time_limit)
               * EPISODE_COST[task]
               for task, size in plan.preset.oracle.items())


def study_cost(plan: Plan) -> float:
    """Estimated compute (s) of every distinct run of the plan, its
    replays and its oracle searches."""
    specs = {**_unique(plan.stage_one()),
             **_unique([frozen for frozen, _ in plan.stage_two()])}
    return (sum(spec.cost for spec in specs.values()) + mechanism_cost(plan)
            + oracle_cost(plan))


def run_study(preset: Preset, executor: Executor,
              progress: Progress = None) -> Study:
    """Runs every distinct scenario of the preset on ``executor``;
    ``progress`` gets each run's estimated cost (s) as it finishes
    (:func:`study_cost` is their total)."""
    plan = Plan(preset)
    # The oracles search from threads of their own beside the stages, so
    # that their runs keep the workers busy while a stage waits for its
    # last run (and a stage's runs while a search step waits for its).
    oracle_threads = ThreadPoolExecutor(max(len(preset.oracle), 1),
                                        thread_name_prefix="oracle")
    try:
        searches = [oracle_threads.submit(
            run_oracle, task, size, executor if progress is None else
            CountingExecutor(executor, functools.partial(
                _installations_done, progress, EPISODE_COST[task])),
            plan.time_limit)
            for task, size in preset.oracle.items()]
        results, traces, replays = _run_stages(plan, executor, progress)
        study = Study(plan, results, [search.result() for search in searches],
                      traces, replays)
    finally:
        # On an error or a signal the worker pool's own exit stops the
        # runs these threads wait for; never wait for them here.
        oracle_threads.shutdown(wait=False, cancel_futures=True)
    if progress is not None:
        progress(mechanism_cost(plan))
    return study


def _installations_done(progress: Callable[[float], None], cost: float,
                        installations: int) -> None:
    """Reports ``installations`` of ``cost`` (s) each to ``progress``."""
    progress(installations * cost)


def _run_stages(plan: Plan, executor: Executor, progress: Progress):
    """The learning and fixed-role runs, then the greedy evaluations and
    the switch replays: (results by scenario, traces, replays)."""
    traced = {dump_scenario(plan.learn(cell).scenario): cell
              for cell in plan.traced()}
    results = _sweep(_unique(plan.stage_one()), executor,
                     progress=progress, logged=traced)
    frozen = {}
    tables = {}
    for spec, learned in plan.stage_two():
        key = dump_scenario(spec.scenario)
        frozen[key] = spec
        tables[key] = results[dump_scenario(learned.scenario)].q_table
    results.update(_sweep(frozen, executor, tables, progress))
    replays = {}
    for allocator, cell in plan.replayed():
        spec, learned = plan.frozen(cell, allocator), plan.learn(cell,
                                                                 allocator)
        crisp = allocator == AllocatorKind.Q_LEARNING
        replays[allocator, cell] = executor.submit(
            switch_counterfactual, cell.task, spec.overrides,
            results[dump_scenario(spec.scenario)].series[0]["alpha"],
            cell.seed, results[dump_scenario(learned.scenario)].q_table
            if crisp else None)
    # Here while the workers replay: the traces are Python arithmetic.
    traces = {cell: learning_trace(plan.learn(cell).scenario,
                                   results[key].learning_log)
              for key, cell in traced.items()}
    return results, traces, {key: future.result()
                             for key, future in replays.items()}

