"""Runs 1,000 consecutive episodes in one process and prints failures,
memory (RSS) and wall time.

By default on the paper's 1-DOF model with the episode cut at 0.5 s, so
each episode is the first 500 ticks of an installation: what is soaked is
the per-episode cycle (context reset, logs, Q-table carried over) and
500,000 ticks of the loop, not whole installations. Usage::

    python scripts/soak.py [--episodes 1000] [--task one_dof]
                           [--time-limit 0.5]
"""

import argparse
import sys

from roledrake.config import load_scenario
from roledrake.soak import rss_mb, soak


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=1000)
    parser.add_argument("--task", default="one_dof")
    parser.add_argument("--time-limit", type=float, default=0.5)
    args = parser.parse_args()
    scenario = load_scenario(task=args.task, overrides=[
        f"task.time_limit={args.time_limit}", "visualization.record=false"])
    before = rss_mb()
    every = max(1, args.episodes // 10)

    def progress(result):
        if (result.episode + 1) % every == 0:
            print(f"  episode {result.episode + 1}: RSS {rss_mb():.1f} MB",
                  file=sys.stderr, flush=True)

    result = soak(scenario, args.episodes, progress)
    print(f"soak: {result.episodes} episodes of {args.task} "
          f"(time limit {args.time_limit} s) in one process; "
          f"{result.failures} failures; statuses {result.statuses}")
    print(f"  RSS {before:.1f} MB before the build, {result.rss_start_mb:.1f}"
          f" MB after episode 1, {result.rss_end_mb:.1f} MB after episode "
          f"{result.episodes}: growth {result.rss_growth_mb:+.1f} MB "
          f"({1024 * result.rss_growth_mb / max(result.episodes - 1, 1):+.1f}"
          f" kB per episode)")
    print(f"  wall time {result.wall_time:.1f} s "
          f"({result.wall_time / result.episodes * 1000:.0f} ms per episode)")
    return 1 if result.failures else 0


if __name__ == "__main__":
    sys.exit(main())
