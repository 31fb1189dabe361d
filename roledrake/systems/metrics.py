"""Cooperation metrics: THF (Eq. 3), TJerk (Eq. 4), OES (Eq. 5).

Per control tick THF adds |f_h| (N) and TJerk adds |jerk| (m/s^3), as the
paper sums them. OES = w1 THF / force_scale + w2 TJerk / jerk_scale
(decision 3; scales of 1 give the paper-literal sum). The same per-tick cost
summed over one allocator period is minus the reward of Eq. 10. Boundary
violations count each time the panel reference point leaves the allowed
region (the paper's "collisions" of the laser point).
"""

from __future__ import annotations


from pydrake.systems.framework import BasicVector, LeafSystem

from roledrake.config import MetricsConfig
from roledrake.task import TaskGeometry, norm

# Discrete state layout.
THF, TJERK, VIOLATIONS, OUTSIDE, REACHED, TICKS = range(6)
TOTAL_NAMES = ("thf", "tjerk", "oes", "violations", "reached", "ticks")


def oes(thf: float, tjerk: float, config: MetricsConfig) -> float:
    """Overall evaluation score of Eq. 5 with normalising scales."""
    return (config.w1 * thf / config.force_scale
            + config.w2 * tjerk / config.jerk_scale)


class CooperationMetrics(LeafSystem):
    """Running THF, TJerk, OES and boundary violations of one episode.

    Input ports:
        f_h: human force (n) N.
        jerk: jerk of the panel (n) m/s^3.
        panel_state: [p (n) m, v (n) m/s].

    Output ports:
        oes: OES so far (1), the allocator's running cost.
        totals: [THF (N), TJerk (m/s^3), OES, violations, reached (0/1),
            ticks] so far.

    Args:
        config: weights and scales.
        geometry: the task's allowed region and target.
        time_step: control period (s).
    """

    def __init__(self, config: MetricsConfig, geometry: TaskGeometry,
                 time_step: float):
        super().__init__()
        n = geometry.dim
        self._config = config
        self._geometry = geometry
        self._f_h = self.DeclareVectorInputPort("f_h", n)
        self._jerk = self.DeclareVectorInputPort("jerk", n)
        self._panel = self.DeclareVectorInputPort("panel_state", 2 * n)
        self._n = n
        self._totals = self.DeclareDiscreteState(TICKS + 1)
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)
        ticket = {self.discrete_state_ticket(self._totals)}
        self.DeclareVectorOutputPort("oes", 1, self._calc_oes,
                                     prerequisites_of_calc=ticket)
        self.DeclareVectorOutputPort("totals", len(TOTAL_NAMES),
                                     self._calc_totals,
                                     prerequisites_of_calc=ticket)

    def reached(self, context) -> bool:
        """True once the panel has come within the target tolerance."""
        return context.get_discrete_state(self._totals).GetAtIndex(
            REACHED) > 0.5

    def _update(self, context, discrete_state):
        # discrete_state starts as a copy of the current totals.
        totals = discrete_state.get_mutable_value(self._totals)
        p = self._panel.Eval(context)[:self._n].tolist()
        totals[THF] += norm(self._f_h.Eval(context).tolist())
        totals[TJERK] += norm(self._jerk.Eval(context).tolist())
        outside = not self._geometry.is_allowed(p)
        if outside and totals[OUTSIDE] < 0.5:
            totals[VIOLATIONS] += 1
        totals[OUTSIDE] = float(outside)
        if self._geometry.reached(p):
            totals[REACHED] = 1.0
        totals[TICKS] += 1

    def _calc_oes(self, context, output: BasicVector):
        totals = context.get_discrete_state(self._totals).get_value()
        output.SetAtIndex(0, oes(totals[THF], totals[TJERK], self._config))

    def _calc_totals(self, context, output: BasicVector):
        totals = context.get_discrete_state(self._totals).get_value()
        output.SetFromVector([
            totals[THF], totals[TJERK],
            oes(totals[THF], totals[TJERK], self._config),
            totals[VIOLATIONS], totals[REACHED], totals[TICKS]])
