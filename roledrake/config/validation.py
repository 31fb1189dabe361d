"""Validation of a loaded scenario: every check names the field it refuses."""

import math
from pathlib import Path
from typing import List, Optional, Sequence

import numpy as np

from roledrake.config.allocator_schema import PER_AXIS_KINDS
from roledrake.config.arm_model import check_arm_model
from roledrake.config.ranges import (  # noqa: F401 (re-exported)
    MAX_SETS_PER_SIGNAL, MAX_ACTIONS, MAX_Q_ENTRIES, MAX_EPISODES, MAX_FEEDBACK_DELAY,
    MAX_TIME_LIMIT, MIN_TIME_STEP, MAX_TIME_STEP, MAX_COORDINATE, MAX_FUZZY_BOUND,
    MAX_PANEL_SIZE, MAX_FILTER_COEFFICIENT, RANGES, Range)
from roledrake.config.schema import (ARM_MODEL_URL, FACTORY_PATTERN,
                                     FEATURE_NAMES, MAX_FILTER_ORDER,
                                     MIN_HUMAN_ROLE, TASK_PHASES,
                                     ActionForm, AllocatorKind,
                                     ArmIkMethod, ArmTaskConfig, ConfigError,
                                     Exploration, FilterKind, FuzzyConfig,
                                     JerkSignal,
                                     LiteralRobotForce,
                                     MetricForm, MetricsConfig, NoiseModel,
                                     OneDofTaskConfig, OperatorConfig,
                                     OperatorVariant, PositionFeature, RoleLaw,
                                     RoleTransition,
                                     Scenario, SensingConfig, SensorModel,
                                     TaskConfig, UpdateRule, allocator_kind)

# Tolerance (relative) of "a whole multiple of the time step".
_TICK_TOLERANCE = 1e-9


def _require(condition: bool, field: str, message: str) -> None:
    if not condition:
        raise ConfigError(f"{field}: {message}")


def _number(value, field: str) -> None:
    _require(isinstance(value, (int, float)) and not isinstance(value, bool),
             field, f"must be a number (got {value!r})")


def _finite(value: float, field: str) -> None:
    _number(value, field)
    _require(math.isfinite(value), field,
             f"must be a finite number (got {value!r})")


def _integer(value, field: str, minimum: int) -> None:
    _require(isinstance(value, int) and not isinstance(value, bool)
             and value >= minimum, field,
             f"must be an integer >= {minimum} (got {value!r})")


def _choice(value: str, options: Sequence[str], field: str) -> None:
    _require(isinstance(value, str) and value in options, field,
             f"must be one of {list(options)} (got {value!r})")


def _flag(value, field: str) -> None:
    _require(isinstance(value, bool), field,
             f"must be true or false (got {value!r})")


def _in_range(value, field: str, bounds: Range) -> None:
    _finite(value, field)
    low = "[" if bounds.closed else "("
    above = value >= bounds.low if bounds.closed else value > bounds.low
    unit = f" {bounds.unit}" if bounds.unit else ""
    _require(above and value <= bounds.high, field,
             f"must lie in {low}{bounds.low:g}, {bounds.high:g}]{unit} "
             f"(got {value:g})")


def _check_ranges(scenario: Scenario) -> None:
    for field, bounds in RANGES.items():
        value = scenario
        for name in field.split("."):
            value = getattr(value, name)
        _in_range(value, field, bounds)


def _vector(values, length: Optional[int], field: str,
            bound: float = MAX_COORDINATE) -> None:
    _require(isinstance(values, (list, tuple)), field,
             f"must be a list of numbers (got {values!r})")
    if length is not None:
        _require(len(values) == length, field,
                 f"must have {length} entries (got {len(values)})")
    for index, value in enumerate(values):
        _in_range(value, f"{field}[{index}]", Range(-bound, bound,
                                                    closed=True))


def _range(values: List[float], field: str) -> None:
    _vector(values, 2, field, MAX_FUZZY_BOUND)
    _require(values[0] < values[1], field,
             f"low must be below high (got {values!r})")


def _ticks(duration: float, time_step: float) -> Optional[int]:
    """``duration`` in whole ticks of ``time_step``, or None."""
    ratio = duration / time_step
    ticks = round(ratio)
    return ticks if abs(ratio - ticks) <= _TICK_TOLERANCE * ratio else None


def _role(value: float, field: str) -> None:
    _finite(value, field)
    _require(MIN_HUMAN_ROLE <= value <= 1, field,
             f"a role alpha_1 must lie in [{MIN_HUMAN_ROLE}, 1] "
             f"(got {value})")


def _validate_task(task: TaskConfig, time_step: float) -> None:
    _require(isinstance(task, (ArmTaskConfig, OneDofTaskConfig)), "task",
             f"must be an ArmTaskConfig or a OneDofTaskConfig (got "
             f"{type(task).__name__})")
    _vector(task.start, None, "task.start")
    dim = task.dim
    expected = 1 if isinstance(task, OneDofTaskConfig) else 3
    _require(dim == expected, "task.start",
             f"the {'one_dof' if expected == 1 else 'arm'} task has "
             f"{expected} coordinate{'s' * (expected > 1)} (got {dim})")
    for name in ("entrance", "target", "low_area_min", "low_area_max"):
        _vector(getattr(task, name), dim, f"task.{name}")
    for index, (low, high) in enumerate(zip(task.low_area_min,
                                            task.low_area_max)):
        _require(low < high, f"task.low_area_min[{index}]",
                 f"must be below task.low_area_max[{index}] (got {low} >= "
                 f"{high})")
    for name in ("start", "entrance"):
        point = getattr(task, name)
        inside = all(low <= p <= high for p, low, high in zip(
            point, task.low_area_min, task.low_area_max))
        _require(inside, f"task.{name}",
                 "must lie inside the low-restricted area box")
    length = math.dist(task.entrance, task.target)
    _require(task.target[0] > task.entrance[0], "task.target",
             f"the opening runs along +x from task.entrance: target[0] must "
             f"exceed entrance[0] {task.entrance[0]} (got {task.target[0]})")
    _require(task.target_tolerance < length, "task.target_tolerance",
             f"must be below the opening's length {length:.4g} m (got "
             f"{task.target_tolerance})")
    _require(task.target_tolerance < math.dist(task.start, task.target),
             "task.target_tolerance",
             "must be below the start's distance from the target")
    _require(task.max_dwell >= task.settle_time, "task.max_dwell",
             f"must be at least task.settle_time {task.settle_time} s, or "
             f"no episode could settle (got {task.max_dwell})")
    _require(_ticks(task.time_limit, time_step) is not None,
             "task.time_limit",
             f"must be a whole number of ticks of time_step {time_step} s "
             f"(got {task.time_limit})")
    # The discrete tracking loop (semi-implicit Euler plant, gains on the
    # sampled state) stays stable with margin when its natural frequency
    # and damping rate are well below the tick rate.
    _require(task.tracking_kp * time_step ** 2 <= 0.25, "task.tracking_kp",
             f"too stiff for time_step {time_step} s: kp h^2 must be "
             f"<= 0.25 (got {task.tracking_kp * time_step ** 2:.3g})")
    _require(task.tracking_kd * time_step <= 0.5, "task.tracking_kd",
             f"too high for time_step {time_step} s: kd h must be <= 0.5 "
             f"(got {task.tracking_kd * time_step:.3g})")
    if isinstance(task, ArmTaskConfig):
        _vector(task.panel_size, 3, "task.panel_size")
        for index, value in enumerate(task.panel_size):
            _in_range(value, f"task.panel_size[{index}]",
                      Range(0, MAX_PANEL_SIZE, "m"))
        _choice(task.ik, ArmIkMethod.values(), "task.ik")
        _validate_arm_model(task)


def _validate_arm_model(task: ArmTaskConfig) -> None:
    for name in ("arm_model", "base_frame", "flange_frame"):
        value = getattr(task, name)
        _require(isinstance(value, str) and value.strip() != "",
                 f"task.{name}", f"must be a non-empty name (got {value!r})")
    _vector(task.base_pose, 6, "task.base_pose")
    _vector(task.flange_to_panel, 6, "task.flange_to_panel", MAX_PANEL_SIZE)
    _require(isinstance(task.model_packages, list), "task.model_packages",
             "must be a list of package.xml files or folders")
    for index, package in enumerate(task.model_packages):
        field = f"task.model_packages[{index}]"
        _require(isinstance(package, str), field, "must be a path")
        path = Path(package).expanduser()
        _require((path / "package.xml").is_file() if path.is_dir()
                 else path.name == "package.xml" and path.is_file(), field,
                 f"{package!r} is neither a package.xml nor a folder "
                 f"holding one")
    if not task.arm_model.startswith(("package://", "model://")):
        path = Path(task.arm_model.removeprefix("file://")).expanduser()
        _require(path.is_file(), "task.arm_model",
                 f"file {str(path)!r} does not exist")
    if task.ik == ArmIkMethod.ANALYTIC:
        defaults = ArmTaskConfig()
        _require(all(getattr(task, name) == getattr(defaults, name) for name
                     in ("arm_model", "base_frame", "flange_frame",
                         "base_pose")), "task.ik",
                 f"'analytic' is the closed form of roledrake's own arm at "
                 f"the world origin ({ARM_MODEL_URL}); use ik: differential "
                 f"for another arm or base pose")
    check_arm_model(task)


def _validate_operator(operator: OperatorConfig, time_step: float) -> None:
    _choice(operator.variant, sorted(OperatorVariant.values()),
            "operator.variant")
    _choice(operator.noise_model, NoiseModel.values(), "operator.noise_model")
    for name in ("impedance_adaptation", "pace_adaptation"):
        _flag(getattr(operator, name), f"operator.{name}")
    _require(operator.tremor_bandwidth < 2 * operator.tremor_frequency,
             "operator.tremor_bandwidth",
             f"must be below twice operator.tremor_frequency (got "
             f"{operator.tremor_bandwidth})")
    nyquist = 0.5 / time_step
    top = operator.tremor_frequency + 0.5 * operator.tremor_bandwidth
    _require(top < nyquist, "operator.tremor_frequency",
             f"the tremor band reaches {top:g} Hz, at or above the Nyquist "
             f"frequency {nyquist:g} Hz of time_step {time_step} s")


def _validate_admittance(scenario: Scenario) -> None:
    admittance = scenario.admittance
    _choice(admittance.role_law, RoleLaw.values(), "admittance.role_law")
    _choice(admittance.literal_robot_force, LiteralRobotForce.values(),
            "admittance.literal_robot_force")
    # role_rate_limit and role_time_constant are in RANGES.
    _choice(admittance.role_transition, RoleTransition.values(),
            "admittance.role_transition")
    # The force sensor reads the hand's inertia too (f = f_muscle - m_h a);
    # the admittance feeds that back as a = f / (alpha_1 M_d) one tick
    # later, which oscillates and grows at the tick rate unless
    # m_h / (alpha_1 M_d) < 1 (the literal law feeds (2 - alpha_1) f_h).
    learning = scenario.learning
    kind = allocator_kind(scenario)
    axis_roles = scenario.allocator.axis_roles
    alpha = (min(axis_roles) if kind == AllocatorKind.FIXED and axis_roles
             else learning.fixed_role if kind == AllocatorKind.FIXED
             else min(learning.schedule) if kind == AllocatorKind.SCHEDULE
             else min(learning.actions) if kind in AllocatorKind.values()
             else MIN_HUMAN_ROLE)
    gain = (1 / alpha if admittance.role_law == RoleLaw.FORCE_SCALING
            else 2 - alpha)
    _require(scenario.operator.hand_mass * gain < admittance.mass,
             "admittance.mass",
             f"must exceed operator.hand_mass x {gain:.3g} = "
             f"{scenario.operator.hand_mass * gain:.4g} kg (the force "
             f"sensor's inertial feedback at the smallest alpha_1 "
             f"{alpha}); got {admittance.mass}")
    # The operator's force also acts on the panel itself, so the same
    # inertial feedback runs through the plant with gain m_h / m_panel.
    _require(scenario.operator.hand_mass < scenario.task.panel_mass,
             "task.panel_mass",
             f"must exceed operator.hand_mass {scenario.operator.hand_mass} "
             f"kg (the force sensor's inertial feedback through the panel); "
             f"got {scenario.task.panel_mass}")


def _validate_learning(scenario: Scenario) -> None:
    learning = scenario.learning
    _flag(learning.frozen, "learning.frozen")
    _require(isinstance(learning.actions, (list, tuple))
             and 1 <= len(learning.actions) <= MAX_ACTIONS,
             "learning.actions",
             f"must list 1 to {MAX_ACTIONS} role values")
    for index, action in enumerate(learning.actions):
        _role(action, f"learning.actions[{index}]")
    _require(len(set(learning.actions)) == len(learning.actions),
             "learning.actions", f"must not repeat a value (got "
             f"{learning.actions})")
    # The allocator starts from initial_role; the fixed baseline holds
    # fixed_role, which must be one of the actions too when it is used.
    fixed = allocator_kind(scenario) == AllocatorKind.FIXED
    names = ["initial_role"] + ["fixed_role"] * fixed
    _role(learning.fixed_role, "learning.fixed_role")
    for name in names:
        value = getattr(learning, name)
        _role(value, f"learning.{name}")
        _require(value in learning.actions, f"learning.{name}",
                 f"must be one of learning.actions {learning.actions} "
                 f"(got {value})")
    # A schedule holds one role per task phase; when it is used, each must
    # lie within the range of the roles an allocator could choose.
    _vector(learning.schedule, len(TASK_PHASES), "learning.schedule")
    low, high = min(learning.actions), max(learning.actions)
    for index, value in enumerate(learning.schedule):
        field = f"learning.schedule[{index}]"
        _role(value, field)
        _require(allocator_kind(scenario) != AllocatorKind.SCHEDULE
                 or low <= value <= high, field,
                 f"the {TASK_PHASES[index]} role must lie in the range of "
                 f"learning.actions [{low}, {high}] (got {value})")
    _require(_ticks(learning.period, scenario.time_step) not in (None, 0),
             "learning.period",
             f"must be a whole multiple of time_step ({scenario.time_step} s;"
             f" got {learning.period} s)")
    _require(learning.period < scenario.task.time_limit, "learning.period",
             "must be shorter than task.time_limit")
    _choice(learning.update_rule, UpdateRule.values(),
            "learning.update_rule")
    _choice(learning.exploration, Exploration.values(),
            "learning.exploration")
    _choice(learning.action_form, ActionForm.values(),
            "learning.action_form")


def _validate_allocator(scenario: Scenario) -> None:
    allocator = scenario.allocator
    kind = allocator.kind
    _require(isinstance(kind, str) and (
        kind in AllocatorKind.values()
        or FACTORY_PATTERN.match(kind) is not None), "allocator.kind",
        f"must be one of {list(AllocatorKind.values())} or "
        f"'package.module:factory' (got {kind!r})")
    for name, value in allocator.params.items():
        _finite(value, f"allocator.params.{name}")
    _flag(allocator.per_axis, "allocator.per_axis")
    _require(not allocator.per_axis or kind not in AllocatorKind.values()
             or AllocatorKind(kind) in PER_AXIS_KINDS,
             "allocator.per_axis",
             f"{kind!r} has one role for all axes; per axis: "
             f"{[str(k.value) for k in PER_AXIS_KINDS]} or a user factory")
    if allocator.axis_roles:
        _require(allocator.per_axis and kind == AllocatorKind.FIXED,
                 "allocator.axis_roles",
                 "needs allocator.per_axis: true with the fixed allocator")
        _vector(allocator.axis_roles, scenario.task.dim,
                "allocator.axis_roles")
        for index, value in enumerate(allocator.axis_roles):
            _role(value, f"allocator.axis_roles[{index}]")
    guard = allocator.oscillation_guard
    _flag(guard.enabled, "allocator.oscillation_guard.enabled")
    nyquist = 0.5 / scenario.time_step
    for field, cutoff in (
            ("allocator.oscillation_guard.band_cutoff", guard.band_cutoff),
            ("force_adaptation.cutoff", scenario.force_adaptation.cutoff)):
        _require(cutoff < nyquist, field,
                 f"must be below the Nyquist frequency {nyquist:g} Hz of "
                 f"time_step {scenario.time_step} s (got {cutoff})")
    _role(guard.raised_role, "allocator.oscillation_guard.raised_role")
    _integer(scenario.zone_bandit.tries, "zone_bandit.tries", 1)
    learner = scenario.role_learner
    _integer(learner.sets_per_signal, "role_learner.sets_per_signal", 2)
    _require(learner.sets_per_signal <= MAX_SETS_PER_SIGNAL,
             "role_learner.sets_per_signal",
             f"must be at most {MAX_SETS_PER_SIGNAL} (got "
             f"{learner.sets_per_signal})")
    adaptation = scenario.force_adaptation
    _require(adaptation.force_high > adaptation.force_low,
             "force_adaptation.force_high",
             f"must exceed force_adaptation.force_low (got "
             f"{adaptation.force_high})")
    _require(adaptation.time_constant >= scenario.time_step,
             "force_adaptation.time_constant",
             f"must be at least time_step {scenario.time_step} s (got "
             f"{adaptation.time_constant})")


def _validate_fuzzy(fuzzy: FuzzyConfig) -> None:
    _choice(fuzzy.position_feature, PositionFeature.values(),
            "fuzzy.position_feature")
    _integer(fuzzy.sets_per_signal, "fuzzy.sets_per_signal", 2)
    _require(fuzzy.sets_per_signal <= MAX_SETS_PER_SIGNAL,
             "fuzzy.sets_per_signal",
             f"must be at most {MAX_SETS_PER_SIGNAL} (Q has sets^4 rows; "
             f"got {fuzzy.sets_per_signal})")
    for name in ("force_range", "force_rate_range", "position_range",
                 "acceleration_range"):
        _range(getattr(fuzzy, name), f"fuzzy.{name}")
    # |f_h|, the distance and |xdd_d| are magnitudes: their ranges must
    # reach above zero.
    for name in ("force_range", "position_range", "acceleration_range"):
        _require(getattr(fuzzy, name)[1] > 0, f"fuzzy.{name}",
                 f"covers a magnitude: high must be > 0 (got "
                 f"{getattr(fuzzy, name)})")


def _validate_variable_damping(scenario: Scenario) -> None:
    damping = scenario.variable_damping
    _role(damping.rest_role, "variable_damping.rest_role")
    _require(damping.cutoff < 0.5 / scenario.time_step,
             "variable_damping.cutoff",
             f"must be below the Nyquist frequency {0.5 / scenario.time_step:g}"
             f" Hz (got {damping.cutoff})")


def _validate_metrics(metrics: MetricsConfig) -> None:
    _require(abs(metrics.w1 + metrics.w2 - 1) < 1e-9, "metrics.w1",
             f"metrics.w1 + metrics.w2 must equal 1 (got {metrics.w1} + "
             f"{metrics.w2})")
    _choice(metrics.jerk_signal, JerkSignal.values(), "metrics.jerk_signal")
    _choice(metrics.form, MetricForm.values(), "metrics.form")


def _validate_sensing(sensing: SensingConfig, time_step: float) -> None:
    # noise_psd, bias, resolution, filter_cutoff and delay are in RANGES.
    _choice(sensing.sensor, SensorModel.values(), "sensing.sensor")
    _choice(sensing.filter, FilterKind.values(), "sensing.filter")
    nyquist = 0.5 / time_step
    if sensing.filter == FilterKind.BUTTERWORTH:
        _integer(sensing.filter_order, "sensing.filter_order", 1)
        _require(sensing.filter_order <= MAX_FILTER_ORDER,
                 "sensing.filter_order",
                 f"must be at most {MAX_FILTER_ORDER} (got "
                 f"{sensing.filter_order})")
        _require(sensing.filter_cutoff < nyquist, "sensing.filter_cutoff",
                 f"must be below the Nyquist frequency {nyquist:.6g} Hz of "
                 f"time_step {time_step} s (got {sensing.filter_cutoff})")
    if sensing.filter == FilterKind.CUSTOM:
        denominator = sensing.filter_denominator
        _vector(denominator, None, "sensing.filter_denominator",
                bound=MAX_FILTER_COEFFICIENT)
        _require(2 <= len(denominator) <= MAX_FILTER_ORDER + 1
                 and denominator[0] != 0 and denominator[-1] != 0,
                 "sensing.filter_denominator",
                 f"must be 2 to {MAX_FILTER_ORDER + 1} coefficients with "
                 f"non-zero first and last (got {denominator})")
        poles = np.roots(denominator)
        _require(bool(np.all(poles.real < 0)), "sensing.filter_denominator",
                 f"is an unstable filter: poles {np.round(poles, 6).tolist()}"
                 f" must have negative real parts")
        _require(bool(np.all(np.abs(poles) < 2 * math.pi * nyquist)),
                 "sensing.filter_denominator",
                 f"has poles at or above the Nyquist frequency {nyquist:.6g}"
                 f" Hz of time_step {time_step} s")
    _require(_ticks(sensing.delay, time_step) is not None, "sensing.delay",
             f"must be a whole number of ticks of time_step {time_step} s "
             f"(got {sensing.delay})")


def validate(scenario: Scenario) -> None:
    """Checks every field for type, range and consistency.

    Raises:
        ConfigError: naming the first offending field.
    """
    _integer(scenario.seed, "seed", 0)
    _require(scenario.seed < 2 ** 63, "seed", "must be below 2^63")
    _integer(scenario.episodes, "episodes", 1)
    _require(scenario.episodes <= MAX_EPISODES, "episodes",
             f"must be at most {MAX_EPISODES} (got {scenario.episodes})")
    _finite(scenario.time_step, "time_step")
    _require(MIN_TIME_STEP <= scenario.time_step <= MAX_TIME_STEP,
             "time_step", f"must lie in [{MIN_TIME_STEP}, {MAX_TIME_STEP}] s "
             f"(got {scenario.time_step})")
    _check_ranges(scenario)
    _validate_task(scenario.task, scenario.time_step)
    _validate_operator(scenario.operator, scenario.time_step)
    _validate_learning(scenario)
    _validate_allocator(scenario)
    _validate_variable_damping(scenario)
    _validate_admittance(scenario)
    _validate_fuzzy(scenario.fuzzy)
    _validate_metrics(scenario.metrics)
    _validate_sensing(scenario.sensing, scenario.time_step)
    entries = (scenario.fuzzy.sets_per_signal ** len(FEATURE_NAMES)
               * len(scenario.learning.actions))
    if scenario.learning.action_form == ActionForm.DELTA:
        entries *= 3  # one row per state and role, three moves
    _require(entries <= MAX_Q_ENTRIES, "learning.actions",
             f"with fuzzy.sets_per_signal {scenario.fuzzy.sets_per_signal} "
             f"the Q-table would hold {entries} values; at most "
             f"{MAX_Q_ENTRIES} (8 MB) fit: use fewer actions or sets")

    visualization = scenario.visualization
    _flag(visualization.record, "visualization.record")
    _require(isinstance(visualization.record_episode, int)
             and not isinstance(visualization.record_episode, bool),
             "visualization.record_episode", "must be an integer")
    _require(-scenario.episodes <= visualization.record_episode
             < scenario.episodes, "visualization.record_episode",
             f"must index one of the {scenario.episodes} episodes "
             f"(got {visualization.record_episode})")

