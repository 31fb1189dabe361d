"""Long runs: many consecutive episodes in one process, with memory use.

``python benchmarks/soak.py [--episodes 1000] [--task one_dof]
[--time-limit 0.5] [--set FIELD=VALUE ...]`` runs the episodes on one
:class:`~roledrake.runner.EpisodeRunner` (one diagram, the Q-table carried
over), keeping only each episode's figures, and prints failures, the
resident set size (RSS) before and after, and the wall time; exit status 1
when an episode failed. By default on the paper's 1-DOF model with the
episode cut at 0.5 s, so that what is soaked is the per-episode cycle
(context reset, logs, Q-table carried over) and 500,000 ticks of the loop,
not whole installations. ``benchmarks/run.py`` prints the memory growth
over 1,000 episodes with :func:`soak`.
"""

from __future__ import annotations

import argparse
import dataclasses
import resource
import sys
import time
from collections import Counter
from typing import Callable, Dict, Optional

from roledrake.config import Scenario, load_scenario
from roledrake.output.results import EpisodeResult
from roledrake.runner import STATUS_REACHED, STATUS_TIME_LIMIT, EpisodeRunner


@dataclasses.dataclass
class SoakResult:
    """Figures of a soak run.

    ``rss_start_mb`` is measured after the first episode (the diagram
    built and every code path warmed up), ``rss_end_mb`` after the last;
    ``failures`` counts episodes that ended other than "reached" or
    "time limit" (their statuses are in ``statuses``).
    """

    episodes: int
    failures: int
    rss_start_mb: float
    rss_end_mb: float
    rss_growth_mb: float
    wall_time: float  # s
    statuses: Dict[str, int]


def rss_mb() -> float:
    """This process's resident set size now (MB), from /proc/self/status;
    where there is none, the peak RSS from ``getrusage``."""
    try:
        with open("/proc/self/status") as status:
            for line in status:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def soak(scenario: Scenario, episodes: int,
         progress: Optional[Callable[[EpisodeResult], None]] = None
         ) -> SoakResult:
    """Runs ``episodes`` consecutive episodes of ``scenario`` in this process.

    Args:
        scenario: a validated scenario (its ``episodes`` is not used).
        episodes: how many to run (>= 1).
        progress: called with each episode's result (its time series is
            dropped afterwards).
    """
    if episodes < 1:
        raise ValueError(f"episodes: must be >= 1 (got {episodes})")
    started = time.perf_counter()
    runner = EpisodeRunner(scenario)
    statuses: Counter = Counter()
    rss_start = 0.0
    for episode in range(episodes):
        result = runner.run_episode(episode)
        statuses[result.status] += 1
        if progress is not None:
            progress(result)
        if episode == 0:
            rss_start = rss_mb()
    rss_end = rss_mb()
    failures = episodes - statuses[STATUS_REACHED] - statuses[
        STATUS_TIME_LIMIT]
    return SoakResult(episodes=episodes, failures=failures,
                      rss_start_mb=rss_start, rss_end_mb=rss_end,
                      rss_growth_mb=rss_end - rss_start,
                      wall_time=time.perf_counter() - started,
                      statuses=dict(statuses))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=1000)
    parser.add_argument("--task", default="one_dof")
    parser.add_argument("--time-limit", type=float, default=0.5)
    parser.add_argument("--set", action="append", default=[],
                        metavar="FIELD=VALUE", help="a scenario override")
    args = parser.parse_args()
    scenario = load_scenario(task=args.task, overrides=[
        f"task.time_limit={args.time_limit}", "visualization.record=false",
        *args.set])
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
