"""The full run's admittance command, recorded tick by tick for replay on
the bare station (measurement (a) of ``benchmarks/run.py`` and
``benchmarks/tick_profile.py``), and the default scenario they both time."""

from __future__ import annotations

from typing import Optional

import numpy as np
from pydrake.systems.framework import EventStatus
from pydrake.trajectories import PiecewisePolynomial

from roledrake.config import Scenario, load_scenario
from roledrake.runner import EpisodeRunner


def scenario_for(task: str, time_limit: Optional[float] = None,
                 episodes: Optional[int] = None) -> Scenario:
    """The default scenario of ``task``, without recording."""
    overrides = ["visualization.record=false"]
    if time_limit is not None:
        overrides.append(f"task.time_limit={time_limit}")
    if episodes is not None:
        overrides.append(f"episodes={episodes}")
    return load_scenario(task=task, overrides=overrides)


def record_desired_motion(scenario: Scenario) -> PiecewisePolynomial:
    """Episode 0's admittance command, one sample per tick, as a
    zero-order hold that gives the station at tick k the command it read
    at tick k in the full diagram."""
    runner = EpisodeRunner(scenario)
    system = runner.system
    root = runner.simulator.get_mutable_context()
    admittance_context = system.admittance.GetMyContextFromRoot(root)
    metrics_context = system.metrics.GetMyContextFromRoot(root)
    port = system.admittance.GetOutputPort("desired_motion")
    times, samples = [], []

    def monitor(context):  # after Initialize and after every tick
        times.append(context.get_time())
        samples.append(port.Eval(admittance_context).copy())
        if system.metrics.reached(metrics_context):
            return EventStatus.ReachedTermination(system.diagram, "reached")
        return EventStatus.DidNothing()

    runner.start_episode(0)
    monitor(root)
    runner.simulator.set_monitor(monitor)
    runner.simulator.AdvanceTo(scenario.task.time_limit)
    runner.simulator.clear_monitor()
    h = scenario.time_step
    # The monitor at t_k sees the command the station reads at t_k (the
    # admittance state of the update at t_(k-1)); each sample holds from
    # half a tick before its time, away from the break points.
    breaks = np.array(times) - 0.5 * h
    breaks[0] = 0.0
    return PiecewisePolynomial.ZeroOrderHold(
        np.append(breaks, breaks[-1] + h), np.array(samples + samples[-1:]).T)


def replay_duration(motion: PiecewisePolynomial, scenario: Scenario) -> float:
    """Simulated time (s) of the recorded episode: its last sample's time
    (the hold's last piece runs from half a tick before it to half a tick
    after)."""
    return motion.end_time() - 0.5 * scenario.time_step
