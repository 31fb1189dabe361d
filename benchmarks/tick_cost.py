"""CPU microseconds per 1 kHz tick of (a) the bare station and (b) the full
diagram over the first seconds of episode 0, for comparing two trees.

``python benchmarks/tick_cost.py --task one_dof`` prints one line:
(a), (b) and (b)/(a), each the least CPU time per tick of ``--repeat``
runs taken in turn in this process ((a) replays episode 0's admittance
command, as in ``benchmarks/run.py``). CPU time of this process, not wall
time, so that other jobs on the machine disturb it less; compare two trees
by running it alternately in each (``PYTHONPATH=<other tree>`` picks the
other tree's roledrake), a few times, and comparing the least figures.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import roledrake
from roledrake.runner import EpisodeRunner

sys.path.insert(0, str(Path(__file__).resolve().parent))
from overhead import cpu_tick_us  # noqa: E402
from replay import record_desired_motion, scenario_for  # noqa: E402
from station import time_station  # noqa: E402


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", choices=["arm", "one_dof"], default="arm")
    parser.add_argument("--seconds", type=float, default=2.0,
                        help="simulated time of each run (s)")
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args(argv)
    scenario = scenario_for(args.task, time_limit=args.seconds)
    motion = record_desired_motion(scenario)
    runner = EpisodeRunner(scenario)
    bare, full = [], []
    for _ in range(args.repeat):
        bare.append(time_station(scenario.task, scenario.time_step,
                                 duration=args.seconds, motion=motion,
                                 clock=time.process_time))
        full.append(cpu_tick_us(runner, args.seconds))
    a, b = min(bare), min(full)
    print(f"{args.task}: (a) {a:.1f} (b) {b:.1f} CPU us/tick, (b)/(a) "
          f"{b / a:.2f} (roledrake from "
          f"{Path(roledrake.__file__).resolve().parent})")


if __name__ == "__main__":
    main()
