"""The plain operator the optimised one is checked against: one Python
LeafSystem, its whole tick in numpy with a ring buffer for the delay
(where the library's is a Diagram of C++ primitives with a Python planner
at the learning period), a fresh copy of every state group and a fresh
force object each tick."""

from __future__ import annotations

import math

import numpy as np
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import LeafSystem

from pydrake.common.value import AbstractValue

from roledrake.config import NoiseModel
from roledrake.systems.human import (MIN_JERK_PEAK_ACCELERATION,
                                     MIN_JERK_PEAK_SPEED, PLAN_PERIOD,
                                     felt_admittance, minimum_jerk,
                                     resolve_variant)
from roledrake.systems.operator_planner import aim, first_plan, next_plan


def plain_comfortable_pace(distance: float, duration: float, mass: float,
                           damping: float, force: float) -> float:
    """:func:`roledrake.systems.human.comfortable_pace` in floats, written
    the straightforward way (the reference operator's)."""
    a = mass * MIN_JERK_PEAK_ACCELERATION * distance / duration ** 2
    b = damping * MIN_JERK_PEAK_SPEED * distance / duration
    if a + b <= force:
        return 1.0
    if a <= 0.0:
        return force / b
    return (math.sqrt(b * b + 4.0 * a * force) - b) / (2.0 * a)


class ReferenceHuman(LeafSystem):
    """The operator in one plain Python LeafSystem, numpy every tick, for
    every noise model and adaptation switch: the same ports as
    :class:`HumanForceModel`; a ring buffer for the perceived position;
    the plan decided at every tick that is a multiple of ``plan_period``
    (the tick computed with the plan before the decision)."""

    def __init__(self, operator, geometry, time_step, panel_body_index=None,
                 p_BP=None, force_axes=None, admittance=None,
                 plan_period=PLAN_PERIOD):
        super().__init__()
        op = resolve_variant(operator)
        n = geometry.dim
        self._op, self._geometry, self._n, self._h = op, geometry, n, time_step
        self._admittance = admittance
        self._white = op.noise_model == NoiseModel.WHITE_PER_TICK
        self._plan_ticks = round(plan_period / time_step)
        self._delay_ticks = int(round(op.feedback_delay / time_step))
        self._panel = self.DeclareVectorInputPort("panel_state", 2 * n)
        self._noise = self.DeclareVectorInputPort(
            "noise", 2 * n if self._white else n)
        if not self._white:
            self._muscle = self.DeclareVectorInputPort("muscle_force", n)
        if op.pace_adaptation:
            self._alpha = self.DeclareVectorInputPort("alpha", 1)
        self._plan = self.DeclareDiscreteState(first_plan(op, geometry))
        # Past positions less the start, oldest first.
        self._past = self.DeclareDiscreteState(
            np.zeros(max(self._delay_ticks, 1) * n))
        self._v_last = self.DeclareDiscreteState(n)
        self._force = self.DeclareDiscreteState(n)
        self._sensed = self.DeclareDiscreteState(n)
        self._trend = self.DeclareDiscreteState(n)
        self._stiffness = self.DeclareDiscreteState([op.stiffness_transport])
        self._clock = self.DeclareDiscreteState(1)
        self.DeclareInitializationDiscreteUpdateEvent(self._aim_first)
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)
        self.DeclareVectorOutputPort("f_h", n, self._calc_f_h)
        if not self._white:
            self.DeclareVectorOutputPort(
                "command", n,
                lambda c, o: o.SetFromVector(self._tick(c)["command"]))
        self.DeclareVectorOutputPort(
            "phase", 1, lambda c, o: o.SetAtIndex(
                0, self._state(c, self._plan)[2 * n + 3]))
        if panel_body_index is not None:
            self._body_index = panel_body_index
            self._p_BP = np.zeros(3) if p_BP is None else np.asarray(p_BP)
            self._axes = (np.eye(3)[:, :n] if force_axes is None
                          else np.asarray(force_axes))
            self.DeclareAbstractOutputPort(
                "spatial_force",
                lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
                self._calc_spatial_force)

    @staticmethod
    def _state(context, group):
        return context.get_discrete_state(group).get_value().copy()

    def _aim_first(self, context, discrete_state):
        n = self._n
        plan = self._state(context, self._plan)
        plan[n:2 * n] = aim(self._op, self._geometry.entrance, plan[:n],
                            self._noise.Eval(context)[-n:])
        discrete_state.set_value(self._plan, plan)

    def _tick(self, context):
        """This tick's command, sensed force and next states."""
        n, op, h = self._n, self._op, self._h
        x = self._panel.Eval(context)
        p, v = x[:n], x[n:]
        plan = self._state(context, self._plan)
        now = (self._state(context, self._clock)[0] if op.pace_adaptation
               else context.get_time())
        pace = 1.0
        if op.pace_adaptation:
            mass, damping = felt_admittance(
                self._admittance, self._alpha.Eval(context)[0], op.hand_mass)
            distance = np.linalg.norm(plan[n:2 * n] - plan[:n])
            pace = (plain_comfortable_pace(distance, plan[2 * n + 1],
                                           mass, damping,
                                           op.comfortable_force)
                    if distance > 0.0 else 1.0)
        p_ref, v_ref = minimum_jerk(plan[:n], plan[n:2 * n], now - plan[2 * n],
                                    plan[2 * n + 1])
        v_ref = v_ref * pace
        stiffness = (op.stiffness_precision if plan[2 * n + 3] > 0.5
                     else op.stiffness_transport)
        new = {"clock": [now + h * pace], "v_last": v}
        error = p_ref - p
        if op.impedance_adaptation:
            trend = self._state(context, self._trend)
            trend = trend + min(h / max(op.feedback_delay, h), 1.0) * (
                error - trend)
            target = max(min(stiffness + op.stiffness_error_gain
                             * np.linalg.norm(error - trend),
                             op.max_stiffness), stiffness)
            current = self._state(context, self._stiffness)[0]
            stiffness = current + min(h / op.stiffness_adaptation_time,
                                      1.0) * (target - current)
            new["trend"], new["stiffness"] = trend, [stiffness]
        command = stiffness * (error + op.damping_to_stiffness * (v_ref - v))
        if self._white:
            sd = (op.noise_coefficient * np.linalg.norm(command)
                  + op.noise_floor)
            beta = min(h / op.muscle_time_constant, 1.0)
            noisy = command + sd * np.sqrt((2.0 - beta) / beta) * (
                self._noise.Eval(context)[:n])
            force = self._state(context, self._force)
            force = force + beta * (noisy - force)
        else:
            force = self._muscle.Eval(context)
        magnitude = np.linalg.norm(force)
        if magnitude > op.max_force:
            force = force * (op.max_force / magnitude)
        sensed = force - op.hand_mass * (
            (v - self._state(context, self._v_last)) / h)
        new["force"], new["sensed"] = force, sensed
        return {"command": command, "sensed": sensed, "new": new,
                "now": now, "p": p, "plan": plan}

    def _update(self, context, discrete_state):
        n = self._n
        tick = self._tick(context)
        groups = {"clock": self._clock, "v_last": self._v_last,
                  "trend": self._trend, "stiffness": self._stiffness,
                  "force": self._force, "sensed": self._sensed}
        for name, value in tick["new"].items():
            discrete_state.set_value(groups[name], value)
        past = self._state(context, self._past)
        perceived = past[:n] + self._geometry.start
        offset = tick["p"] - self._geometry.start
        if self._delay_ticks == 0:
            perceived = offset + self._geometry.start
        else:
            discrete_state.set_value(self._past,
                                     np.concatenate([past[n:], offset]))
        plan, now = tick["plan"], tick["now"]
        if (round(context.get_time() / self._h) % self._plan_ticks == 0
                and now - plan[2 * n] >= plan[2 * n + 1]):
            discrete_state.set_value(self._plan, next_plan(
                self._op, self._geometry, plan, now, perceived,
                self._noise.Eval(context)[-n:]))

    def _calc_f_h(self, context, output):
        output.SetFromVector(self._state(context, self._sensed)
                             if self._white else self._tick(context)["sensed"])

    def _calc_spatial_force(self, context, output):
        f = self.GetOutputPort("f_h").Eval(context)
        applied = ExternallyAppliedSpatialForce()
        applied.body_index = self._body_index
        applied.p_BoBq_B = self._p_BP
        applied.F_Bq_W = SpatialForce(np.zeros(3), self._axes @ f)
        output.set_value([applied])
