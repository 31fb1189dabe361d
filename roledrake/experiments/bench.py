"""`roledrake bench`: role allocators on one bench (docs/guide/bench.md).

Every allocator meets a population of simulated operators
(:mod:`roledrake.experiments.population`): operators drawn by seed from
the literature ranges, in every named variant (the strata), each of its
own draw. Allocators that learn train on the *training* operators and seeds, one
learned state carried from run to run through all of them, and are scored
frozen (``learning.frozen: true``) on *held-out* operators and seeds; the
others are scored on the held-out ones directly. The references are
chosen on training data too: the oracle phase schedule and the best fixed
role (:mod:`roledrake.experiments.oracle`) on the oracle's training units,
then scored like any entry. Results are one row per scored run and
episode and a leaderboard (:mod:`roledrake.experiments.leaderboard`).
"""

from __future__ import annotations

import dataclasses
import time
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from roledrake.config import (AllocatorKind, Scenario, dump_scenario,
                              load_scenario)
from roledrake.experiments.oracle import (OracleResult, installations_left,
                                          run_oracle, schedule_overrides,
                                          schedule_text)
from roledrake.experiments.presets import ORACLE as ORACLE_SIZES
from roledrake.experiments.presets import OracleSearch, OracleSize
from roledrake.experiments.population import Operator, population
from roledrake.output.results import RunResult
from roledrake.sweep import CountingExecutor, run_scenario, worker_pool

# Built-in allocators that learn (trained, then scored frozen).
LEARNERS = (AllocatorKind.Q_LEARNING, AllocatorKind.FUZZY_Q,
            AllocatorKind.ROLE_LEARNER, AllocatorKind.ZONE_BANDIT)
BUILT_IN = tuple(kind.value for kind in (
    AllocatorKind.Q_LEARNING, AllocatorKind.FUZZY_Q,
    AllocatorKind.ROLE_LEARNER, AllocatorKind.ZONE_BANDIT,
    AllocatorKind.VARIABLE_DAMPING, AllocatorKind.FORCE_ADAPTATION))
STRATA = ("nominal", "hesitant", "aggressive", "noisy")
# Draws of held-out operators start here; training draws start at 0.
HELD_OUT_DRAW = 1000
ORACLE = "oracle"
# The deep-RL entry (roledrake.experiments.ppo): not an allocator kind; it
# trains through the Gymnasium environment instead of a scenario.
PPO_ENTRY = "ppo"


@dataclasses.dataclass(frozen=True)
class BenchPreset:
    """Size of a bench.

    Attributes:
        task: "one_dof" or "arm".
        allocators: allocator kinds (built-in or "module:factory").
        fixed_roles: the fixed roles alpha_1 on the board.
        strata: the named operator variants.
        train_operators, eval_operators: operators drawn per stratum for
            training and for scoring, each of its own draw (never the
            same draws).
        train_seeds, train_episodes: each training operator's seeds and
            installations per seed.
        eval_seeds, eval_episodes: each held-out operator's seeds and
            installations per seed.
        oracle: how the oracle schedule and the best fixed role are
            chosen (on the nominal operator's training seeds; scored on
            the board, not by the oracle).
        time_limit: overrides task.time_limit (s) when set.
        per_axis: kinds of ``allocators`` that also run with one role
            per task axis (``allocator.per_axis``; docs/guide/allocators.md),
            as the entry "<kind> per axis".
        guarded: kinds of ``allocators`` that also run inside the
            oscillation guard (``allocator.oscillation_guard``, after
            Dimeas & Aspragathos 2016), as the entry "<kind> + guard".
        variants: named entries that train like a learner (board name,
            overrides), e.g. :data:`PAPER_ABLATION`.
        optional: entries that ``roledrake bench`` adds to
            ``allocators`` when their packages are installed (``ppo``:
            the ``rl`` extra), printing a line for each left out.
    """

    task: str
    allocators: Tuple[str, ...]
    fixed_roles: Tuple[float, ...]
    strata: Tuple[str, ...]
    train_operators: int
    eval_operators: int
    train_seeds: Tuple[int, ...]
    train_episodes: int
    eval_seeds: Tuple[int, ...]
    eval_episodes: int
    oracle: OracleSize
    time_limit: Optional[float] = None
    per_axis: Tuple[str, ...] = ()
    guarded: Tuple[str, ...] = ()
    variants: Tuple[Tuple[str, Tuple[str, ...]], ...] = ()
    optional: Tuple[str, ...] = ()

    def training_population(self) -> List[Operator]:
        return population(self.strata, 0, self.train_operators)

    def held_out_population(self) -> List[Operator]:
        return population(self.strata, HELD_OUT_DRAW, self.eval_operators)


_ROLES = (0.1, 0.2, 0.4, 0.6, 0.8, 1.0)
# The paper's learner, ablated (docs/guide/allocators.md, "The paper's method,
# ablated"): each row adds one change to the one before it.
_SMOOTH = ("allocator.kind=q_learning",
           # Low-pass filtered alpha_1, tau = 0.5 s: the lowest greedy OES
           # of the measured role transitions (training seeds only).
           "admittance.role_transition=first_order",
           "admittance.role_time_constant=0.5")
# 0.99 per 10 ms learning period: a horizon 1 / (1 - 0.99) of 100 periods,
# 1 s (the paper's 0.9 is 10 periods, 0.1 s).
_HORIZON = (*_SMOOTH, "learning.discount=0.99")
_DELTA = (*_HORIZON, "learning.action_form=delta")
PAPER_ABLATION = (("q_learning + smooth", _SMOOTH),
                  ("q_learning + smooth + 1 s horizon", _HORIZON),
                  ("q_learning + smooth + 1 s horizon + delta", _DELTA))
BENCH_PRESETS = {
    # Seconds, for tests.
    "tiny": BenchPreset(
        task="one_dof", allocators=(AllocatorKind.Q_LEARNING.value,),
        fixed_roles=(0.4, 0.8), strata=("nominal",), train_operators=1,
        eval_operators=2, train_seeds=(0,), train_episodes=2,
        eval_seeds=(100,), eval_episodes=1,
        oracle=OracleSize(OracleSearch.EXHAUSTIVE, (0,), (),
                          actions=(0.4, 0.8)),
        time_limit=1.0),
    # 20 independent held-out operators; docs/guide/bench.md has the measured
    # time, with the oracle's search and with its result file reused.
    "default": BenchPreset(
        task="one_dof", allocators=BUILT_IN, fixed_roles=_ROLES,
        strata=STRATA, train_operators=2, eval_operators=5,
        train_seeds=(0,), train_episodes=3, eval_seeds=(100,),
        eval_episodes=2,
        oracle=dataclasses.replace(ORACLE_SIZES["one_dof"], test_seeds=()),
        guarded=(AllocatorKind.Q_LEARNING.value,), variants=PAPER_ABLATION,
        optional=(PPO_ENTRY,)),
    # For a Dask cluster (docs/guide/bench.md: its estimated cost).
    "full": BenchPreset(
        task="one_dof", allocators=BUILT_IN, fixed_roles=_ROLES,
        strata=STRATA, train_operators=5, eval_operators=25,
        train_seeds=(0, 1), train_episodes=3, eval_seeds=(100, 101),
        eval_episodes=3,
        oracle=OracleSize(OracleSearch.EXHAUSTIVE, (0, 1, 2, 3, 4), (),
                          episodes=2),
        guarded=(AllocatorKind.Q_LEARNING.value,)),
    # The arm, where the adaptive allocators also run one role per axis
    # (transport and insertion directions), beside the zone bandit (the
    # paper's learners refuse per_axis and are not on it).
    "arm": BenchPreset(
        task="arm", allocators=(AllocatorKind.FORCE_ADAPTATION.value,
                                AllocatorKind.VARIABLE_DAMPING.value,
                                AllocatorKind.ZONE_BANDIT.value),
        fixed_roles=(0.2, 0.4, 0.6, 1.0), strata=("nominal", "aggressive"),
        train_operators=2, eval_operators=3, train_seeds=(0,),
        train_episodes=3, eval_seeds=(100,), eval_episodes=1,
        oracle=dataclasses.replace(ORACLE_SIZES["arm"], test_seeds=()),
        per_axis=(AllocatorKind.FORCE_ADAPTATION.value,
                  AllocatorKind.VARIABLE_DAMPING.value)),
}


@dataclasses.dataclass(frozen=True)
class Entry:
    """An allocator on the board: its overrides and whether it trains
    first (the built-in learners and every user allocator, whose learned
    state, if any, is then carried in)."""

    overrides: Tuple[str, ...]
    learns: bool


def fixed_name(role: float) -> str:
    """The board name of the fixed role ``role``."""
    return f"fixed {role:g}"


def fixed_entry(role: float) -> Entry:
    """The fixed role ``role`` as an entry."""
    return Entry((f"allocator.kind={AllocatorKind.FIXED}",
                  f"learning.fixed_role={role!r}"), False)


def entries(preset: BenchPreset) -> Dict[str, Entry]:
    """The allocators of ``preset`` by board name (the oracle, and the
    best fixed role if it is not one of ``fixed_roles``, are added once
    they are chosen; ``ppo``, which runs no scenario, is not one)."""
    found = {fixed_name(role): fixed_entry(role)
             for role in preset.fixed_roles}
    for kind in preset.allocators:
        if kind == PPO_ENTRY:
            continue
        learns = (kind not in AllocatorKind.values()
                  or AllocatorKind(kind) in LEARNERS)
        found[kind] = Entry((f"allocator.kind={kind}",), learns)
    for kind in preset.per_axis:
        found[f"{kind} per axis"] = Entry(
            (f"allocator.kind={kind}", "allocator.per_axis=true"), False)
    for kind in preset.guarded:
        found[f"{kind} + guard"] = Entry(
            (f"allocator.kind={kind}",
             "allocator.oscillation_guard.enabled=true"),
            found[kind].learns)
    for name, overrides in preset.variants:
        found[name] = Entry(tuple(overrides), True)
    return found


@dataclasses.dataclass
class BenchRun:
    """One scored run: allocator, held-out operator and seed, with the
    figures of its episodes (:meth:`EpisodeResult.summary` and
    ``peak_force``)."""

    allocator: str
    operator: Operator
    seed: int
    episodes: List[Dict[str, object]]


@dataclasses.dataclass
class JobTime:
    """The measured wall and CPU times (s) of one run of ``episodes``
    installations of ``allocator`` (``phase``: train, score, calibrate,
    or oracle: its whole search, CPU time not measured)."""

    allocator: str
    phase: str
    episodes: int
    wall_time: float
    cpu_time: float = float("nan")


@dataclasses.dataclass
class BenchResult:
    """What :func:`run_bench` returns: the scored runs, the oracle's
    search (its schedule and the best fixed role, chosen on its training
    units) and every run's time."""

    runs: List[BenchRun]
    oracle: OracleResult
    times: List[JobTime]

    @property
    def oracle_schedule(self) -> Tuple[float, ...]:
        return self.oracle.oracle

    @property
    def best_fixed(self) -> str:
        """The board name of the best fixed role."""
        return fixed_name(self.oracle.best_fixed)


@dataclasses.dataclass
class TimedRun:
    """A run's result and the CPU time (s) of the process that ran it
    (unlike its wall time, not inflated by other work on the machine)."""

    result: RunResult
    cpu_time: float

    @property
    def episodes(self) -> List[Dict[str, object]]:
        return self.result.episodes

    @property
    def installations(self) -> int:
        """Episodes run."""
        return self.result.installations


def peak_force(series: Dict[str, np.ndarray]) -> float:
    """The largest operator force |f_h| (N) of an episode's 100 Hz log
    (NaN for an empty log)."""
    force = np.linalg.norm(series["f_h"], axis=1)
    return float(force.max()) if force.size else float("nan")


def bench_run(scenario_yaml: str, q_table: Optional[np.ndarray],
              scored: bool) -> TimedRun:
    """:func:`~roledrake.sweep.run_scenario`, timed; a ``scored`` run
    adds each episode's peak operator force (N; the largest |f_h| of its
    100 Hz log) to its figures, and no series is returned."""
    started = time.process_time()
    result = run_scenario(scenario_yaml, keep_series=(1 << 30) * scored,
                          q_table=q_table)
    for episode, series in zip(result.episodes, result.series):
        episode["peak_force"] = peak_force(series)
    result.series = []
    return TimedRun(result, time.process_time() - started)


@dataclasses.dataclass
class Job:
    """A run of a bench: scored or not, started from the learned state
    of the job keyed ``parent`` (if any)."""

    scenario: Scenario
    scored: bool
    # The job whose learned state this one starts from.
    parent: Optional[tuple] = None


def run_jobs(executor: Executor, jobs: Dict[tuple, Job]
             ) -> Dict[tuple, TimedRun]:
    """Runs every job once its parent is done, as many at once as the
    executor takes; results by key."""
    done: Dict[tuple, TimedRun] = {}
    running: Dict[Future, tuple] = {}
    waiting = dict(jobs)

    def submit_ready():
        for key in [key for key, job in waiting.items()
                    if job.parent is None or job.parent in done]:
            job = waiting.pop(key)
            table = done[job.parent].result.q_table if job.parent else None
            running[executor.submit(bench_run, dump_scenario(job.scenario),
                                    table, job.scored)] = key

    submit_ready()
    while running:
        finished, _ = wait(list(running), return_when=FIRST_COMPLETED)
        for future in finished:
            done[running.pop(future)] = future.result()
        submit_ready()
    return done


def training_links(preset: BenchPreset) -> List[Tuple[Operator, int]]:
    """(operator, seed) of each run of a learner's training chain, in
    order: every training operator on every training seed, seed by seed,
    the strata interleaved."""
    training = preset.training_population()
    return [(training[stratum * preset.train_operators + index], seed)
            for seed in preset.train_seeds
            for index in range(preset.train_operators)
            for stratum in range(len(preset.strata))]


def training_installations(preset: BenchPreset) -> int:
    """Installations of one learner's training."""
    return (len(preset.training_population()) * len(preset.train_seeds)
            * preset.train_episodes)


def scoring_installations(preset: BenchPreset) -> int:
    """Installations of one entry's scoring."""
    return (len(preset.held_out_population()) * len(preset.eval_seeds)
            * preset.eval_episodes)


def planned_installations(preset: BenchPreset,
                          base: Sequence[str] = ()) -> int:
    """Installations of :func:`run_bench` (the oracle's search as
    :func:`installations_left` counts it: none when its result file is
    kept; the best fixed role counted among ``fixed_roles``)."""
    board = entries(preset)
    learners = sum(entry.learns for entry in board.values())
    deep = PPO_ENTRY in preset.allocators
    return ((learners + deep) * training_installations(preset)
            + (len(board) + 1 + deep) * scoring_installations(preset)
            + installations_left(preset.task, preset.oracle,
                                 common_overrides(preset, base)))


def common_overrides(preset: BenchPreset, base: Sequence[str]) -> List[str]:
    """The overrides under every run of ``preset``."""
    common = [*base, "visualization.record=false"]
    if preset.time_limit is not None:
        common.append(f"task.time_limit={preset.time_limit!r}")
    return common


def check_entries(preset: BenchPreset, base: Sequence[str] = ()) -> None:
    """Builds each entry's scenario, and the diagram of each user
    allocator, before anything runs, so that a bad configuration fails
    at once in one line naming its field (ConfigError)."""
    from roledrake.runner import EpisodeRunner
    common = common_overrides(preset, base)
    for name, entry in entries(preset).items():
        scenario = load_scenario(task=preset.task,
                                 overrides=[*common, *entry.overrides])
        if name not in AllocatorKind.values() and not name.startswith(
                "fixed "):
            EpisodeRunner(scenario)


def run_bench(preset: BenchPreset, base: Sequence[str] = (),
              executor: Optional[Executor] = None, workers: int = 2,
              on_done: Optional[Callable[[int], None]] = None,
              on_reused: Callable[[str], None] = lambda path: None,
              ppo_entry: Optional[Callable] = None) -> BenchResult:
    """Chooses the oracle, trains the learners and scores every entry of
    ``preset`` on every held-out operator and seed.

    Args:
        preset: the sizes.
        base: overrides under every scenario (e.g. a user allocator's
            ``allocator.params``).
        executor, workers: where to run: any concurrent.futures
            Executor (e.g. Dask's ``Client(...).get_executor()``), or a
            process pool of ``workers`` when None.
        on_done: called with the number of installations of each run as
            it finishes.
        on_reused: called with the path of the oracle's result file when
            its search is read back instead of run.
        ppo_entry: what trains and scores the ``ppo`` entry when the
            preset lists it (:func:`roledrake.experiments.ppo.bench_entry`,
            handed in so that this module does not import the one that
            builds on it).
    """
    if PPO_ENTRY in preset.allocators and ppo_entry is None:
        raise ValueError("ppo_entry: the preset lists ppo; pass "
                         "roledrake.experiments.ppo.bench_entry")
    if executor is None:
        with worker_pool(workers) as pool:
            return run_bench(preset, base, pool, workers, on_done,
                             on_reused, ppo_entry)
    if on_done is not None:
        executor = CountingExecutor(executor, on_done)
    common = common_overrides(preset, base)

    def scenario(entry: Entry, operator: Operator, seed: int, episodes: int,
                 frozen: bool = False) -> Scenario:
        greedy = ["learning.frozen=true"] if frozen else []
        return load_scenario(task=preset.task, overrides=[
            *common, *entry.overrides, *operator.overrides(), *greedy,
            f"seed={seed}", f"episodes={episodes}"])

    oracle = run_oracle(preset.task, preset.oracle, executor, common,
                        on_reused)
    deep = None
    if PPO_ENTRY in preset.allocators:
        deep = executor.submit(ppo_entry, preset, tuple(base))
    board = entries(preset)
    board.setdefault(fixed_name(oracle.best_fixed),
                     fixed_entry(oracle.best_fixed))
    board[ORACLE] = Entry(schedule_overrides(oracle.oracle), False)
    links = training_links(preset)
    jobs: Dict[tuple, Job] = {}
    for name, entry in board.items():
        if not entry.learns:
            continue
        parent = None
        for index, (operator, seed) in enumerate(links):
            key = ("train", name, index)
            jobs[key] = Job(scenario(entry, operator, seed,
                                      preset.train_episodes), False, parent)
            parent = key
    # Scoring: the learners frozen, from their chain's last state.
    for name, entry in board.items():
        last = ("train", name, len(links) - 1) if entry.learns else None
        for operator in preset.held_out_population():
            for seed in preset.eval_seeds:
                jobs[("score", name, operator.name, seed)] = Job(
                    scenario(entry, operator, seed, preset.eval_episodes,
                             frozen=entry.learns), True, last)
    results = run_jobs(executor, jobs)
    operators = {operator.name: operator
                 for operator in preset.held_out_population()}
    runs = [BenchRun(key[1], operators[key[2]], key[3],
                     results[key].episodes)
            for key in jobs if key[0] == "score"]
    times = [JobTime(key[1], key[0], len(run.episodes),
                     run.result.wall_time, run.cpu_time)
             for key, run in results.items()]
    if deep is not None:
        trained = deep.result()
        units = [(operator, seed)
                 for operator in preset.held_out_population()
                 for seed in preset.eval_seeds]
        runs += [BenchRun(PPO_ENTRY, operator, seed, episodes)
                 for (operator, seed), episodes in zip(units, trained.units)]
        times += [JobTime(PPO_ENTRY, "train", trained.trained,
                          trained.train_wall, trained.train_cpu),
                  JobTime(PPO_ENTRY, "score", len(units)
                          * preset.eval_episodes, trained.score_wall,
                          trained.score_cpu)]
    if oracle.run_time > 0:
        size = preset.oracle
        times.append(JobTime(ORACLE, "oracle", size.episodes * len(
            oracle.train) * len(size.train_units()), oracle.run_time))
    return BenchResult(runs, oracle, times)


def oracle_label(schedule: Tuple[float, ...]) -> str:
    """The oracle's row name with its schedule."""
    return f"{ORACLE} {schedule_text(schedule)}"
