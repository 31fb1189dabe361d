"""Statistics for the reproduction, in plain numpy.

The claims' intervals are two-sided Student-t confidence intervals across
independent runs (seeds x operators); the figures draw percentile
bootstrap intervals (:func:`bootstrap_ci`), which stay within the range of
the values, and the bench's noise share a paired bootstrap interval of a
ratio of means (:func:`ratio_of_means_ci`). The t quantile is computed exactly
from the regularised incomplete beta function (Numerical Recipes' continued
fraction), so no statistics package is needed.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Sequence

import numpy as np


def _beta_continued_fraction(a: float, b: float, x: float) -> float:
    """Continued fraction of the incomplete beta function (Lentz)."""
    tiny, qab, qap, qam = 1e-300, a + b, a + 1.0, a - 1.0
    c, d = 1.0, 1.0 - qab * x / qap
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 300):
        m2 = 2 * m
        for numerator in (m * (b - m) * x / ((qam + m2) * (a + m2)),
                          -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))):
            d = 1.0 + numerator * d
            d = 1.0 / (d if abs(d) > tiny else tiny)
            c = 1.0 + numerator / c
            c = c if abs(c) > tiny else tiny
            h *= d * c
        if abs(d * c - 1.0) < 1e-15:
            break
    return h


def incomplete_beta(a: float, b: float, x: float) -> float:
    """Regularised incomplete beta I_x(a, b) for x in [0, 1]."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    log_front = (math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b)
                 + a * math.log(x) + b * math.log1p(-x))
    if x < (a + 1.0) / (a + b + 2.0):
        return math.exp(log_front) * _beta_continued_fraction(a, b, x) / a
    return 1.0 - (math.exp(log_front)
                  * _beta_continued_fraction(b, a, 1.0 - x) / b)


def t_cdf(t: float, df: float) -> float:
    """Cumulative distribution of Student's t with ``df`` degrees."""
    tail = 0.5 * incomplete_beta(df / 2.0, 0.5, df / (df + t * t))
    return 1.0 - tail if t >= 0 else tail


def t_quantile(probability: float, df: float) -> float:
    """Quantile of Student's t (e.g. 0.975 for a two-sided 95 % CI)."""
    if not 0.0 < probability < 1.0:
        raise ValueError(f"probability {probability} not in (0, 1)")
    if probability < 0.5:
        return -t_quantile(1.0 - probability, df)
    low, high = 0.0, 1.0
    while t_cdf(high, df) < probability:
        high *= 2.0
    for _ in range(200):
        middle = 0.5 * (low + high)
        if t_cdf(middle, df) < probability:
            low = middle
        else:
            high = middle
        if high - low < 1e-12 * max(1.0, high):
            break
    return 0.5 * (low + high)


@dataclasses.dataclass(frozen=True)
class Estimate:
    """A mean and its confidence interval [low, high] from ``n`` values
    (NaN bounds when n < 2)."""

    mean: float
    low: float
    high: float
    n: int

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
    half = (t_quantile(0.5 + level / 2.0, n - 1)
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
    """Mean of the finite ``values`` with a percentile bootstrap interval
    (``resamples`` resamples, a fixed ``seed``: the same values give the
    same interval). The interval lies within the values' range, so it
    respects the quantity's (a force or a time never gets a band below
    zero); with n < 2 it is NaN."""
    data = np.asarray(values, dtype=float)
    data = data[np.isfinite(data)]
    n = data.size
    if n < 2:
        return Estimate(float(data.mean()) if n else math.nan, math.nan,
                        math.nan, n)
    low, high = _percentile_interval(
        lambda rows: data[rows].mean(axis=1), n, level, resamples, seed)
    return Estimate(float(data.mean()), low, high, n)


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
    half = t_quantile(0.5 + level / 2.0, n - 2) * se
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
