"""``roledrake oracle``: searches the oracle phase schedule and the best
fixed role on a task's training units, scores both on its held-out units,
prints the table, the search's cost per schedule and the wall time, and
writes ``oracle.json`` and ``oracle.md`` (docs/guide/bench.md, "References").
The search is kept in its result file (:mod:`oracle_cache`), which
``roledrake bench`` and ``roledrake reproduce`` read back when their
scenarios match."""

from __future__ import annotations

import json
import math
import os
import time
from pathlib import Path
from typing import Sequence

from roledrake.config import TASK_PHASES
from roledrake.experiments.oracle import (OracleResult, installations_left,
                                          oracle_table, run_oracle,
                                          schedule_text)
from roledrake.experiments.presets import ORACLE
from roledrake.experiments.report import markdown_table
from roledrake.output.io import ResultSet, atomic_write_text
from roledrake.output.progress import Progress
from roledrake.sweep import CountingExecutor, worker_pool


def _number(value: float):
    """``value``, or None (JSON null) when it is not finite."""
    return value if math.isfinite(value) else None


def result_record(result: OracleResult) -> dict:
    """The search and its held-out scores as JSON-able data."""
    return {
        "task": result.task, "search": result.size.search,
        "phases": list(TASK_PHASES),
        "training_units": [[list(operator), seed] for operator, seed
                           in result.size.train_units()],
        "held_out_units": [[list(operator), seed] for operator, seed
                           in result.size.test_units()],
        "installations_per_unit": result.size.episodes,
        "best_fixed": result.best_fixed, "oracle": list(result.oracle),
        "training_oes": [{"schedule": list(schedule), "oes": value}
                         for schedule, value in result.train.items()],
        "held_out_oes": {"best_fixed": result.fixed_test.tolist(),
                         "oracle": result.oracle_test.tolist()},
        "oracle_over_best_fixed": {
            "mean": _number(result.ratio.mean), "low": _number(
                result.ratio.low), "high": _number(result.ratio.high),
            "n": result.ratio.n},
        "compute_time_s": result.compute_time}


def cost_line(result: OracleResult) -> str:
    """The search's measured compute per schedule, and this call's."""
    schedules = len(result.train)
    per = result.search_time / schedules if schedules else float("nan")
    now = ("read back from its result file" if result.reused
           else "searched now")
    return (f"{result.task}: {schedules} schedules x "
            f"{len(result.size.train_units())} training units x "
            f"{result.size.episodes} installations, search compute "
            f"{result.search_time:.0f} s ({per:.2f} s per schedule), "
            f"held-out scoring {result.compute_time - result.search_time:.0f}"
            f" s; {now}, this call's runs {result.run_time:.0f} s")


def oracle_command(tasks: Sequence[str], workers: int, out: Path,
                   command: str) -> int:
    """The command; see ``roledrake oracle --help``."""
    started = time.perf_counter()
    results = []
    total = sum(installations_left(task, ORACLE[task]) for task in tasks)
    with worker_pool(workers) as pool, Progress(
            total, "oracle", unit="installation") as bar:
        counted = CountingExecutor(pool, bar.update)
        for task in tasks:
            results.append(run_oracle(
                task, ORACLE[task], counted, on_reused=lambda path:
                bar.write(f"oracle: its search read from {path}")))
    wall = time.perf_counter() - started
    table = markdown_table(oracle_table(results))
    print(table, end="")
    for result in results:
        print(cost_line(result))
        print(f"  {result.task}: oracle {schedule_text(result.oracle)}, "
              f"held-out OES / best fixed {result.ratio.text()}")
    timed = (f"`{command}`: wall time {wall:.1f} s on {workers} workers "
             f"({os.cpu_count()} CPUs)")
    print(timed)
    record = json.dumps([result_record(r) for r in results], indent=1,
                        allow_nan=False) + "\n"
    page = (f"# Oracle\n\nWritten by `{command}`.\n\n{timed}.\n\n{table}\n"
            + "".join(f"- {cost_line(r)}\n" for r in results))
    # The two files go to a staging folder and replace the previous
    # oracle's in ``out`` as one set (roledrake.output.io.ResultSet): an
    # interrupt or error while they are written leaves the previous pair
    # whole, never a new oracle.json beside an old oracle.md. (The search
    # itself is kept in its cache file, oracle_cache, written on its own.)
    files = {"oracle.json": record, "oracle.md": page}
    result_set = ResultSet(out)
    with result_set as staging:
        for name, text in files.items():
            atomic_write_text(staging / name, text)
    for name in files:
        print(f"  {name}: {out / name}")
    if result_set.removed:
        print(f"  removed from an earlier oracle in {out}: "
              + ", ".join(path.name for path in result_set.removed))
    return 0
