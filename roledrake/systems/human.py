"""The simulated operator: intent, arm impedance, delay, noise, saturation.

The operator knows the target and the two areas; the robot does not. Its
behaviour is built from the motor-control literature (``docs/reference/operator.md``):

* intent: minimum-jerk movements to sub-goals with Fitts-timed corrective
  sub-movements and endpoint scatter
  (:mod:`roledrake.systems.operator_planner`), planned once per learning
  period on the panel position as it was ``feedback_delay`` seconds ago;
* arm impedance around the planned path: stiffness K, damping 0.05 K and the
  hand's mass (Selen, Franklin & Wolpert 2009); K rises in the precision
  phase (the cause of coupled instability, Ferraguti et al. 2019); it acts
  on the panel's current state, without neural delay;
* with ``noise_model: physiological`` the command leaves through the
  ``command`` port and comes back as ``muscle_force`` from a chain of Drake
  primitives (second-order muscle filter, signal-dependent noise, tremor:
  :class:`roledrake.systems.operator_noise.PhysiologicalForce`); with
  ``white_per_tick`` (the previous reading) a first-order muscle lag here
  filters the command plus white noise per tick of SD ``noise_coefficient``
  |f| (Harris & Wolpert 1998); the force saturates at ``max_force``;
* ``impedance_adaptation``: the stiffness rises with the unexpected part of
  the tracking error and relaxes to the phase's value (Franklin et al.
  2008; Burdet et al. 2001);
* ``pace_adaptation``: the plan's clock slows so that the planned motion's
  peak force against the felt admittance (mass and damping, from alpha_1)
  stays within ``comfortable_force``.

The force reported is what a force sensor between the hand and the panel
reads now: the muscle force less the force that accelerates the hand.

Everything per tick is Drake C++: one ``SymbolicVectorSystem`` (reference,
impedance, adaptation, pace, saturation, hand-mass term), a
``DiscreteTimeDelay`` for the perceived position, multiplexers; the Python
planner runs once per planning period.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Optional

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.multibody.tree import BodyIndex
from pydrake.symbolic import (MakeVectorVariable, Variable, if_then_else,
                              sqrt)
from pydrake.symbolic import max as symbolic_max
from pydrake.symbolic import min as symbolic_min
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import (Demultiplexer, DiscreteTimeDelay,
                                        Multiplexer, SymbolicVectorSystem)

from roledrake.config import (OPERATOR_VARIANTS, AdmittanceConfig,
                              NoiseModel, OperatorConfig, OperatorVariant,
                              RoleLaw)
from roledrake.systems.operator_planner import OperatorPlanner, plan_size
from roledrake.task import TaskGeometry
# minimum_jerk is re-exported: roledrake.systems.human.minimum_jerk stays.
from roledrake.trajectories import minimum_jerk  # noqa: F401

# Peak acceleration and speed of a minimum-jerk movement over D in T are
# these multiples of D / T^2 and D / T (Flash & Hogan 1985).
MIN_JERK_PEAK_ACCELERATION = 10.0 / math.sqrt(3.0)
MIN_JERK_PEAK_SPEED = 1.875
# Planning period (s) of a HumanForceModel built on its own; the loop's
# diagram plans at the learning period.
PLAN_PERIOD = 0.01


def resolve_variant(operator: OperatorConfig) -> OperatorConfig:
    """The operator with its variant's factors applied (variant "nominal")."""
    variant = OperatorVariant.parse(operator.variant, "operator.variant")
    changes = {name: getattr(operator, name) * factor
               for name, factor in OPERATOR_VARIANTS[variant].items()}
    return dataclasses.replace(operator, variant=OperatorVariant.NOMINAL.value,
                               **changes)


def felt_admittance(admittance: AdmittanceConfig, alpha, hand_mass: float):
    """(mass kg, damping N s/m) the operator feels at role ``alpha``: the
    admittance's M_d and D_d divided by its force gain (1 / alpha_1 for
    ``force_scaling``, 2 - alpha_1 for ``literal`` with f_r = f_h), plus
    the hand's own mass. ``alpha`` may be a float or a symbolic
    expression."""
    gain = (1.0 / alpha if admittance.role_law == RoleLaw.FORCE_SCALING
            else 2.0 - alpha)
    return hand_mass + admittance.mass / gain, admittance.damping / gain


def comfortable_pace(distance, duration, mass, damping, force):
    """Rate (0, 1] at which to run a minimum-jerk plan over ``distance`` m
    in ``duration`` s so that its peak mass and damping force stays within
    ``force`` N: the largest p with m a_pk p^2 + d v_pk p <= force (1 at
    distance 0). The arguments are symbolic expressions, and so is the
    result (the operator's tick system evaluates it)."""
    a = mass * MIN_JERK_PEAK_ACCELERATION * distance / (duration * duration)
    b = damping * MIN_JERK_PEAK_SPEED * distance / duration
    return if_then_else(distance == 0.0, 1.0, if_then_else(
        a + b <= force, 1.0, if_then_else(
            a <= 0.0, force / b,
            (sqrt(b * b + 4.0 * a * force) - b) / (2.0 * a))))


def _norm(values):
    total = values[0] * values[0]
    for value in values[1:]:
        total = total + value * value
    return sqrt(total)


@dataclasses.dataclass(frozen=True)
class TickLayout:
    """Where each quantity sits in the tick system's state and output."""

    state: dict
    output: dict
    state_size: int
    output_size: int


def _layout(n: int, white: bool, adapt: bool, paced: bool) -> TickLayout:
    state, at = {}, 0
    for name, size, used in (("v_last", n, True), ("force", n, white),
                             ("sensed", n, white), ("trend", n, adapt),
                             ("stiffness", 1, adapt), ("clock", 1, paced)):
        if used:
            state[name] = slice(at, at + size)
            at += size
    output, out = {}, 0
    for name, size, used in (("f_h", n, True), ("command", n, not white),
                             ("clock", 1, paced), ("offset", n, True)):
        if used:
            output[name] = slice(out, out + size)
            out += size
    return TickLayout(state, output, at, out)


def tick_system(operator: OperatorConfig, geometry: TaskGeometry,
                time_step: float, admittance: Optional[AdmittanceConfig]
                ) -> tuple:
    """The operator's 1 kHz tick as one SymbolicVectorSystem.

    Input: [panel p (n) m, v (n) m/s, plan (2n + 4), drive (n), (alpha)]:
    drive is the muscle force (N, ``physiological``) or the white force
    noise (standard normal, ``white_per_tick``); alpha only with
    ``pace_adaptation``.

    Output: [f_h (n) N, (command (n) N), (plan clock (s)), p - start (n)
    m]; f_h is the sensor's reading now (``physiological``) or the lagged
    force's state (``white_per_tick``, as before).

    Returns:
        (system, :class:`TickLayout`).
    """
    op, h, n = operator, time_step, geometry.dim
    white = (NoiseModel.parse(op.noise_model, "operator.noise_model")
             == NoiseModel.WHITE_PER_TICK)
    adapt, paced = op.impedance_adaptation, op.pace_adaptation
    layout = _layout(n, white, adapt, paced)
    t = Variable("t")
    x = MakeVectorVariable(layout.state_size, "x")
    p = MakeVectorVariable(n, "p")
    v = MakeVectorVariable(n, "v")
    plan = MakeVectorVariable(plan_size(n), "plan")
    drive = MakeVectorVariable(n, "drive")
    alpha = Variable("alpha")
    inputs = list(p) + list(v) + list(plan) + list(drive) + (
        [alpha] if paced else [])

    def state(name):
        return list(x[layout.state[name]])

    p_a, p_b = plan[:n], plan[n:2 * n]
    t_a, duration, phase = plan[2 * n], plan[2 * n + 1], plan[2 * n + 3]
    now = state("clock")[0] if paced else t
    s = symbolic_min(symbolic_max((now - t_a) / duration, 0.0), 1.0)
    shape = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
    rate = 30.0 * s * s * (1.0 - s) * (1.0 - s) / duration
    updates = {"v_last": list(v)}
    if paced:
        mass, damping = felt_admittance(admittance, alpha, op.hand_mass)
        pace = comfortable_pace(_norm([p_b[i] - p_a[i] for i in range(n)]),
                                duration, mass, damping, op.comfortable_force)
        rate = rate * pace
        updates["clock"] = [now + h * pace]
    stiffness = if_then_else(phase > 0.5, op.stiffness_precision,
                             op.stiffness_transport)
    errors = [p_a[i] + shape * (p_b[i] - p_a[i]) - p[i] for i in range(n)]
    if adapt:
        follow = min(h / max(op.feedback_delay, h), 1.0)
        trend = [m + follow * (e - m) for m, e in zip(state("trend"), errors)]
        unexpected = _norm([e - m for e, m in zip(errors, trend)])
        target = symbolic_max(symbolic_min(
            stiffness + op.stiffness_error_gain * unexpected,
            op.max_stiffness), stiffness)
        # The state holds K - stiffness_transport: zero at the start.
        current = state("stiffness")[0] + op.stiffness_transport
        stiffness = current + min(h / op.stiffness_adaptation_time, 1.0) * (
            target - current)
        updates["trend"] = trend
        updates["stiffness"] = [stiffness - op.stiffness_transport]
    command = [stiffness * (errors[i] + op.damping_to_stiffness * (
        rate * (p_b[i] - p_a[i]) - v[i])) for i in range(n)]
    if white:
        beta = min(h / op.muscle_time_constant, 1.0)
        # Scales the white noise so that, after the muscle lag, the force's
        # SD is the requested one (stationary variance of AR(1)).
        gain = ((op.noise_coefficient * _norm(command) + op.noise_floor)
                * math.sqrt((2.0 - beta) / beta))
        force = [f + beta * ((c + gain * w) - f)
                 for f, c, w in zip(state("force"), command, drive)]
    else:
        force = list(drive)
    magnitude = _norm(force)
    scale = op.max_force / magnitude
    force = [if_then_else(magnitude > op.max_force, f * scale, f)
             for f in force]
    sensed = [f - op.hand_mass * ((vi - vl) / h)
              for f, vi, vl in zip(force, v, state("v_last"))]
    outputs = {"offset": [p[i] - geometry.start[i] for i in range(n)]}
    if paced:
        outputs["clock"] = [now]
    if white:
        updates["force"], updates["sensed"] = force, sensed
        outputs["f_h"] = state("sensed")
    else:
        outputs["f_h"], outputs["command"] = sensed, command
    dynamics = [None] * layout.state_size
    for name, where in layout.state.items():
        dynamics[where] = updates[name]
    output = [None] * layout.output_size
    for name, where in layout.output.items():
        output[where] = outputs[name]
    system = SymbolicVectorSystem(
        time=t, state=x, input=inputs, dynamics=dynamics, output=output,
        time_period=h)
    return system, layout


class SpatialForceOnPanel(LeafSystem):
    """The sensed force (n) N as one ``ExternallyAppliedSpatialForce`` at
    P of the panel body (the packing the plant's input needs)."""

    def __init__(self, body_index: BodyIndex, p_BP: np.ndarray,
                 force_axes: np.ndarray):
        super().__init__()
        self._axes = np.asarray(force_axes, float)
        self._f = self.DeclareVectorInputPort("f_h", self._axes.shape[1])
        applied = ExternallyAppliedSpatialForce()
        applied.body_index = body_index
        applied.p_BoBq_B = np.asarray(p_BP, float)
        self._applied = [applied]
        self._no_torque = np.zeros(3)
        self.DeclareAbstractOutputPort(
            "spatial_force",
            lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc, prerequisites_of_calc={
                self.input_port_ticket(self._f.get_index())})

    def _calc(self, context, output):
        # The output copies the list's value; the one force object is
        # reused so that only its wrench changes per tick.
        self._applied[0].F_Bq_W = SpatialForce(
            self._no_torque, self._axes @ self._f.Eval(context))
        output.set_value(self._applied)


class HumanForceModel(Diagram):
    """Force of the simulated operator on the panel, at the control rate.

    Input ports:
        panel_state: [p (n) m, v (n) m/s] of the panel reference point.
        noise: standard normal samples (a ``RandomSource``): with
            ``white_per_tick`` 2n per tick, n for the force noise and n for
            the aim of a newly planned movement; with ``physiological`` n,
            the aim, read once per planning period.
        muscle_force: (``physiological`` only) the arm's force (n) N, from
            :class:`~roledrake.systems.operator_noise.PhysiologicalForce`.
        alpha: (``pace_adaptation`` only) the human's role alpha_1 (1).

    Output ports:
        f_h: sensed human force (n) N (``physiological``: read now, from
            ``muscle_force`` and the panel's velocity).
        command: (``physiological`` only) the impedance command (n) N,
            from the panel state now.
        spatial_force: the same force as a list with one
            ``ExternallyAppliedSpatialForce`` on the panel (only when a panel
            body is given).
        phase: 0 while transporting, 1 in the precision phase.

    Inside: ``planner`` (:class:`OperatorPlanner`, every
    ``plan_period``), ``perceived_position`` (a ``DiscreteTimeDelay`` of
    ``feedback_delay``, when it is at least one tick), ``tick`` (the
    SymbolicVectorSystem of :func:`tick_system`), multiplexers.

    Args:
        operator: operator parameters (its variant is applied here).
        geometry: the task the operator has in mind.
        time_step: control period (s).
        panel_body_index: body the force acts on, for ``spatial_force``.
        p_BP: application point in that body's frame (m).
        force_axes: 3 x n matrix mapping the n task axes to world axes.
        admittance: the controller whose feel sets the pace (needed with
            ``pace_adaptation``).
        plan_period: planning period (s), a whole number of ticks.
        planner: a system in place of the :class:`OperatorPlanner` (e.g.
            :class:`~roledrake.systems.intent.IntentPlanner`) with its
            ports; its ``panel_state`` input, if any, reads the panel
            state and its ``intent`` input is exported as ``intent``.
    """

    def __init__(self, operator: OperatorConfig, geometry: TaskGeometry,
                 time_step: float,
                 panel_body_index: Optional[BodyIndex] = None,
                 p_BP: Optional[np.ndarray] = None,
                 force_axes: Optional[np.ndarray] = None,
                 admittance: Optional[AdmittanceConfig] = None,
                 plan_period: float = PLAN_PERIOD,
                 planner: Optional[LeafSystem] = None):
        super().__init__()
        op = resolve_variant(operator)
        n = geometry.dim
        self._op, self._n = op, n
        if op.pace_adaptation and admittance is None:
            raise ValueError("operator.pace_adaptation needs the admittance")
        white = (NoiseModel.parse(op.noise_model, "operator.noise_model")
                 == NoiseModel.WHITE_PER_TICK)
        builder = DiagramBuilder()
        tick, layout = tick_system(op, geometry, time_step, admittance)
        self._tick = builder.AddNamedSystem("tick", tick)
        self._layout = layout
        sizes = [2 * n, plan_size(n), n] + [1] * op.pace_adaptation
        joined = builder.AddNamedSystem("tick_inputs", Multiplexer(sizes))
        builder.Connect(joined.get_output_port(), tick.get_input_port())
        split = builder.AddNamedSystem("tick_outputs", Demultiplexer(
            [where.stop - where.start for where in layout.output.values()]))
        builder.Connect(tick.get_output_port(), split.get_input_port())
        outputs = {name: split.get_output_port(index)
                   for index, name in enumerate(layout.output)}
        custom = planner is not None
        if planner is None:
            planner = OperatorPlanner(op, geometry, plan_period,
                                      op.pace_adaptation)
        planner = builder.AddNamedSystem("planner", planner)
        self._planner = planner
        builder.Connect(planner.GetOutputPort("plan"),
                        joined.get_input_port(1))
        if op.pace_adaptation:
            builder.Connect(outputs["clock"], planner.GetInputPort("clock"))
        delay_ticks = int(round(op.feedback_delay / time_step))
        perceived = outputs["offset"]
        if delay_ticks > 0:
            # DiscreteTimeDelay(h, N) is read N + 1 ticks late by a
            # discrete update (measured, pydrake 1.51); it starts at zero
            # offset, i.e. at the start.
            delay = builder.AddNamedSystem(
                "perceived_position",
                DiscreteTimeDelay(time_step, delay_ticks - 1, n))
            builder.Connect(perceived, delay.get_input_port())
            perceived = delay.get_output_port()
        builder.Connect(perceived, planner.GetInputPort("perceived"))

        builder.ExportInput(joined.get_input_port(0), "panel_state")
        if custom and planner.HasInputPort("panel_state"):
            builder.ConnectInput("panel_state",
                                 planner.GetInputPort("panel_state"))
        if custom and planner.HasInputPort("intent"):
            builder.ExportInput(planner.GetInputPort("intent"), "intent")
        if white:
            noise = builder.AddNamedSystem("noise_split",
                                           Demultiplexer([n, n]))
            builder.ExportInput(noise.get_input_port(), "noise")
            builder.Connect(noise.get_output_port(0),
                            joined.get_input_port(2))
            builder.Connect(noise.get_output_port(1),
                            planner.GetInputPort("aim_noise"))
        else:
            builder.ExportInput(planner.GetInputPort("aim_noise"), "noise")
            builder.ExportInput(joined.get_input_port(2), "muscle_force")
            builder.ExportOutput(outputs["command"], "command")
        if op.pace_adaptation:
            builder.ExportInput(joined.get_input_port(3), "alpha")
        builder.ExportOutput(outputs["f_h"], "f_h")
        builder.ExportOutput(planner.GetOutputPort("phase"), "phase")
        if panel_body_index is not None:
            adapter = builder.AddNamedSystem("spatial_force", (
                SpatialForceOnPanel(
                    panel_body_index,
                    np.zeros(3) if p_BP is None else p_BP,
                    np.eye(3)[:, :n] if force_axes is None else force_axes)))
            builder.Connect(outputs["f_h"], adapter.get_input_port())
            builder.ExportOutput(adapter.get_output_port(), "spatial_force")
        builder.BuildInto(self)

    def plan(self, context) -> np.ndarray:
        """The current plan [p_a, p_b, t_a, duration, goal, phase]
        (``context``: this system's)."""
        return self._planner.plan(
            self.GetSubsystemContext(self._planner, context)).copy()

    def set_plan(self, context, plan) -> None:
        """Replaces the current plan (e.g. to hold a test's operator)."""
        self._planner.set_plan(self.GetMutableSubsystemContext(
            self._planner, context), plan)

    def tick_state(self, context, name: str) -> np.ndarray:
        """A part of the tick's state (``v_last``, ``force``, ``sensed``,
        ``trend``, ``clock``; ``stiffness`` in N/m), ``context`` this
        system's."""
        values = self.GetSubsystemContext(self._tick, context) \
            .get_discrete_state(0).get_value()[self._layout.state[name]]
        if name == "stiffness":
            return values + self._op.stiffness_transport
        return values.copy()
