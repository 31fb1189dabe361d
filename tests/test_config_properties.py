"""Property-based tests of validation: generated valid scenarios build and
simulate with finite state; each generated invalid one is refused naming
the field that was made invalid.

Validity is known by construction (valid ranges, then one mutation from a
catalogue of invalid values), not by asking the validator. Print how many
configurations were tried with::

    python -m pytest tests/test_config_properties.py \\
        --hypothesis-show-statistics
"""

import copy
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from roledrake.config import (ConfigError, OneDofTaskConfig, Scenario,
                              dump_scenario, load_scenario,
                              load_scenario_text, validate)
from roledrake.runner import EpisodeRunner

NAN, INF = math.nan, math.inf


def _floats(low, high):
    return st.floats(low, high, allow_nan=False, allow_infinity=False)


@st.composite
def valid_scenarios(draw):
    """A 1-DOF scenario valid by construction, short enough to simulate
    (0.05-0.2 s, one episode)."""
    h = draw(st.sampled_from([0.0005, 0.001, 0.002]))
    period_ticks = draw(st.integers(1, 20))
    limit_ticks = draw(st.integers(max(period_ticks + 1, round(0.05 / h)),
                                   round(0.2 / h)))
    actions = draw(st.lists(_floats(0.1, 1.0), min_size=1, max_size=6,
                            unique=True))
    law = draw(st.sampled_from(["force_scaling", "literal"]))
    mass = draw(_floats(5.0, 60.0))
    gain = 1 / min(actions) if law == "force_scaling" else 2 - min(actions)
    start = draw(_floats(-1.0, 1.0))
    entrance = start + draw(_floats(0.0, 1.5))
    target = entrance + draw(_floats(0.05, 0.5))
    kind, frozen = draw(st.sampled_from([
        ("q_learning", False), ("q_learning", True), ("fixed", False),
        ("schedule", False)]))
    w1 = draw(_floats(0.0, 1.0))

    scenario = Scenario(task=OneDofTaskConfig())
    scenario.seed = draw(st.integers(0, 2 ** 31))
    scenario.episodes = 1
    scenario.time_step = h
    scenario.visualization.record = False
    task = scenario.task
    task.start, task.entrance, task.target = [start], [entrance], [target]
    task.low_area_min = [min(start, entrance) - draw(_floats(0.01, 1.0))]
    task.low_area_max = [max(start, entrance) + draw(_floats(0.0, 1.0))]
    task.target_tolerance = draw(_floats(0.001, 0.04))
    task.opening_half_width = draw(_floats(0.001, 0.1))
    task.overshoot_allowance = draw(_floats(0.0, 0.1))
    task.time_limit = limit_ticks * h
    task.panel_mass = draw(_floats(1.0, 300.0))
    task.tracking_kp = draw(_floats(1.0, 0.2 / h ** 2))
    task.tracking_kd = draw(_floats(0.0, 0.45 / h))
    operator = scenario.operator
    operator.variant = draw(st.sampled_from(
        ["nominal", "hesitant", "aggressive", "noisy"]))
    operator.stiffness_transport = draw(_floats(10.0, 2000.0))
    operator.stiffness_precision = draw(_floats(10.0, 3000.0))
    # Both inertial-feedback bounds, with a margin of 2.
    operator.hand_mass = draw(_floats(0.05, 0.5 * min(mass / gain,
                                                      task.panel_mass)))
    operator.feedback_delay = draw(_floats(0.0, 0.5))
    operator.muscle_time_constant = draw(_floats(0.001, 0.2))
    operator.noise_coefficient = draw(_floats(0.0, 0.5))
    operator.max_force = draw(_floats(1.0, 300.0))
    operator.transport_speed = draw(_floats(0.05, 1.0))
    admittance = scenario.admittance
    admittance.mass, admittance.role_law = mass, law
    admittance.damping = draw(_floats(1.0, 400.0))
    admittance.stiffness = draw(_floats(0.0, 500.0))
    for name in ("max_force", "max_acceleration"):
        setattr(admittance, name, draw(_floats(0.01, 5000.0)))
    admittance.max_speed = draw(_floats(0.01, 100.0))
    admittance.max_saturation_time = draw(_floats(0.01, 600.0))
    admittance.role_transition = draw(st.sampled_from(
        ["step", "rate_limit", "first_order"]))
    admittance.role_rate_limit = draw(_floats(1e-3, 1e6))
    admittance.role_time_constant = draw(_floats(1e-4, 600.0))
    fuzzy = scenario.fuzzy
    fuzzy.sets_per_signal = draw(st.integers(2, 6))
    for name in ("force_range", "force_rate_range", "position_range",
                 "acceleration_range"):
        low = draw(_floats(-10.0, 10.0))
        setattr(fuzzy, name, [low, max(low, 0.0) + draw(_floats(0.1, 300))])
    learning = scenario.learning
    learning.actions = actions
    learning.initial_role = draw(st.sampled_from(actions))
    learning.fixed_role = draw(st.sampled_from(actions))
    learning.schedule = draw(st.lists(st.sampled_from(actions), min_size=3,
                                      max_size=3))
    learning.frozen = frozen
    scenario.allocator.kind = kind
    learning.period = period_ticks * h
    learning.learning_rate = draw(_floats(0.01, 1.0))
    learning.discount = draw(_floats(0.0, 1.0))
    learning.update_rule = draw(st.sampled_from(["sarsa", "q_learning"]))
    learning.exploration = draw(st.sampled_from(["greedy",
                                                 "epsilon_greedy"]))
    learning.epsilon = draw(_floats(0.0, 1.0))
    learning.action_form = draw(st.sampled_from(["absolute", "delta"]))
    metrics = scenario.metrics
    metrics.w1, metrics.w2 = w1, 1.0 - w1
    metrics.force_scale = draw(_floats(0.01, 1000.0))
    metrics.jerk_scale = draw(_floats(0.01, 1000.0))
    metrics.jerk_signal = draw(st.sampled_from(["commanded", "measured"]))
    return scenario


def _not_positive():
    return st.one_of(_floats(-1e6, 0.0), st.sampled_from([NAN, INF, -INF]))


def _not_number():
    return st.sampled_from(["1.0", None, True, [1.0]])


# field -> (strategy of (scenario -> bad value), the field the error names)
def _constant(values):
    return values.map(lambda value: lambda scenario: value)


_POSITIVE = [
    "task.opening_half_width", "task.target_tolerance", "task.time_limit",
    "task.panel_mass", "task.tracking_kp", "operator.stiffness_transport",
    "operator.stiffness_precision", "operator.hand_mass",
    "operator.muscle_time_constant", "operator.max_force",
    "operator.transport_speed", "operator.insertion_speed",
    "operator.alignment_tolerance", "admittance.mass", "admittance.damping",
    "admittance.max_force", "admittance.max_acceleration",
    "admittance.max_speed", "admittance.max_saturation_time",
    "admittance.role_rate_limit", "admittance.role_time_constant",
    "learning.period", "metrics.force_scale", "metrics.jerk_scale",
    "visualization.frames_per_second", "time_step"]
_NON_NEGATIVE = [
    "task.overshoot_allowance", "task.tracking_kd", "admittance.stiffness",
    "operator.damping_to_stiffness", "operator.feedback_delay",
    "operator.noise_coefficient", "operator.noise_floor",
    "operator.aim_error", "operator.fitts_intercept", "operator.fitts_slope"]
_FRACTIONS = ["learning.discount", "learning.epsilon"]
_CHOICES = ["operator.variant", "admittance.role_law",
            "admittance.literal_robot_force", "admittance.role_transition",
            "learning.update_rule", "learning.exploration",
            "learning.action_form", "metrics.jerk_signal"]

MUTATIONS = {}
for _name in _POSITIVE:
    MUTATIONS[_name] = (_constant(st.one_of(_not_positive(), _not_number())),
                        _name)
for _name in _NON_NEGATIVE:
    MUTATIONS[_name] = (_constant(st.one_of(
        _floats(-1e6, -1e-9), st.sampled_from([NAN, INF, -INF]),
        _not_number())), _name)
# No physical quantity here reaches 1e30 (products of two would overflow).
for _name in _POSITIVE + _NON_NEGATIVE:
    MUTATIONS[f"{_name}#huge"] = (_constant(st.sampled_from(
        [1e30, 1e155, 1e308])), _name)
for _name in _FRACTIONS:
    MUTATIONS[_name] = (_constant(st.one_of(
        _floats(1.0 + 1e-9, 1e6), _floats(-1e6, -1e-9),
        st.sampled_from([NAN]), _not_number())), _name)
for _name in _CHOICES:
    MUTATIONS[_name] = (_constant(st.one_of(st.text(max_size=8),
                                            st.sampled_from([None, 1]))),
                        _name)
MUTATIONS.update({
    "learning.frozen": (_constant(st.sampled_from([None, 1, "yes", 0.0])),
                        "learning.frozen"),
    "seed": (_constant(st.one_of(st.integers(max_value=-1),
                                 st.sampled_from([1.5, "1", True]))),
             "seed"),
    "episodes": (_constant(st.one_of(st.integers(max_value=0),
                                     st.sampled_from([2.0, "3", True]))),
                 "episodes"),
    "time_step#range": (_constant(st.one_of(_floats(0.0101, 1.0),
                                            _floats(1e-9, 0.99e-4))),
                        "time_step"),
    "task.time_limit#ticks": (st.floats(0.1, 0.9).map(
        lambda fraction: lambda s: s.task.time_limit
        + fraction * s.time_step), "task.time_limit"),
    "task.time_limit#long": (_constant(_floats(600.5, 1e6)),
                             "task.time_limit"),
    "task.target_tolerance#long": (st.just(lambda s: abs(
        s.task.target[0] - s.task.entrance[0]) * 1.01),
        "task.target_tolerance"),
    "task.tracking_kp#stiff": (st.floats(0.26, 100).map(
        lambda c: lambda s: c / s.time_step ** 2), "task.tracking_kp"),
    "task.tracking_kd#high": (st.floats(0.51, 100).map(
        lambda c: lambda s: c / s.time_step), "task.tracking_kd"),
    "task.start": (_constant(st.one_of(
        st.lists(_floats(-1, 1), min_size=2, max_size=4), st.just([]),
        st.just([NAN]), st.just("0.0"))), "task.start"),
    "task.start#outside": (st.just(lambda s: [s.task.low_area_min[0] - 1]),
                           "task.start"),
    "task.target": (_floats(0.0, 1.0).map(
        lambda back: lambda s: [s.task.entrance[0] - back]), "task.target"),
    "task.low_area_min": (st.just(lambda s: list(s.task.low_area_max)),
                          "task.low_area_min[0]"),
    "operator.feedback_delay#long": (_constant(_floats(1.01, 100)),
                                     "operator.feedback_delay"),
    "operator.aim_error#large": (_constant(_floats(1.01, 100)),
                                 "operator.aim_error"),
    # A hand heavier than the admittance's mass (gain >= 1).
    "admittance.mass#light": (st.floats(0.01, 1.0).map(
        lambda factor: lambda s: factor * s.operator.hand_mass),
        "admittance.mass"),
    "task.panel_mass#light": (st.floats(0.01, 1.0).map(
        lambda factor: lambda s: factor * s.operator.hand_mass),
        "task.panel_mass"),
    "fuzzy.sets_per_signal": (_constant(st.one_of(
        st.integers(max_value=1), st.integers(11, 1000),
        st.sampled_from([2.5, "5", True]))), "fuzzy.sets_per_signal"),
    "fuzzy.force_range": (_constant(st.one_of(
        st.tuples(_floats(0, 100), _floats(0, 100)).map(
            lambda pair: [max(pair), min(pair)]),
        st.just([NAN, 1.0]), st.just([1.0]), st.just([-5.0, 0.0]))),
        "fuzzy.force_range"),
    "fuzzy.force_rate_range": (_constant(st.sampled_from(
        [[1.0, -1.0], [0.0, 0.0], [0.0, INF], [1.0, 2.0, 3.0]])),
        "fuzzy.force_rate_range"),
    "learning.actions": (_constant(st.one_of(
        st.just([]), st.lists(_floats(0.1, 1.0), min_size=1).map(
            lambda values: values + values[:1]))), "learning.actions"),
    "learning.actions#role": (_constant(st.one_of(
        _floats(-10, 0.0999), _floats(1.0001, 10),
        st.sampled_from([NAN, INF, "0.4"])).map(lambda bad: [bad])),
        "learning.actions[0]"),
    "learning.initial_role": (st.just(lambda s: min(
        s.learning.actions) - 1e-6 if min(s.learning.actions) > 0.1 + 1e-5
        else max(s.learning.actions) + 1e-6), "learning.initial_role"),
    "learning.schedule": (st.just(lambda s: [
        max(s.learning.actions) + 1e-6] * 3), "learning.schedule[0]"),
    "learning.fixed_role": (_constant(st.one_of(
        _floats(-1, 0.0999), _floats(1.0001, 10),
        st.sampled_from([NAN]))), "learning.fixed_role"),
    "learning.learning_rate": (_constant(st.one_of(
        st.just(0.0), _floats(1.0001, 10), st.sampled_from([NAN]))),
        "learning.learning_rate"),
    "learning.period#ticks": (st.floats(0.1, 0.9).map(
        lambda fraction: lambda s: s.learning.period
        + fraction * s.time_step), "learning.period"),
    "learning.period#long": (st.just(lambda s: s.task.time_limit),
                             "learning.period"),
    "metrics.w1": (_constant(st.one_of(_floats(1.0001, 5),
                                       _floats(-5, -1e-4))), "metrics.w1"),
    "metrics.w2": (_constant(_floats(0, 1)), "metrics.w1"),
    "visualization.record": (_constant(st.sampled_from(["yes", 1, None])),
                             "visualization.record"),
    "visualization.record_episode": (_constant(st.one_of(
        st.integers(1, 100), st.integers(max_value=-2))),
        "visualization.record_episode"),
})


def _set(scenario, field, value):
    *path, name = field.split("#")[0].split(".")
    owner = scenario
    for part in path:
        owner = getattr(owner, part)
    setattr(owner, name, value)


@st.composite
def invalid_scenarios(draw):
    """(scenario, the field its error must name): a valid scenario with one
    value made invalid."""
    scenario = draw(valid_scenarios())
    field = draw(st.sampled_from(sorted(MUTATIONS)))
    values, expected = MUTATIONS[field]
    value = draw(values)(scenario)
    if field == "metrics.w2" and abs(scenario.metrics.w1 + value - 1) < 1e-6:
        # Keep the sum off 1 and w2 itself in [0, 1].
        value += -0.5 if value > 0.5 else 0.5
    if field == "learning.fixed_role":
        scenario.allocator.kind = "fixed"
    if field == "learning.schedule":
        scenario.allocator.kind = "schedule"
    _set(scenario, field, value)
    return scenario, expected


@pytest.mark.slow
@settings(max_examples=600, deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(invalid_scenarios())
def test_every_invalid_scenario_is_refused_naming_its_field(case):
    scenario, field = case
    try:
        validate(scenario)
    except ConfigError as error:
        assert str(error).startswith(f"{field}"), (field, str(error))
        assert "\n" not in str(error)
    else:
        raise AssertionError(f"accepted an invalid {field}")


@pytest.mark.slow
@settings(max_examples=100, deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(valid_scenarios())
def test_every_valid_scenario_builds_and_simulates_finitely(scenario):
    validate(scenario)
    # It survives its own YAML, too.
    again = load_scenario_text(dump_scenario(scenario))
    assert again == scenario
    runner = EpisodeRunner(copy.deepcopy(scenario))
    result = runner.run_episode(0)
    assert not result.status.startswith("non-finite"), result.status
    context = runner.simulator.get_context()
    state = context.get_discrete_state()
    assert all(np.isfinite(state.get_value(group)).all()
               for group in range(state.num_groups()))
    assert np.isfinite(runner.q_table).all()
    assert result.ticks >= 1


@settings(max_examples=150, deadline=None)
@given(st.sampled_from([
    ("learning.discount", "abc"), ("learning.discount", "[1, 2]"),
    ("seed", "1.5"), ("episodes", "true"), ("task.start", "abc"),
    ("learning.actions", "0.3"), ("admittance.mass", "-3"),
    ("metrics.w1", "{a: 1}"), ("fuzzy.sets_per_signal", "0"),
    ("task.time_limit", "0.0105"), ("learning.nonsense", "1"),
    ("admittance.max_speed", ".nan"), ("task.tracking_kp", "1e9")]),
    st.sampled_from(["one_dof", "arm"]))
def test_bad_yaml_values_are_refused_naming_the_field(case, task):
    field, text = case
    try:
        load_scenario(task=task, overrides=[f"{field}={text}"])
    except ConfigError as error:
        message = str(error)
        assert field.split(".")[-1] in message, message
        assert "\n" not in message
    else:
        raise AssertionError(f"accepted {field}={text}")
