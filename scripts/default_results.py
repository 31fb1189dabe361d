"""Prints every figure in docs/guide/usage.md, from scratch.

Runs the default 30-installation learning run on the arm and on the 1-DOF
model, five installations with the role fixed at 0.4 on each, and the
first-episode sensitivity to the hand's mass and the arm's IK chain. The
runs are independent, so they go to worker processes (each builds its own
diagram from its scenario). About 4 minutes on 2 cores.

Run: python scripts/default_results.py [--workers 2]
"""

import argparse
import time
from typing import Dict, List, Tuple

from roledrake.config import load_scenario
from roledrake.output.results import learning_summary
from roledrake.runner import EpisodeRunner
from roledrake.sweep import worker_pool

FIXED = ["allocator.kind=fixed", "learning.fixed_role=0.4"]
NO_RECORD = ["visualization.record=false"]

# name -> (task, overrides)
RUNS: Dict[str, Tuple[str, List[str]]] = {
    "arm learning": ("arm", []),
    "1-DOF learning": ("one_dof", []),
    "arm fixed 0.4": ("arm", ["episodes=5", *FIXED]),
    "1-DOF fixed 0.4": ("one_dof", ["episodes=5", *FIXED]),
    "arm, learning, differential IK": ("arm", ["episodes=1"]),
    "arm, learning, analytic IK": ("arm", ["episodes=1", "task.ik=analytic"]),
    "arm, learning, hand mass 0.001 kg": (
        "arm", ["episodes=1", "operator.hand_mass=0.001"]),
    "arm, learning, analytic IK, hand mass 0.001 kg": (
        "arm", ["episodes=1", "task.ik=analytic",
                "operator.hand_mass=0.001"]),
    "arm, fixed 0.4, differential IK": ("arm", ["episodes=1", *FIXED]),
    "arm, fixed 0.4, analytic IK": (
        "arm", ["episodes=1", *FIXED, "task.ik=analytic"]),
}


def run(name: str) -> Tuple[str, Dict[str, object], float]:
    """One scenario in this process; returns its summary and wall time."""
    task, overrides = RUNS[name]
    scenario = load_scenario(task=task, overrides=[*overrides, *NO_RECORD])
    started = time.perf_counter()
    results = EpisodeRunner(scenario).run()
    return name, learning_summary(results), time.perf_counter() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    started = time.perf_counter()
    with worker_pool(args.workers) as pool:
        summaries = {name: (summary, wall) for name, summary, wall in
                     pool.map(run, RUNS)}

    print("| run | episodes | OES first | OES last | change | "
          "THF first (N s) | THF last (N s) | TJerk first (m/s^2) | "
          "TJerk last (m/s^2) | time first (s) | "
          "time last (s) | alpha first | alpha last | reached | "
          "violations | max tracking error (mm) | wall (s) |")
    print("|" + " --- |" * 17)
    for name, (s, wall) in summaries.items():
        print(f"| {name} | {s['episodes']} (window {s['window']}) | "
              f"{s['oes_first_mean']:.1f} | {s['oes_last_mean']:.1f} | "
              f"{s['oes_change_percent']:+.1f} % | "
              f"{s['thf_N_s_first_mean']:.1f} | "
              f"{s['thf_N_s_last_mean']:.1f} | "
              f"{s['tjerk_m_s2_first_mean']:.1f} | "
              f"{s['tjerk_m_s2_last_mean']:.1f} | "
              f"{s['completion_time_s_first_mean']:.2f} | "
              f"{s['completion_time_s_last_mean']:.2f} | "
              f"{s['mean_alpha_first_mean']:.2f} | "
              f"{s['mean_alpha_last_mean']:.2f} | "
              f"{s['reached']}/{s['episodes']} | {s['violations_total']} | "
              f"{1000 * s['max_tracking_error_m']:.2f} | {wall:.1f} |")
    print(f"\ntotal wall time {time.perf_counter() - started:.1f} s "
          f"with {args.workers} workers")


if __name__ == "__main__":
    main()
