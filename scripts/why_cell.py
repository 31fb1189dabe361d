"""The reproduction's "Why" tables for one operator and seed per task,
without the rest of the study: its learning run (30 installations), the
learning trace, the greedy evaluation, the six fixed roles and the switch
replays (roledrake.experiments.why; docs/report.md, "Why").

Run: python scripts/why_cell.py [--tasks one_dof arm] [--seed 0]
                                [--variant nominal] [--workers 2]
"""

import argparse
import dataclasses
import sys
import time

from roledrake.experiments import PRESETS, run_study
from roledrake.experiments.report import why_markdown
from roledrake.sweep import worker_pool


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", nargs="+", default=["one_dof"])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--variant", default="nominal")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    preset = dataclasses.replace(
        PRESETS["default"], name="why cell",
        seeds={task: (args.seed,) for task in args.tasks},
        variants={task: (args.variant,) for task in args.tasks},
        fuzzy_seeds={}, w1_values=(), w1_seeds=(), oracle={})
    started = time.perf_counter()
    with worker_pool(args.workers) as pool:
        study = run_study(preset, pool)
    print(why_markdown(study))
    print(f"{study.runs} runs, {time.perf_counter() - started:.0f} s with "
          f"{args.workers} workers")
    return 0


if __name__ == "__main__":
    sys.exit(main())
