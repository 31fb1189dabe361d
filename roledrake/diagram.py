"""Assembly of the role-allocation loop into one Drake Diagram.

The builder helpers follow the Drake idiom ``add_x(builder, ...) -> System``:
each adds one roledrake system, names it and wires it to what it needs, so a
user can take the pieces they want into their own diagram.
:func:`make_diagram` assembles the whole loop of DESIGN.md for a scenario::

    HumanForceModel --f_h--> ForceSensing --f--> AdmittanceController --x_d--> station
          ^          (F/T sensor, low-pass)           ^ alpha_1                  |
          |          role allocator <-- (features, fuzzy encoder) <--------------+
          +--------- CooperationMetrics (THF, TJerk, OES, reward) <--------------+
"""

from __future__ import annotations

import dataclasses
from typing import Dict, List, Optional

import numpy as np
from pydrake.common import RandomDistribution
from pydrake.geometry import Meshcat
from pydrake.systems.framework import Diagram, DiagramBuilder, System
from pydrake.systems.primitives import (DiscreteDerivative, LogVectorOutput,
                                        MatrixGain, Multiplexer, RandomSource,
                                        VectorLogSink)

from roledrake.config import (ConfigError, JerkSignal, LiteralRobotForce,
                              NoiseModel, PositionFeature, RoleLaw, Scenario,
                              allocator_kind)
from roledrake.station import PanelPointState, Station, add_station
from roledrake.systems import (AdmittanceController, CooperationFeatures,
                               CooperationMetrics, FuzzyStateEncoder,
                               HumanForceModel)
from roledrake.systems.contract import LOOP_SIGNALS
from roledrake.systems.human import resolve_variant
from roledrake.systems.intent import (IntentMode, IntentPlanner, LiveInput,
                                      MeshcatIntent, intent_scale)
from roledrake.systems.operator_noise import PhysiologicalForce
from roledrake.systems.registry import make_allocator
from roledrake.systems.sensing import ForceSensing, is_ideal
from roledrake.task import TaskGeometry
from roledrake.output.visualization import RunVisualizer, add_visualization

# Period (s) of the time series kept for plots and results.
LOG_PERIOD = 0.01


@dataclasses.dataclass(frozen=True)
class DiagramSystems:
    """The classes :func:`make_diagram` builds the 1 kHz systems from: the
    optimised ones by default; :mod:`roledrake.testing` has plain stand-ins
    with the same constructor and ports."""

    human: type = HumanForceModel
    admittance: type = AdmittanceController
    metrics: type = CooperationMetrics
    panel_sensor: type = PanelPointState  # the arm's; 1-DOF has none


class LoggedRows:
    """One signal's samples within a VectorLog shared with other signals:
    ``data()``, ``sample_times()`` and ``num_samples()`` as a VectorLog."""

    def __init__(self, log, rows: slice):
        self._log, self._rows = log, rows

    def data(self) -> np.ndarray:
        """The signal's samples, one column each."""
        return self._log.data()[self._rows]

    def sample_times(self) -> np.ndarray:
        """When each sample was taken (s)."""
        return self._log.sample_times()

    def num_samples(self) -> int:
        """How many samples the log holds."""
        return self._log.num_samples()


@dataclasses.dataclass(frozen=True)
class LogReader:
    """A named signal's rows of the VectorLogSink it is logged into (one
    sink per logging period); ``FindLog(context)`` reads it as a
    VectorLogSink's would."""

    sink: VectorLogSink
    rows: slice

    def FindLog(self, context) -> LoggedRows:  # noqa: N802 (Drake's name)
        """The signal's samples in ``context`` (any context holding the
        sink)."""
        return LoggedRows(self.sink.FindLog(context), self.rows)


def add_logs(builder: DiagramBuilder,
             signals: Dict[str, tuple]) -> Dict[str, LogReader]:
    """Logs each of ``signals`` (name: (output port, period s)) with one
    VectorLogSink per period, a Multiplexer before it when it logs more
    than one signal (one sink costs about 1.5 µs per tick whatever its
    size; the Multiplexer runs only when the sink samples).

    Returns:
        A reader per name.
    """
    periods: Dict[float, list] = {}
    for name, (port, period) in signals.items():
        periods.setdefault(period, []).append((name, port))
    readers = {}
    for period, group in periods.items():
        label = f"log_{period * 1e3:g}ms"
        source = group[0][1]
        if len(group) > 1:
            mux = builder.AddNamedSystem(f"{label}_inputs", Multiplexer(
                [port.size() for _, port in group]))
            for index, (_, port) in enumerate(group):
                builder.Connect(port, mux.get_input_port(index))
            source = mux.get_output_port()
        sink = LogVectorOutput(source, builder, period)
        sink.set_name(label)
        start = 0
        for name, port in group:
            readers[name] = LogReader(sink, slice(start, start + port.size()))
            start += port.size()
    return readers


def log_sinks(logs: Dict[str, LogReader]) -> List[VectorLogSink]:
    """The distinct sinks behind ``logs``, in order."""
    return list(dict.fromkeys(reader.sink for reader in logs.values()))


@dataclasses.dataclass
class AllocatorParts:
    """The allocator and the signal systems added for it (None if not)."""

    allocator: System
    features: Optional[CooperationFeatures] = None
    encoder: Optional[FuzzyStateEncoder] = None


@dataclasses.dataclass
class CooperationDiagram:
    """The built diagram and handles to its parts.

    ``diagram`` exports the output ports ``alpha`` (alpha_1), ``f_h``
    (the operator's force, N), ``panel_state`` ([p (m), v (m/s)] of the
    panel point) and ``totals`` (:class:`CooperationMetrics`), so that a
    user's diagram can nest it (``builder.AddSystem(system.diagram)``)
    and read them."""

    diagram: Diagram
    scenario: Scenario
    geometry: TaskGeometry
    station: Station
    human: HumanForceModel
    admittance: AdmittanceController
    features: Optional[CooperationFeatures]  # None when nothing reads them
    encoder: Optional[FuzzyStateEncoder]
    allocator: System  # see roledrake.systems.contract
    metrics: CooperationMetrics
    logs: Dict[str, LogReader]  # one VectorLogSink per logging period
    visualizer: Optional[RunVisualizer] = None
    intent: Optional[MeshcatIntent] = None  # roledrake live only


def add_human(builder: DiagramBuilder, scenario: Scenario,
              station: Station, geometry: TaskGeometry,
              implementation: type = HumanForceModel,
              planner: Optional[System] = None) -> HumanForceModel:
    """Adds the simulated operator (an ``implementation`` instance), its
    noise source, and applies its force to the panel: as a vector into
    ``station.task_force_input`` where the station has one (1-DOF; the
    operator then has no ``spatial_force`` output), else through the
    operator's ``spatial_force`` into ``station.applied_force_input``.

    The physiological operator's noise input is only its aim scatter, read
    once per planning period: its source is sampled at that period, so a
    seed draws the same aims at every time step (the previous reading's
    source, which also feeds its per-tick force noise, runs every tick).

    ``planner`` replaces the operator's planner (see
    :class:`~roledrake.systems.human.HumanForceModel`)."""
    period = scenario.learning.period
    direct = station.task_force_input is not None
    human = builder.AddNamedSystem("human", implementation(
        scenario.operator, geometry, scenario.time_step,
        panel_body_index=None if direct else station.panel_body.index(),
        p_BP=station.p_BP,
        force_axes=station.task_axes, admittance=scenario.admittance,
        plan_period=period, **({} if planner is None
                                else {"planner": planner})))
    physiological = scenario.operator.noise_model == NoiseModel.PHYSIOLOGICAL
    noise = builder.AddNamedSystem("human_noise", RandomSource(
        RandomDistribution.kGaussian, human.GetInputPort("noise").size(),
        period if physiological else scenario.time_step))
    builder.Connect(noise.get_output_port(), human.GetInputPort("noise"))
    if physiological:
        arm = builder.AddNamedSystem("human_arm", PhysiologicalForce(
            resolve_variant(scenario.operator), station.dim,
            scenario.time_step))
        builder.Connect(human.GetOutputPort("command"),
                        arm.GetInputPort("command"))
        builder.Connect(arm.GetOutputPort("muscle_force"),
                        human.GetInputPort("muscle_force"))
    builder.Connect(station.panel_state_output,
                    human.GetInputPort("panel_state"))
    if direct:
        builder.Connect(human.GetOutputPort("f_h"), station.task_force_input)
    else:
        builder.Connect(human.GetOutputPort("spatial_force"),
                        station.applied_force_input)
    return human


def add_sensing(builder: DiagramBuilder, scenario: Scenario,
                station: Station, f_true_port):
    """Adds the F/T sensor, filter and delay of ``scenario.sensing`` after
    the true force ``f_true_port``.

    Returns:
        The port of the force the controller reads (n) N: ``f_true_port``
        itself under the previous reading (no sensor, no filter).
    """
    if is_ideal(scenario.sensing):
        return f_true_port
    sensing = builder.AddNamedSystem("force_sensing", ForceSensing(
        scenario.sensing, station.dim, scenario.time_step))
    builder.Connect(f_true_port, sensing.GetInputPort("f_true"))
    return sensing.GetOutputPort("f")


def add_admittance(builder: DiagramBuilder, scenario: Scenario,
                   station: Station, f_h_port,
                   implementation: type = AdmittanceController,
                   alpha_size: int = 1) -> AdmittanceController:
    """Adds the admittance controller (an ``implementation`` instance)
    driven by ``f_h_port`` and makes the station track its desired
    motion; ``alpha_size`` n gives it one role per axis."""
    per_axis = {"alpha_size": alpha_size} if alpha_size > 1 else {}
    admittance = builder.AddNamedSystem("admittance", implementation(
        scenario.admittance, scenario.task.start, scenario.time_step,
        **per_axis))
    builder.Connect(f_h_port, admittance.GetInputPort("f_h"))
    config = scenario.admittance
    law = RoleLaw.parse(config.role_law, "admittance.role_law")
    if law is RoleLaw.LITERAL:
        # f_r from its named source; the only one is the sensed human force.
        source = LiteralRobotForce.parse(config.literal_robot_force,
                                         "admittance.literal_robot_force")
        f_r_port = {LiteralRobotForce.MEASURED_HUMAN_FORCE: f_h_port}[source]
        builder.Connect(f_r_port, admittance.GetInputPort("f_r"))
    builder.Connect(admittance.GetOutputPort("desired_motion"),
                    station.desired_motion_input)
    return admittance


def add_role_allocator(builder: DiagramBuilder, scenario: Scenario,
                       station: Station, f_h_port, acceleration_port,
                       cost_port, allocator: Optional[System] = None
                       ) -> AllocatorParts:
    """Adds the allocator ``allocator.kind`` names (or ``allocator``, made
    by :func:`~roledrake.systems.registry.make_allocator`) and wires each
    of its
    inputs to the loop signal of the same name
    (:data:`~roledrake.systems.contract.LOOP_SIGNALS`); the features and
    the fuzzy encoder are added only when something reads them.

    Connect the allocator's output ``alpha`` to the admittance controller.

    Raises:
        ConfigError: naming ``allocator.kind`` (see
            :func:`~roledrake.systems.registry.make_allocator`), or an
            input whose size is not its signal's.
    """
    allocator = builder.AddNamedSystem(
        "role_allocator", allocator or make_allocator(scenario))
    period = scenario.learning.period
    parts = AllocatorParts(allocator)

    def features():
        if parts.features is None:
            task = scenario.task
            position = PositionFeature.parse(scenario.fuzzy.position_feature,
                                             "fuzzy.position_feature")
            waypoints = (None
                         if position == PositionFeature.DISTANCE_FROM_START
                         else [task.start, task.entrance, task.target])
            parts.features = builder.AddNamedSystem(
                "features", CooperationFeatures(
                    station.dim, task.start, period, waypoints))
            builder.Connect(f_h_port, parts.features.GetInputPort("f_h"))
            builder.Connect(station.panel_state_output,
                            parts.features.GetInputPort("panel_state"))
            builder.Connect(acceleration_port,
                            parts.features.GetInputPort("acceleration"))
        return parts.features

    def encoder():
        if parts.encoder is None:
            fuzzy = scenario.fuzzy
            parts.encoder = builder.AddNamedSystem(
                "fuzzy_encoder", FuzzyStateEncoder(
                    [fuzzy.force_range, fuzzy.force_rate_range,
                     fuzzy.position_range, fuzzy.acceleration_range],
                    fuzzy.sets_per_signal))
            builder.Connect(features().GetOutputPort("signals"),
                            parts.encoder.GetInputPort("signals"))
        return parts.encoder

    def uniform(size):
        return builder.AddNamedSystem("allocator_noise", RandomSource(
            RandomDistribution.kUniform, size, period)).get_output_port()

    sources = {
        "f_h": lambda size: f_h_port,
        "panel_state": lambda size: station.panel_state_output,
        "acceleration": lambda size: acceleration_port,
        "signals": lambda size: features().GetOutputPort("signals"),
        "fuzzy_state": lambda size: encoder().GetOutputPort("state"),
        "memberships": lambda size: encoder().GetOutputPort("memberships"),
        "cost": lambda size: cost_port,
        "uniform": uniform,
    }
    assert set(sources) == set(LOOP_SIGNALS), "every signal has a source"
    # In declaration order; the built-ins declare uniform last, so the
    # random sources keep their order and the runs their numbers.
    for index in range(allocator.num_input_ports()):
        port = allocator.get_input_port(index)
        source = sources[port.get_name()](port.size())
        if source.size() != port.size():
            raise ConfigError(
                f"allocator.kind: {allocator_kind(scenario)!r} input "
                f"{port.get_name()!r} has size {port.size()}; the signal "
                f"has {source.size()}")
        builder.Connect(source, port)
    return parts


def add_measured_jerk(builder: DiagramBuilder, station: Station,
                      time_step: float):
    """Jerk of the measured panel motion: the second backward difference of
    the measured velocity, in Drake's C++ primitives.

    Returns:
        The output port of the jerk (dim) m/s^3.
    """
    dim = station.dim
    velocity = builder.AddNamedSystem("measured_velocity", MatrixGain(
        np.hstack([np.zeros((dim, dim)), np.eye(dim)])))
    acceleration = builder.AddNamedSystem(
        "measured_acceleration", DiscreteDerivative(dim, time_step))
    jerk = builder.AddNamedSystem("measured_jerk",
                                  DiscreteDerivative(dim, time_step))
    builder.Connect(station.panel_state_output, velocity.get_input_port())
    builder.Connect(velocity.get_output_port(), acceleration.get_input_port())
    builder.Connect(acceleration.get_output_port(), jerk.get_input_port())
    return jerk.get_output_port()


def add_metrics(builder: DiagramBuilder, scenario: Scenario,
                station: Station, geometry: TaskGeometry, f_h_port,
                commanded_jerk_port,
                implementation: type = CooperationMetrics
                ) -> CooperationMetrics:
    """Adds THF/TJerk/OES and boundary-violation bookkeeping (an
    ``implementation`` instance), on the jerk signal ``metrics.jerk_signal``
    names (commanded or measured)."""
    metrics = builder.AddNamedSystem("metrics", implementation(
        scenario.metrics, geometry, scenario.time_step))
    builder.Connect(f_h_port, metrics.GetInputPort("f_h"))
    signal = JerkSignal.parse(scenario.metrics.jerk_signal,
                              "metrics.jerk_signal")
    jerk_port = (commanded_jerk_port if signal is JerkSignal.COMMANDED
                 else add_measured_jerk(builder, station, scenario.time_step))
    builder.Connect(jerk_port, metrics.GetInputPort("jerk"))
    builder.Connect(station.panel_state_output,
                    metrics.GetInputPort("panel_state"))
    return metrics


def add_live_input(builder: DiagramBuilder, scenario: Scenario,
                   geometry: TaskGeometry, live: LiveInput):
    """The person's intent in place of the operator's plan: returns the
    planner to give :func:`add_human` and a function that adds the
    browser's input and connects it to the operator, once added."""
    operator = resolve_variant(scenario.operator)
    mode = IntentMode(live.mode)
    period = scenario.learning.period
    planner = IntentPlanner(operator, geometry, period,
                            operator.pace_adaptation, mode)

    def connect(human):
        step, full = intent_scale(mode, operator)
        source = builder.AddNamedSystem("intent", MeshcatIntent(
            live.meshcat, period, live.source, step, full))
        builder.Connect(source.get_output_port(),
                        human.GetInputPort("intent"))
        return source
    return planner, connect


def make_diagram(scenario: Scenario, meshcat: Optional[Meshcat] = None,
                 systems: Optional[DiagramSystems] = None,
                 live: Optional[LiveInput] = None) -> CooperationDiagram:
    """Builds the whole role-allocation loop for ``scenario``.

    Args:
        scenario: a validated scenario (:func:`roledrake.load_scenario`).
        meshcat: if given, the scene, the human force and alpha_1 are drawn
            there (see :mod:`roledrake.output.visualization`).
        systems: the classes of the 1 kHz systems (default: the optimised
            ones of :class:`DiagramSystems`).
        live: a person's input in place of the operator's plan
            (``roledrake live``; :mod:`roledrake.systems.intent`).
    """
    if systems is None:
        systems = DiagramSystems()
    builder = DiagramBuilder()
    geometry = TaskGeometry(scenario.task)
    station = add_station(builder, scenario.task, scenario.time_step,
                          panel_sensor=systems.panel_sensor)
    planner = connect_live = None
    if live is not None:
        planner, connect_live = add_live_input(builder, scenario, geometry,
                                               live)
    human = add_human(builder, scenario, station, geometry, systems.human,
                      planner)
    intent = connect_live(human) if connect_live is not None else None
    f_h = human.GetOutputPort("f_h")
    # The controller, the features and THF see the force as sensed.
    f_sensed = add_sensing(builder, scenario, station, f_h)
    # Made first: the admittance takes its alpha's size (1, or one role
    # per axis).
    allocator = make_allocator(scenario)
    alpha_size = allocator.GetOutputPort("alpha").size()
    admittance = add_admittance(builder, scenario, station, f_sensed,
                                systems.admittance, alpha_size)
    metrics = add_metrics(builder, scenario, station, geometry, f_sensed,
                          admittance.GetOutputPort("jerk"), systems.metrics)
    parts = add_role_allocator(
        builder, scenario, station, f_sensed,
        admittance.GetOutputPort("acceleration"),
        metrics.GetOutputPort("oes"), allocator)
    alpha = parts.allocator.GetOutputPort("alpha")
    builder.Connect(alpha, admittance.GetInputPort("alpha"))
    if alpha_size > 1:
        # The operator, the logs and the drawing see the mean of the
        # per-axis roles.
        mean = builder.AddNamedSystem("alpha_mean", MatrixGain(
            np.full((1, alpha_size), 1.0 / alpha_size)))
        builder.Connect(alpha, mean.get_input_port())
        alpha = mean.get_output_port()
    if scenario.operator.pace_adaptation:
        builder.Connect(alpha, human.GetInputPort("alpha"))

    logged = {name: (port, LOG_PERIOD) for name, port in {
        "alpha": alpha, "f_h": f_h,
        "panel_state": station.panel_state_output,
        "desired_motion": admittance.GetOutputPort("desired_motion"),
        "jerk": admittance.GetOutputPort("jerk"),
    }.items()}
    # The fuzzy features at every learning step, for the visitation report
    # (when the allocator reads them).
    if parts.features is not None:
        logged["signals"] = (parts.features.GetOutputPort("signals"),
                             scenario.learning.period)
    logs = add_logs(builder, logged)

    visualizer = None
    if meshcat is not None:
        visualizer = add_visualization(builder, scenario, station, geometry,
                                       meshcat, f_h, alpha)
    # Named outputs, for a user's diagram that nests this one: alpha_1
    # (1), the operator's force f_h (n, N), [p, v] of the panel point
    # (2n; m, m/s) and the metrics' totals (CooperationMetrics).
    for name, port in {"alpha": alpha, "f_h": f_h,
                       "panel_state": station.panel_state_output,
                       "totals": metrics.GetOutputPort("totals")}.items():
        builder.ExportOutput(port, name)
    diagram = builder.Build()
    diagram.set_name("roledrake")
    return CooperationDiagram(
        diagram=diagram, scenario=scenario, geometry=geometry,
        station=station, human=human, admittance=admittance,
        features=parts.features, encoder=parts.encoder,
        allocator=parts.allocator, metrics=metrics, logs=logs,
        visualizer=visualizer, intent=intent)
