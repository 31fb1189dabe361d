"""The C++ systems on the 1 kHz path and their cheaper alternatives.

``python benchmarks/primitives.py`` prints, as markdown:

* every SymbolicVectorSystem of the full diagram (b), per task: its
  sizes and the µs of one discrete update and of one output evaluation,
  in a context of its own holding episode 0's state and inputs at 0.5 s
  (time nudged between calls, so that nothing is cached);
* the same work in Drake's dedicated primitives at two sizes (3 and 12
  inputs): a linear output y = D u (MatrixGain), a clip (Saturation) and
  a linear discrete update x+ = A x + B u (LinearSystem), and whether a
  MatrixGain gives the SymbolicVectorSystem's values bit for bit;
* every RandomSource of (b) and its size (one source for all of them
  would draw other numbers: a merge changes every run's noise).

Each figure is the best of 7 rounds of 3,000 calls.
"""

from __future__ import annotations

import timeit

import numpy as np
from pydrake.symbolic import MakeVectorVariable
from pydrake.symbolic import max as sym_max
from pydrake.symbolic import min as sym_min
from pydrake.systems.framework import Diagram
from pydrake.systems.primitives import (LinearSystem, MatrixGain,
                                        RandomSource, Saturation,
                                        SymbolicVectorSystem)

from roledrake.config import load_scenario
from roledrake.runner import EpisodeRunner

# Simulated time (s) of episode 0 whose state and inputs are timed.
AT = 0.5


def per_call_us(call) -> float:
    """Best of 7 rounds of 3,000 calls, µs per call."""
    return min(timeit.repeat(call, number=3000, repeat=7)) / 3000 * 1e6


def _leaves(system, path: str = ""):
    """(path, leaf) of every leaf system inside ``system``."""
    for sub in system.GetSystems():
        name = f"{path}/{sub.get_name()}"
        if isinstance(sub, Diagram):
            yield from _leaves(sub, name)
        else:
            yield name, sub


def _costs(system, context) -> tuple:
    """(µs per discrete update or None, µs per output evaluation)."""
    output = system.get_output_port()

    def evaluate():
        context.SetTime(context.get_time() + 1e-7)
        output.Eval(context)

    def update():
        context.SetTime(context.get_time() + 1e-7)
        system.EvalUniquePeriodicDiscreteUpdate(context)
    stateful = context.num_discrete_state_groups() > 0
    return (per_call_us(update) if stateful else None,
            per_call_us(evaluate))


def _fixed_inputs(system, values) -> object:
    context = system.CreateDefaultContext()
    port = system.get_input_port()
    port.FixValue(context, values)
    return context


def path_rows(task: str) -> list:
    """Markdown rows of every SymbolicVectorSystem and RandomSource of (b)."""
    runner = EpisodeRunner(load_scenario(task=task, overrides=[
        "visualization.record=false"]))
    runner.start_episode(0)
    runner.advance_to(AT)
    root = runner.simulator.get_context()
    rows = []
    for path, leaf in _leaves(runner.system.diagram):
        live = leaf.GetMyContextFromRoot(root)
        if isinstance(leaf, RandomSource):
            rows.append(f"| {task} | {path} | RandomSource | – | – | "
                        f"{leaf.get_output_port().size()} | – | – |")
        if not isinstance(leaf, SymbolicVectorSystem):
            continue
        context = leaf.CreateDefaultContext()
        context.SetTimeStateAndParametersFrom(live)
        inputs = 0
        if leaf.num_input_ports():
            port = leaf.get_input_port()
            port.FixValue(context, port.Eval(live))
            inputs = port.size()
        states = (context.get_discrete_state_vector().size()
                  if context.num_discrete_state_groups() else 0)
        update, output = _costs(leaf, context)
        rows.append(f"| {task} | {path} | SymbolicVectorSystem | {inputs} "
                    f"| {states} | {leaf.get_output_port().size()} | "
                    f"{'–' if update is None else f'{update:.1f}'} | "
                    f"{output:.1f} |")
    return rows


def alternative_rows(seed: int = 0) -> list:
    """Markdown rows: each kind of work as a SymbolicVectorSystem and as
    Drake's primitive, µs per call, at 3 and 12 inputs."""
    rng = np.random.default_rng(seed)
    rows = []
    for size in (3, 12):
        u = MakeVectorVariable(size, "u")
        x = MakeVectorVariable(size, "x")
        gain = rng.random((size, size))
        a = 0.1 * rng.random((size, size))
        values = rng.standard_normal(size)
        bound = np.full(size, 0.1)
        symbolic = SymbolicVectorSystem(state=[], input=u, output=gain @ u)
        primitive = MatrixGain(gain)
        outputs = [_costs(s, _fixed_inputs(s, values))[1]
                   for s in (symbolic, primitive)]
        same = sum(np.array_equal(
            symbolic.get_output_port().Eval(_fixed_inputs(symbolic, v)),
            primitive.get_output_port().Eval(_fixed_inputs(primitive, v)))
            for v in rng.standard_normal((200, size)))
        rows.append(f"| y = D u, {size} inputs | {outputs[0]:.1f} | "
                    f"MatrixGain {outputs[1]:.1f} | {same} of 200 |")
        clip = SymbolicVectorSystem(state=[], input=u, output=[
            sym_min(sym_max(value, -0.1), 0.1) for value in u])
        saturation = Saturation(-bound, bound)
        clipped = [_costs(s, _fixed_inputs(s, values))[1]
                   for s in (clip, saturation)]
        rows.append(f"| clip, {size} inputs | {clipped[0]:.1f} | "
                    f"Saturation {clipped[1]:.1f} | – |")
        dynamics = SymbolicVectorSystem(
            state=x, input=u, dynamics=a @ x + gain @ u, output=x,
            time_period=1e-3)
        linear = LinearSystem(a, gain, np.eye(size), np.zeros((size, size)),
                              1e-3)
        updated = [_costs(s, _fixed_inputs(s, values))[0]
                   for s in (dynamics, linear)]
        rows.append(f"| x+ = A x + B u, {size} states | {updated[0]:.1f} | "
                    f"LinearSystem {updated[1]:.1f} | – |")
    return rows


def main() -> None:
    print("| task | system | kind | inputs | states | outputs | µs per "
          "update | µs per output |")
    print("|---|---|---|---|---|---|---|---|")
    for task in ("one_dof", "arm"):
        print("\n".join(path_rows(task)))
    print("\n| work | SymbolicVectorSystem, µs | primitive, µs | "
          "primitive's values bit for bit |")
    print("|---|---|---|---|")
    print("\n".join(alternative_rows()))


if __name__ == "__main__":
    main()
