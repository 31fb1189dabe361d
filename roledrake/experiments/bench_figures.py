"""One figure per leaderboard column (docs/bench.md): each allocator's
mean (geometric for the ratios, on a log axis) with its 95 % CI, over its
units' values coloured by stratum."""

from __future__ import annotations

import io
from pathlib import Path
from typing import Dict, List, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from roledrake.experiments.bench import ORACLE, BenchRun  # noqa: E402
from roledrake.experiments.leaderboard import (METRICS, RATIOS,  # noqa: E402
                                               Leaderboard, unit_means)
from roledrake.io import atomic_write_bytes  # noqa: E402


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
                        label="mean, 95 % CI" if row == rows[0] else None)
    if quantity in dict(RATIOS):
        ax.axvline(1.0, color="0.4", linestyle="--", linewidth=1)
    finite = np.array([v for by_stratum in values.values()
                       for points in by_stratum.values() for v in points
                       if np.isfinite(v) and v > 0])
    # Ratios on a log scale (their intervals are symmetric there).
    if quantity in dict(RATIOS) or (finite.size
                                    and finite.max() > 30 * finite.min()):
        ax.set_xscale("log")
    ax.set_yticks(rows, [oracle_label if name == ORACLE else name
                         for name in order])
    ax.set_xlabel(label + " per unit (held-out operator, seed)")
    ax.grid(axis="x", alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    ax.set_title(f"Bench: {label}")
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=110)
    plt.close(figure)
    return atomic_write_bytes(path, buffer.getvalue())


def plot_columns(runs: Sequence[BenchRun], board: Leaderboard,
                 oracle_label: str, folder: Path) -> Dict[str, Path]:
    """Every column's figure as ``folder/bench_<quantity>.png``."""
    return {quantity: plot_column(runs, board, quantity, label,
                                  oracle_label,
                                  folder / f"bench_{quantity}.png")
            for quantity, label in (*METRICS, *RATIOS)}
