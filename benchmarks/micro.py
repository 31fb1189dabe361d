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

    What runs at a learning instant in Python: the runner's checks, then
    the periodic updates of the features and of a Python allocator
    (inside the oscillation guard too), which evaluate the fuzzy
    encoder's and the features' outputs. :meth:`run` invalidates exactly
    these systems (it rewrites their state with itself) and redoes that
    work at the current instant; everything upstream of them (Drake's C++
    and the 1 kHz Python systems) stays cached, as it is after the tick's
    own evaluation.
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
        """The instant's Python, once (after :meth:`invalidate`)."""
        runner = self._runner
        runner._watched_tick = -1
        runner._checks(self._root.get_time())
        for part, context in self._updated:
            part.EvalUniquePeriodicDiscreteUpdate(context)

    def cost_us(self, repeats: int) -> float:
        """Fastest of ``repeats`` :meth:`run` s, less the invalidation, µs."""
        def timed(work) -> float:
            best = float("inf")
            for _ in range(repeats):
                started = timeit.default_timer()
                work()
                best = min(best, timeit.default_timer() - started)
            return best
        both = timed(lambda: (self.invalidate(), self.run()))
        return (both - timed(self.invalidate)) * 1e6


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


def learning_table(seconds: float = LEARNING_SECONDS) -> list:
    """:func:`learning_step_rows` as markdown table lines."""
    return ["| allocator | task | Python µs per learning step |",
            "|---|---|---|"] + [
        f"| {label} | {task} | {us:.1f} |"
        for label, task, us in learning_step_rows(seconds)]


def table() -> list:
    """The measurements as markdown table lines."""
    return ["| system (arm) | µs per call |", "|---|---|"] + [
        f"| {name} | {us:.1f} |" for name, us in rows()]


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--learning", action="store_true",
                        help="the learning period's Python per allocator")
    args = parser.parse_args(argv)
    print("\n".join(learning_table() if args.learning else table()))


if __name__ == "__main__":
    main()
