"""Where a roledrake run spends its time, on this machine.

``python benchmarks/run.py`` prints, as markdown (section 3 of
``docs/report.md`` is this output):

* microseconds per 1 kHz tick of (a) the bare station: the plant and its
  arm controller (diff IK -> interpolator -> inverse dynamics), no
  roledrake system, replaying the desired motion (``[p_d, v_d]``, sampled
  every tick) that the admittance controller produced in the full run, so
  that the differential IK solves the same problems; (b) the full
  role-allocation diagram, episode 0 of the default scenario run by
  ``EpisodeRunner`` (the runner's checks once per learning period
  included); (c) the same with Meshcat drawing and recording the episode
  (checked after every tick); and (b)/(a) — for the
  arm and for the 1-DOF model; and (b) built with the plain numpy
  reference systems of :mod:`roledrake.testing` (what the optimised 1 kHz
  path is checked against), to show what the optimisation gained.
  Each figure is the best of ``--repeat`` runs, all taken in turn;
* the real-time factor of (b), the wall time of a full learning run
  (``run_scenario``: build, 30 episodes), and ticks per second of a sweep
  (``run_sweep``) with 1 and 2 worker processes;
* memory growth (RSS) over 1,000 consecutive arm episodes in one process
  (``benchmarks/soak.py``), each cut at ``soak_time_limit`` so that the
  measurement covers 1,000 context resets, log clears and Q-table
  carry-overs plus the ticks, in minutes rather than an hour;
* single systems outside a diagram (``benchmarks/micro.py``);
* a per-system breakdown of (b): every Python callback of every roledrake
  system (and the runner's checks) is wrapped in a timer that keeps its
  exclusive time (time spent evaluating another timed callback upstream
  counts for that one); what remains of the tick is Drake's C++: the plant,
  SceneGraph, the differential IK, the C++ primitives and the framework's
  event dispatch and caching. The timers themselves cost about a
  microsecond per call, so the timed tick is slightly longer than (b);
* what issue 12's (b)/(a) target leaves for roledrake's 1 kHz systems
  once the learner and the runner's checks are paid (each measured as (b)
  less (b) with it switched off), and the arm learning run at the bare
  station's own cost against its 60 s target.

``--quick`` shortens every run so that the whole benchmark takes seconds
(its figures are then only a smoke test).
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import functools
import inspect
import os
import platform
import subprocess
import sys
import time
import unittest.mock
from collections import Counter, defaultdict
from importlib.metadata import version
from pathlib import Path
from typing import Callable, Dict, List, Optional

import numpy as np
from pydrake.common import RandomDistribution
from pydrake.systems.framework import (Diagram, DiagramBuilder, LeafSystem)
from pydrake.systems.primitives import (ConstantVectorSource,
                                        DiscreteTimeDelay, LogVectorOutput,
                                        RandomSource)
from pydrake.trajectories import PiecewisePolynomial

from roledrake.config import Scenario, dump_scenario, load_scenario
from roledrake.diagram import LOG_PERIOD
from roledrake.output.io import atomic_write_text, write_csv
from roledrake.output.progress import Progress
from roledrake.runner import EpisodeRunner
from soak import soak
from roledrake.sweep import run_scenario, run_sweep
from roledrake.testing import REFERENCE_SYSTEMS
from roledrake.output.visualization import start_meshcat

sys.path.insert(0, str(Path(__file__).resolve().parent))
import micro  # noqa: E402
import tick_profile  # noqa: E402
from replay import (record_desired_motion,  # noqa: E402
                    replay_duration, scenario_for)
from station import time_station  # noqa: E402

# The benchmark's part of docs/report.md lies between these lines.
BEGIN = "<!-- benchmark output begins -->"
END = "<!-- benchmark output ends -->"
DRAKE_CPP = "Drake C++ (plant, diff IK, primitives, framework)"
# Prefixes of the methods that roledrake systems hand to Drake as callbacks.
CALLBACK_PREFIXES = ("_calc", "_update", "_step", "_publish", "_aim")


@dataclasses.dataclass
class Settings:
    """How long each measurement runs."""

    time_limit: Optional[float]  # s per timed episode (None: the task's)
    learning_episodes: Optional[int]  # None: the scenario's
    learning_time_limit: Optional[float]
    sweep_runs: int
    sweep_time_limit: float
    soak_episodes: int
    soak_time_limit: float  # s per soak episode
    repeat: int


def episode_tick_us(runner: EpisodeRunner, record: bool = False) -> float:
    """Microseconds per tick of episode 0 on ``runner``."""
    started = time.perf_counter()
    result = runner.run_episode(0, record=record)
    return (time.perf_counter() - started) / result.ticks * 1e6


def tick_costs(scenario: Scenario, motion: PiecewisePolynomial,
               repeat: int) -> Dict[str, float]:
    """(a), (b), (c) and (b) built from the plain reference systems, in
    microseconds per tick, each the best of ``repeat`` runs taken in turn
    (the least disturbed by other jobs)."""
    runners = {"full": EpisodeRunner(scenario),
               "recorded": EpisodeRunner(scenario, meshcat=start_meshcat()),
               "plain": EpisodeRunner(scenario, systems=REFERENCE_SYSTEMS)}
    times = {"bare": [], **{name: [] for name in runners}}
    for _ in range(repeat):
        times["bare"].append(time_station(
            scenario.task, scenario.time_step,
            duration=replay_duration(motion, scenario), motion=motion))
        for name, runner in runners.items():
            times[name].append(episode_tick_us(
                runner, record=name == "recorded"))
    return {name: min(values) for name, values in times.items()}


# ----------------------------------------------------------------------------
# Per-system breakdown.


def _roledrake_leaf_classes() -> List[type]:
    import roledrake.diagram  # noqa: F401  (imports every system module)
    found, pending = [], list(LeafSystem.__subclasses__())
    while pending:
        cls = pending.pop()
        pending.extend(cls.__subclasses__())
        if cls.__module__.startswith("roledrake."):
            found.append(cls)
    return found


class CallbackTimers:
    """Exclusive wall time of every roledrake callback, per system name."""

    def __init__(self):
        self.seconds: Dict[str, float] = defaultdict(float)
        self.calls: Dict[str, int] = defaultdict(int)
        self._children = [0.0]

    def wrap(self, function: Callable, label: Callable) -> Callable:
        """``function`` timed under ``label(self_argument)``."""
        children, seconds, calls = self._children, self.seconds, self.calls

        def timed(owner, *args):
            children.append(0.0)
            started = time.perf_counter()
            try:
                return function(owner, *args)
            finally:
                elapsed = time.perf_counter() - started
                key = label(owner)
                seconds[key] += elapsed - children.pop()
                calls[key] += 1
                children[-1] += elapsed
        return timed

    @contextlib.contextmanager
    def patched(self):
        """Systems constructed inside this block are timed."""
        originals = []
        names = {}

        def system_name(system):
            key = id(system)
            if key not in names:
                names[key] = system.get_name()
            return names[key]

        for cls in _roledrake_leaf_classes():
            for name, member in list(vars(cls).items()):
                if inspect.isfunction(member) and name.startswith(
                        CALLBACK_PREFIXES):
                    originals.append((cls, name, member))
                    setattr(cls, name, self.wrap(member, system_name))
        try:
            yield
        finally:
            for cls, name, member in originals:
                setattr(cls, name, member)


def _parts(timers: CallbackTimers, ticks: int, total: float
           ) -> Dict[str, float]:
    """Per-tick exclusive times (us), the C++ remainder and the total."""
    parts = {name: seconds / ticks * 1e6
             for name, seconds in timers.seconds.items()}
    parts[DRAKE_CPP] = total - sum(parts.values())
    parts["timed tick"] = total
    return parts


def timed_bare(scenario: Scenario, motion: PiecewisePolynomial
               ) -> Dict[str, float]:
    """The parts of one timed (a) run."""
    timers = CallbackTimers()
    duration = replay_duration(motion, scenario)
    with timers.patched():
        total = time_station(scenario.task, scenario.time_step,
                             duration=duration, motion=motion)
    return _parts(timers, round(duration / scenario.time_step), total)


def timed_full(scenario: Scenario) -> Dict[str, float]:
    """The parts of one timed (b) run, the runner's checks included."""
    timers = CallbackTimers()
    with timers.patched():
        runner = EpisodeRunner(scenario)
    runner._checks = functools.partial(timers.wrap(
        EpisodeRunner._checks, lambda _: "runner checks"), runner)
    timers.seconds.clear()
    started = time.perf_counter()
    ticks = runner.run_episode(0).ticks
    return _parts(timers, ticks, (time.perf_counter() - started) / ticks
                  * 1e6)


def breakdown(scenario: Scenario, motion: PiecewisePolynomial,
              repeat: int) -> List[tuple]:
    """Rows (part, us per tick in (a) or None, in (b) or None), from the
    fastest of ``repeat`` timed runs of each."""
    runs = [(timed_bare(scenario, motion), timed_full(scenario))
            for _ in range(repeat)]
    bare = min((run[0] for run in runs), key=lambda p: p["timed tick"])
    full = min((run[1] for run in runs), key=lambda p: p["timed tick"])
    names = sorted(set(bare) | set(full), key=lambda name: (
        name in (DRAKE_CPP, "timed tick"), name == "timed tick",
        -full.get(name, 0.0)))
    return [(name, bare.get(name), full.get(name)) for name in names]


# ----------------------------------------------------------------------------
# Framework overhead: what one more of each kind of system costs in (b).

# Copies of a system added to (b) to measure its marginal cost; enough that
# their sum stands above the run-to-run noise.
COPIES = 20
# At most this many ticks per overhead run (s of simulated time x 1000).
OVERHEAD_TICKS = 3000
# Simulated seconds of each run of the sampling profile.
PROFILE_SECONDS = 3.0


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

    def ticks_every_step(system) -> bool:
        event = system.GetUniquePeriodicDiscreteUpdateAttribute()
        return event is not None and event.period_sec() == h

    return {
        "logger": len(runner.system.logs),
        # The allocator's source ticks once per learning period.
        "random": sum(s.get_name() != "allocator_noise" for s in randoms),
        "cpp": len(leaves) - len(python) - len(randoms)
        - len(runner.system.logs),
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
    for kind, label in OVERHEAD_ROWS.items():
        each = (best[kind] - best[None]) / COPIES
        rows.append((label, each, counts[kind], each * counts[kind]))
    return rows


# ----------------------------------------------------------------------------
# What the targets leave room for (issue 12).

# (b)/(a) targets of issue 12.
RATIO_TARGETS = {"arm": 1.5, "one_dof": 4.0}
# Wall-time target of the default 30-episode arm run (s).
LEARNING_RUN_TARGET = 60.0
# Parts of (b) measured by switching them off: (row label, the overrides
# that do it).
ABLATIONS = {
    "learner": ("the learner (allocator, features, fuzzy encoder at the "
                "learning period): (b) less (b) with the role fixed",
                ("allocator.kind=fixed",)),
    "sensing": ("the force-sensing chain (F/T sensor model, low-pass): (b) "
                "less (b) with an ideal sensor and no filter",
                ("sensing.sensor=ideal", "sensing.filter=none")),
}


def bounds(task: str, scenario: Scenario, ticks: int, repeat: int,
           costs: Dict[str, float], checks: float) -> List[tuple]:
    """Rows (figure, µs per tick) of what issue 12's (b)/(a) target leaves
    for roledrake's 1 kHz systems once the learner and the runner's
    ``checks`` (the overhead table's) are paid; ``costs`` are the first
    table's (a) and (b).

    Each part is (b) less (b) with that part switched off (ABLATIONS),
    CPU time over the first ``ticks`` ticks of episode 0, best of
    ``repeat`` runs taken in turn; the role held fixed at
    ``learning.fixed_role`` (the learner's initial role) and the ideal
    sensor change the trajectory a little, not the work per tick.
    """
    duration = ticks * scenario.time_step
    runners = {None: EpisodeRunner(scenario)}
    for part, (_, overrides) in ABLATIONS.items():
        runners[part] = EpisodeRunner(load_scenario(overrides=overrides,
                                                    base=scenario))
    times = defaultdict(list)
    for _ in range(repeat):
        for part, runner in runners.items():
            times[part].append(cpu_tick_us(runner, duration))
    best = {part: min(values) for part, values in times.items()}
    shares = {part: best[None] - best[part] for part in ABLATIONS}
    ratio = RATIO_TARGETS[task]
    allowed = (ratio - 1.0) * costs["bare"]
    learner = shares["learner"]
    return [("(a) bare station (first table)", costs["bare"]),
            ("what roledrake adds now: (b) - (a) (first table)",
             costs["full"] - costs["bare"]),
            (f"what the target lets it add: ({ratio:g} - 1) x (a)", allowed),
            *((label, shares[part])
              for part, (label, _) in ABLATIONS.items()),
            ("the runner's checks (overhead table)", checks),
            ("left for every 1 kHz system (operator, sensing chain, "
             "admittance, metrics, loggers, noise sources): allowed - "
             "learner - checks", allowed - learner - checks)]


# ----------------------------------------------------------------------------
# Runs and sweeps.


def learning_run(task: str, settings: Settings) -> Dict[str, float]:
    """Wall and CPU time (s) and ticks of a whole learning run in this
    process (CPU time is less sensitive to other jobs than wall time)."""
    scenario = scenario_for(task, settings.learning_time_limit,
                            settings.learning_episodes)
    cpu = time.process_time()
    result = run_scenario(dump_scenario(scenario))
    statuses = Counter(e["status"] for e in result.episodes)
    return {"episodes": len(result.episodes),
            "wall": result.wall_time, "cpu": time.process_time() - cpu,
            "ticks": sum(e["ticks"] for e in result.episodes),
            "statuses": ", ".join(f"{count} {status}" for status, count
                                  in statuses.most_common())}


def sweep_rate(task: str, workers: int, settings: Settings) -> float:
    """Ticks per second of ``run_sweep`` over ``sweep_runs`` seeds (pool
    start and diagram builds included)."""
    scenarios = [load_scenario(task=task, overrides=[
        f"seed={seed}", "episodes=1",
        f"task.time_limit={settings.sweep_time_limit}",
        "visualization.record=false"])
        for seed in range(settings.sweep_runs)]
    started = time.perf_counter()
    results = run_sweep(scenarios, workers=workers)
    wall = time.perf_counter() - started
    return sum(e["ticks"] for r in results for e in r.episodes) / wall


# ----------------------------------------------------------------------------
# Report.


def machine() -> List[str]:
    """Lines naming the machine and the software."""
    cpu = platform.processor() or "unknown CPU"
    with contextlib.suppress(OSError, subprocess.SubprocessError):
        for line in subprocess.run(["lscpu"], capture_output=True,
                                   text=True, check=True).stdout.splitlines():
            if line.startswith("Model name:"):
                cpu = line.split(":", 1)[1].strip()
    load = os.getloadavg()
    return [f"- CPU: {cpu}, {os.cpu_count()} logical CPUs "
            f"(load average at the end {load[0]:.2f}, {load[1]:.2f}, "
            f"{load[2]:.2f})",
            f"- Python {platform.python_version()}, drake "
            f"{version('drake')}, numpy {np.__version__}, roledrake "
            f"{version('roledrake')}"]


def _cell(value: Optional[float]) -> str:
    return "–" if value is None else f"{value:.1f}"


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true",
                        help="tiny runs (seconds): a smoke test only")
    parser.add_argument("--update", type=Path, metavar="FILE",
                        help="also write the output into FILE between "
                        f"the lines {BEGIN!r} and {END!r}")
    parser.add_argument("--repeat", type=int, default=3,
                        help="repeats of each per-tick figure (best)")
    parser.add_argument("--csv", type=Path, metavar="FILE",
                        help="also write every figure to FILE, one row "
                        "each: figure, task, value, unit")
    args = parser.parse_args(argv)
    if args.quick:
        settings = Settings(time_limit=0.1, learning_episodes=2,
                            learning_time_limit=0.05, sweep_runs=2,
                            sweep_time_limit=0.05, soak_episodes=5,
                            soak_time_limit=0.02, repeat=1)
    else:
        settings = Settings(time_limit=None, learning_episodes=None,
                            learning_time_limit=None, sweep_runs=4,
                            sweep_time_limit=2.0, soak_episodes=1000,
                            soak_time_limit=0.2, repeat=args.repeat)
    lines, figures = [], []
    # Steps: two tick-cost tables, the learning run, two sweeps, the soak,
    # two breakdowns, two overhead tables, two bounds tables, the single
    # systems, and the sampling profile when perf is there.
    profiling = tick_profile.available()
    bar = Progress(13 + profiling, "benchmark", unit="step")

    def out(line: str) -> None:
        bar.write(line, sys.stdout)
        lines.append(line)

    def figure(name: str, task: str, value: float, unit: str) -> None:
        figures.append({"figure": name, "task": task, "value": value,
                        "unit": unit})

    out("## Per 1 kHz tick (best of %d, µs)\n" % settings.repeat)
    out("| model | (a) bare station | (b) full diagram | (c) full + "
        "Meshcat recording | (b)/(a) | real-time factor of (b) | "
        "(b) with the plain reference systems | ticks per run |")
    out("|---|---|---|---|---|---|---|---|")
    episodes, tick_costs_of, checks = {}, {}, {}
    for task in ("arm", "one_dof"):
        scenario = scenario_for(task, settings.time_limit)
        motion = record_desired_motion(scenario)
        episodes[task] = scenario, motion
        costs = tick_costs(scenario, motion, settings.repeat)
        ticks = round(replay_duration(motion, scenario) / scenario.time_step)
        tick_costs_of[task] = costs
        for part in ("bare", "full", "recorded", "plain"):
            figure(f"tick cost, {part}", task, costs[part], "us")
        figure("ticks per run", task, ticks, "ticks")
        bar.update()
        out(f"| {task} | {costs['bare']:.0f} | {costs['full']:.0f} | "
            f"{costs['recorded']:.0f} | "
            f"{costs['full'] / costs['bare']:.2f} | "
            f"{1000.0 / costs['full']:.2f} | {costs['plain']:.0f} | "
            f"{ticks} |")
    out("\n## Learning run and sweep\n")
    run = learning_run("arm", settings)
    figure("learning run wall time", "arm", run["wall"], "s")
    figure("learning run CPU time", "arm", run["cpu"], "s")
    bar.update()
    out("| figure | value |")
    out("|---|---|")
    out(f"| arm learning run, {run['episodes']} episodes "
        f"({run['ticks']} ticks), wall time incl. build | "
        f"{run['wall']:.1f} s ({run['wall'] / run['ticks'] * 1e6:.0f} "
        f"µs/tick; CPU time of this process {run['cpu']:.1f} s; episodes:"
        f" {run['statuses']}) |")
    for workers in (1, 2):
        rate = sweep_rate("arm", workers, settings)
        figure(f"sweep rate, {workers} workers", "arm", rate, "ticks/s")
        bar.update()
        out(f"| arm sweep, {settings.sweep_runs} runs of "
            f"{settings.sweep_time_limit} s, {workers} worker process"
            f"{'es' if workers > 1 else ''} | {rate:.0f} ticks/s |")
    memory = soak(scenario_for("arm", settings.soak_time_limit),
                  settings.soak_episodes)
    figure("soak RSS growth", "arm", memory.rss_growth_mb, "MB")
    figure("soak failures", "arm", memory.failures, "episodes")
    bar.update()
    out(f"| arm memory, {memory.episodes} consecutive episodes of "
        f"{settings.soak_time_limit} s in one process | RSS "
        f"{memory.rss_start_mb:.1f} MB after episode 1, "
        f"{memory.rss_end_mb:.1f} MB after episode {memory.episodes}: "
        f"growth {memory.rss_growth_mb:+.1f} MB; {memory.failures} "
        f"failures; {memory.wall_time:.0f} s |")
    for task, (scenario, motion) in episodes.items():
        out(f"\n## Breakdown, {task}: exclusive time per tick (µs, "
            f"fastest of {settings.repeat} timed runs)\n")
        out("| part | (a) bare station | (b) full diagram |")
        out("|---|---|---|")
        for name, bare, full in breakdown(scenario, motion,
                                          settings.repeat):
            out(f"| {name} | {_cell(bare)} | {_cell(full)} |")
            for part, value in (("bare", bare), ("full", full)):
                if value is not None:
                    figure(f"breakdown {part}: {name}", task, value, "us")
        bar.update()
    for task, (scenario, motion) in episodes.items():
        ticks = overhead_ticks(scenario, motion)
        out(f"\n## Framework overhead, {task}: marginal cost in (b) (CPU "
            f"µs per tick, first {ticks} ticks of episode 0, best of "
            f"{settings.repeat})\n")
        out("| part | µs per instance | instances in (b) | µs per tick "
            "in (b) |")
        out("|---|---|---|---|")
        for name, each, count, total in overhead(scenario, ticks,
                                                 settings.repeat):
            out(f"| {name} | {_cell(each)} | "
                f"{'–' if count is None else count} | {_cell(total)} |")
            figure(f"overhead: {name}", task, total, "us")
            if name == CHECKS_ROW:
                checks[task] = total
        bar.update()
    for task, (scenario, motion) in episodes.items():
        ticks = overhead_ticks(scenario, motion)
        out(f"\n## What the (b)/(a) target leaves, {task} (CPU µs per "
            f"tick, first {ticks} ticks of episode 0, best of "
            f"{settings.repeat})\n")
        out("| figure | µs per tick |")
        out("|---|---|")
        for name, value in bounds(task, scenario, ticks, settings.repeat,
                                  tick_costs_of[task], checks[task]):
            out(f"| {name} | {value:.1f} |")
            figure(f"bound: {name}", task, value, "us")
        bar.update()
    station_only = tick_costs_of["arm"]["bare"] * run["ticks"] * 1e-6
    figure("learning run at the bare station's cost", "arm", station_only,
           "s")
    out(f"\nThe arm learning run above at the bare station's own cost, "
        f"(a) x {run['ticks']} ticks: {station_only:.1f} s, against the "
        f"{LEARNING_RUN_TARGET:g} s target for the whole run.")
    seconds = PROFILE_SECONDS if settings.time_limit is None else min(
        PROFILE_SECONDS, settings.time_limit)
    if profiling:
        out(f"\n## Where a tick's CPU time goes, arm (benchmarks/tick_profile.py:"
            f" perf samples inside AdvanceTo, first {seconds:g} s of "
            f"episode 0; CPU µs per tick)\n")
        for line in tick_profile.table("arm", seconds):
            out(line)
        bar.update()
    else:
        out("\n(No sampling profile: Linux perf is not available.)")
    out("\n## Single systems outside a diagram (benchmarks/micro.py)\n")
    for line in micro.table():
        out(line)
    bar.update()
    bar.close()
    out("\n## Machine\n")
    for line in machine():
        out(line)
    if args.update is not None:
        replace_between_markers(args.update, "\n".join(lines))
    if args.csv is not None:
        write_csv(args.csv, figures)


def replace_between_markers(path: Path, text: str) -> None:
    """Puts ``text`` between the BEGIN and END lines of ``path``."""
    document = path.read_text()
    head, found, rest = document.partition(BEGIN)
    _, found_end, tail = rest.partition(END)
    if not (found and found_end):
        raise ValueError(f"{path}: needs the lines {BEGIN} and {END}")
    atomic_write_text(path, f"{head}{BEGIN}\n{text}\n{END}{tail}")


if __name__ == "__main__":
    main()
