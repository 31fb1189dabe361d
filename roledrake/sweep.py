"""Many independent runs at once, on any ``concurrent.futures.Executor``.

A sweep is a list of scenarios. Each worker receives one scenario as YAML
text (plain data, so any executor can ship it: a process pool, or Dask's
``distributed.Client(...).get_executor()``), builds its own diagram, runs it
and returns a :class:`RunResult` of plain numbers. Results depend only on
the scenarios, never on which executor or worker ran them.
"""

from __future__ import annotations

import contextlib
import time
from concurrent.futures import (Executor, Future, ProcessPoolExecutor,
                                as_completed)
from typing import Callable, Dict, Iterator, List, Optional, Sequence, Tuple

import numpy as np

from roledrake.config import Scenario, dump_scenario, load_scenario_text
from roledrake.output.results import EpisodeResult, RunResult
from roledrake.runner import EpisodeRunner


@contextlib.contextmanager
def worker_pool(workers: int) -> Iterator[ProcessPoolExecutor]:
    """A process pool of ``workers`` that, when the block raises (an error,
    Ctrl-C, SIGTERM), cancels the runs not started and kills the running
    ones before re-raising, instead of waiting for them to finish (an arm
    learning run takes minutes). A block that ends normally waits for its
    runs as usual."""
    pool = ProcessPoolExecutor(workers)
    try:
        yield pool
    except BaseException:
        # No public way to stop a running worker before Python 3.14; the
        # pool forgets its processes on shutdown, so they go first.
        processes = list((getattr(pool, "_processes", None) or {}).values())
        for process in processes:
            process.kill()
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


class CountingExecutor(Executor):
    """Passes work to ``executor`` and calls ``on_done(installations)``
    as each run finishes (for a progress bar); :func:`pool_size` sees the
    wrapped pool's size."""

    def __init__(self, executor: Executor,
                 on_done: Callable[[int], None]):
        self._executor, self._on_done = executor, on_done
        self._max_workers = pool_size(executor)

    def submit(self, fn, /, *args, **kwargs) -> Future:
        future = self._executor.submit(fn, *args, **kwargs)
        future.add_done_callback(
            lambda f: not f.cancelled() and f.exception() is None
            and self._on_done(f.result().installations))
        return future


def pool_size(executor: Executor) -> int:
    """How many runs ``executor`` runs at once: a process or thread pool's
    workers (``max_workers``, which the standard pools keep only as a
    private attribute), else 1."""
    return max(int(getattr(executor, "_max_workers", 1) or 1), 1)


def run_scenario(scenario_yaml: str, keep_series: int = 0,
                 q_table: Optional[np.ndarray] = None,
                 learning_log: bool = False) -> RunResult:
    """Runs one scenario (YAML text from ``dump_scenario``) in this process.

    Args:
        scenario_yaml: the scenario.
        keep_series: return the time series of this many final episodes.
        q_table: optional starting Q-table (e.g. a learned one to evaluate
            with ``learning.frozen: true``).
        learning_log: return every episode's fuzzy features and alpha_1
            at every learning step (``RunResult.learning_log``); only for
            an allocator that reads the features.

    Raises:
        ValueError: ``learning_log`` for a scenario whose allocator reads
            no fuzzy features (nothing logs them).
    """
    scenario = load_scenario_text(scenario_yaml)
    started = time.perf_counter()
    runner = EpisodeRunner(scenario, q_table=q_table)
    log: Optional[List[Dict[str, np.ndarray]]] = None
    progress = None
    if learning_log:
        signals = runner.system.logs.get("signals")
        if signals is None:
            raise ValueError(
                "learning_log: the scenario's allocator reads no fuzzy "
                f"features (allocator.kind={scenario.allocator.kind})")
        log = []

        def progress(result: EpisodeResult) -> None:
            # Read before the next episode clears the logs.
            features = signals.FindLog(runner.simulator.get_context())
            log.append({"signals": features.data().T.copy(),
                        "alpha": result.series["alpha"]})
    results = runner.run(progress=progress)
    kept = results[len(results) - min(max(keep_series, 0), len(results)):]
    return RunResult(episodes=[r.summary() for r in results],
                     q_table=runner.q_table,
                     series=[r.series for r in kept],
                     wall_time=time.perf_counter() - started,
                     learning_log=log)


def run_sweep(scenarios: Sequence[Scenario],
              executor: Optional[Executor] = None, workers: int = 2,
              keep_series: int = 0,
              q_tables: Optional[Sequence[Optional[np.ndarray]]] = None,
              on_done: Optional[Callable[[int], None]] = None,
              learning_logs: Optional[Sequence[bool]] = None
              ) -> List[RunResult]:
    """Runs every scenario; results come back in the scenarios' order.

    Args:
        scenarios: validated scenarios (each carries its own seed).
        executor: where to run; a process pool of ``workers`` when None
            (an executor passed in is left open for the caller).
        workers: size of the default process pool.
        keep_series: see :func:`run_scenario`.
        q_tables: optional starting Q-table per scenario.
        on_done: called with a scenario's index as its run finishes (in
            this thread, in the order they finish; for progress bars).
        learning_logs: optional per scenario, whether its run returns its
            ``learning_log`` (see :func:`run_scenario`); none do when None.
    """
    texts = [dump_scenario(scenario) for scenario in scenarios]
    tables = list(q_tables) if q_tables is not None else [None] * len(texts)
    logged = (list(learning_logs) if learning_logs is not None
              else [False] * len(texts))
    for name, given in (("q_tables", tables), ("learning_logs", logged)):
        if len(given) != len(texts):
            raise ValueError(f"{name}: {len(given)} given for "
                             f"{len(texts)} scenarios")
    jobs = list(zip(texts, tables, logged))
    if executor is not None:
        return _map(executor, jobs, keep_series, on_done)
    with worker_pool(workers) as pool:
        return _map(pool, jobs, keep_series, on_done)


def _map(executor: Executor,
         jobs: List[Tuple[str, Optional[np.ndarray], bool]],
         keep_series: int,
         on_done: Optional[Callable[[int], None]]) -> List[RunResult]:
    futures = [executor.submit(run_scenario, text, keep_series, table, log)
               for text, table, log in jobs]
    if on_done is not None:
        index = {future: number for number, future in enumerate(futures)}
        for future in as_completed(futures):
            on_done(index[future])
    return [future.result() for future in futures]
