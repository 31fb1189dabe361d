"""Admittance control with the human's role alpha_1 (Eq. 7, decision 1).

Default reading ("force_scaling"): the human supplies the fraction alpha_1 of
the force that drives the panel, so the robot adds
f_r = f_h (1 - alpha_1) / alpha_1 and the desired motion obeys

    M_d xdd_d + D_d xd_d + K_d (x_d - x_anchor) = f_h / alpha_1.

The "literal" reading is Eq. 7 as printed: the right-hand side is
f_h + (1 - alpha_1) f_r with f_r from the ``f_r`` input port.

Each axis is integrated exactly for an input held over the tick (zero-order
hold), so the step response matches the continuous closed form at the ticks.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.analysis import DiscreteTimeApproximation
from pydrake.systems.framework import BasicVector, LeafSystem
from pydrake.systems.primitives import LinearSystem

from roledrake.config import AdmittanceConfig

ROLE_LAWS = ("force_scaling", "literal")


def zero_order_hold(mass: float, damping: float, stiffness: float,
                    time_step: float):
    """(A_d, B_d) of M xdd + D xd + K x = u for the state [x, xd]."""
    continuous = LinearSystem(
        A=np.array([[0.0, 1.0], [-stiffness / mass, -damping / mass]]),
        B=np.array([[0.0], [1.0 / mass]]), C=np.eye(2), D=np.zeros((2, 1)))
    discrete = DiscreteTimeApproximation(continuous, time_step)
    return discrete.A(), discrete.B()[:, 0]


class AdmittanceController(LeafSystem):
    """Desired panel motion from the human force and the role alpha_1.

    Input ports:
        f_h: measured human force (n) N.
        alpha: the human's role alpha_1 in (0, 1] (1).
        f_r: robot force (n) N; only with ``role_law="literal"``.

    Output ports:
        desired_motion: [x_d (n) m, xd_d (n) m/s] for the next tick.
        acceleration: xdd_d (n) m/s^2 of the last tick.
        jerk: (xdd_d[k] - xdd_d[k-1]) / time_step (n) m/s^3.
        robot_force: the force the robot adds, f_r (n) N.

    Args:
        config: M_d (kg), D_d (N s/m), K_d (N/m), the role law.
        initial_position: x_d at t = 0 and the spring anchor x_anchor (m).
        time_step: control period (s).
    """

    def __init__(self, config: AdmittanceConfig, initial_position,
                 time_step: float):
        super().__init__()
        if config.role_law not in ROLE_LAWS:
            raise ValueError(
                f"admittance.role_law: unknown {config.role_law!r}")
        x0 = np.asarray(initial_position, dtype=float)
        n = x0.size
        self._n = n
        self._law = config.role_law
        self._mass, self._damping, self._stiffness = (
            config.mass, config.damping, config.stiffness)
        self._anchor = x0
        self._h = time_step
        self._A, self._B = zero_order_hold(config.mass, config.damping,
                                           config.stiffness, time_step)

        self._f_h = self.DeclareVectorInputPort("f_h", n)
        self._alpha = self.DeclareVectorInputPort("alpha", 1)
        self._f_r = (self.DeclareVectorInputPort("f_r", n)
                     if self._law == "literal" else None)
        # State: [x_d, xd_d, xdd_d, jerk], each n.
        self._state = self.DeclareDiscreteState(
            np.concatenate([x0, np.zeros(3 * n)]))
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
        if self._law == "force_scaling":
            return f_h / alpha
        return f_h + (1.0 - alpha) * f_r

    def robot_force(self, f_h: np.ndarray, alpha: float,
                    f_r: np.ndarray | None = None) -> np.ndarray:
        """The force the robot adds to the human's (N)."""
        return self.driving_force(f_h, alpha, f_r) - f_h

    def _inputs(self, context):
        f_r = self._f_r.Eval(context) if self._f_r is not None else None
        return self._f_h.Eval(context), self._alpha.Eval(context)[0], f_r

    def _update(self, context, discrete_state):
        n = self._n
        state = context.get_discrete_state(self._state).get_value()
        x, v, a_last = state[:n], state[n:2 * n], state[2 * n:3 * n]
        u = self.driving_force(*self._inputs(context))
        # Anchor the spring: integrate the offset from x_anchor.
        offset = x - self._anchor
        a = (u - self._damping * v - self._stiffness * offset) / self._mass
        A, B = self._A, self._B
        offset_next = A[0, 0] * offset + A[0, 1] * v + B[0] * u
        v_next = A[1, 0] * offset + A[1, 1] * v + B[1] * u
        jerk = (a - a_last) / self._h
        discrete_state.set_value(self._state, np.concatenate(
            [self._anchor + offset_next, v_next, a, jerk]))

    def _calc_motion(self, context, output: BasicVector):
        output.SetFromVector(
            context.get_discrete_state(self._state).get_value()[:2 * self._n])

    def _calc_slice(self, context, output: BasicVector, block: int):
        n = self._n
        output.SetFromVector(context.get_discrete_state(
            self._state).get_value()[block * n:(block + 1) * n])

    def _calc_robot_force(self, context, output: BasicVector):
        output.SetFromVector(self.robot_force(*self._inputs(context)))
