"""What sharing the schedules' beginnings saves the exhaustive oracle.

``python benchmarks/branching.py`` runs every phase schedule of the
paper's six actions (216) on one seed of the default 1-DOF scenario twice,
in turn on one process pool: each as a run of its own (``run_sweep``),
then grouped by their transport role through
:func:`roledrake.experiments.branching.run_schedules`, which runs each
shared beginning once. It prints, for both, the simulated time, the
compute (the runs' wall times summed over the workers) and the wall time,
and how many of the 216 OES are identical (all of them, or the sharing is
wrong). ``--task arm`` takes about 3x longer.
"""

from __future__ import annotations

import argparse
import itertools
import time

from roledrake.config import PAPER_ACTIONS, dump_scenario, load_scenario
from roledrake.experiments.branching import run_schedules, schedule_allocator
from roledrake.sweep import run_sweep, worker_pool


def _scenario(task: str, seed: int, schedule):
    return load_scenario(task=task, overrides=[
        f"seed={seed}", "episodes=1", "visualization.record=false",
        *schedule_allocator(schedule)])


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", choices=["arm", "one_dof"],
                        default="one_dof")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    schedules = list(itertools.product(PAPER_ACTIONS, repeat=3))
    with worker_pool(args.workers) as pool:
        started = time.perf_counter()
        own = run_sweep([_scenario(args.task, args.seed, schedule)
                         for schedule in schedules], executor=pool)
        own_wall = time.perf_counter() - started
        started = time.perf_counter()
        futures = [pool.submit(run_schedules, dump_scenario(_scenario(
            args.task, args.seed, (role,) * 3)),
            [s for s in schedules if s[0] == role]) for role in PAPER_ACTIONS]
        shared = [future.result() for future in futures]
        shared_wall = time.perf_counter() - started
    oes = {schedule: runs.episodes[schedule][0]["oes"] for runs in shared
           for schedule in runs.episodes}
    identical = sum(oes[schedule] == result.episodes[0]["oes"]
                    for schedule, result in zip(schedules, own))
    own_simulated = sum(result.episodes[0]["ticks"] for result in own) * (
        load_scenario(task=args.task).time_step)
    own_compute = sum(result.wall_time for result in own)
    shared_compute = sum(runs.wall_time for runs in shared)
    shared_simulated = sum(runs.simulated for runs in shared)
    print(f"{args.task}, seed {args.seed}, {len(schedules)} schedules, "
          f"{args.workers} workers")
    print("| | simulated (s) | compute (s) | wall (s) |")
    print("|---|---|---|---|")
    print(f"| a run each | {own_simulated:.0f} | {own_compute:.0f} | "
          f"{own_wall:.0f} |")
    print(f"| shared beginnings | {shared_simulated:.0f} | "
          f"{shared_compute:.0f} | {shared_wall:.0f} |")
    print(f"| shared / each | {shared_simulated / own_simulated:.2f} | "
          f"{shared_compute / own_compute:.2f} | "
          f"{shared_wall / own_wall:.2f} |")
    print(f"identical OES: {identical} of {len(schedules)}")


if __name__ == "__main__":
    main()
