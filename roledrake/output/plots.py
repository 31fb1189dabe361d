"""Matplotlib figures of a run (the learning curve and the last episode)
and of the reproduction (panels of curves with interval bands, bars)."""

from __future__ import annotations

import dataclasses
import io
import textwrap
from pathlib import Path
from typing import Dict, Optional, Sequence, Tuple

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import MaxNLocator, ScalarFormatter  # noqa: E402
import numpy as np  # noqa: E402

from roledrake.output.io import atomic_write_bytes  # noqa: E402
from roledrake.output.results.episode import (  # noqa: E402
                                              EpisodeResult, comparison_window)


def _save(figure, path: Path) -> Path:
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=120)
    plt.close(figure)
    return atomic_write_bytes(path, buffer.getvalue())


# Per-episode figures of the learning curve: (EpisodeResult field, axis
# label); THF and TJerk are the time integrals, in N s and m/s^2.
CURVE_PANELS = (("oes", "OES"), ("thf_integral", "THF (N s)"),
                ("tjerk_integral", "TJerk (m/s$^2$)"),
                ("completion_time", "completion time (s)"))
PHASE_COLOURS = {"transport": "tab:green", "approach": "tab:orange",
                 "insertion": "tab:red"}
# Width (s) of the running mean drawn over the alpha_1 trace.
ALPHA_MEAN_WINDOW = 1.0


def plain_axis(axis) -> None:
    """Ticks in plain numbers, without an offset or power label ("1e6" or
    "+4e4" at the axis end)."""
    formatter = ScalarFormatter(useOffset=False)
    formatter.set_scientific(False)
    axis.set_major_formatter(formatter)


def plot_learning_curve(results: Sequence[EpisodeResult], path: Path,
                        reference: Optional[Dict[str, float]] = None,
                        reference_label: str = "best fixed role") -> Path:
    """OES, THF (N s), TJerk (m/s^2) and completion time per episode (the
    paper's Figs. 8 and 9, with the force and jerk terms OES weighs);
    lower is better in every panel. The first and last windows the run's
    summary compares (:func:`roledrake.output.results.comparison_window`) are
    shaded.

    Args:
        results: the run's episodes.
        path: PNG file to write.
        reference: optional per-episode means of a reference run by field
            (e.g. the best fixed role), drawn as dashed lines.
        reference_label: its legend label.
    """
    episodes = np.array([r.episode + 1 for r in results])
    window = comparison_window(len(results))
    spans = (((episodes[0] - 0.5, episodes[window - 1] + 0.5),
              (episodes[-window] - 0.5, episodes[-1] + 0.5))
             if len(results) else ())
    figure, axes = plt.subplots(2, 2, figsize=(10, 6.5), sharex=True,
                                layout="constrained")
    for ax, (name, label) in zip(axes.flat, CURVE_PANELS):
        values = np.array([getattr(r, name) for r in results], float)
        for index, (low, high) in enumerate(spans):
            ax.axvspan(low, high, color="0.85", zorder=0, label=(
                f"compared: first and last {window}" if index == 0
                else None))
        ax.plot(episodes, values, "o-", markersize=3, label="learning")
        if reference is not None and np.isfinite(reference.get(name,
                                                               np.nan)):
            ax.axhline(reference[name], color="0.3", linestyle="--",
                       label=reference_label)
        if not np.isfinite(values).any():
            _no_data(ax, "no data: no installation reached the target"
                     if name == "completion_time" else "no data")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        plain_axis(ax.yaxis)
    axes.flat[0].legend(fontsize=8)
    for ax in axes[1]:
        ax.set_xlabel("installation (episode)")
    figure.suptitle(f"Learning curve, {len(results)} installations "
                    f"(lower is better)")
    return _save(figure, path)


def running_mean(values: np.ndarray, samples: int) -> np.ndarray:
    """Centred mean over ``samples`` neighbouring values (fewer at the
    ends, where the window is cut to the series)."""
    values = np.asarray(values, float)
    samples = max(1, min(int(samples), values.size))
    kernel = np.ones(samples)
    return (np.convolve(values, kernel, mode="same")
            / np.convolve(np.ones(values.size), kernel, mode="same"))


def plot_episode(result: EpisodeResult, path: Path,
                 phases: Optional[Dict[str, float]] = None) -> Path:
    """alpha_1 and |f_h| over time in one episode (Figs. 10 and 11), with
    the start time (s) of each task phase marked when ``phases`` is given
    (:func:`roledrake.task.phase_starts`). alpha_1, which may switch every
    learning period, is a light step trace under its running mean over
    :data:`ALPHA_MEAN_WINDOW`."""
    series = result.series
    time = series["time"]
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(7, 6), sharex=True,
                                         layout="constrained")
    top.step(time, series["alpha"], where="post", color="tab:purple",
             alpha=0.25, linewidth=0.6, label=r"$\alpha_1$")
    if time.size > 1:
        step = float(np.median(np.diff(time)))
        top.plot(time, running_mean(series["alpha"],
                                    round(ALPHA_MEAN_WINDOW / step)),
                 color="tab:purple", linewidth=2,
                 label=f"{ALPHA_MEAN_WINDOW:g} s running mean")
    top.set_ylabel(r"human role $\alpha_1$")
    top.set_ylim(0, 1.05)
    top.set_title(f"Episode {result.episode + 1} ({result.status})")
    bottom.plot(time, np.linalg.norm(series["f_h"], axis=1),
                color="tab:blue")
    bottom.set_ylabel(r"$|f_h|$ (N)")
    bottom.set_xlabel("time (s)")
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
        plain_axis(ax.yaxis)
        for phase, start in (phases or {}).items():
            ax.axvline(start, color=PHASE_COLOURS[phase], linestyle="--",
                       linewidth=1, label=(f"{phase} from {start:.2f} s"
                                           if ax is top else None))
    top.legend(fontsize=8, loc="lower right")
    return _save(figure, path)


def _no_data(ax, note: str) -> None:
    ax.text(0.5, 0.5, note, transform=ax.transAxes, ha="center",
            va="center", color="0.4", wrap=True)


# A curve with its confidence band: x, mean, CI low, CI high.
Band = Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


@dataclasses.dataclass
class Panel:
    """One axes of a figure: curves with bands, or bars with error bars.

    ``bands`` maps a legend label to a :data:`Band`; ``bars`` maps a
    category label to (mean, CI low, CI high); ``lines`` maps a legend
    label to a reference value drawn as a dashed line; ``empty`` is the
    note shown when the panel has no finite value; ``integer_x`` puts
    ticks on whole numbers only (episodes).
    """

    title: str
    xlabel: str
    ylabel: str
    bands: Dict[str, Band] = dataclasses.field(default_factory=dict)
    bars: Dict[str, Tuple[float, float, float]] = dataclasses.field(
        default_factory=dict)
    markers: bool = False
    ylim: Optional[Tuple[float, float]] = None
    lines: Dict[str, float] = dataclasses.field(default_factory=dict)
    empty: str = "no data"
    integer_x: bool = False


def plot_panels(panels: Sequence[Panel], path: Path, title: str,
                note: str = "") -> Path:
    """Panels side by side; bands and error bars are 95 % intervals.

    Args:
        panels: the axes, left to right.
        path: PNG file to write.
        title: the figure's title.
        note: a line under the title (e.g. the number of runs), wrapped to
            the figure's width.
    """
    width = 5.2 * len(panels)
    figure, axes = plt.subplots(1, len(panels), figsize=(width, 4.4),
                                squeeze=False, layout="constrained")
    for ax, panel in zip(axes[0], panels):
        finite = False
        for index, (label, (x, mean, low, high)) in enumerate(
                panel.bands.items()):
            color = f"C{index}"
            ax.plot(x, mean, "o-" if panel.markers else "-", color=color,
                    label=label, markersize=4)
            shown = np.isfinite(low) & np.isfinite(high)
            ax.fill_between(np.asarray(x)[shown], low[shown], high[shown],
                            color=color, alpha=0.2, linewidth=0)
            finite |= bool(np.isfinite(mean).any())
        if panel.bars:
            labels = list(panel.bars)
            means = np.array([panel.bars[k][0] for k in labels])
            errors = np.array([[m - panel.bars[k][1], panel.bars[k][2] - m]
                               for k, m in zip(labels, means)]).T
            colors = ["C1" if k.startswith("learned") else "C0"
                      for k in labels]
            ax.bar(labels, means, color=colors,
                   yerr=np.nan_to_num(errors), capsize=4)
            ax.tick_params(axis="x", rotation=35)
            finite |= bool(np.isfinite(means).any())
        for index, (label, value) in enumerate(panel.lines.items()):
            ax.axhline(value, color=f"C{len(panel.bands) + index}",
                       linestyle="--", label=label)
        if not finite:
            _no_data(ax, panel.empty)
            ax.set_xticks([])
            ax.set_yticks([])
        elif panel.integer_x:
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_title(panel.title)
        ax.set_xlabel(panel.xlabel)
        ax.set_ylabel(panel.ylabel)
        if panel.ylim is not None:
            ax.set_ylim(*panel.ylim)
        ax.grid(alpha=0.3)
        if (panel.bands or panel.lines) and finite:
            ax.legend(fontsize=8)
    text = title + (f"\n{textwrap.fill(note, int(11 * width))}"
                    if note else "")
    figure.suptitle(text, fontsize=10)
    return _save(figure, path)
