"""The typed configuration of a roledrake experiment: the YAML format.

A :class:`Scenario` nests one dataclass per part of the system; its fields
are the keys of a scenario file (``roledrake config`` prints them all). Every
default is the paper's value where the paper gives one (Liu et al. 2023,
Sec. 4.2) and a documented choice otherwise (see ``docs/reference/readings.md``).
The task, operator and allocator sections are in
:mod:`~roledrake.config.task_schema`, :mod:`~roledrake.config.operator_schema`
and :mod:`~roledrake.config.allocator_schema` (re-exported here).
Loading is in :mod:`roledrake.config.load`, range checks in
:mod:`roledrake.config.validation`.
"""

import dataclasses
from typing import Dict, List, Optional, Tuple, Union

# The sections that live in their own modules, re-exported: this module
# is the whole YAML format.
from roledrake.config.allocator_schema import (  # noqa: F401 (re-exported)
    FACTORY_PATTERN, ActionForm, AllocatorConfig, AllocatorKind,
    Exploration, ForceAdaptationConfig, LearningConfig,
    OscillationGuardConfig, RoleLearnerConfig, UpdateRule,
    VariableDampingConfig, ZoneBanditConfig)
from roledrake.config.base import (  # noqa: F401 (re-exported)
    ARM_MODEL_URL, MIN_HUMAN_ROLE, PAPER_ACTIONS, Choice, ConfigError, _list)
from roledrake.config.operator_schema import (  # noqa: F401 (re-exported)
    OPERATOR_VARIANTS, NoiseModel, OperatorConfig, OperatorVariant)
from roledrake.config.task_schema import (  # noqa: F401 (re-exported)
    ARM_IK_METHODS, ArmIkMethod, ArmTaskConfig, OneDofTaskConfig, TaskConfig)


class RoleLaw(Choice):
    """``admittance.role_law``: how alpha_1 enters the admittance law."""

    # M xdd + D xd + K (x - x0) = f_h / alpha_1 (default).
    FORCE_SCALING = "force_scaling"
    # ... = f_h + (1 - alpha_1) f_r, Eq. 7 as printed.
    LITERAL = "literal"


class LiteralRobotForce(Choice):
    """``admittance.literal_robot_force``: the source of f_r in the literal
    law."""

    # The sensed human force itself.
    MEASURED_HUMAN_FORCE = "measured_human_force"


class RoleTransition(Choice):
    """``admittance.role_transition``: how the admittance law moves from
    one alpha_1 to the next (``docs/guide/allocators.md``, "Role transitions")."""

    # alpha_1 as the allocator gives it (the paper's literal reading).
    STEP = "step"
    # alpha_1 moves towards the allocator's at most ``role_rate_limit``
    # per second.
    RATE_LIMIT = "rate_limit"
    # A first-order low-pass of time constant ``role_time_constant``.
    FIRST_ORDER = "first_order"


@dataclasses.dataclass
class AdmittanceConfig:
    """Admittance law of Eq. 7 (see ``docs/reference/readings.md``, decision 1)."""

    # Desired mass (kg), damping (N s/m) and stiffness (N/m) per axis.
    mass: float = 20.0
    damping: float = 100.0
    stiffness: float = 0.0
    role_law: str = RoleLaw.FORCE_SCALING.value
    literal_robot_force: str = LiteralRobotForce.MEASURED_HUMAN_FORCE.value
    # Safety limits of the commanded motion (see docs/guide/reliability.md): the
    # driving force (N), acceleration (m/s^2) and speed (m/s) are clipped to
    # these; the defaults sit above what the nominal operator can produce
    # (150 N / alpha_1 0.1 = 1500 N), so they bind only on a fault.
    max_force: float = 2000.0
    max_acceleration: float = 100.0
    max_speed: float = 2.0
    # The loop counts as diverged, and the episode stops, once the limits
    # have bound this long (s) net: the count rises 1 s per second while a
    # limit binds and falls 1 s per second while none does.
    max_saturation_time: float = 0.5
    # How the alpha_1 the law divides by follows the allocator's: ``step``
    # (as given), ``rate_limit`` (at most role_rate_limit, 1/s) or
    # ``first_order`` (time constant role_time_constant, s). Either starts
    # each episode at the allocator's first alpha_1, so a fixed role is
    # unaffected.
    role_transition: str = RoleTransition.STEP.value
    role_rate_limit: float = 2.0  # 1/s
    role_time_constant: float = 0.1  # s


class SensorModel(Choice):
    """``sensing.sensor``: what measures the hand-panel force."""

    # A 6-axis F/T sensor: noise, bias, resolution (the default).
    FT_SENSOR = "ft_sensor"
    # The true force (the previous reading).
    IDEAL = "ideal"


class FilterKind(Choice):
    """``sensing.filter``: the controller's low-pass filter."""

    # Butterworth of ``filter_order`` and ``filter_cutoff`` (the default).
    BUTTERWORTH = "butterworth"
    # ``filter_denominator``, with unit DC gain.
    CUSTOM = "custom"
    # No filter (the previous reading).
    NONE = "none"


# Highest filter order accepted.
MAX_FILTER_ORDER = 8


@dataclasses.dataclass
class SensingConfig:
    """What the controller reads of the hand-panel force (``docs/reference/readings.md``,
    decision 9; ``roledrake.systems.sensing``).

    The true force passes a 6-axis F/T sensor (``sensor: ft_sensor``: white
    noise of the given two-sided PSD per force axis, a constant bias, and
    quantisation to ``resolution``), a low-pass filter and a delay, then
    reaches the admittance law, the fuzzy features and THF. ``sensor:
    ideal``, ``filter: none`` and ``delay: 0`` together are the previous
    reading: the controller sees the true force, unfiltered.

    Defaults: an ATI Gamma SI-130-10 class sensor (Fx, Fy range 130 N,
    resolution 1/40 N; its noise taken as one resolution step RMS at the
    7 kHz output rate of ATI's Net F/T) and a 2nd-order Butterworth at
    20 Hz; sources in ``docs/reference/readings.md``.
    """

    sensor: str = SensorModel.FT_SENSOR.value
    # Two-sided PSD of the sensor's white noise per axis (N^2/Hz): sampled
    # every time_step h its SD is sqrt(noise_psd / h).
    noise_psd: float = 8.93e-8
    # Offset left after taring, added to every axis (N).
    bias: float = 0.0
    # Quantisation step of the reading (N); 0 turns quantisation off.
    resolution: float = 0.025
    filter: str = FilterKind.BUTTERWORTH.value
    filter_order: int = 2
    filter_cutoff: float = 20.0  # Hz
    # Custom filter: coefficients of its continuous-time denominator in s
    # (highest power first); the numerator is the last one (unit DC gain).
    filter_denominator: List[float] = _list()
    # Transport delay of the reading (s), a whole number of ticks.
    delay: float = 0.0


# The signals of the fuzzy state, in order: |f_h| (N), d|f_h|/dt (N/s), the
# position feature (m) and |xdd_d| (m/s^2).
FEATURE_NAMES = ("force", "force_rate", "position", "acceleration")

# The phases of an installation, in task order and in the order of
# ``learning.schedule`` (see roledrake.task.TaskGeometry.phase).
TASK_PHASES = ("transport", "approach", "insertion")


class PositionFeature(Choice):
    """``fuzzy.position_feature``: what the position signal measures."""

    # Path left to the target along start -> entrance -> target (default).
    PATH_TO_TARGET = "path_to_target"
    # Distance from the start (the previous reading).
    DISTANCE_FROM_START = "distance_from_start"


@dataclasses.dataclass
class FuzzyConfig:
    """Fuzzy state X = {|f_h|, d|f_h|/dt, position, |xdd_d|}.

    Each signal is covered by ``sets_per_signal`` evenly spaced triangular
    membership functions over its [low, high] range. Range sources:
    ``docs/reference/readings.md``, decision 5.
    """

    sets_per_signal: int = 5
    position_feature: str = PositionFeature.PATH_TO_TARGET.value
    # Fitted to the 2.5th-97.5th percentiles measured with the default
    # sensing chain; the position's puts set boundaries at the entrance and
    # one opening length (0.3 m) before it.
    force_range: List[float] = _list(0.0, 34.0)  # N
    force_rate_range: List[float] = _list(-400.0, 400.0)  # N/s
    position_range: List[float] = _list(0.15, 1.35)  # m
    acceleration_range: List[float] = _list(0.0, 3.9)  # m/s^2


class JerkSignal(Choice):
    """``metrics.jerk_signal``: whose jerk the cost counts."""

    # The commanded admittance trajectory's.
    COMMANDED = "commanded"
    # The measured panel motion's (second backward difference of its
    # velocity).
    MEASURED = "measured"


class MetricForm(Choice):
    """``metrics.form``: the form of THF and TJerk (Eqs. 3, 4) that OES and
    the reward use."""

    # Time integrals of |f_h| (N s) and |jerk| (m/s^2) (the default).
    INTEGRAL = "integral"
    # The paper's per-tick sums (N, m/s^3), which grow like 1 / time_step
    # (the previous reading).
    SUM = "sum"


@dataclasses.dataclass
class MetricsConfig:
    """Weights and normalising scales of OES (Eq. 5) and the reward (Eq. 10).

    Per control tick the cost is w1 |f_h| / force_scale +
    w2 |jerk| / jerk_scale, times the tick's length h in the ``integral``
    form (OES then in s); in the ``sum`` form scales of 1 give the
    paper-literal sums.
    """

    w1: float = 0.5
    w2: float = 0.5
    force_scale: float = 10.0  # N
    jerk_scale: float = 30.0  # m/s^3
    jerk_signal: str = JerkSignal.COMMANDED.value
    form: str = MetricForm.INTEGRAL.value
    # Weight of the precision term (overshoot / task.target_tolerance
    # + time outside the allowed region + settling time, in s) added to
    # OES and the reward; 0: precision is reported, not scored.
    precision_weight: float = 0.0


@dataclasses.dataclass
class VisualizationConfig:
    """Meshcat recording of one episode to self-contained HTML."""

    record: bool = True
    # Which episode to record (0-based); negative counts from the end.
    record_episode: int = -1
    frames_per_second: float = 32.0


@dataclasses.dataclass
class Scenario:
    """Everything one experiment needs; randomness flows from ``seed``."""

    seed: int = 0
    episodes: int = 30
    # Control and plant time step (s); the paper's 1 kHz.
    time_step: float = 0.001
    task: Union[ArmTaskConfig, OneDofTaskConfig] = dataclasses.field(
        default_factory=ArmTaskConfig)
    operator: OperatorConfig = dataclasses.field(
        default_factory=OperatorConfig)
    admittance: AdmittanceConfig = dataclasses.field(
        default_factory=AdmittanceConfig)
    fuzzy: FuzzyConfig = dataclasses.field(default_factory=FuzzyConfig)
    learning: LearningConfig = dataclasses.field(
        default_factory=LearningConfig)
    metrics: MetricsConfig = dataclasses.field(default_factory=MetricsConfig)
    sensing: SensingConfig = dataclasses.field(default_factory=SensingConfig)
    variable_damping: VariableDampingConfig = dataclasses.field(
        default_factory=VariableDampingConfig)
    force_adaptation: ForceAdaptationConfig = dataclasses.field(
        default_factory=ForceAdaptationConfig)
    role_learner: RoleLearnerConfig = dataclasses.field(
        default_factory=RoleLearnerConfig)
    zone_bandit: ZoneBanditConfig = dataclasses.field(
        default_factory=ZoneBanditConfig)
    allocator: AllocatorConfig = dataclasses.field(
        default_factory=AllocatorConfig)
    visualization: VisualizationConfig = dataclasses.field(
        default_factory=VisualizationConfig)


TASKS = {"arm": ArmTaskConfig, "one_dof": OneDofTaskConfig}


def allocator_kind(scenario: Scenario) -> str:
    """The allocator ``scenario`` runs: ``allocator.kind``."""
    return scenario.allocator.kind


def q_table_shape(scenario: Scenario) -> Optional[Tuple[int, int]]:
    """(fuzzy states, actions) of the scenario's Q-table, for the tabular
    allocators (the phase schedule holds one, unused): sets_per_signal to
    the power of the fuzzy signals, one per ``*_range`` field of
    ``scenario.fuzzy``; None for any other allocator (which checks the
    shape itself when given the state)."""
    if allocator_kind(scenario) not in (AllocatorKind.Q_LEARNING,
                                        AllocatorKind.FUZZY_Q,
                                        AllocatorKind.SCHEDULE):
        return None
    signals = sum(field.name.endswith("_range")
                  for field in dataclasses.fields(scenario.fuzzy))
    states = scenario.fuzzy.sets_per_signal ** signals
    if (allocator_kind(scenario) == AllocatorKind.Q_LEARNING
            and scenario.learning.action_form == ActionForm.DELTA):
        # One row per fuzzy state and current role; three moves.
        return (states * len(scenario.learning.actions), 3)
    return (states, len(scenario.learning.actions))


def default_scenario(task: str = "arm") -> Scenario:
    """The paper's defaults on the named task ("arm" or "one_dof")."""
    if task not in TASKS:
        raise ConfigError(f"task: unknown task {task!r}; choose from "
                          f"{sorted(TASKS)}")
    return Scenario(task=TASKS[task]())


def scenario_fields(scenario: Scenario) -> Dict[str, object]:
    """Every leaf value of ``scenario`` by its dotted field name
    (``"learning.period"``), in field order."""
    def leaves(data, prefix=""):
        for key, value in data.items():
            if isinstance(value, dict):
                yield from leaves(value, f"{prefix}{key}.")
            else:
                yield f"{prefix}{key}", value
    return dict(leaves(dataclasses.asdict(scenario)))
