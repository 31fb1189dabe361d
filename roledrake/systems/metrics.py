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

Precision (reported beside OES; scored only with
``metrics.precision_weight`` > 0): the overshoot (m), the furthest the
panel went past the target along the opening's axis; the time outside the
allowed region (s); and the settling time (s), from the first arrival
within the target tolerance to the start of the stay there that settles
it (0 for a clean arrival). The episode ends at the target once the panel
has stayed within the tolerance for ``task.settle_time`` (s; 0 ends it on
arrival, the paper's reading), or ``task.max_dwell`` (s) after its first
arrival if it has not settled by then: so an overshoot is observable.

The bookkeeping runs every control tick, so it is a C++
``SymbolicVectorSystem`` (a discrete update of 15 numbers), not Python.
It stays one: its update is not linear (norms, comparisons, the
arrival and settling flags), so no LinearSystem, AffineSystem, Gain,
Adder or Saturation does it alone, and each further system costs about
1.2 to 1.6 µs per tick in dispatch, as much as the whole update saves
(``python benchmarks/primitives.py``: the update 11.6 µs on the 1-DOF
model, 15.2 µs on the arm; a 12-state LinearSystem update 3.7 to 4.1 µs
against 19 to 22 µs as a SymbolicVectorSystem, a gain or a clip 2 to
3 µs as a primitive, on a loaded machine).
"""

from __future__ import annotations

import numpy as np
from pydrake.symbolic import (MakeVectorVariable, if_then_else, logical_and,
                              logical_not, logical_or, sqrt)
from pydrake.symbolic import max as smax
from pydrake.systems.framework import Context, Diagram, DiagramBuilder
from pydrake.systems.primitives import (MatrixGain, Multiplexer,
                                        SymbolicVectorSystem)

from roledrake.config import MetricForm, MetricsConfig
from roledrake.task import TaskGeometry

# Discrete state layout. ARRIVED is 1 from the tick the panel first came
# within the target tolerance, ARRIVAL_TIME (s) that tick's time; IN_BAND
# counts the ticks of its current stay within the tolerance; SETTLED is 1
# once a stay has lasted task.settle_time; REACHED is 1 once the episode
# has ended at the target: settled, or task.max_dwell after the arrival.
(THF, TJERK, VIOLATIONS, OUTSIDE, REACHED, TICKS, THF_INTEGRAL,
 TJERK_INTEGRAL, ARRIVED, ARRIVAL_TIME, IN_BAND, OVERSHOOT, TIME_OUTSIDE,
 SETTLING_TIME, SETTLED) = range(15)
STATE_SIZE = SETTLED + 1
TOTAL_NAMES = ("thf", "tjerk", "oes", "violations", "reached", "ticks",
               "thf_integral", "tjerk_integral", "overshoot", "time_outside",
               "settling_time", "settled", "arrival_time")
# State index of each total but OES (computed from them).
TOTAL_STATE = {"thf": THF, "tjerk": TJERK, "violations": VIOLATIONS,
               "reached": REACHED, "ticks": TICKS,
               "thf_integral": THF_INTEGRAL,
               "tjerk_integral": TJERK_INTEGRAL, "overshoot": OVERSHOOT,
               "time_outside": TIME_OUTSIDE, "settling_time": SETTLING_TIME,
               "settled": SETTLED, "arrival_time": ARRIVAL_TIME}


def oes(thf: float, tjerk: float, config: MetricsConfig,
        precision: float = 0.0) -> float:
    """Overall evaluation score of Eq. 5 with normalising scales (floats
    or symbolic Expressions), of THF and TJerk in the form
    ``config.form`` uses (:func:`scored_columns`), plus
    ``config.precision_weight`` times ``precision``
    (:func:`precision_cost`) when that weight is not 0."""
    score = (config.w1 * thf / config.force_scale
             + config.w2 * tjerk / config.jerk_scale)
    if config.precision_weight:
        score = score + config.precision_weight * precision
    return score


def precision_cost(overshoot, time_outside, settling_time,
                   geometry: TaskGeometry):
    """The precision term that ``metrics.precision_weight`` scores: the
    overshoot (m) in units of the target tolerance plus the time outside
    the allowed region and the settling time, in seconds (a pure
    number)."""
    return overshoot / geometry.tolerance + time_outside + settling_time


def settle_ticks(geometry: TaskGeometry, time_step: float) -> int:
    """Ticks the panel must stay within the target tolerance to end the
    episode (at least the arrival tick)."""
    return max(1, round(geometry.settle_time / time_step))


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
        totals: [THF tick sum, TJerk tick sum, OES, violations,
            reached (0/1: ended at the target), ticks, THF (N s),
            TJerk (m/s^2), overshoot (m), time outside (s), settling
            time (s), settled (0/1), arrival time (s)] so far
            (:data:`TOTAL_NAMES`); from the tick the episode ended on
            they hold (ticks then counts the episode's ticks).

    Inside: a Multiplexer of the inputs, a discrete SymbolicVectorSystem
    ``totals`` (the state layout above, period ``time_step``) and a
    MatrixGain for ``oes``.

    Args:
        config: weights and scales.
        geometry: the task's allowed region and target.
        time_step: control period (s).
    """

    def __init__(self, config: MetricsConfig, geometry: TaskGeometry,
                 time_step: float):
        super().__init__()
        n = geometry.dim
        x = MakeVectorVariable(STATE_SIZE, "totals")
        u = MakeVectorVariable(4 * n, "u")  # [f_h, jerk, p, v]
        f_h, jerk, p = list(u[:n]), list(u[n:2 * n]), list(u[2 * n:3 * n])
        outside = if_then_else(geometry.allowed_formula(p), 0.0, 1.0)
        update = [None] * STATE_SIZE
        force = sqrt(sum(f * f for f in f_h))
        jerk_norm = sqrt(sum(j * j for j in jerk))
        now = x[TICKS] * time_step
        update[THF] = x[THF] + force
        update[TJERK] = x[TJERK] + jerk_norm
        # Rectangle rule: each tick's value held over the tick.
        update[THF_INTEGRAL] = x[THF_INTEGRAL] + time_step * force
        update[TJERK_INTEGRAL] = x[TJERK_INTEGRAL] + time_step * jerk_norm
        # A violation is counted when P leaves the region.
        update[VIOLATIONS] = x[VIOLATIONS] + outside * (1.0 - x[OUTSIDE])
        update[OUTSIDE] = outside
        update[TIME_OUTSIDE] = x[TIME_OUTSIDE] + time_step * outside
        past = sum((c - g) * a for c, g, a in
                   zip(p, geometry.target, geometry.axis))
        update[OVERSHOOT] = smax(x[OVERSHOOT], past)
        in_band = geometry.reached_formula(p)
        update[ARRIVED] = if_then_else(in_band, 1.0, x[ARRIVED])
        update[ARRIVAL_TIME] = if_then_else(x[ARRIVED] > 0.5,
                                            x[ARRIVAL_TIME], now)
        update[IN_BAND] = if_then_else(in_band, x[IN_BAND] + 1.0, 0.0)
        # Out of the band after the arrival: the stay that settles it
        # begins one tick later at the earliest.
        update[SETTLING_TIME] = if_then_else(
            logical_and(x[ARRIVED] > 0.5, logical_not(in_band)),
            now + time_step - x[ARRIVAL_TIME], x[SETTLING_TIME])
        update[SETTLED] = if_then_else(
            update[IN_BAND] >= settle_ticks(geometry, time_step), 1.0,
            x[SETTLED])
        dwelled = logical_and(
            update[ARRIVED] > 0.5,
            now + time_step - update[ARRIVAL_TIME]
            >= geometry.max_dwell - 0.5 * time_step)  # whole ticks
        update[REACHED] = if_then_else(
            logical_or(update[SETTLED] > 0.5, dwelled), 1.0, x[REACHED])
        update[TICKS] = x[TICKS] + 1.0
        # Once the panel has settled the totals hold: an episode that runs
        # on past its last tick (to the end of a learning period, see
        # EpisodeRunner.advance_to) scores as if it had stopped there.
        done = x[REACHED] > 0.5
        update = [if_then_else(done, x[index], value)
                  for index, value in enumerate(update)]
        scored = [x[TOTAL_STATE[name]] for name in scored_columns(config)]
        precision = precision_cost(x[OVERSHOOT], x[TIME_OUTSIDE],
                                   x[SETTLING_TIME], geometry)
        output = [oes(*scored, config, precision) if name == "oes"
                  else x[TOTAL_STATE[name]] for name in TOTAL_NAMES]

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
        """True once the episode has ended at the target (settled or
        dwelled; ``context``: this system's context)."""
        return self.totals_view(context)[REACHED] > 0.5

    def totals_view(self, context: Context) -> np.ndarray:
        """The totals state (the layout above) as a live view into
        ``context`` (this system's): it follows the simulation without
        further calls into Drake."""
        return self.GetSubsystemContext(self._totals, context) \
            .get_discrete_state_vector().get_value()
