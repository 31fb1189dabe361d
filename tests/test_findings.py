"""The validation rows' measures, on signals whose answer is known."""

import numpy as np
import pytest

from roledrake.trajectories import minimum_jerk_profile
from roledrake.config import load_scenario
from roledrake.experiments.findings import (Row, _isometric_force, _onset,
                                            _profile_shape, markdown)


def test_profile_shape_of_an_ideal_minimum_jerk_movement():
    time = np.arange(0.0, 3.0, 0.001)
    speed = np.array([minimum_jerk_profile(t, 3.0)[1] for t in time])
    ratio, peak_at = _profile_shape(time, speed)
    assert peak_at == pytest.approx(0.5, abs=0.01)
    # Trimmed at 5 % of the peak: below the untrimmed 1.875.
    assert 1.5 < ratio < 1.875


def test_onset_is_the_heaviest_role_above_half():
    assert _onset({1.0: 0.2, 0.6: 0.55, 0.4: 0.4, 0.1: 0.9}) == 0.6
    assert _onset({1.0: 0.2, 0.4: 0.3}) == 0.0


def test_markdown_has_one_line_per_row():
    rows = [Row("f", "s", "m", "yes", {}), Row("g", "t", "n", "no", {})]
    lines = markdown(rows).splitlines()
    assert len(lines) == 4 and lines[-1] == "| g | t | n | no |"


def test_isometric_force_varies_by_the_operators_rule_along_and_across():
    """The muscle force for a constant command has the SD of the
    operator's noise rule (0.1 |f| + 0.3 N, plus tremor) along the force
    and across it alike, at any direction."""
    operator = load_scenario(task="arm").operator
    expected = np.hypot(operator.noise_coefficient * 20.0
                        + operator.noise_floor, operator.tremor_rms)
    for angle in (0.0, 2.0):
        force = _isometric_force(operator, 20.0, angle, seed=1)
        unit = np.array([np.cos(angle), np.sin(angle)])
        across = np.array([-unit[1], unit[0]])
        assert np.mean(force @ unit) == pytest.approx(20.0, abs=0.5)
        for direction in (unit, across):
            assert np.std(force @ direction) == pytest.approx(expected,
                                                              rel=0.1)
