"""Statistics for the bench and the reproduction (numpy and scipy.stats).

- Quantities that may take either sign (differences, slopes): the mean
  with a two-sided Student-t interval (:func:`mean_ci`).
- Positive or non-negative quantities (OES, forces, times): the mean with a
  bootstrap interval (:func:`positive_mean_ci`, BCa from scipy.stats), which
  stays within the values' range and so never goes below zero.
- Ratios of positive quantities (an allocator's OES over a reference's on
  the same units): the geometric mean of the paired ratios with a t
  interval on their logarithms, back-transformed (:func:`ratio_ci`). Its
  interval is positive, and that of B/A is the reciprocal of A/B's.
- A family of comparisons: Holm's step-down adjustment (:func:`holm`).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Sequence

import numpy as np
from scipy import stats as scipy_stats


@dataclasses.dataclass(frozen=True)
class Estimate:
    """A mean and its confidence interval [low, high] from ``n`` values
    (NaN bounds when n < 2)."""

    mean: float
    low: float
    high: float
    n: int
    # Two-sided p value of the test the interval inverts (NaN if none).
    p_value: float = math.nan

    def above(self, value: float = 0.0) -> bool:
        """The whole interval lies above ``value``."""
        return bool(self.low > value)

    def below(self, value: float = 0.0) -> bool:
        """The whole interval lies below ``value``."""
        return bool(self.high < value)

    def text(self, digits: int = 3) -> str:
        """``mean [low, high]`` with ``digits`` significant digits."""
        if self.n < 2:
            return f"{self.mean:.{digits}g} (n={self.n})"
        return (f"{self.mean:.{digits}g} [{self.low:.{digits}g}, "
                f"{self.high:.{digits}g}]")


def _t_quantile(probability: float, df: float) -> float:
    """Quantile of Student's t (0.975 for a two-sided 95 % interval)."""
    return float(scipy_stats.t.ppf(probability, df))


def mean_ci(values: Sequence[float], level: float = 0.95) -> Estimate:
    """Mean of the finite ``values`` with its t-based confidence interval."""
    data = np.asarray(values, dtype=float)
    data = data[np.isfinite(data)]
    n = data.size
    if n == 0:
        return Estimate(math.nan, math.nan, math.nan, 0)
    mean = float(data.mean())
    if n < 2:
        return Estimate(mean, math.nan, math.nan, n)
    half = (_t_quantile(0.5 + level / 2.0, n - 1)
            * float(data.std(ddof=1)) / math.sqrt(n))
    return Estimate(mean, mean - half, mean + half, n)


def _percentile_interval(statistic, n: int, level: float, resamples: int,
                         seed: int):
    """(low, high): the percentile bootstrap interval of ``statistic``,
    a function of a (resamples, n) array of indices that returns one value
    per row, from ``resamples`` resamples of n indices drawn with ``seed``."""
    rng = np.random.default_rng(seed)
    values = statistic(rng.integers(0, n, size=(resamples, n)))
    tail = 50.0 * (1.0 - level)
    low, high = np.percentile(values, [tail, 100.0 - tail])
    return float(low), float(high)


def bootstrap_ci(values: Sequence[float], level: float = 0.95,
                 resamples: int = 2000, seed: int = 0) -> Estimate:
    """Mean of the finite ``values`` with a BCa bootstrap interval
    (scipy.stats.bootstrap, ``resamples`` resamples drawn with ``seed``:
    the same values give the same interval). The interval lies within the
    values' range, so that of a positive quantity (a force, a time, OES)
    never goes below zero; with n < 2 it is NaN, and a sample of one value
    repeated has the interval [value, value]."""
    data = np.asarray(values, dtype=float)
    data = data[np.isfinite(data)]
    n = data.size
    if n < 2:
        return Estimate(float(data.mean()) if n else math.nan, math.nan,
                        math.nan, n)
    mean = float(data.mean())
    if np.ptp(data) == 0.0:
        return Estimate(mean, mean, mean, n)
    result = scipy_stats.bootstrap(
        (data,), np.mean, confidence_level=level, n_resamples=resamples,
        method="BCa", rng=np.random.default_rng(seed))
    low, high = (float(result.confidence_interval.low),
                 float(result.confidence_interval.high))
    if not (math.isfinite(low) and math.isfinite(high)):
        low, high = _percentile_interval(lambda rows: data[rows].mean(axis=1),
                                         n, level, resamples, seed)
    # BCa's bounds are bootstrap means: inside the range but for rounding.
    low, high = max(low, float(data.min())), min(high, float(data.max()))
    return Estimate(mean, low, high, n)


def geometric_mean_ci(values: Sequence[float],
                      level: float = 0.95) -> Estimate:
    """Geometric mean of the finite positive ``values`` with the t interval
    of their mean logarithm, back-transformed (always positive); the p
    value tests a geometric mean of 1 (two-sided)."""
    data = np.asarray(values, dtype=float)
    data = data[np.isfinite(data) & (data > 0)]
    logs = mean_ci(np.log(data), level)
    p_value = (float(scipy_stats.ttest_1samp(np.log(data), 0.0).pvalue)
               if data.size >= 2 and np.ptp(np.log(data)) > 0 else math.nan)
    return Estimate(math.exp(logs.mean) if data.size else math.nan,
                    math.exp(logs.low), math.exp(logs.high), logs.n, p_value)


def ratio_ci(numerator: Sequence[float], denominator: Sequence[float],
             level: float = 0.95) -> Estimate:
    """Paired ratio of positive quantities (the same unit under two
    entries): the geometric mean of numerator / denominator with a t
    interval on the log ratios, back-transformed, and the p value of a
    ratio of 1. Pairs with a non-finite or non-positive member are dropped.
    ``ratio_ci(b, a)`` is exactly the reciprocal of ``ratio_ci(a, b)``."""
    a = np.asarray(numerator, dtype=float)
    b = np.asarray(denominator, dtype=float)
    if a.shape != b.shape:
        raise ValueError(f"paired samples differ in shape: {a.shape}, "
                         f"{b.shape}")
    keep = np.isfinite(a) & np.isfinite(b) & (a > 0) & (b > 0)
    return geometric_mean_ci(a[keep] / b[keep], level)


def holm(p_values: Sequence[float]) -> np.ndarray:
    """Holm's step-down adjusted p values of a family of tests (NaN stays
    NaN and does not count in the family): reject test i at family-wise
    level a when its adjusted p value is below a."""
    p = np.asarray(p_values, dtype=float)
    adjusted = np.full(p.shape, math.nan)
    finite = np.flatnonzero(np.isfinite(p))
    order = finite[np.argsort(p[finite], kind="stable")]
    running = 0.0
    for rank, index in enumerate(order):
        running = max(running, min(1.0, (order.size - rank) * p[index]))
        adjusted[index] = running
    return adjusted


def ratio_of_means_ci(numerator: Sequence[float],
                      denominator: Sequence[float], level: float = 0.95,
                      resamples: int = 2000, seed: int = 0) -> Estimate:
    """mean(numerator) / mean(denominator) over pairs (the same run or
    installation), with a percentile bootstrap interval that resamples
    the pairs (a fixed ``seed``); pairs with a non-finite member are
    dropped; with n < 2 the interval is NaN."""
    a = np.asarray(numerator, dtype=float)
    b = np.asarray(denominator, dtype=float)
    if a.shape != b.shape:
        raise ValueError(f"paired samples differ in shape: {a.shape}, "
                         f"{b.shape}")
    keep = np.isfinite(a) & np.isfinite(b)
    a, b = a[keep], b[keep]
    n = a.size
    ratio = float(a.mean() / b.mean()) if n else math.nan
    if n < 2:
        return Estimate(ratio, math.nan, math.nan, n)
    low, high = _percentile_interval(
        lambda rows: a[rows].mean(axis=1) / b[rows].mean(axis=1), n, level,
        resamples, seed)
    return Estimate(ratio, low, high, n)


def paired_difference(a: Sequence[float], b: Sequence[float],
                      level: float = 0.95) -> Estimate:
    """Mean of a - b over pairs (same run) with its confidence interval;
    pairs with a non-finite member are dropped."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape:
        raise ValueError(f"paired samples differ in shape: {a.shape}, "
                         f"{b.shape}")
    return mean_ci(a - b, level)


def slope(x: Sequence[float], y: Sequence[float]) -> float:
    """Least-squares slope of y on x over the finite points (NaN if fewer
    than two distinct x)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    keep = np.isfinite(x) & np.isfinite(y)
    x, y = x[keep], y[keep]
    if x.size < 2 or np.ptp(x) == 0:
        return math.nan
    centred = x - x.mean()
    return float(centred @ (y - y.mean()) / (centred @ centred))


def slope_ci(x: Sequence[float], y: Sequence[float],
             level: float = 0.95) -> Estimate:
    """Ordinary least-squares slope of y on x with its t interval (n - 2
    degrees of freedom); for points pooled across runs."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    keep = np.isfinite(x) & np.isfinite(y)
    x, y = x[keep], y[keep]
    n = x.size
    b = slope(x, y)
    if n < 3 or not math.isfinite(b):
        return Estimate(b, math.nan, math.nan, n)
    centred = x - x.mean()
    residual = y - y.mean() - b * centred
    se = math.sqrt(float(residual @ residual) / (n - 2)
                   / float(centred @ centred))
    half = _t_quantile(0.5 + level / 2.0, n - 2) * se
    return Estimate(b, b - half, b + half, n)


def run_slopes(curves: np.ndarray, episodes: Sequence[int]) -> np.ndarray:
    """Slope per run (row of ``curves``) over the 1-based ``episodes``."""
    columns = np.asarray(episodes) - 1
    return np.array([slope(episodes, row[columns]) for row in curves])


@dataclasses.dataclass(frozen=True)
class PlateauTest:
    """Whether learning curves level off over a window of episodes.

    ``slope`` is the mean over runs of each run's least-squares slope over
    the window, as a fraction of the window's mean value per episode; the
    curves level off when its whole confidence interval lies within
    +-``tolerance`` (an equivalence test: a noisy window whose interval is
    wide does not pass).
    """

    slope: Estimate
    tolerance: float
    window: Sequence[int]

    @property
    def levels_off(self) -> bool:
        """The interval of the relative slope lies inside the tolerance."""
        return bool(-self.tolerance < self.slope.low
                    and self.slope.high < self.tolerance)


def plateau_test(curves: np.ndarray, window: Sequence[int],
                 tolerance: float = 0.02,
                 level: float = 0.95) -> PlateauTest:
    """Plateau test of per-run curves, shape (runs, episodes).

    Args:
        curves: one row per run, one column per episode (1-based).
        window: the 1-based episodes to test (e.g. 25..30).
        tolerance: largest relative change per episode still called flat.
    """
    curves = np.atleast_2d(np.asarray(curves, dtype=float))
    columns = np.asarray(window) - 1
    scale = np.nanmean(curves[:, columns], axis=1)
    relative = run_slopes(curves, window) / scale
    return PlateauTest(mean_ci(relative, level), tolerance, tuple(window))


def pearson(x: Sequence[float], y: Sequence[float]) -> float:
    """Correlation coefficient of the finite pairs (NaN if degenerate)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    keep = np.isfinite(x) & np.isfinite(y)
    x, y = x[keep] - x[keep].mean(), y[keep] - y[keep].mean()
    norm = math.sqrt(float(x @ x) * float(y @ y))
    return float(x @ y / norm) if norm > 0 else math.nan
