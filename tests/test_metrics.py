import dataclasses

import numpy as np
import pytest

from roledrake.config import ArmTaskConfig, MetricsConfig
from roledrake.systems import CooperationMetrics
from roledrake.systems.metrics import TOTAL_NAMES, scored_columns
from roledrake.task import TaskGeometry

from conftest import step_discrete


def _metrics(task=None, **changes):
    config = dataclasses.replace(MetricsConfig(), **changes)
    geometry = TaskGeometry(dataclasses.replace(ArmTaskConfig(),
                                                **(task or {})))
    metrics = CooperationMetrics(config, geometry, 0.001)
    return metrics, metrics.CreateDefaultContext(), geometry


def _fix(metrics, context, f_h, jerk, position):
    metrics.GetInputPort("f_h").FixValue(context, f_h)
    metrics.GetInputPort("jerk").FixValue(context, jerk)
    metrics.GetInputPort("panel_state").FixValue(
        context, np.concatenate([position, np.zeros(3)]))


def _totals(metrics, context):
    return dict(zip(TOTAL_NAMES,
                    metrics.GetOutputPort("totals").Eval(context)))


def test_sums_on_a_known_signal():
    metrics, context, geometry = _metrics(w1=0.3, w2=0.7, force_scale=2.0,
                                          jerk_scale=4.0, form="sum")
    _fix(metrics, context, [3.0, 4.0, 0.0], [0.0, 2.0, 0.0], geometry.start)
    step_discrete(metrics, context, times=10)
    totals = _totals(metrics, context)
    assert totals["thf"] == pytest.approx(50.0)      # 10 ticks x 5 N
    assert totals["tjerk"] == pytest.approx(20.0)    # 10 ticks x 2 m/s^3
    assert totals["oes"] == pytest.approx(0.3 * 50 / 2 + 0.7 * 20 / 4)
    assert metrics.GetOutputPort("oes").Eval(context)[0] == totals["oes"]
    assert totals["ticks"] == 10
    assert totals["violations"] == 0 and totals["reached"] == 0


def test_paper_literal_sums_with_unit_scales():
    metrics, context, geometry = _metrics(force_scale=1.0, jerk_scale=1.0,
                                          form="sum")
    _fix(metrics, context, [1.0, 0.0, 0.0], [0.0, 0.0, 3.0], geometry.start)
    step_discrete(metrics, context, times=4)
    expected = 0.5 * 4 + 0.5 * 12
    assert _totals(metrics, context)["oes"] == pytest.approx(expected)


def test_violations_count_each_exit_and_reaching_is_latched():
    metrics, context, geometry = _metrics(task={"settle_time": 0.0})
    zero = np.zeros(3)
    outside = geometry.entrance + [0.1, 0.0, 0.0] + [0, 0.1, 0]  # off axis
    inside_opening = geometry.entrance + 0.5 * (geometry.target -
                                                geometry.entrance)
    assert not geometry.is_allowed(outside)
    assert geometry.is_allowed(inside_opening)
    for position, ticks in ((geometry.start, 3), (outside, 5),
                            (inside_opening, 2), (outside, 1),
                            (geometry.target, 1), (inside_opening, 1)):
        _fix(metrics, context, zero, zero, position)
        step_discrete(metrics, context, times=ticks)
    totals = _totals(metrics, context)
    assert totals["violations"] == 2
    assert totals["reached"] == 1
    assert metrics.reached(context)


def test_integrals_are_the_sums_times_the_tick():
    metrics, context, geometry = _metrics()
    _fix(metrics, context, [3.0, 4.0, 0.0], [0.0, 2.0, 0.0], geometry.start)
    step_discrete(metrics, context, times=10)
    totals = _totals(metrics, context)
    assert totals["thf_integral"] == pytest.approx(10 * 0.001 * 5.0)
    assert totals["tjerk_integral"] == pytest.approx(10 * 0.001 * 2.0)


@pytest.mark.parametrize("form, thf, tjerk", [
    ("integral", "thf_integral", "tjerk_integral"), ("sum", "thf", "tjerk")])
def test_oes_uses_the_form_the_config_names(form, thf, tjerk):
    metrics, context, geometry = _metrics(form=form)
    _fix(metrics, context, [1.0, 0.0, 0.0], [0.0, 0.0, 3.0], geometry.start)
    step_discrete(metrics, context, times=4)
    totals = _totals(metrics, context)
    config = MetricsConfig(form=form)
    assert totals["oes"] == pytest.approx(0.5 * totals[thf] / config.force_scale
                                          + 0.5 * totals[tjerk]
                                          / config.jerk_scale)
    assert scored_columns(config) == (thf, tjerk)


def _walk(metrics, context, geometry, path):
    """Holds P at each (offset along the opening's axis from the target
    (m), ticks) of ``path`` in turn."""
    zero = np.zeros(3)
    for along, ticks in path:
        _fix(metrics, context, zero, zero, geometry.target
             + along * geometry.axis)
        step_discrete(metrics, context, times=ticks)
    return _totals(metrics, context)


def test_an_overshoot_is_measured_and_the_episode_ends_once_settled():
    # h = 1 ms; settle 0.1 s = 100 ticks. Arrive at tick 10, go 15 mm
    # past the target (out of the 10 mm band) for 20 ticks, come back.
    metrics, context, geometry = _metrics(task={"settle_time": 0.1,
                                                "max_dwell": 1.0})
    totals = _walk(metrics, context, geometry, [
        (-0.05, 10), (0.0, 5), (0.015, 20), (0.004, 99)])
    assert totals["reached"] == 0 and totals["settled"] == 0
    assert totals["overshoot"] == pytest.approx(0.015)
    assert totals["arrival_time"] == pytest.approx(0.010)
    # Left the band at tick 15, back at tick 35: settling 25 ms.
    assert totals["settling_time"] == pytest.approx(0.025)
    totals = _walk(metrics, context, geometry, [(0.004, 1), (0.0, 50)])
    assert totals["settled"] == 1 and totals["reached"] == 1
    assert totals["ticks"] == 10 + 5 + 20 + 100  # held from the end on
    # The corridor ends 20 mm past the target: 15 mm is still inside.
    assert totals["time_outside"] == 0.0


def test_an_unsettled_panel_ends_after_the_dwell():
    metrics, context, geometry = _metrics(task={"settle_time": 0.1,
                                                "max_dwell": 0.2})
    swing = [(0.0, 30), (0.05, 30)] * 5  # in and out, 50 mm past
    totals = _walk(metrics, context, geometry, [(-0.05, 10)] + swing)
    assert totals["reached"] == 1 and totals["settled"] == 0
    assert totals["ticks"] == 10 + 200       # 0.2 s after the arrival
    assert totals["overshoot"] == pytest.approx(0.05)
    # 50 mm past the target is outside the corridor (it ends at 20 mm):
    # three of the 30-tick swings out fell within the dwell.
    assert totals["time_outside"] == pytest.approx(0.09)


def test_precision_is_scored_only_with_its_weight():
    path = [(-0.05, 10), (0.03, 20), (0.0, 100)]
    plain = _walk(*_metrics(task={"settle_time": 0.05}), path)
    scored = _walk(*_metrics(task={"settle_time": 0.05},
                             precision_weight=2.0), path)
    geometry = TaskGeometry(ArmTaskConfig())
    precision = (scored["overshoot"] / geometry.tolerance
                 + scored["time_outside"] + scored["settling_time"])
    assert precision > 0
    assert scored["oes"] == pytest.approx(plain["oes"] + 2.0 * precision)
