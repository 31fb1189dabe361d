"""One figure per leaderboard column (docs/guide/bench.md): each allocator's
mean (geometric for the ratios, on a log axis; every other quantity on a
linear one) with its 95 % CI, over its units' values coloured by stratum.
A column whose every value is 0 (no boundary violation anywhere) gets no
figure."""

from __future__ import annotations

import io
import math
from pathlib import Path
from typing import Dict, List, Sequence, Tuple

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import FuncFormatter  # noqa: E402
import numpy as np  # noqa: E402

from roledrake.experiments.bench import ORACLE, BenchRun  # noqa: E402
from roledrake.experiments.leaderboard import (METRICS, RATIOS,  # noqa: E402
                                               Leaderboard, unit_means)
from roledrake.output.io import atomic_write_bytes  # noqa: E402
from roledrake.output.plots import plain_axis  # noqa: E402
from roledrake.output.results import column  # noqa: E402


def _unit_values(runs: Sequence[BenchRun], board: Leaderboard,
                 quantity: str) -> Dict[str, Dict[str, List[float]]]:
    """allocator -> stratum -> the units' values of ``quantity``."""
    name = "oes" if quantity in dict(RATIOS) else quantity
    means = unit_means(runs, name)
    reference = (board.reference(quantity) if quantity in dict(RATIOS)
                 else None)
    strata = {run.operator.name: run.operator.stratum for run in runs}
    values: Dict[str, Dict[str, List[float]]] = {}
    for allocator, units in means.items():
        for unit, value in units.items():
            if reference is not None:
                value = value / means[reference][unit]
            values.setdefault(allocator, {}).setdefault(
                strata[unit[0]], []).append(value)
    return values


def plot_column(runs: Sequence[BenchRun], board: Leaderboard,
                quantity: str, label: str, oracle_label: str,
                path: Path) -> Path:
    """The figure of one column, allocators in the board's order."""
    order = board.order()
    values = _unit_values(runs, board, quantity)
    strata = list(dict.fromkeys(run.operator.stratum for run in runs))
    colours = dict(zip(strata, plt.get_cmap("tab10").colors))
    figure, ax = plt.subplots(figsize=(8, 0.45 * len(order) + 1.6),
                              layout="constrained")
    rows = np.arange(len(order))[::-1]
    for row, name in zip(rows, order):
        for offset, stratum in enumerate(strata):
            points = values.get(name, {}).get(stratum, [])
            ax.plot(points, np.full(len(points), row - 0.25 + 0.12 * offset),
                    "o", markersize=3, alpha=0.6, color=colours[stratum],
                    label=stratum if row == rows[0] else None)
        estimate = board.estimates[name][quantity]
        if np.isfinite(estimate.mean):
            low = estimate.low if np.isfinite(estimate.low) else estimate.mean
            high = (estimate.high if np.isfinite(estimate.high)
                    else estimate.mean)
            ax.errorbar(estimate.mean, row + 0.2,
                        xerr=[[estimate.mean - low], [high - estimate.mean]],
                        fmt="s", color="black", capsize=3, markersize=5,
                        label=(("geometric mean" if quantity in dict(RATIOS)
                                else "mean") + ", 95 % CI")
                        if row == rows[0] else None)
    if quantity in dict(RATIOS):
        ax.axvline(1.0, color="0.4", linestyle="--", linewidth=1)
    # Ratios on a log scale (their intervals are symmetric there).
    if quantity in dict(RATIOS):
        ax.set_xscale("log")
        ax.xaxis.set_major_formatter(FuncFormatter(
            lambda value, _: f"{value:g}"))
        # Minor ticks labelled at 2 and 5 of each decade only.
        ax.xaxis.set_minor_formatter(FuncFormatter(
            lambda value, _: f"{value:g}" if value > 0 and round(
                value / 10 ** math.floor(math.log10(value))) in (2, 5)
            else ""))
    else:
        plain_axis(ax.xaxis)
    ax.set_yticks(rows, [oracle_label if name == ORACLE else name
                         for name in order])
    ax.set_xlabel(label + " per unit (held-out operator, seed)")
    ax.grid(axis="x", alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    ax.set_title(f"{label}, lower is better")
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=110)
    plt.close(figure)
    return atomic_write_bytes(path, buffer.getvalue())


def all_zero(runs: Sequence[BenchRun], board: Leaderboard,
             quantity: str) -> bool:
    """Every unit's value of ``quantity`` is 0: its figure would be
    empty."""
    values = [v for by_stratum in _unit_values(runs, board,
                                               quantity).values()
              for points in by_stratum.values() for v in points]
    return bool(values) and all(v == 0 for v in values)


def figure_name(quantity: str) -> str:
    """``bench_<quantity>.png``, the quantity by its unit-carrying name."""
    return f"bench_{column(quantity)}.png"


def plot_columns(runs: Sequence[BenchRun], board: Leaderboard,
                 oracle_label: str, folder: Path
                 ) -> Tuple[Dict[str, Path], List[str]]:
    """Every column's figure as ``folder/``:func:`figure_name`, but for
    the columns whose every value is 0 (:func:`all_zero`); returns the
    figures written by quantity, and the quantities skipped."""
    written, skipped = {}, []
    for quantity, label in (*METRICS, *RATIOS):
        if all_zero(runs, board, quantity):
            skipped.append(quantity)
            continue
        written[quantity] = plot_column(runs, board, quantity, label,
                                        oracle_label,
                                        folder / figure_name(quantity))
    return written, skipped
