"""Admittance control with the human's role alpha_1 (Eq. 7, decision 1).

Default reading ("force_scaling"): the human supplies the fraction alpha_1 of
the force that drives the panel, so the robot adds
f_r = f_h (1 - alpha_1) / alpha_1 and the desired motion obeys

    M_d xdd_d + D_d xd_d + K_d (x_d - x_anchor) = f_h / alpha_1.

alpha_1 is one role for every axis, or one per axis (per-axis roles,
docs/guide/allocators.md): then axis i is driven by f_h[i] / alpha_1[i].

The "literal" reading is Eq. 7 as printed: the right-hand side is
f_h + (1 - alpha_1) f_r with f_r from the ``f_r`` input port.

Role transitions (``admittance.role_transition``, docs/guide/allocators.md): the
alpha_1 the law uses, and the safety check sees, is the allocator's as
given (``step``, the paper's reading), or follows it at a limited rate
(``rate_limit``) or through a first-order low-pass (``first_order``); both
start every episode at the allocator's first alpha_1, so a constant role
is unchanged bit for bit, and pass an unsafe alpha_1 (outside [0.1, 1], or
NaN) as given, so the controller stops at that tick as under ``step``. The
``role`` output is the alpha_1 in effect.

Each axis is integrated exactly for an input held over the tick (zero-order
hold), so the step response matches the continuous closed form at the ticks.

Safety (``docs/guide/reliability.md``): the driving force, the acceleration and the
speed of the commanded motion are clipped to the configured limits inside the
tick (symbolic min/max); the controller stops (its state held, the reason in
:meth:`AdmittanceController.stop_reason`, which the runner reads once per
learning period) when alpha_1 leaves [MIN_HUMAN_ROLE, 1] (NaN included) or
when the limits have bound for ``max_saturation_time`` net (a diverging
loop). A non-finite force turns the state non-finite, which the runner's
watch finds within a learning period.

Everything per tick is Drake C++: a ``Multiplexer`` of the inputs, then a
chain of four ``SymbolicVectorSystem`` stages (``driving_force``,
``force_limit``, ``free_step``, ``step``), each reading the whole output
of the one before; ``driving_force`` holds the role transition's state
(none for ``step``), ``step`` holds the state (its discrete update at the
tick is the controller's step) and outputs it with the spring anchor put
back; ``Demultiplexer``s cut the outputs. The arithmetic is that of
the plain Python controller (:class:`roledrake.testing.ReferenceAdmittance`)
in the same order, so with K_d = 0 a 1-DOF run is bit-identical to it.
"""

from __future__ import annotations

import math
from typing import Callable, Optional

import numpy as np
from pydrake.symbolic import (Expression, MakeVectorVariable, Variable,
                              if_then_else, logical_and, logical_not,
                              logical_or, sqrt)
from pydrake.symbolic import max as symbolic_max
from pydrake.systems.analysis import DiscreteTimeApproximation
from pydrake.systems.framework import Context, Diagram, DiagramBuilder
from pydrake.systems.primitives import (Demultiplexer, LinearSystem,
                                        Multiplexer, SymbolicVectorSystem)

from roledrake.config import (MIN_HUMAN_ROLE, AdmittanceConfig, RoleLaw,
                              RoleTransition)

# Codes of the stop flag in the state.
RUNNING, UNSAFE_ALPHA, DIVERGED = 0.0, 1.0, 2.0


def zero_order_hold(mass: float, damping: float, stiffness: float,
                    time_step: float):
    """(A_d, B_d) of M xdd + D xd + K x = u for the state [x, xd]."""
    continuous = LinearSystem(
        A=np.array([[0.0, 1.0], [-stiffness / mass, -damping / mass]]),
        B=np.array([[0.0], [1.0 / mass]]), C=np.eye(2), D=np.zeros((2, 1)))
    discrete = DiscreteTimeApproximation(continuous, time_step)
    return discrete.A(), discrete.B()[:, 0]


def _dot(a, b) -> Expression:
    total = a[0] * b[0]
    for x, y in zip(a[1:], b[1:]):
        total = total + x * y
    return total


class AdmittanceController(Diagram):
    """Desired panel motion from the human force and the role alpha_1.

    Input ports:
        f_h: measured human force (n) N.
        alpha: the human's role alpha_1 in (0, 1] (``alpha_size``: 1, or
            n for one role per axis).
        f_r: robot force (n) N; only with ``role_law="literal"``.

    Output ports:
        desired_motion: [x_d (n) m, xd_d (n) m/s] for the next tick.
        acceleration: xdd_d (n) m/s^2 of the last tick.
        jerk: (xdd_d[k] - xdd_d[k-1]) / time_step (n) m/s^3.
        robot_force: the force the robot adds, f_r (n) N.
        role: the alpha_1 in effect (``alpha_size``), after the role
            transition (``config.role_transition``).

    State (of the stage ``step``): [x_d - x_anchor, xd_d, xdd_d, jerk]
    (each n), the net saturated time (s, see
    :class:`roledrake.config.AdmittanceConfig`), and the stop flag, value
    and time (s) that :meth:`stop_reason` reports. Unless
    ``role_transition`` is ``step``, the stage ``driving_force`` holds the
    alpha_1 in effect at the last tick and a flag that the episode has
    started (0 in the default state, so a reset context starts from the
    first alpha_1 input).

    Args:
        config: M_d (kg), D_d (N s/m), K_d (N/m), the role law and
            transition, the limits.
        initial_position: x_d at t = 0 and the spring anchor x_anchor (m).
        time_step: control period (s).
        alpha_size: 1 (one role) or n (one role per axis).
    """

    def __init__(self, config: AdmittanceConfig, initial_position,
                 time_step: float, alpha_size: int = 1):
        super().__init__()
        law = RoleLaw.parse(config.role_law, "admittance.role_law")
        anchor = np.asarray(initial_position, dtype=float)
        n = anchor.size
        if alpha_size not in (1, n):
            raise ValueError(f"admittance: alpha has size {alpha_size}; "
                             f"it must be 1 or the {n} axes")
        m = alpha_size
        self._n, self._config, self._anchor = n, config, anchor
        literal = law is RoleLaw.LITERAL
        builder = DiagramBuilder()

        def add(name, system):
            return builder.AddNamedSystem(name, system)

        # One Multiplexer, then a chain of stages, each taking the whole
        # output of the one before: what a later stage needs passes
        # through the earlier ones unchanged (an output that is an input
        # variable). The last stage holds the state (its discrete update at
        # the tick is the controller's step).
        step, out_sizes = _step(config, anchor, time_step, m)
        add("step", step)
        outputs = add("outputs", Demultiplexer(out_sizes))
        builder.Connect(step.get_output_port(), outputs.get_input_port())
        motion = outputs.get_output_port(0)
        inputs = add("inputs", Multiplexer([n, m] + [n] * literal + [2 * n]))
        builder.Connect(motion, inputs.get_input_port(2 + literal))
        force = add("driving_force",
                    _driving_force(config, n, literal, m, time_step))
        limit = add("force_limit", _force_limit(config, anchor, m))
        free = add("free_step", _free_step(config, n, time_step, m))
        chain = [inputs, force, limit, free, step]
        for before, after in zip(chain[:-1], chain[1:]):
            builder.Connect(before.get_output_port(), after.get_input_port())
        force_split = add("driving_force_split",
                          Demultiplexer([n, n, m, 2 * n]))
        builder.Connect(force.get_output_port(), force_split.get_input_port())

        builder.ExportInput(inputs.get_input_port(0), "f_h")
        builder.ExportInput(inputs.get_input_port(1), "alpha")
        if literal:
            builder.ExportInput(inputs.get_input_port(2), "f_r")
        builder.ExportOutput(motion, "desired_motion")
        builder.ExportOutput(outputs.get_output_port(1), "acceleration")
        builder.ExportOutput(outputs.get_output_port(2), "jerk")
        builder.ExportOutput(force_split.get_output_port(1), "robot_force")
        builder.ExportOutput(force_split.get_output_port(2), "role")
        builder.BuildInto(self)
        self._step_stage = step

    def state(self, context: Context) -> np.ndarray:
        """[x_d, xd_d, xdd_d, jerk, saturated time] now (``context``: this
        system's)."""
        n = self._n
        values = self._state_values(context)
        return np.concatenate([values[:n] + self._anchor,
                               values[n:4 * n + 1]])

    def stop_reason(self, context: Context) -> Optional[str]:
        """Why the controller stopped (its state is held since), or None
        while it runs (``context``: this system's)."""
        return self._reason(self._state_values(context))

    def stop_watch(self, context: Context) -> Callable[[], Optional[str]]:
        """:meth:`stop_reason` of ``context`` (this system's) as a function
        of no arguments, reading a live view of the state taken once: no
        call into Drake while the controller runs (the runner's check
        once per learning period)."""
        values = self._state_values(context)
        stop = values.size - 3
        reason = self._reason
        return lambda: None if values[stop] == RUNNING else reason(values)

    def _reason(self, values: np.ndarray) -> Optional[str]:
        """:meth:`stop_reason` of the controller's state ``values``."""
        stop, value, time = values[-3:]
        config = self._config
        if stop == UNSAFE_ALPHA and not math.isfinite(value):
            return f"non-finite: admittance.alpha at t = {time:.3f} s"
        if stop == UNSAFE_ALPHA:
            return (f"unsafe: admittance.alpha = {value} outside "
                    f"[{MIN_HUMAN_ROLE}, 1] at t = {time:.3f} s")
        if stop == DIVERGED:
            return (f"diverged: admittance at its limits for "
                    f"{config.max_saturation_time} s (max_force "
                    f"{config.max_force} N, max_acceleration "
                    f"{config.max_acceleration} m/s^2, max_speed "
                    f"{config.max_speed} m/s) at t = {time:.3f} s")
        return None

    def _state_values(self, context: Context) -> np.ndarray:
        return self.GetSubsystemContext(self._step_stage, context) \
            .get_discrete_state(0).get_value()


# The tick in four SymbolicVectorSystems: each intermediate value is a
# variable of the next stage, so Drake's expression rewriting (which merges
# products and quotients of expressions) cannot change the order of the
# arithmetic, which is that of the plain controller. Each stage's input is
# the previous stage's whole output; the values a later stage needs pass
# through (``passed``: fresh variables, output as they came in).


def _roles(m: int, n: int):
    """The role variables (m: 1 or n) and, per axis, the role that drives
    it."""
    roles = [Variable("alpha")] if m == 1 else list(
        MakeVectorVariable(m, "alpha"))
    return roles, [roles[0]] * n if m == 1 else roles


def _transition(config: AdmittanceConfig, h: float, roles: list):
    """The alpha_1 in effect (one per role variable) and the transition's
    state and update, or (``roles``, [], []) for ``step``.

    State: [alpha_1 in effect at the last tick (m), 1 once the episode has
    started (else 0, its default)]. The tick's role starts from the last
    one, or from the input itself at the episode's first tick, so the
    first alpha_1 (the allocator's initial role) is taken as given and a
    constant role passes bit for bit:

    * ``rate_limit``: towards the input by at most role_rate_limit h;
    * ``first_order``: last + (1 - e^(-h / tau)) (input - last), the exact
      response of tau y' + y = alpha_1 with the input held over the tick.

    An input outside [MIN_HUMAN_ROLE, 1] (or NaN) passes as given, so the
    stage ``step`` stops the controller at that very tick, as under
    ``step``: the transition never hides an unsafe allocator.
    """
    kind = RoleTransition.parse(config.role_transition,
                                "admittance.role_transition")
    if kind is RoleTransition.STEP:
        return roles, [], []
    last = list(MakeVectorVariable(len(roles), "alpha_last"))
    started = Variable("started")
    start = [if_then_else(started > 0.5, y, alpha)
             for y, alpha in zip(last, roles)]
    if kind is RoleTransition.RATE_LIMIT:
        most = config.role_rate_limit * h
        effect = [if_then_else(alpha - y > most, y + most, if_then_else(
            alpha - y < -most, y - most, alpha))
            for y, alpha in zip(start, roles)]
    else:
        gain = -math.expm1(-h / config.role_time_constant)
        effect = [y + gain * (alpha - y) for y, alpha in zip(start, roles)]
    effect = [if_then_else(logical_and(alpha >= MIN_HUMAN_ROLE, alpha <= 1.0),
                           y, alpha) for y, alpha in zip(effect, roles)]
    return effect, last + [started], effect + [Expression(1.0)]


def _driving_force(config: AdmittanceConfig, n: int, literal: bool, m: int,
                   h: float) -> SymbolicVectorSystem:
    """[f_h, alpha (m), (f_r), x_d, v] -> [u, u - f_h, alpha in effect,
    x_d, v]: the driving force (N) and the robot's force (N), with the
    role transition's state (see :func:`_transition`) unless it is
    ``step``."""
    f_h = MakeVectorVariable(n, "f_h")
    roles, _ = _roles(m, n)
    effect, state, update = _transition(config, h, roles)
    alpha = [effect[0]] * n if m == 1 else effect
    f_r = MakeVectorVariable(n, "f_r") if literal else None
    if literal:
        u = [f_h[i] + (1.0 - alpha[i]) * f_r[i] for i in range(n)]
    else:
        u = [f_h[i] / alpha[i] for i in range(n)]
    passed = list(MakeVectorVariable(2 * n, "motion"))
    inputs = list(f_h) + roles + (list(f_r) if literal else []) + passed
    outputs = u + [u[i] - f_h[i] for i in range(n)] + effect + passed
    if not state:
        return SymbolicVectorSystem(input=inputs, output=outputs)
    return SymbolicVectorSystem(state=state, input=inputs, dynamics=update,
                                output=outputs, time_period=h)


def _force_limit(config: AdmittanceConfig, anchor: np.ndarray,
                 m: int) -> SymbolicVectorSystem:
    """[u, u - f_h, alpha (m), x_d, v] -> [u clipped to max_force, 1 if it
    was clipped else 0, x_d - x_anchor, v, alpha (m)]."""
    n = anchor.size
    u = MakeVectorVariable(n, "u")
    x = MakeVectorVariable(n, "x")
    within = _dot(u, u) <= config.max_force ** 2
    scale = if_then_else(within, 1.0, config.max_force / sqrt(_dot(u, u)))
    clipped = [if_then_else(within, u[i], u[i] * scale) for i in range(n)]
    robot = list(MakeVectorVariable(n, "robot_force"))
    roles = list(MakeVectorVariable(m, "alpha"))
    v = list(MakeVectorVariable(n, "v"))
    return SymbolicVectorSystem(
        input=list(u) + robot + roles + list(x) + v,
        output=clipped + [if_then_else(within, 0.0, 1.0)]
        + [x[i] - anchor[i] for i in range(n)] + v + roles)


def _free_step(config: AdmittanceConfig, n: int, h: float,
               m: int) -> SymbolicVectorSystem:
    """[u, clipped, offset, v, alpha (m)] -> [a, offset_next, v_next, u,
    clipped, offset, alpha (m)]: the exact zero-order-hold tick, no
    limits."""
    A, B = zero_order_hold(config.mass, config.damping, config.stiffness, h)
    # Made in the order of the sums (Drake adds the terms of a linear
    # combination in the order its variables were made).
    offset = MakeVectorVariable(n, "offset")
    v = MakeVectorVariable(n, "v")
    u = MakeVectorVariable(n, "u")
    clipped = Variable("clipped")
    roles = list(MakeVectorVariable(m, "alpha"))
    M, D, K = config.mass, config.damping, config.stiffness
    a = [(u[i] - D * v[i] - K * offset[i]) / M for i in range(n)]
    offset_next = [A[0, 0] * offset[i] + A[0, 1] * v[i] + B[0] * u[i]
                   for i in range(n)]
    v_next = [A[1, 0] * offset[i] + A[1, 1] * v[i] + B[1] * u[i]
              for i in range(n)]
    limit = list(u) + [clipped] + list(offset)
    return SymbolicVectorSystem(
        input=limit + list(v) + roles,
        output=a + offset_next + v_next + limit + roles)


def _step(config: AdmittanceConfig, anchor: np.ndarray, h: float,
          m: int) -> tuple:
    """The controller's state and step: state [x_d - x_anchor, xd_d,
    xdd_d, jerk, saturated time, stop flag, stop value, stop time],
    updated every ``h`` from the input [free step, alpha (m)] at time t:
    the free step unless a limit binds (then the tick at a constant,
    clipped acceleration with the speed clipped), the saturation timer and
    the stop flag; the state is held once stopped or if any alpha is
    unsafe (the stop value is the first unsafe one). Output: the state
    with x_d for x_d - x_anchor.

    Returns:
        (system, the sizes of the output's parts: [x_d, xd_d] (2n), xdd_d,
        jerk (n each), the rest (4)).
    """
    n = anchor.size
    t = Variable("t")
    held = MakeVectorVariable(n, "held")  # x_d - x_anchor in the state
    v = MakeVectorVariable(n, "v")
    a_last = MakeVectorVariable(n, "a_last")
    jerk_last = MakeVectorVariable(n, "jerk_last")
    saturation, stop, stop_value, stop_time = MakeVectorVariable(4, "stop")
    a = MakeVectorVariable(n, "a")
    offset_next = MakeVectorVariable(n, "offset_next")
    v_next = MakeVectorVariable(n, "v_next")
    u = MakeVectorVariable(n, "u")
    force_clipped = Variable("force_clipped")
    offset = MakeVectorVariable(n, "offset")
    roles, _ = _roles(m, n)
    max_a, max_v = config.max_acceleration, config.max_speed

    within = logical_and(_dot(a, a) <= max_a ** 2,
                         _dot(v_next, v_next) <= max_v ** 2)
    magnitude = sqrt(_dot(a, a))
    strong = magnitude > max_a
    a_scale = if_then_else(strong, max_a / magnitude, 1.0)
    a_1 = [if_then_else(strong, a[i] * a_scale, a[i]) for i in range(n)]
    v_1 = [v[i] + a_1[i] * h for i in range(n)]
    speed = sqrt(_dot(v_1, v_1))
    fast = speed > max_v
    v_scale = if_then_else(fast, max_v / speed, 1.0)
    v_2 = [if_then_else(fast, v_1[i] * v_scale, v_1[i]) for i in range(n)]
    a_2 = [if_then_else(fast, (v_2[i] - v[i]) / h, a_1[i])
           for i in range(n)]
    offset_2 = [offset[i] + 0.5 * (v[i] + v_2[i]) * h for i in range(n)]
    a_f = [if_then_else(within, a[i], a_2[i]) for i in range(n)]
    v_f = [if_then_else(within, v_next[i], v_2[i]) for i in range(n)]
    offset_f = [if_then_else(within, offset_next[i], offset_2[i])
                for i in range(n)]
    jerk = [(a_f[i] - a_last[i]) / h for i in range(n)]
    saturated = logical_or(force_clipped > 0.5, logical_not(within))
    saturation_next = if_then_else(
        logical_or(saturated, saturation > 0.0),
        symbolic_max(saturation + if_then_else(saturated, h, -h), 0.0),
        saturation)

    running = stop == RUNNING
    each_safe = [logical_and(alpha >= MIN_HUMAN_ROLE, alpha <= 1.0)
                 for alpha in roles]
    safe, unsafe_value = each_safe[-1], roles[-1]
    for alpha_safe, alpha in zip(each_safe[-2::-1], roles[-2::-1]):
        safe = logical_and(alpha_safe, safe)
        unsafe_value = if_then_else(alpha_safe, unsafe_value, alpha)
    move = logical_and(running, safe)
    diverged = saturation_next > config.max_saturation_time
    stopping = logical_and(running, logical_or(logical_not(safe),
                                               diverged))
    stop_next = if_then_else(running, if_then_else(
        safe, if_then_else(diverged, DIVERGED, RUNNING), UNSAFE_ALPHA), stop)
    new = offset_f + v_f + a_f + jerk + [saturation_next]
    old = (list(held) + list(v) + list(a_last) + list(jerk_last)
           + [saturation])
    update = ([if_then_else(move, x, y) for x, y in zip(new, old)]
              + [stop_next, if_then_else(stopping, unsafe_value,
                                         stop_value),
                 if_then_else(stopping, t, stop_time)])
    state = (list(held) + list(v) + list(a_last) + list(jerk_last)
             + [saturation, stop, stop_value, stop_time])
    inputs = (list(a) + list(offset_next) + list(v_next)
              + list(u) + [force_clipped] + list(offset) + roles)
    # x_d = (x_d - x_anchor) + x_anchor, as an Adder adds them.
    output = [held[i] + anchor[i] for i in range(n)] + state[n:]
    system = SymbolicVectorSystem(time=t, state=state, input=inputs,
                                  dynamics=update, output=output,
                                  time_period=h)
    return system, [2 * n, n, n, 4]
