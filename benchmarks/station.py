"""Cost per 1 kHz tick of a station alone (no roledrake systems).

``python benchmarks/station.py`` prints microseconds per tick of the arm
with ``ik="differential"``, with ``ik="analytic"`` and of the 1-DOF
station, each driven by a minimum-jerk motion (see ``docs/reference/arm.md``).
"""

from __future__ import annotations

import time
from typing import Callable, Optional, Union

from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, TrajectorySource
from pydrake.trajectories import Trajectory

from roledrake.config import ArmTaskConfig, OneDofTaskConfig
from roledrake.station import add_station, minimum_jerk_motion


def station_simulator(task: Union[ArmTaskConfig, OneDofTaskConfig],
                      time_step: float = 0.001, duration: float = 2.0,
                      evaluate_panel_state: bool = True,
                      motion: Optional[Trajectory] = None,
                      **options) -> Simulator:
    """The station alone, driven from a C++ TrajectorySource, initialised.

    Builds the station (``options`` go to ``add_station``), drives it with
    ``motion`` (a trajectory of ``[p_d, v_d]``) or, by default, a
    minimum-jerk motion from ``task.start`` to ``task.entrance`` over
    ``duration`` s; evaluates ``panel_state_output`` every tick (a C++
    VectorLogSink) if ``evaluate_panel_state``; returns the Simulator
    after ``Initialize``.
    """
    builder = DiagramBuilder()
    station = add_station(builder, task, time_step, **options)
    if motion is None:
        source = TrajectorySource(
            minimum_jerk_motion([task.start, task.entrance], [duration]),
            output_derivative_order=1, zero_derivatives_beyond_limits=True)
    else:
        source = TrajectorySource(motion)
    builder.AddNamedSystem("desired_motion_source", source)
    builder.Connect(source.get_output_port(), station.desired_motion_input)
    if evaluate_panel_state:
        LogVectorOutput(station.panel_state_output, builder,
                        publish_period=time_step).set_name("panel_state_log")
    diagram = builder.Build()
    simulator = Simulator(diagram)
    station.set_initial_conditions(simulator.get_mutable_context())
    simulator.Initialize()
    return simulator


def time_station(task: Union[ArmTaskConfig, OneDofTaskConfig],
                 time_step: float = 0.001, duration: float = 2.0,
                 evaluate_panel_state: bool = True,
                 motion: Optional[Trajectory] = None,
                 clock: Callable[[], float] = time.perf_counter,
                 **options) -> float:
    """Microseconds per control tick of the station alone
    (:func:`station_simulator`; ``Simulator.AdvanceTo(duration)`` timed by
    ``clock``: wall time by default, ``time.process_time`` for CPU)."""
    simulator = station_simulator(task, time_step, duration,
                                  evaluate_panel_state, motion, **options)
    start = clock()
    simulator.AdvanceTo(duration)
    return (clock() - start) / round(duration / time_step) * 1e6


def main() -> None:
    print(f"arm (differential IK): {time_station(ArmTaskConfig()):.1f} "
          f"us/tick")
    print(f"arm (analytic IK):     "
          f"{time_station(ArmTaskConfig(), ik='analytic'):.1f} us/tick")
    print(f"1-DOF:                 {time_station(OneDofTaskConfig()):.1f} "
          f"us/tick")


if __name__ == "__main__":
    main()
