"""A saved run's learned policy scored frozen (greedy, no learning) on new
seeds: the same runs as the reproduction's greedy evaluation of a learned
Q-table (``learning.frozen: true``), so the run's own seed gives back that
evaluation's scores bit for bit. And the best fixed role of a scenario, the
reference line of the learning curve."""

from __future__ import annotations

import csv
import hashlib
import io
import math
from concurrent.futures import Executor
from pathlib import Path
from typing import Callable, Dict, Optional, Sequence, Tuple

import numpy as np

from roledrake.config import (AllocatorKind, Scenario, dump_scenario,
                              load_scenario)
from roledrake.output.io import ResultSet, atomic_write_text, check_writable
from roledrake.partial import PartialStore
from roledrake.output.progress import Progress
from roledrake.output.results import (EPISODE_COLUMNS, EPISODE_FIELDS,
                                      RunResult, SavedRun, load)
from roledrake.experiments.stats import bootstrap_ci
from roledrake.sweep import run_sweep, worker_pool


def evaluation_scenario(scenario: Scenario, seed: int,
                        episodes: int) -> Scenario:
    """``scenario`` greedy on a fixed Q-table for ``episodes``
    installations of ``seed``, without recording."""
    return load_scenario(base=scenario, overrides=[
        f"seed={seed}", f"episodes={episodes}",
        "learning.frozen=true",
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


def evaluate_command(run_dir: Path, seeds: Sequence[int], episodes: int,
                     workers: int, out: Optional[Path], resume: bool,
                     argv: Sequence[str]) -> int:
    """``roledrake evaluate``: scores the run folder's policy on ``seeds``
    and writes ``out`` (default: evaluation.csv added to the run folder's
    set), keeping each seed's run in ``<out without suffix>.partial``
    until then (:mod:`roledrake.partial`); the exit status."""
    # Everything is checked before anything is simulated: the run folder
    # (every file load reads; a bad one is refused naming it, and nothing
    # is written) and where the evaluation goes.
    target = run_dir / "evaluation.csv" if out is None else out
    run = load(run_dir)
    check_writable(target.parent, "evaluation folder")
    policy = hashlib.sha256(dump_scenario(run.scenario).encode()
                            + np.ascontiguousarray(run.q_table).tobytes())
    store = PartialStore(target.with_suffix(".partial"), "evaluate", {
        "run": policy.hexdigest()[:16], "seeds": list(seeds),
        "episodes": episodes}, resume)

    def work() -> None:
        with worker_pool(workers) as pool, Progress(
                len(seeds), "evaluate", unit="seed") as bar:
            results = evaluate(run, seeds, episodes,
                               executor=store.executor(pool),
                               on_done=lambda index: bar.update())
        for seed, result in results.items():
            oes = bootstrap_ci([e["oes"] for e in result.episodes])
            reached = sum(bool(e["reached"]) for e in result.episodes)
            print(f"seed {seed}: OES {oes.text()}, {reached}/{episodes} "
                  f"reached the target")
        pooled = bootstrap_ci([e["oes"] for result in results.values()
                               for e in result.episodes])
        print(f"frozen policy of {run_dir} over {len(seeds)} seeds x "
              f"{episodes} installations: OES {pooled.text()}")
        text = evaluation_csv(results)
        if out is None:
            # Added to the run folder's set: its manifest lists it.
            with ResultSet(run_dir, add=True) as staging:
                atomic_write_text(staging / target.name, text)
        else:
            atomic_write_text(target, text)
        print(f"  evaluation: {target}")

    return store.run(work, argv)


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
        f"episodes={episodes}", f"allocator.kind={AllocatorKind.FIXED}",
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
