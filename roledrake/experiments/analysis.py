"""Figures of runs for the claims: per-episode values, comparison windows,
time series averaged over episodes and their phases."""

from __future__ import annotations

import dataclasses
from typing import List, Sequence, Tuple

import numpy as np

from roledrake.config import Scenario
from roledrake.experiments.plan import RunSpec, Study
from roledrake.output.results import comparison_window
from roledrake.experiments.stats import Estimate, bootstrap_ci
from roledrake.sweep import RunResult
from roledrake.systems.metrics import oes, scored_columns
from roledrake.task import APPROACH_DISTANCE, START_PHASE


def episode_values(result: RunResult, name: str) -> np.ndarray:
    """One per-episode figure (``oes``, ``thf``, ``completion_time``, ...)
    of a run."""
    return np.array([episode[name] for episode in result.episodes],
                    dtype=float)


def curves(study: Study, specs: Sequence[RunSpec], name: str) -> np.ndarray:
    """Per-episode figure of each run, shape (runs, episodes)."""
    return np.array([episode_values(study[spec], name) for spec in specs])


def windows(episodes: int) -> Tuple[range, range, range]:
    """1-based first and last windows of the comparison (1-5, 26-30 for
    30 episodes) and the plateau window (25-30)."""
    width = comparison_window(episodes)
    plateau = min(6, episodes)
    return (range(1, width + 1), range(episodes - width + 1, episodes + 1),
            range(episodes - plateau + 1, episodes + 1))


def window_text(window: range) -> str:
    """``first-last`` of a 1-based window (one number for one episode)."""
    return (f"{window.start}-{window.stop - 1}" if len(window) > 1
            else f"{window.start}")


def window_mean(values: np.ndarray, window: range) -> np.ndarray:
    """Mean over the window's episodes, NaN where none is finite (e.g. no
    installation reached the target)."""
    selected = values[..., np.asarray(window) - 1]
    count = np.isfinite(selected).sum(axis=-1)
    total = np.where(np.isfinite(selected), selected, 0.0).sum(axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, total / np.maximum(count, 1), np.nan)


def equal_weight_oes(result: RunResult, scenario: Scenario,
                     window: range) -> float:
    """OES with w1 = w2 = 0.5 of the window's mean THF and TJerk (to
    compare runs that learned with different weights)."""
    metrics = dataclasses.replace(scenario.metrics, w1=0.5, w2=0.5)
    thf, tjerk = scored_columns(metrics)
    return oes(float(window_mean(episode_values(result, thf), window)),
               float(window_mean(episode_values(result, tjerk), window)),
               metrics)


def mean_series(result: RunResult, name: str) -> np.ndarray:
    """Mean over the kept episodes of a 100 Hz series (|.| of vectors),
    padded with NaN where shorter episodes have ended."""
    rows = [np.abs(s[name]) if s[name].ndim == 1
            else np.linalg.norm(s[name], axis=1) for s in result.series]
    length = max(row.size for row in rows)
    padded = np.full((len(rows), length), np.nan)
    for index, row in enumerate(rows):
        padded[index, :row.size] = row
    return np.nanmean(padded, axis=0)


def phase_means(result: RunResult, scenario: Scenario,
                name: str) -> Tuple[float, float, float]:
    """Mean of a series in the start, low-restricted and approach/high
    phases, averaged over the kept episodes (NaN where a phase is empty)."""
    entrance = np.asarray(scenario.task.entrance)
    means = []
    for s in result.series:
        values = (s[name] if s[name].ndim == 1
                  else np.linalg.norm(s[name], axis=1))
        time = s["time"]
        near = np.linalg.norm(s["position"] - entrance, axis=1) \
            < APPROACH_DISTANCE
        approach = (int(np.argmax(near)) if near.any() else values.size)
        phases = (
            (time > 0) & (time <= START_PHASE),
            (time > START_PHASE) & (np.arange(values.size) < approach),
            np.arange(values.size) >= approach)
        means.append([float(values[p].mean()) if p.any() else np.nan
                      for p in phases])
    per_phase = np.array(means).T   # phases x kept episodes
    return tuple(window_mean(per_phase,
                             range(1, per_phase.shape[1] + 1)).tolist())


def estimate_columns(matrix: np.ndarray) -> Tuple[np.ndarray, ...]:
    """Mean and 95 % bootstrap interval (low, high) of each column over
    the rows' finite values
    (:func:`~roledrake.experiments.stats.bootstrap_ci`)."""
    estimates: List[Estimate] = [bootstrap_ci(column)
                                 for column in matrix.T]
    return tuple(np.array([getattr(e, name) for e in estimates])
                 for name in ("mean", "low", "high"))


def jerk_share(result: RunResult, scenario: Scenario) -> float:
    """Fraction of the run's OES that comes from the TJerk term (of the
    form OES scores, ``metrics.form``)."""
    metrics = scenario.metrics
    _, tjerk = scored_columns(metrics)
    jerk = metrics.w2 * episode_values(result, tjerk) / metrics.jerk_scale
    return float(np.mean(jerk / episode_values(result, "oes")))


