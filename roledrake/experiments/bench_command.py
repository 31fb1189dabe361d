"""``roledrake bench``: runs a bench preset, prints the leaderboard, the
headline and the time, and writes the CSVs, the board and the figures
(docs/guide/bench.md); or, with ``estimate``, prints a preset's cost from run
times measured now or read from an earlier bench's times.csv."""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import os
import time
from concurrent.futures import Executor
from pathlib import Path
from typing import Iterator, List, Optional, Sequence

from roledrake.config import ConfigError
from roledrake.experiments import ppo
from roledrake.experiments.bench import (BENCH_PRESETS, PPO_ENTRY,
                                         BenchPreset, BenchResult, JobTime,
                                         check_entries, oracle_label,
                                         planned_installations, run_bench)
from roledrake.experiments.bench_cost import (calibrate, estimate,
                                              fit_timing)
from roledrake.experiments.leaderboard import (leaderboard, leaderboard_csv,
                                               leaderboard_markdown,
                                               runs_csv)
from roledrake.output.io import ResultSet, atomic_write_text
from roledrake.partial import PARTIAL, PartialError, PartialStore
from roledrake.output.progress import Progress
from roledrake.sweep import worker_pool

# Workers the --full estimate is printed for besides --workers.
CLUSTER_WORKERS = (16, 64)


@contextlib.contextmanager
def _executor(scheduler: Optional[str], workers: int
              ) -> Iterator[Executor]:
    """A process pool of ``workers``, or the executor of the Dask
    cluster at ``scheduler`` (``tcp://host:8786``)."""
    if scheduler is None:
        with worker_pool(workers) as pool:
            yield pool
        return
    try:
        from distributed import Client
    except ImportError:
        raise ConfigError("--scheduler: needs Dask (pip install -e "
                          "'.[dask]')") from None
    with Client(scheduler) as client:
        yield client.get_executor()


def timing_table(result: BenchResult) -> str:
    """The measured run times of a bench as a tidy CSV."""
    lines = ["allocator,phase,installations,wall_time,cpu_time"]
    lines += [f"{t.allocator},{t.phase},{t.episodes},{t.wall_time!r},"
              f"{t.cpu_time!r}" for t in result.times]
    return "\n".join(lines) + "\n"


def read_timing_table(path: Path) -> List[JobTime]:
    """The runs of a ``times.csv`` written by :func:`timing_table`."""
    try:
        rows = list(csv.DictReader(path.read_text().splitlines()))
        return [JobTime(row["allocator"], row["phase"],
                        int(row["installations"]), float(row["wall_time"]),
                        float(row["cpu_time"])) for row in rows]
    except (KeyError, TypeError, ValueError) as error:
        raise ConfigError(f"--timings {str(path)!r}: not a bench "
                          f"times.csv ({error})") from None


def _estimates(preset_name: str, preset: BenchPreset, timing, workers: int
               ) -> List[str]:
    counts = sorted({workers, *CLUSTER_WORKERS})
    per = ", ".join(f"{name} {value:.2f}" for name, value in
                    sorted(timing.per_installation.items()))
    return [f"measured CPU time: build {timing.build:.2f} s a run; s per "
            f"installation: {per}"] + [
        f"estimate of --preset {preset_name}: "
        f"{estimate(preset, timing, count).text()}" for count in counts]


def with_optional(preset: BenchPreset, allocators: Sequence[str]
                  ) -> BenchPreset:
    """``preset`` with the ``allocators`` asked for and those of its
    ``optional`` entries whose packages are installed, printing one line
    for each left out.

    Raises:
        ConfigError: ``ppo`` is asked for and its packages are not
            installed.
    """
    package = ppo.missing()
    if PPO_ENTRY in allocators and package is not None:
        raise ppo.refusal(package)
    added = list(allocators)
    for name in preset.optional:
        if name == PPO_ENTRY and package is not None:
            print(ppo.skipped_line(package))
        else:
            added.append(name)
    return dataclasses.replace(preset, allocators=tuple(dict.fromkeys(
        [*preset.allocators, *added])))


def bench_command(preset_name: str, allocators: Sequence[str],
                  overrides: Sequence[str], workers: int, out: Path,
                  docs: Optional[Path], scheduler: Optional[str],
                  only_estimate: bool, argv: Sequence[str],
                  timings: Optional[Path] = None,
                  resume: bool = False) -> int:
    """The command; see ``roledrake bench --help``. ``argv``: its command
    line, for the page and the line that resumes it."""
    preset = with_optional(BENCH_PRESETS[preset_name], allocators)
    check_entries(preset, overrides)
    started = time.perf_counter()
    if only_estimate:
        if resume:
            raise PartialError("--resume: --estimate keeps no runs to "
                               "continue")
        _estimate(preset_name, preset, overrides, workers, scheduler,
                  timings, started)
        return 0
    store = PartialStore(out / PARTIAL, "bench", {
        "preset": preset_name, "allocator": list(allocators),
        "set": list(overrides)}, resume)
    return store.run(lambda: _bench(
        preset, overrides, workers, out, docs, scheduler, " ".join(argv),
        started, store), argv)


def _estimate(preset_name: str, preset: BenchPreset,
              overrides: Sequence[str], workers: int,
              scheduler: Optional[str], timings: Optional[Path],
              started: float) -> None:
    """Prints the preset's estimated cost, from ``timings`` or from run
    times measured now."""
    if timings is not None:
        times = read_timing_table(timings)
    else:
        with _executor(scheduler, workers) as executor:
            times = calibrate(preset, executor, overrides)
    for line in _estimates(preset_name, preset, fit_timing(times),
                           workers):
        print(line)
    if timings is None:
        print(f"  calibration wall time "
              f"{time.perf_counter() - started:.1f} s")


def _bench(preset: BenchPreset, overrides: Sequence[str], workers: int,
           out: Path, docs: Optional[Path], scheduler: Optional[str],
           command: str, started: float, store: PartialStore) -> None:
    """Runs the bench, keeping its runs in ``store``, and writes it."""
    with _executor(scheduler, workers) as executor:
        with Progress(planned_installations(preset, overrides), "bench",
                      unit="installation") as bar:
            result = run_bench(preset, overrides, store.executor(executor),
                               on_done=bar.update, on_reused=lambda path:
                               print(f"oracle: its search read from {path}"),
                               ppo_entry=ppo.bench_entry)
    wall = time.perf_counter() - started
    board = leaderboard(result.runs, result.best_fixed)
    label = oracle_label(result.oracle_schedule)
    table = leaderboard_markdown(board, label)
    print(table, end="")
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    timed = (f"`{command}`: wall time {wall:.1f} s on {workers} workers "
             f"({os.cpu_count()} CPUs, load average {load:.1f} at the end)")
    print(timed)
    full = BENCH_PRESETS["full"]
    if (preset.task, preset.time_limit) == (full.task, full.time_limit):
        # Installations as long as the full preset's: its cost from them.
        for line in _estimates("full", full, fit_timing(result.times),
                               workers):
            print(line)
    files = {"runs.csv": runs_csv(result.runs),
             "leaderboard.csv": leaderboard_csv(board),
             "times.csv": timing_table(result),
             "leaderboard.md": _page(table, timed, command)}
    from roledrake.experiments.bench_figures import figure_name, plot_columns
    # The tables and figures go to a staging folder and replace the
    # previous bench in ``out`` as one set (roledrake.output.io.ResultSet): an
    # interrupt or error while they are written leaves the previous
    # bench whole, never a mix of two. A figure skipped now (every value
    # 0) that an earlier bench wrote goes with the rest of that bench.
    result_set = ResultSet(out)
    with result_set as staging:
        for name, text in files.items():
            atomic_write_text(staging / name, text)
        figures, skipped = (plot_columns(result.runs, board, label, staging)
                            if docs is None else ({}, []))
    for name in files:
        print(f"  {name}: {out / name}")
    for path in figures.values():
        print(f"  figure: {out / Path(path).name}")
    if result_set.removed:
        print(f"  removed from an earlier bench in {out}: "
              + ", ".join(path.name for path in result_set.removed))
    if docs is not None:
        figures, skipped = plot_columns(result.runs, board, label,
                                        docs / "images")
        for path in figures.values():
            print(f"  figure: {path}")
    for quantity in skipped:
        print(f"  figure skipped: {figure_name(quantity)} (every value is "
              f"0)")


def _page(table: str, timed: str, command: str) -> str:
    """The board's page, leaderboard.md: written by the command, never by
    hand."""
    return (f"# Leaderboard\n\nWritten by `{command}` "
            f"(protocol and population: `docs/guide/bench.md`); do not edit by "
            f"hand.\n\n{timed}.\n\n{table}\nFigures per column: "
            f"`bench_<quantity>.png` in the command's figure folder "
            f"(`docs/images/` with `--docs docs`, else `--out`).\n")
