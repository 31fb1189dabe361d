"""Cost of single systems, outside any diagram.

``python benchmarks/micro.py`` prints microseconds per call (best of 5
rounds of 2,000 calls) of:

* a discrete update that does nothing, on a Python LeafSystem (the price
  of calling Python from Drake's C++ at all);
* the operator's 1 kHz update, optimised (the C++ ``tick`` of the
  ``HumanForceModel`` Diagram) and plain (:mod:`roledrake.testing`);
* the metrics' update: the C++ SymbolicVectorSystem of
  ``CooperationMetrics`` against the plain Python LeafSystem;
* the arm's panel sensor (``PanelPointState``) against the plain version
  and against the C++ candidate of issue 12: a stateless
  ``SymbolicVectorSystem`` whose outputs are P's position and velocity as
  expressions of [q, v], from the plant scalar-converted to ``Expression``
  (:func:`symbolic_panel_sensor`).

``python benchmarks/micro.py --learning`` prints instead the Python time
of the learning period (:func:`learning_step_rows`): µs per learning step
(10 ms) of every built-in allocator, on both tasks, in the full diagram.

Updates are timed through ``EvalUniquePeriodicDiscreteUpdate`` with the
context's time nudged between calls (so that nothing is cached), sensors
through their output port with the input changed between calls.
"""

from __future__ import annotations

import argparse
import timeit

import numpy as np
from pydrake.multibody.tree import BodyIndex
from pydrake.symbolic import MakeVectorVariable
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import SymbolicVectorSystem

from roledrake.config import AllocatorKind, load_scenario
from roledrake.runner import EpisodeRunner
from roledrake.station import PanelPointState, add_station
from roledrake.systems import CooperationMetrics, HumanForceModel
from roledrake.task import TaskGeometry
from roledrake.testing import (ReferenceHuman, ReferenceMetrics,
                               ReferencePanelState)

class IdlePython(LeafSystem):
    """A Python system whose periodic update (``time_step`` s) does
    nothing: the price of calling Python from Drake's C++ at all."""

    def __init__(self, time_step: float):
        super().__init__()
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0,
                                                self._update)
        self.DeclareDiscreteState(1)

    def _update(self, context, discrete_state):
        pass


def per_call_us(call) -> float:
    """Best of 5 rounds of 2,000 calls, microseconds per call."""
    return min(timeit.repeat(call, number=2000, repeat=5)) / 2000 * 1e6


def update_us(system, context) -> float:
    """One periodic discrete update, nothing cached."""
    def call():
        context.SetTime(context.get_time() + 1e-7)
        system.EvalUniquePeriodicDiscreteUpdate(context)
    return per_call_us(call)


def human_us(cls, scenario, geometry) -> float:
    """One 1 kHz update of the operator: of the plain LeafSystem, or of
    the C++ ``tick`` subsystem of the optimised Diagram (its 100 Hz
    planner not included), its input fixed."""
    human = cls(scenario.operator, geometry, scenario.time_step,
                panel_body_index=BodyIndex(1), p_BP=np.zeros(3))
    if isinstance(human, Diagram):
        tick = human.GetSubsystemByName("tick")
        context = tick.CreateDefaultContext()
        port = tick.get_input_port()
        port.FixValue(context, np.full(port.size(), 0.01))
        context.SetTime(0.05)
        return update_us(tick, context)
    context = human.CreateDefaultContext()
    human.GetInputPort("panel_state").FixValue(
        context, np.r_[geometry.start + 0.01, 0.1, 0.1, 0.1])
    # The noise, and the muscle force of the physiological chain.
    for name in ("noise", "muscle_force"):
        if human.HasInputPort(name):
            port = human.GetInputPort(name)
            port.FixValue(context, np.full(port.size(), 0.3))
    context.SetTime(0.05)
    return update_us(human, context)


def metrics_us(cls, scenario, geometry) -> float:
    metrics = cls(scenario.metrics, geometry, scenario.time_step)
    context = metrics.CreateDefaultContext()
    metrics.GetInputPort("f_h").FixValue(context, np.ones(3))
    metrics.GetInputPort("jerk").FixValue(context, np.ones(3))
    metrics.GetInputPort("panel_state").FixValue(
        context, np.r_[geometry.start, np.zeros(3)])
    return update_us(metrics, context)


def sensor_us(make, station) -> float:
    sensor = make(station.plant, station.frame_P)
    context = sensor.CreateDefaultContext()
    state = np.r_[station.initial_positions, np.full(6, 0.1)]
    port, output = sensor.get_input_port(), sensor.get_output_port()

    def call():
        state[0] += 1e-9
        port.FixValue(context, state)
        output.Eval(context)
    return per_call_us(call)


def symbolic_panel_sensor(plant, frame_P):
    """P's [p_WP, v_WP] as a C++ SymbolicVectorSystem of the plant state:
    the forward kinematics of ``plant.ToSymbolic()`` at symbolic [q, v]
    (one input, one output, as :class:`PanelPointState`)."""
    symbolic = plant.ToSymbolic()
    context = symbolic.CreateDefaultContext()
    q = MakeVectorVariable(plant.num_positions(), "q")
    v = MakeVectorVariable(plant.num_velocities(), "v")
    symbolic.SetPositions(context, q)
    symbolic.SetVelocities(context, v)
    frame = symbolic.GetFrameByName(frame_P.name(),
                                    frame_P.model_instance())
    output = np.concatenate([
        frame.CalcPoseInWorld(context).translation(),
        frame.CalcSpatialVelocityInWorld(context).translational()])
    return SymbolicVectorSystem(state=[], input=np.concatenate([q, v]),
                                output=output)


def rows():
    """(system, us per call) of every measurement above."""
    scenario = load_scenario(task="arm")
    geometry = TaskGeometry(scenario.task)
    station = add_station(DiagramBuilder(), scenario.task,
                          scenario.time_step)
    idle = IdlePython(scenario.time_step)
    return [
        ("empty Python update (a LeafSystem)",
         update_us(idle, idle.CreateDefaultContext())),
        ("operator update, optimised (its C++ tick)",
         human_us(HumanForceModel, scenario, geometry)),
        ("operator update, plain numpy", human_us(ReferenceHuman, scenario,
                                                  geometry)),
        ("metrics update, C++ SymbolicVectorSystem",
         metrics_us(CooperationMetrics, scenario, geometry)),
        ("metrics update, plain Python LeafSystem",
         metrics_us(ReferenceMetrics, scenario, geometry)),
        ("panel sensor, frame P (optimised)",
         sensor_us(PanelPointState, station)),
        ("panel sensor, body shifted in numpy (plain)",
         sensor_us(ReferencePanelState, station)),
        ("panel sensor, symbolic forward kinematics (C++ "
         "SymbolicVectorSystem)", sensor_us(symbolic_panel_sensor, station)),
    ]


# Learning instants of episode 0 timed per allocator (one in every
# LEARNING_STRIDE of its first LEARNING_SECONDS s), and repeats of each.
LEARNING_SECONDS = 3.0
LEARNING_STRIDE = 10
LEARNING_REPEATS = 20


def _python_leaves(system) -> list:
    """Roledrake's Python LeafSystems inside ``system``, recursively."""
    if isinstance(system, Diagram):
        return [leaf for sub in system.GetSystems()
                for leaf in _python_leaves(sub)]
    return ([] if type(system).__module__.startswith("pydrake")
            else [system])


class LearningInstant:
    """The Python work of one learning instant on a runner, repeatable.

    What runs at a learning instant in Python: the features' output, for
    the signals log at the end of the tick that arrives there, and the
    runner's checks; then, at the start of the next tick, once more the
    features' output (the noise sources' draws, an unrestricted update
    before the discrete ones, have put the operator's force upstream out
    of date), the periodic updates of the features and of a
    Python allocator (inside the oscillation guard too), which evaluate
    the fuzzy encoder's outputs. :meth:`run` invalidates exactly these
    systems (it rewrites their state with itself), before the checks and
    again before the updates, and redoes that work at the current
    instant; everything upstream of them (Drake's C++ and the 1 kHz
    Python systems) stays cached, as it is after the tick's own
    evaluation.
    """

    def __init__(self, runner: EpisodeRunner):
        system = runner.system
        root = runner.simulator.get_mutable_context()
        parts = [part for part in (system.features, system.encoder)
                 if part is not None] + _python_leaves(system.allocator)
        self._contexts = [(part, part.GetMyMutableContextFromRoot(root))
                          for part in parts]
        self._updated = [(part, context) for part, context in self._contexts
                         if part.GetUniquePeriodicDiscreteUpdateAttribute()]
        self._runner = runner
        self._root = root

    def invalidate(self) -> None:
        """Marks the learning-period systems' values out of date."""
        for _, context in self._contexts:
            for group in range(context.num_discrete_state_groups()):
                state = context.get_mutable_discrete_state(group)
                state.SetFromVector(state.value())

    def run(self) -> None:
        """The instant's Python, once, with the two invalidations."""
        runner = self._runner
        self.invalidate()
        runner._watched_tick = -1
        runner._checks(self._root.get_time())
        self.invalidate()
        for part, context in self._updated:
            part.EvalUniquePeriodicDiscreteUpdate(context)

    def cost_us(self, repeats: int) -> float:
        """Fastest of ``repeats`` :meth:`run` s, less its invalidations,
        µs."""
        def fastest(work) -> float:
            best = float("inf")
            for _ in range(repeats):
                started = timeit.default_timer()
                work()
                best = min(best, timeit.default_timer() - started)
            return best
        return (fastest(self.run) - 2 * fastest(self.invalidate)) * 1e6


def learning_step_us(task: str, overrides=(),
                     seconds: float = LEARNING_SECONDS) -> float:
    """Mean over learning instants of episode 0 of ``task`` (every
    LEARNING_STRIDE-th within its first ``seconds``) of
    :meth:`LearningInstant.cost_us`: the learning period's Python per
    learning step (µs), the runner's checks included."""
    scenario = load_scenario(task=task, overrides=[
        "visualization.record=false", *overrides])
    runner = EpisodeRunner(scenario)
    instant = LearningInstant(runner)
    period = scenario.learning.period
    runner.start_episode(0)
    costs = []
    for step in range(LEARNING_STRIDE, round(seconds / period) + 1,
                      LEARNING_STRIDE):
        if runner.advance_to(step * period):
            break
        watched = runner._watched_tick
        costs.append(instant.cost_us(LEARNING_REPEATS))
        runner._watched_tick = watched
    return sum(costs) / len(costs)


def learning_configurations():
    """(label, overrides) of every built-in allocator, and of the paper's
    inside the oscillation guard."""
    rows = [(kind, [f"allocator.kind={kind}"])
            for kind in AllocatorKind.values()]
    rows.append(("q_learning + oscillation guard", [
        "allocator.kind=q_learning",
        "allocator.oscillation_guard.enabled=true"]))
    return rows


def learning_step_rows(seconds: float = LEARNING_SECONDS):
    """(allocator, task, µs of Python per learning step)."""
    return [(label, task, learning_step_us(task, overrides, seconds))
            for label, overrides in learning_configurations()
            for task in ("one_dof", "arm")]


def learning_table_lines(rows) -> list:
    """:func:`learning_step_rows` ``rows`` as markdown table lines, one
    per allocator, a column per task."""
    tasks = list(dict.fromkeys(task for _, task, _ in rows))
    cells = {}
    for label, task, us in rows:
        cells.setdefault(label, {})[task] = f"{us:.1f}"
    return ([f"| allocator | {' | '.join(tasks)} |",
             "|---" * (len(tasks) + 1) + "|"]
            + [f"| {label} | {' | '.join(by_task[t] for t in tasks)} |"
               for label, by_task in cells.items()])


def table() -> list:
    """The measurements as markdown table lines."""
    return ["| system (arm) | µs per call |", "|---|---|"] + [
        f"| {name} | {us:.1f} |" for name, us in rows()]


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--learning", action="store_true",
                        help="the learning period's Python per allocator")
    args = parser.parse_args(argv)
    print("\n".join(learning_table_lines(learning_step_rows())
                    if args.learning else table()))


if __name__ == "__main__":
    main()
