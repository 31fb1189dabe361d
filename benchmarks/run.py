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
* what the (b)/(a) target leaves for roledrake's 1 kHz systems once the
  learner and the runner's checks are paid (each measured as (b) less (b)
  with it switched off), and the arm learning run at the bare station's
  own cost against its target;
* the learning period's Python per learning step of every built-in
  allocator on both tasks (``benchmarks/micro.py --learning``);
* every target beside its measured figure, with pass or FAIL
  (``benchmarks/targets.py``).

One module per part: ``per_tick.py``, ``learning_runs.py``,
``breakdown.py``, ``overhead.py``, ``targets.py``, ``micro.py``,
``tick_profile.py``; ``markdown.py`` writes the report.

``--quick`` shortens every run so that the whole benchmark takes seconds
(its figures are then only a smoke test).
"""

from __future__ import annotations


from __future__ import annotations

import argparse
import sys
from pathlib import Path

from roledrake.output.io import write_csv
from roledrake.output.progress import Progress

sys.path.insert(0, str(Path(__file__).resolve().parent))
import micro  # noqa: E402
import tick_profile  # noqa: E402
from breakdown import breakdown  # noqa: E402
from learning_runs import Settings, learning_run, sweep_rate  # noqa: E402
from markdown import (BEGIN, END, cell, machine,  # noqa: E402
                      replace_between_markers)
from overhead import CHECKS_ROW, overhead, overhead_ticks  # noqa: E402
from per_tick import tick_costs  # noqa: E402
from replay import (record_desired_motion,  # noqa: E402
                    replay_duration, scenario_for)
from soak import soak  # noqa: E402
from targets import LEARNING_RUN_TARGET, bounds, target_rows  # noqa: E402

# Simulated seconds of each run of the sampling profile.
PROFILE_SECONDS = 3.0
# Simulated seconds of episode 0 per allocator for the learning period's
# Python in a --quick run.
QUICK_LEARNING_SECONDS = 0.1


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
    # systems, the learning period, and the sampling profile when perf is
    # there.
    profiling = tick_profile.available()
    bar = Progress(14 + profiling, "benchmark", unit="step")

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
            out(f"| {name} | {cell(bare)} | {cell(full)} |")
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
            out(f"| {name} | {cell(each)} | "
                f"{'–' if count is None else count} | {cell(total)} |")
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
    seconds = (micro.LEARNING_SECONDS if settings.time_limit is None
               else QUICK_LEARNING_SECONDS)
    out(f"\n## The learning period's Python per learning step "
        f"(benchmarks/micro.py --learning: µs, mean over every "
        f"{micro.LEARNING_STRIDE}th learning instant of the first "
        f"{seconds:g} s of episode 0, each the fastest of "
        f"{micro.LEARNING_REPEATS})\n")
    steps = micro.learning_step_rows(seconds)
    for line in micro.learning_table_lines(steps):
        out(line)
    for label, task, us in steps:
        figure(f"learning-period Python: {label}", task, us, "us")
    bar.update()
    out("\n## Targets\n")
    out("| target | measured | verdict |")
    out("|---|---|---|")
    ratios = {task: costs["full"] / costs["bare"]
              for task, costs in tick_costs_of.items()}
    for target, measured, verdict in target_rows(
            ratios, steps, run, memory.rss_growth_mb, memory.episodes):
        out(f"| {target} | {measured} | {verdict} |")
    bar.close()
    out("\n## Machine\n")
    for line in machine():
        out(line)
    if args.update is not None:
        replace_between_markers(args.update, "\n".join(lines))
    if args.csv is not None:
        write_csv(args.csv, figures)



if __name__ == "__main__":
    main()
