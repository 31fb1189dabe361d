"""Framework overhead: what one more system of each kind costs in the full
diagram (b), and the runner's checks (see ``benchmarks/run.py``)."""

from __future__ import annotations

import time
import unittest.mock
from collections import defaultdict
from typing import Dict, List, Optional

import numpy as np
from pydrake.common import RandomDistribution
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import (ConstantVectorSource,
                                        DiscreteTimeDelay, LogVectorOutput,
                                        RandomSource)
from pydrake.trajectories import PiecewisePolynomial

from roledrake.config import Scenario
from roledrake.diagram import LOG_PERIOD, log_sinks
from roledrake.runner import EpisodeRunner

import micro
from replay import replay_duration

# Copies of a system added to (b) to measure its marginal cost; enough that
# their sum stands above the run-to-run noise.
COPIES = 20
# At most this many ticks per overhead run (s of simulated time x 1000).
OVERHEAD_TICKS = 3000


class _PythonOutput(LeafSystem):
    """A Python system with one stateless vector output (1 value)."""

    def __init__(self):
        super().__init__()
        self._input = self.DeclareVectorInputPort("u", 1)
        self.DeclareVectorOutputPort(
            "y", 1, self._calc, prerequisites_of_calc={
                self.input_port_ticket(self._input.get_index())})

    def _calc(self, context, output):
        output.SetAtIndex(0, self._input.Eval(context)[0])


def _extra_systems(kind: str, builder: DiagramBuilder, scenario: Scenario,
                   f_h_port) -> None:
    """Adds COPIES systems of ``kind`` to the loop's builder."""
    h = scenario.time_step
    n = f_h_port.size()
    source = builder.AddSystem(ConstantVectorSource(np.ones(1)))
    for _ in range(COPIES):
        if kind == "logger":
            LogVectorOutput(f_h_port, builder, LOG_PERIOD)
        elif kind == "random":
            builder.AddSystem(RandomSource(RandomDistribution.kGaussian, n,
                                           h))
        elif kind == "cpp":
            delay = builder.AddSystem(DiscreteTimeDelay(h, 1, 1))
            builder.Connect(source.get_output_port(),
                            delay.get_input_port())
        elif kind == "python":
            builder.AddSystem(micro.IdlePython(h))
        elif kind == "python_output":
            # A C++ delay pulls the Python output every tick.
            relay = builder.AddSystem(_PythonOutput())
            delay = builder.AddSystem(DiscreteTimeDelay(h, 1, 1))
            builder.Connect(source.get_output_port(),
                            relay.get_input_port())
            builder.Connect(relay.get_output_port(), delay.get_input_port())


def _with_extra(kind: Optional[str], scenario: Scenario) -> EpisodeRunner:
    """A runner of (b) whose diagram holds COPIES extra ``kind`` systems
    (none for None)."""
    if kind is None:
        return EpisodeRunner(scenario)
    import roledrake.diagram as diagram_module

    class Builder(DiagramBuilder):
        def Build(self):
            f_h = self.GetSubsystemByName("human").GetOutputPort("f_h")
            _extra_systems(kind, self, scenario, f_h)
            return super().Build()

    with unittest.mock.patch.object(diagram_module, "DiagramBuilder",
                                    Builder):
        return EpisodeRunner(scenario)


def cpu_tick_us(runner: EpisodeRunner, duration: float,
                checked: bool = True) -> float:
    """CPU microseconds per tick of episode 0 advanced to ``duration``
    (CPU time is less disturbed by other jobs than wall time); with
    ``checked`` False the simulator advances in one call, without the
    runner's checks."""
    runner.start_episode(0)
    started = time.process_time()
    if checked:
        runner.advance_to(duration)
    else:
        runner.simulator.AdvanceTo(duration)
    ticks = round(duration / runner.scenario.time_step)
    return (time.process_time() - started) / ticks * 1e6


def _leaf_systems(system) -> List:
    """Every leaf system inside ``system`` (a Diagram), recursively."""
    leaves = []
    for subsystem in system.GetSystems():
        if isinstance(subsystem, Diagram):
            leaves += _leaf_systems(subsystem)
        else:
            leaves.append(subsystem)
    return leaves


def _instances(runner: EpisodeRunner) -> Dict[str, int]:
    """How many systems of each measured kind (b) holds. Python outputs:
    every output port of a Python system (an upper bound: some are pulled
    only every learning period)."""
    h = runner.scenario.time_step
    leaves = _leaf_systems(runner.system.diagram)
    python = [s for s in leaves
              if not type(s).__module__.startswith("pydrake")]
    randoms = [s for s in leaves if isinstance(s, RandomSource)]
    sinks = log_sinks(runner.system.logs)

    def ticks_every_step(system) -> bool:
        event = system.GetUniquePeriodicDiscreteUpdateAttribute()
        return event is not None and event.period_sec() == h

    return {
        "logger": len(sinks),
        # The allocator's source ticks once per learning period.
        "random": sum(s.get_name() != "allocator_noise" for s in randoms),
        "cpp": len(leaves) - len(python) - len(randoms) - len(sinks),
        "python": sum(ticks_every_step(s) for s in python),
        "python_output": sum(s.num_output_ports() for s in python),
    }


OVERHEAD_ROWS = {
    "logger": "a 100 Hz VectorLogSink (C++)",
    "random": "a 1 kHz RandomSource (C++)",
    "cpp": "a C++ system (a 1 kHz DiscreteTimeDelay; an upper bound for "
           "the stateless ones counted with it)",
    "python": "a Python system with an empty 1 kHz update",
    "python_output": "a Python vector output pulled every tick",
}


MERGED_NOISE_ROW = ("saved by one RandomSource for all the 1 kHz ones and a "
                    "Demultiplexer (not built: it draws other numbers)")
CHECKS_ROW = ("the runner's checks (per learning period: the non-finite "
              "watch, the admittance's stop, the target)")


def overhead_ticks(scenario: Scenario, motion: PiecewisePolynomial) -> int:
    """Ticks of the overhead and bounds runs: episode 0's, at most
    OVERHEAD_TICKS."""
    return min(round(replay_duration(motion, scenario) / scenario.time_step),
               OVERHEAD_TICKS)


def overhead(scenario: Scenario, ticks: int, repeat: int) -> List[tuple]:
    """Rows (part, µs per instance, instances in (b), µs per tick in (b)).

    Marginal costs: (b) with COPIES more systems of a kind, against (b)
    itself, over the first ``ticks`` ticks of episode 0 (the same
    trajectory: the extra systems feed nothing back), best of ``repeat``
    runs taken in turn; the runner's checks by (b) against (b) advanced
    in one ``AdvanceTo`` without them.
    The Python systems' count is an upper bound of their cost as events
    and outputs (each has one update or output per tick at most). A part
    within the run-to-run noise can come out negative.
    """
    duration = ticks * scenario.time_step
    runners = {kind: _with_extra(kind, scenario)
               for kind in (None, *OVERHEAD_ROWS)}
    unchecked = EpisodeRunner(scenario)
    times = defaultdict(list)
    for _ in range(repeat):
        for kind, runner in runners.items():
            times[kind].append(cpu_tick_us(runner, duration))
        times["no checks"].append(cpu_tick_us(unchecked, duration,
                                              checked=False))
    best = {kind: min(values) for kind, values in times.items()}
    counts = _instances(runners[None])
    rows = [("(b), CPU", None, None, best[None]),
            (CHECKS_ROW, None, 1, best[None] - best["no checks"])]
    each = {kind: (best[kind] - best[None]) / COPIES
            for kind in OVERHEAD_ROWS}
    for kind, label in OVERHEAD_ROWS.items():
        rows.append((label, each[kind], counts[kind],
                     each[kind] * counts[kind]))
    # One source for all the 1 kHz ones, split by a Demultiplexer (which
    # would draw other numbers): n - 1 sources fewer, one C++ system more.
    rows.append((MERGED_NOISE_ROW, None, None,
                 (counts["random"] - 1) * each["random"] - each["cpp"]))
    return rows


