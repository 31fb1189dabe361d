"""The plain systems the optimised 1 kHz path is checked against.

Each computes what its optimised counterpart computes, written the
straightforward way: the operator (:mod:`roledrake.testing.reference_human`),
the metrics (a Python LeafSystem with numpy region
checks, where the library's is a C++ SymbolicVectorSystem) and the arm's
panel sensor (the panel body's pose and velocity shifted to P in numpy,
where the library reads frame P) and the admittance law (a Python
LeafSystem in numpy, where the library's is a Diagram of C++ primitives).
:data:`REFERENCE_SYSTEMS` builds a whole
diagram from them: ``make_diagram(scenario, systems=REFERENCE_SYSTEMS)``.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from roledrake.config import (MIN_HUMAN_ROLE, AdmittanceConfig, MetricForm,
                              RoleLaw, RoleTransition)
from roledrake.diagram import DiagramSystems
from roledrake.systems.admittance import zero_order_hold
from roledrake.testing.reference_human import ReferenceHuman
from roledrake.systems.metrics import (
    ARRIVAL_TIME, ARRIVED, IN_BAND, OUTSIDE, OVERSHOOT, REACHED,
    SETTLED, SETTLING_TIME, STATE_SIZE, THF, THF_INTEGRAL, TICKS, TIME_OUTSIDE,
    TJERK, TJERK_INTEGRAL, TOTAL_NAMES, TOTAL_STATE, VIOLATIONS, oes,
    precision_cost, settle_ticks)


def _allowed(geometry, p):
    """The allowed region (low area or corridor) in numpy."""
    if np.all(p >= geometry.low_min) and np.all(p <= geometry.low_max):
        return True
    offset = p - geometry.entrance
    along = float(offset @ geometry.axis)
    return (0.0 <= along <= geometry.corridor_end and np.linalg.norm(
        offset - along * geometry.axis) <= geometry.half_width)


class ReferenceMetrics(LeafSystem):
    """The metrics as a Python LeafSystem in plain numpy."""

    def __init__(self, config, geometry, time_step):
        super().__init__()
        n = geometry.dim
        self._config, self._geometry, self._n = config, geometry, n
        self._h = time_step
        self._scored = ((THF_INTEGRAL, TJERK_INTEGRAL)
                        if MetricForm.parse(config.form, "metrics.form")
                        == MetricForm.INTEGRAL else (THF, TJERK))
        self._f_h = self.DeclareVectorInputPort("f_h", n)
        self._jerk = self.DeclareVectorInputPort("jerk", n)
        self._panel = self.DeclareVectorInputPort("panel_state", 2 * n)
        self._totals = self.DeclareDiscreteState(STATE_SIZE)
        self._settle = settle_ticks(geometry, time_step)
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)
        self.DeclareVectorOutputPort("oes", 1, self._calc_oes)
        self.DeclareVectorOutputPort("totals", len(TOTAL_NAMES),
                                     self._calc_totals)

    def reached(self, context):
        return context.get_discrete_state(self._totals).GetAtIndex(
            REACHED) > 0.5

    def totals_view(self, context):
        return context.get_discrete_state(self._totals).get_value()

    def _update(self, context, discrete_state):
        totals = context.get_discrete_state(self._totals).get_value().copy()
        if totals[REACHED] > 0.5:
            return  # the totals hold once the target is reached
        geometry = self._geometry
        p = self._panel.Eval(context)[:self._n]
        force = np.linalg.norm(self._f_h.Eval(context))
        jerk = np.linalg.norm(self._jerk.Eval(context))
        totals[THF] += force
        totals[TJERK] += jerk
        totals[THF_INTEGRAL] += self._h * force
        totals[TJERK_INTEGRAL] += self._h * jerk
        outside = not _allowed(geometry, p)
        if outside and totals[OUTSIDE] < 0.5:
            totals[VIOLATIONS] += 1
        totals[OUTSIDE] = float(outside)
        totals[TIME_OUTSIDE] += self._h * outside
        totals[OVERSHOOT] = max(totals[OVERSHOOT],
                                float(np.dot(p - geometry.target,
                                             geometry.axis)))
        now = totals[TICKS] * self._h
        if np.linalg.norm(p - geometry.target) <= geometry.tolerance:
            if totals[ARRIVED] < 0.5:
                totals[ARRIVED], totals[ARRIVAL_TIME] = 1.0, now
            totals[IN_BAND] += 1
        else:
            if totals[ARRIVED] > 0.5:
                totals[SETTLING_TIME] = now + self._h - totals[ARRIVAL_TIME]
            totals[IN_BAND] = 0.0
        if totals[IN_BAND] >= self._settle:
            totals[SETTLED] = 1.0
        if totals[SETTLED] > 0.5 or (
                totals[ARRIVED] > 0.5 and now + self._h - totals[ARRIVAL_TIME]
                >= geometry.max_dwell - 0.5 * self._h):
            totals[REACHED] = 1.0
        totals[TICKS] += 1
        discrete_state.set_value(self._totals, totals)

    def _oes(self, context):
        totals = context.get_discrete_state(self._totals).get_value()
        thf, tjerk = self._scored
        return oes(totals[thf], totals[tjerk], self._config, precision_cost(
            totals[OVERSHOOT], totals[TIME_OUTSIDE], totals[SETTLING_TIME],
            self._geometry))

    def _calc_oes(self, context, output):
        output.SetAtIndex(0, self._oes(context))

    def _calc_totals(self, context, output):
        totals = context.get_discrete_state(self._totals).get_value()
        output.SetFromVector([self._oes(context) if name == "oes"
                              else totals[TOTAL_STATE[name]]
                              for name in TOTAL_NAMES])


class ReferencePanelState(LeafSystem):
    """[p_WP, v_WP] from the panel body's pose and spatial velocity."""

    def __init__(self, plant, frame_P):
        super().__init__()
        self._plant, self._scratch = plant, plant.CreateDefaultContext()
        self._body = frame_P.body()
        self._p_BP = frame_P.GetFixedPoseInBodyFrame().translation()
        self._state = self.DeclareVectorInputPort(
            "plant_state", plant.num_multibody_states())
        self.DeclareVectorOutputPort("panel_state", 6, self._calc)

    def _calc(self, context, output):
        plant, scratch = self._plant, self._scratch
        plant.SetPositionsAndVelocities(scratch, self._state.Eval(context))
        X_WB = plant.EvalBodyPoseInWorld(scratch, self._body)
        V_WB = plant.EvalBodySpatialVelocityInWorld(scratch, self._body)
        r = X_WB.rotation().multiply(self._p_BP)
        output.SetFromVector(np.concatenate([
            X_WB.translation() + r,
            V_WB.translational() + np.cross(V_WB.rotational(), r)]))


class ReferenceAdmittance(LeafSystem):
    """The admittance law as a Python LeafSystem, numpy per tick: the same
    ports as :class:`~roledrake.systems.AdmittanceController`; it stops
    the simulation itself (``EventStatus.ReachedTermination``).

    Input ports:
        f_h: measured human force (n) N.
        alpha: the human's role alpha_1 in (0, 1] (1).
        f_r: robot force (n) N; only with ``role_law="literal"``.

    Output ports:
        desired_motion: [x_d (n) m, xd_d (n) m/s] for the next tick.
        acceleration: xdd_d (n) m/s^2 of the last tick.
        jerk: (xdd_d[k] - xdd_d[k-1]) / time_step (n) m/s^3.
        robot_force: the force the robot adds, f_r (n) N.

    State: [x_d, xd_d, xdd_d, jerk] (each n) and the net saturated time
    (s, see :class:`roledrake.config.AdmittanceConfig`); unless
    ``role_transition`` is ``step``, a second group [alpha_1 in effect at
    the last tick, 1 once started].

    Args:
        config: M_d (kg), D_d (N s/m), K_d (N/m), the role law and
            transition, the limits.
        initial_position: x_d at t = 0 and the spring anchor x_anchor (m).
        time_step: control period (s).
    """

    def __init__(self, config: AdmittanceConfig, initial_position,
                 time_step: float):
        super().__init__()
        self._law = RoleLaw.parse(config.role_law, "admittance.role_law")
        x0 = np.asarray(initial_position, dtype=float)
        n = x0.size
        self._n = n
        self._mass, self._damping, self._stiffness = (
            config.mass, config.damping, config.stiffness)
        self._anchor = x0
        self._h = time_step
        self._A, self._B = zero_order_hold(config.mass, config.damping,
                                           config.stiffness, time_step)
        self._max_force = config.max_force
        self._max_acceleration = config.max_acceleration
        self._max_speed = config.max_speed
        self._max_saturation = config.max_saturation_time
        self._max_force_squared = config.max_force ** 2
        self._max_acceleration_squared = config.max_acceleration ** 2
        self._max_speed_squared = config.max_speed ** 2

        self._transition = RoleTransition.parse(
            config.role_transition, "admittance.role_transition")
        self._most_change = config.role_rate_limit * time_step
        self._gain = -math.expm1(-time_step / config.role_time_constant)
        self._f_h = self.DeclareVectorInputPort("f_h", n)
        self._alpha = self.DeclareVectorInputPort("alpha", 1)
        self._f_r = (self.DeclareVectorInputPort("f_r", n)
                     if self._law is RoleLaw.LITERAL else None)
        # State: [x_d, xd_d, xdd_d, jerk] (each n), saturated time.
        self._state = self.DeclareDiscreteState(
            np.concatenate([x0, np.zeros(3 * n + 1)]))
        # [alpha_1 in effect at the last tick, 1 once started].
        self._role_state = (None if self._transition is RoleTransition.STEP
                            else self.DeclareDiscreteState(2))
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)
        ticket = {self.discrete_state_ticket(self._state)}
        self.DeclareVectorOutputPort(
            "desired_motion", 2 * n, self._calc_motion,
            prerequisites_of_calc=ticket)
        self.DeclareVectorOutputPort(
            "acceleration", n, lambda c, o: self._calc_slice(c, o, 2),
            prerequisites_of_calc=ticket)
        self.DeclareVectorOutputPort(
            "jerk", n, lambda c, o: self._calc_slice(c, o, 3),
            prerequisites_of_calc=ticket)
        self.DeclareVectorOutputPort(
            "robot_force", n, self._calc_robot_force,
            prerequisites_of_calc={self.all_input_ports_ticket()})

    def driving_force(self, f_h: np.ndarray, alpha: float,
                      f_r: np.ndarray | None = None) -> np.ndarray:
        """Right-hand side of the admittance law (N)."""
        if self._law is RoleLaw.FORCE_SCALING:
            return f_h / alpha
        return f_h + (1.0 - alpha) * f_r

    def robot_force(self, f_h: np.ndarray, alpha: float,
                    f_r: np.ndarray | None = None) -> np.ndarray:
        """The force the robot adds to the human's (N)."""
        return self.driving_force(f_h, alpha, f_r) - f_h

    def _inputs(self, context):
        """(f_h, the alpha_1 in effect, f_r)."""
        f_r = self._f_r.Eval(context) if self._f_r is not None else None
        return self._f_h.Eval(context), self._role(context), f_r

    def _role(self, context) -> float:
        """The alpha_1 in effect: the input after the role transition."""
        alpha = self._alpha.Eval(context)[0]
        if self._role_state is None or not MIN_HUMAN_ROLE <= alpha <= 1.0:
            return alpha  # also NaN: an unsafe role passes as given
        last, started = context.get_discrete_state(
            self._role_state).get_value()
        last = last if started > 0.5 else alpha
        if self._transition is RoleTransition.RATE_LIMIT:
            if alpha - last > self._most_change:
                return last + self._most_change
            if alpha - last < -self._most_change:
                return last - self._most_change
            return alpha
        return last + self._gain * (alpha - last)

    def _update(self, context, discrete_state):
        n, h = self._n, self._h
        state = context.get_discrete_state(self._state).get_value()
        x, v, a_last = state[:n], state[n:2 * n], state[2 * n:3 * n]
        f_h, alpha, f_r = self._inputs(context)
        if not MIN_HUMAN_ROLE <= alpha <= 1.0:  # also refuses NaN
            return self._refuse(context, "alpha", alpha)
        u = self.driving_force(f_h, alpha, f_r)
        # |u|^2 is NaN or inf when an input is; compare squares (cheap).
        force_squared = u @ u
        saturated = not force_squared <= self._max_force_squared
        if saturated:
            if not np.isfinite(u).all():
                port = "f_h" if not np.isfinite(f_h).all() else "f_r"
                return self._refuse(context, port, None)
            u = u * (self._max_force / math.sqrt(force_squared))
        # Anchor the spring: integrate the offset from x_anchor.
        offset = x - self._anchor
        a = (u - self._damping * v - self._stiffness * offset) / self._mass
        A, B = self._A, self._B
        offset_next = A[0, 0] * offset + A[0, 1] * v + B[0] * u
        v_next = A[1, 0] * offset + A[1, 1] * v + B[1] * u
        if not (a @ a <= self._max_acceleration_squared
                and v_next @ v_next <= self._max_speed_squared):
            saturated = True
            a, v_next, offset_next = self._limited_step(a, v, offset)
        jerk = (a - a_last) / h
        saturation = state[4 * n:]  # [net saturated time (s)]
        if saturated or saturation[0] > 0.0:
            saturation = [max(saturation[0] + (h if saturated else -h), 0.0)]
        discrete_state.set_value(self._state, np.concatenate(
            [self._anchor + offset_next, v_next, a, jerk, saturation]))
        if self._role_state is not None:
            discrete_state.set_value(self._role_state, [alpha, 1.0])
        if saturation[0] > self._max_saturation:
            return EventStatus.ReachedTermination(
                self, f"diverged: admittance at its limits for "
                      f"{self._max_saturation} s (max_force "
                      f"{self._max_force} N, max_acceleration "
                      f"{self._max_acceleration} m/s^2, max_speed "
                      f"{self._max_speed} m/s)")
        return None

    def _limited_step(self, a, v, offset):
        """One tick at constant acceleration with |a| and |v| clipped.

        Returns:
            (a, v_next, offset_next): the acceleration applied over the
            tick (m/s^2), the speed (m/s) and offset (m) at its end.
        """
        h = self._h
        magnitude = math.sqrt(float(a @ a))
        if magnitude > self._max_acceleration:
            a = a * (self._max_acceleration / magnitude)
        v_next = v + a * h
        speed = math.sqrt(float(v_next @ v_next))
        if speed > self._max_speed:
            v_next = v_next * (self._max_speed / speed)
            a = (v_next - v) / h
        return a, v_next, offset + 0.5 * (v + v_next) * h

    def _refuse(self, context, port: str, value) -> EventStatus:
        """Stops the episode, state unchanged, naming the bad input."""
        if value is not None and math.isfinite(value):
            reason = (f"unsafe: admittance.{port} = {value} outside "
                      f"[{MIN_HUMAN_ROLE}, 1]")
        else:
            reason = f"non-finite: admittance.{port}"
        return EventStatus.ReachedTermination(
            self, f"{reason} at t = {context.get_time():.3f} s")

    def _calc_motion(self, context, output: BasicVector):
        output.SetFromVector(
            context.get_discrete_state(self._state).get_value()[:2 * self._n])

    def _calc_slice(self, context, output: BasicVector, block: int):
        n = self._n
        output.SetFromVector(context.get_discrete_state(
            self._state).get_value()[block * n:(block + 1) * n])

    def _calc_robot_force(self, context, output: BasicVector):
        output.SetFromVector(self.robot_force(*self._inputs(context)))


REFERENCE_SYSTEMS = DiagramSystems(human=ReferenceHuman,
                                   admittance=ReferenceAdmittance,
                                   metrics=ReferenceMetrics,
                                   panel_sensor=ReferencePanelState)
