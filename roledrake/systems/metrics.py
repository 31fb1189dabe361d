"""Cooperation metrics: THF (Eq. 3), TJerk (Eq. 4), OES (Eq. 5).

Per control tick THF adds |f_h| (N) and TJerk adds |jerk| (m/s^3), as the
paper sums them; their time integrals add h |f_h| (N s) and h |jerk|
(m/s^2), which do not grow as the tick h shrinks. OES = w1 THF /
force_scale + w2 TJerk / jerk_scale of the form ``metrics.form`` names
(decision 3; in the sum form scales of 1 give the paper-literal sum).
The same per-tick cost summed over one allocator period is minus the
reward of Eq. 10. Boundary
violations count each time the panel reference point leaves the allowed
region (the paper's "collisions" of the laser point).

The bookkeeping runs every control tick, so it is a C++
``SymbolicVectorSystem`` (a discrete update of six numbers), not Python.
"""

from __future__ import annotations

import numpy as np
from pydrake.symbolic import MakeVectorVariable, if_then_else, sqrt
from pydrake.systems.framework import Context, Diagram, DiagramBuilder
from pydrake.systems.primitives import (MatrixGain, Multiplexer,
                                        SymbolicVectorSystem)

from roledrake.config import MetricForm, MetricsConfig
from roledrake.task import TaskGeometry

# Discrete state layout.
(THF, TJERK, VIOLATIONS, OUTSIDE, REACHED, TICKS, THF_INTEGRAL,
 TJERK_INTEGRAL) = range(8)
TOTAL_NAMES = ("thf", "tjerk", "oes", "violations", "reached", "ticks",
               "thf_integral", "tjerk_integral")
# State index of each running total.
TOTAL_STATE = {"thf": THF, "tjerk": TJERK, "thf_integral": THF_INTEGRAL,
               "tjerk_integral": TJERK_INTEGRAL}


def oes(thf: float, tjerk: float, config: MetricsConfig) -> float:
    """Overall evaluation score of Eq. 5 with normalising scales (floats
    or symbolic Expressions), of THF and TJerk in the form
    ``config.form`` uses (:func:`scored_columns`)."""
    return (config.w1 * thf / config.force_scale
            + config.w2 * tjerk / config.jerk_scale)


def scored_columns(config: MetricsConfig):
    """Names of the (THF, TJerk) totals that OES and the reward use."""
    form = MetricForm.parse(config.form, "metrics.form")
    return (("thf_integral", "tjerk_integral") if form == MetricForm.INTEGRAL
            else ("thf", "tjerk"))


class CooperationMetrics(Diagram):
    """Running THF, TJerk, OES and boundary violations of one episode.

    Input ports:
        f_h: human force (n) N.
        jerk: jerk of the panel (n) m/s^3.
        panel_state: [p (n) m, v (n) m/s].

    Output ports:
        oes: OES so far (1), the allocator's running cost.
        totals: [THF (N), TJerk (m/s^3), OES, violations, reached (0/1),
            ticks, THF integral (N s), TJerk integral (m/s^2)] so far;
            from the tick the target is reached on they hold (ticks then
            counts the episode's ticks).

    Inside: a Multiplexer of the inputs, a discrete SymbolicVectorSystem
    ``totals`` (state [THF, TJerk, violations, outside (0/1), reached
    (0/1), ticks, THF integral, TJerk integral], period ``time_step``) and
    a MatrixGain for ``oes``.

    Args:
        config: weights and scales.
        geometry: the task's allowed region and target.
        time_step: control period (s).
    """

    def __init__(self, config: MetricsConfig, geometry: TaskGeometry,
                 time_step: float):
        super().__init__()
        n = geometry.dim
        x = MakeVectorVariable(TJERK_INTEGRAL + 1, "totals")
        u = MakeVectorVariable(4 * n, "u")  # [f_h, jerk, p, v]
        f_h, jerk, p = list(u[:n]), list(u[n:2 * n]), list(u[2 * n:3 * n])
        outside = if_then_else(geometry.allowed_formula(p), 0.0, 1.0)
        update = [None] * (TJERK_INTEGRAL + 1)
        force = sqrt(sum(f * f for f in f_h))
        jerk_norm = sqrt(sum(j * j for j in jerk))
        update[THF] = x[THF] + force
        update[TJERK] = x[TJERK] + jerk_norm
        # Rectangle rule: each tick's value held over the tick.
        update[THF_INTEGRAL] = x[THF_INTEGRAL] + time_step * force
        update[TJERK_INTEGRAL] = x[TJERK_INTEGRAL] + time_step * jerk_norm
        # A violation is counted when P leaves the region.
        update[VIOLATIONS] = x[VIOLATIONS] + outside * (1.0 - x[OUTSIDE])
        update[OUTSIDE] = outside
        update[REACHED] = if_then_else(geometry.reached_formula(p), 1.0,
                                       x[REACHED])
        update[TICKS] = x[TICKS] + 1.0
        # Once the target is reached the totals hold: an episode that runs
        # on past its last tick (to the end of a learning period, see
        # EpisodeRunner.advance_to) scores as if it had stopped there.
        done = x[REACHED] > 0.5
        update = [if_then_else(done, x[index], value)
                  for index, value in enumerate(update)]
        scored = [x[TOTAL_STATE[name]] for name in scored_columns(config)]
        output = [x[THF], x[TJERK], oes(*scored, config), x[VIOLATIONS],
                  x[REACHED], x[TICKS], x[THF_INTEGRAL], x[TJERK_INTEGRAL]]

        builder = DiagramBuilder()
        inputs = builder.AddNamedSystem("inputs", Multiplexer([n, n, 2 * n]))
        self._totals = builder.AddNamedSystem("totals", SymbolicVectorSystem(
            state=x, input=u, dynamics=update, output=output,
            time_period=time_step))
        selector = np.zeros((1, len(TOTAL_NAMES)))
        selector[0, TOTAL_NAMES.index("oes")] = 1.0
        oes_gain = builder.AddNamedSystem("oes", MatrixGain(selector))
        builder.Connect(inputs.get_output_port(),
                        self._totals.get_input_port())
        builder.Connect(self._totals.get_output_port(),
                        oes_gain.get_input_port())
        for index, name in enumerate(("f_h", "jerk", "panel_state")):
            builder.ExportInput(inputs.get_input_port(index), name)
        builder.ExportOutput(oes_gain.get_output_port(), "oes")
        builder.ExportOutput(self._totals.get_output_port(), "totals")
        builder.BuildInto(self)

    def reached(self, context: Context) -> bool:
        """True once the panel has come within the target tolerance
        (``context``: this system's context)."""
        return self.totals_view(context)[REACHED] > 0.5

    def totals_view(self, context: Context) -> np.ndarray:
        """The totals state [THF, TJerk, violations, outside, reached,
        ticks] as a live view into ``context`` (this system's): it follows
        the simulation without further calls into Drake."""
        return self.GetSubsystemContext(self._totals, context) \
            .get_discrete_state_vector().get_value()
