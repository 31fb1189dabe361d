"""The bench's and the reproduction's statistics against hand-computed
values, and the properties every printed interval must have."""

import math

import numpy as np
import pytest

from hypothesis import given, settings
from hypothesis import strategies as st

from roledrake.experiments.stats import (
                                         Estimate, bootstrap_ci, geometric_mean_ci, holm, mean_ci,
                                         paired_difference, pearson, plateau_test, ratio_ci, ratio_of_means_ci,
                                         slope_ci)


def test_mean_ci_of_a_known_sample():
    # mean 3, SD sqrt(2.5), SE sqrt(0.5), t(0.975, 4) = 2.7764.
    estimate = mean_ci([1, 2, 3, 4, 5])
    half = 2.776445 * math.sqrt(0.5)
    assert estimate.mean == 3.0 and estimate.n == 5
    assert estimate.low == pytest.approx(3 - half, rel=1e-6)
    assert estimate.high == pytest.approx(3 + half, rel=1e-6)
    assert estimate.above(1.0) and not estimate.above(1.1)


def test_mean_ci_drops_non_finite_and_needs_two_values():
    assert mean_ci([2.0, np.nan]).n == 1
    assert math.isnan(mean_ci([2.0]).low)
    assert mean_ci([]).n == 0
    assert Estimate(1.0, math.nan, math.nan, 1).text() == "1 (n=1)"


def test_paired_difference():
    estimate = paired_difference([3, 5, 7], [1, 2, 3])  # 2, 3, 4
    assert estimate.mean == pytest.approx(3.0)
    assert estimate.low == pytest.approx(3 - 4.302653 / math.sqrt(3))
    with pytest.raises(ValueError):
        paired_difference([1, 2], [1, 2, 3])


def test_slope_ci_by_hand():
    # b = Sxy / Sxx = 4.5 / 5; SSE = 0.7; SE = sqrt(0.7 / 2 / 5).
    estimate = slope_ci([0, 1, 2, 3], [0, 1, 1, 3])
    half = 4.302653 * math.sqrt(0.07)
    assert estimate.mean == pytest.approx(0.9)
    assert estimate.low == pytest.approx(0.9 - half, rel=1e-6)
    assert estimate.high == pytest.approx(0.9 + half, rel=1e-6)


def _runs(curve, noise=0.0, runs=4):
    rng = np.random.default_rng(0)
    episodes = np.arange(1, 31)
    return np.array([curve(episodes) * (1 + noise * rng.standard_normal(30))
                     for _ in range(runs)])


def test_plateau_test_accepts_a_curve_that_levels_off():
    curves = _runs(lambda e: 1000 + 5000 * np.exp(-e / 4), noise=0.002)
    result = plateau_test(curves, range(25, 31), tolerance=0.02)
    assert result.levels_off
    assert abs(result.slope.mean) < 0.005


def test_plateau_test_rejects_a_curve_still_falling():
    # Slope -200 per episode against a window mean of 4500: -4.4 %.
    curves = _runs(lambda e: 10000 - 200.0 * e, noise=0.002)
    result = plateau_test(curves, range(25, 31), tolerance=0.02)
    assert not result.levels_off
    assert result.slope.mean == pytest.approx(-200 / 4500, rel=0.05)


def test_plateau_test_rejects_a_window_too_noisy_to_tell():
    curves = _runs(lambda e: np.full(e.shape, 1000.0), noise=0.3, runs=2)
    assert not plateau_test(curves, range(25, 31)).levels_off


def test_pearson():
    assert pearson([1, 2, 3], [2, 4, 6]) == pytest.approx(1.0)
    assert pearson([1, 2, 3], [3, 2, 1]) == pytest.approx(-1.0)
    assert math.isnan(pearson([1, 1, 1], [1, 2, 3]))


def test_bootstrap_ci_stays_in_the_range_where_t_does_not():
    # Two positive values far apart: the t interval goes below zero.
    values = [1.0, 30.0]
    assert mean_ci(values).low < 0
    estimate = bootstrap_ci(values)
    assert 1.0 <= estimate.low < estimate.mean < estimate.high <= 30.0
    assert estimate == bootstrap_ci(values)           # fixed seed
    assert math.isnan(bootstrap_ci([5.0, math.nan]).low)   # n = 1


def test_ratio_of_means_ci_resamples_pairs():
    # A constant ratio per pair: every resample gives it.
    exact = ratio_of_means_ci([2.0, 4.0, 6.0], [1.0, 2.0, 3.0])
    assert (exact.mean, exact.low, exact.high, exact.n) == (2.0, 2.0, 2.0, 3)
    # The ratio of the means, not the mean of the ratios (1 and 3 -> 2).
    estimate = ratio_of_means_ci([1.0, 9.0], [1.0, 3.0])
    assert estimate.mean == pytest.approx(2.5)
    assert 1.0 <= estimate.low < estimate.mean < estimate.high <= 3.0
    assert estimate == ratio_of_means_ci([1.0, 9.0], [1.0, 3.0])  # seed
    # A pair with a non-finite member is dropped; n = 1 has no interval.
    single = ratio_of_means_ci([4.0, math.nan], [2.0, 1.0])
    assert single.mean == 2.0 and single.n == 1 and math.isnan(single.low)
    with pytest.raises(ValueError, match="differ in shape"):
        ratio_of_means_ci([1.0, 2.0], [1.0])


positive = st.floats(min_value=1e-3, max_value=1e4, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(st.lists(positive, min_size=2, max_size=30))
def test_no_interval_of_a_positive_quantity_goes_below_zero(values):
    for estimate in (bootstrap_ci(values), geometric_mean_ci(values)):
        assert estimate.low > 0 and estimate.high >= estimate.low
    # The bootstrap's bounds are resampled means: within the values' range.
    estimate = bootstrap_ci(values)
    assert min(values) * (1 - 1e-9) <= estimate.low
    assert estimate.high <= max(values) * (1 + 1e-9)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(positive, positive), min_size=2, max_size=30))
def test_a_ratio_interval_is_positive_and_b_over_a_is_its_reciprocal(pairs):
    a, b = (np.array(side) for side in zip(*pairs))
    forward, backward = ratio_ci(a, b), ratio_ci(b, a)
    assert forward.low > 0
    assert forward.mean * backward.mean == pytest.approx(1.0)
    assert forward.low * backward.high == pytest.approx(1.0)
    assert forward.high * backward.low == pytest.approx(1.0)
    if math.isfinite(forward.p_value):
        assert forward.p_value == pytest.approx(backward.p_value)


def test_ratio_ci_is_a_geometric_mean_with_a_log_t_interval():
    # Ratios 1/2, 2, 4: logs -ln 2, ln 2, 2 ln 2; mean ln 2 / ... by hand.
    logs = np.log([0.5, 2.0, 4.0])
    half = 4.302652729911275 * logs.std(ddof=1) / math.sqrt(3)   # t(0.975, 2)
    estimate = ratio_ci([1.0, 2.0, 4.0], [2.0, 1.0, 1.0])
    assert estimate.mean == pytest.approx(math.exp(logs.mean()))
    assert estimate.low == pytest.approx(math.exp(logs.mean() - half))
    assert estimate.high == pytest.approx(math.exp(logs.mean() + half))
    assert 0 < estimate.p_value < 1
    # A pair with a non-finite or non-positive member is dropped.
    assert ratio_ci([1.0, 2.0, math.nan, 0.0], [1.0, 1.0, 1.0, 1.0]).n == 2
    with pytest.raises(ValueError, match="differ in shape"):
        ratio_ci([1.0, 2.0], [1.0])


def test_bootstrap_ci_of_a_constant_sample_is_that_value():
    assert bootstrap_ci([2.5, 2.5, 2.5]) == Estimate(2.5, 2.5, 2.5, 3)


def test_holm_by_hand():
    # Sorted 0.01, 0.03, 0.04: 3 x 0.01, max(0.03, 2 x 0.03), max(., 0.04).
    adjusted = holm([0.04, 0.01, math.nan, 0.03])
    assert adjusted[[0, 1, 3]] == pytest.approx([0.06, 0.03, 0.06])
    assert math.isnan(adjusted[2])
    assert holm([0.9, 0.01]) == pytest.approx([0.9, 0.02])
    assert holm([0.9, 0.8]) == pytest.approx([1.0, 1.0])
    assert holm([]).size == 0


def test_the_reports_intervals_of_positive_quantities_stay_positive():
    # Skewed positive values whose t interval goes below zero.
    from roledrake.experiments.why import _text
    values = [0.001] * 9 + [10.0]
    t_low = mean_ci(values).low
    assert t_low < 0
    for text in (_text(values), _text(values, ratio=True)):
        low = float(text.split("[")[1].split(",")[0])
        assert low > 0, text
