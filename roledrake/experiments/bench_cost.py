"""What a bench costs, from measured run times (``roledrake bench
--estimate``; docs/guide/bench.md).

A run's CPU time is modelled as ``build + per_installation[allocator] x
installations``: one build time shared by every run (the diagram's
construction) and one time per installation for each allocator, fitted by
least squares to measured runs. CPU time, not wall time: on a machine
shared with other work a run's wall time grows with the load, its CPU time
hardly; a worker of a cluster with a core of its own runs in about its CPU
time. The estimate sums that model over the preset's planned runs.
"""

from __future__ import annotations

import dataclasses
from concurrent.futures import Executor
from typing import Dict, List, Sequence

import numpy as np

from roledrake.config import load_scenario
from roledrake.experiments.bench import (ORACLE, PPO_ENTRY, BenchPreset,
                                         Job, JobTime, common_overrides,
                                         entries, run_jobs,
                                         scoring_installations,
                                         training_installations)
from roledrake.experiments.oracle import oracle_installations
from roledrake.experiments.presets import OracleSearch


@dataclasses.dataclass
class Timing:
    """Fitted run times (s): ``build`` per run, ``per_installation`` by
    allocator."""

    build: float
    per_installation: Dict[str, float]

    def installation(self, allocator: str) -> float:
        """An allocator's time per installation; an allocator not measured
        (a user's, or the oracle's schedule) takes the slowest measured."""
        fallback = max(self.per_installation.values())
        return self.per_installation.get(allocator, fallback)


def fit_timing(times: Sequence[JobTime]) -> Timing:
    """Least-squares fit of the run model to the CPU times of measured
    runs (the oracle's summed search is left out: it is many runs in one
    figure, without CPU time)."""
    runs = [time for time in times if time.phase != "oracle"]
    names = sorted({time.allocator for time in runs})
    design = np.zeros((len(runs), 1 + len(names)))
    design[:, 0] = 1.0
    for row, time in enumerate(runs):
        design[row, 1 + names.index(time.allocator)] = time.episodes
    cpu = np.array([time.cpu_time for time in runs])
    solution = np.linalg.lstsq(design, cpu, rcond=None)[0]
    if solution[0] < 0:
        # A negative build time (noisy runs of few distinct lengths) is
        # refitted as none, rather than clipped after the fit.
        solution = np.concatenate([[0.0], np.linalg.lstsq(
            design[:, 1:], cpu, rcond=None)[0]])
    per = {name: max(float(value), 0.0)
           for name, value in zip(names, solution[1:])}
    return Timing(float(solution[0]), per)


def calibrate(preset: BenchPreset, executor: Executor,
              base: Sequence[str] = ()) -> List[JobTime]:
    """Measures the entries of ``preset``: one run of two installations
    each and one of one installation of the first fixed role (to separate
    the build time), nominal operator, seed 0."""
    board = entries(preset)
    jobs = {(name, episodes): Job(load_scenario(task=preset.task, overrides=[
        *common_overrides(preset, base), *board[name].overrides, "seed=0",
        f"episodes={episodes}"]), False)
        for name, episodes in [(name, 2) for name in board]
        + [(next(iter(board)), 1)]}
    return [JobTime(name, "calibrate", episodes, run.result.wall_time,
                    run.cpu_time)
            for (name, episodes), run in run_jobs(executor, jobs).items()]


@dataclasses.dataclass
class Estimate:
    """The estimated cost of a preset (s of one core, and of wall time on
    ``workers`` workers with a core each)."""

    installations: int
    runs: int
    cpu: float
    wall: float
    workers: int

    def text(self) -> str:
        return (f"{self.installations} installations in {self.runs} runs: "
                f"about {self.cpu / 3600:.3g} core-hours, {self.wall / 60:.1f}"
                f" min of wall time on {self.workers} workers")


def estimate(preset: BenchPreset, timing: Timing, workers: int) -> Estimate:
    """The cost of :func:`~roledrake.experiments.bench.run_bench` on
    ``preset``: the oracle's search first (as many runs at once as it
    offers: all for the exhaustive search, one phase's actions for the
    coordinate one), then training chains and scoring, no faster than the
    longest chain."""
    board = entries(preset)
    size = preset.oracle
    oracle_runs = oracle_installations(size) // size.episodes
    oracle_cpu = oracle_runs * (timing.build + size.episodes
                                * timing.installation(ORACLE))
    parallel = (oracle_runs if size.search == OracleSearch.EXHAUSTIVE
                else len(size.actions))
    links = len(preset.training_population()) * len(preset.train_seeds)
    scored_runs = scoring_installations(preset) // preset.eval_episodes
    cpu, chain, runs = 0.0, 0.0, oracle_runs
    installations = oracle_installations(size)
    for name in [*board, ORACLE]:
        per = timing.installation(name)
        cpu += scored_runs * timing.build + scoring_installations(
            preset) * per
        runs += scored_runs
        installations += scoring_installations(preset)
        if name in board and board[name].learns:
            training = links * timing.build + training_installations(
                preset) * per
            cpu += training
            runs += links
            installations += training_installations(preset)
            chain = max(chain, training + timing.build
                        + preset.eval_episodes * per)
    if PPO_ENTRY in preset.allocators:
        # One run: its training, then its scoring, in one process (its
        # time per installation is the slowest measured unless measured).
        deep = ((training_installations(preset)
                 + scoring_installations(preset))
                * timing.installation(PPO_ENTRY))
        cpu, chain, runs = cpu + deep, max(chain, deep), runs + 1
        installations += (training_installations(preset)
                          + scoring_installations(preset))
    wall = oracle_cpu / min(workers, parallel) + max(cpu / workers, chain)
    return Estimate(installations, runs, cpu + oracle_cpu, wall, workers)
