"""Per-system breakdown of a tick: the exclusive time of every roledrake
Python callback (and of the runner's checks), the rest being Drake's C++
(see ``benchmarks/run.py``)."""

from __future__ import annotations

import functools
import time
from typing import Dict, List

from pydrake.trajectories import PiecewisePolynomial

from roledrake.config import Scenario
from roledrake.runner import EpisodeRunner

from replay import replay_duration
from station import time_station
from timers import CallbackTimers

DRAKE_CPP = "Drake C++ (plant, diff IK, primitives, framework)"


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

