"""Command line: ``roledrake run``, ``config``, ``evaluate``, ``show``,
``reproduce``, ``bench``, ``oracle`` and ``live``."""

from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path
from typing import List, Optional

from roledrake.app.checkpoint import (claim_checkpoint, path_collision,
                                      resolve_run)
from roledrake.config import TASKS, dump_scenario, load_scenario
from roledrake.guard import EXIT_FAILURE, guarded
from roledrake.output.io import check_writable

DESCRIPTION = """\
roledrake: Q-learning role allocation for physical human-robot cooperation
(Liu et al. 2023), simulated with Drake.

  roledrake run                   30 installations on the arm, results in
                                  ./roledrake-results
  roledrake run --task one_dof    the paper's 1-DOF model instead
  roledrake config > my.yaml      the full default configuration, to edit
  roledrake run --config my.yaml --set metrics.w1=0.8 --set metrics.w2=0.2
  roledrake run --checkpoint run.ckpt           save after every episode
  roledrake run --checkpoint run.ckpt --resume  continue a stopped run
  roledrake show roledrake-results              the summary of a run
  roledrake evaluate roledrake-results --seeds 10 11 12
                                  its learned policy, frozen, on new seeds
  roledrake reproduce --preset tiny             the paper's claims rerun
  roledrake reproduce --preset tiny --resume    continue after Ctrl-C
  roledrake bench --preset tiny                 allocators on one bench
  roledrake oracle                the room to win on the 1-DOF model
  roledrake live --task one_dof   drive the panel yourself in the browser

Every error prints one line naming the problem and exits with status 2.
"""


# --resume of the commands that keep their completed runs on Ctrl-C.
RESUME = ("continue an interrupted run of this command: the runs kept in "
          "its partial folder are read back, the others run (the same "
          "options are needed, --workers aside)")


class UsageError(ValueError):
    """A command line the user can correct; printed as one line."""


class _Parser(argparse.ArgumentParser):
    """argparse that reports a bad command line as one line, exit 2."""

    def error(self, message):
        raise UsageError(f"{message} (see {self.prog} --help)")


def _path(text: str) -> Path:
    """A path argument; an empty one would mean the working folder."""
    if not text.strip():
        raise argparse.ArgumentTypeError("must not be empty")
    return Path(text)


def _integer(text: str) -> int:
    """An integer argument in decimal, as the YAML fields take them
    (Python's int() would also take 1_000)."""
    if not re.fullmatch(r"\s*[-+]?[0-9]+\s*", text):
        raise argparse.ArgumentTypeError(
            f"must be a decimal integer (got {text[:40]!r})")
    return int(text)


def _add_scenario_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", type=_path, metavar="FILE",
                        help="YAML scenario; omitted keys keep defaults")
    parser.add_argument("--task", choices=sorted(TASKS),
                        help="start from this task's defaults (default: arm)")
    parser.add_argument("--set", dest="overrides", action="append",
                        default=[], metavar="FIELD=VALUE",
                        help="override one field, value in YAML "
                             "(repeatable), e.g. learning.discount=0.8")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="roledrake", description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=_version())
    commands = parser.add_subparsers(dest="command", required=True,
                                     parser_class=_Parser)

    run = commands.add_parser(
        "run", help="run an experiment and write its results",
        description="Runs the scenario's installations on one diagram and "
                    "writes episodes.csv, last_episode.csv, summary.json, "
                    "scenario.yaml, policy.npz, series.csv.gz, "
                    "learning_curve.png, last_episode.png and "
                    "recording.html to the output folder as one set "
                    "(replaced whole, or not at all), with manifest.json "
                    "listing them; of an earlier run's files there it "
                    "removes only those its manifest lists and this run "
                    "does not write. Ctrl-C keeps the completed "
                    "episodes' results, marked partial (exit status 2).")
    _add_scenario_arguments(run)
    run.add_argument("--episodes", type=_integer,
                     help="number of installations (overrides episodes)")
    run.add_argument("--seed", type=_integer,
                     help="random seed (overrides seed)")
    run.add_argument("--out", type=_path, default=Path("roledrake-results"),
                     help="output folder (default: %(default)s)")
    run.add_argument("--no-record", action="store_true",
                     help="skip Meshcat and the HTML recording")
    run.add_argument("--quiet", action="store_true",
                     help="no per-episode progress lines")
    run.add_argument("--verbose", action="store_true",
                     help="also Drake's informational lines (Meshcat URL)")
    run.add_argument("--reference-episodes", type=int, default=0,
                     metavar="N",
                     help="also run each action as a fixed role for N "
                          "installations and draw the best on the "
                          "learning curve (default: 0, none)")
    run.add_argument("--series", action=argparse.BooleanOptionalAction,
                     help="write every episode's time series to "
                          "series.csv.gz (default: when it holds at most "
                          "2 million values)")
    run.add_argument("--checkpoint", type=_path, metavar="PATH",
                     help="save the Q-table and run state here after "
                          "every episode (refused if PATH exists, unless "
                          "--resume)")
    run.add_argument("--resume", action="store_true",
                     help="continue the run saved in --checkpoint: its "
                          "scenario, or the one given if it differs only "
                          "in episodes and visualization")

    config = commands.add_parser(
        "config", help="print the resolved scenario as YAML",
        description="Prints the scenario that run would use, as YAML.")
    _add_scenario_arguments(config)

    show = commands.add_parser(
        "show", help="print the summary of a run folder",
        description="Prints summary.json of a run folder as run does.")
    show.add_argument("run_dir", type=Path, metavar="RUN_DIR")

    evaluate = commands.add_parser(
        "evaluate", help="score a run's learned policy frozen on new seeds",
        description="Runs the policy.npz of RUN_DIR greedily, without "
                    "learning (learning.frozen=true), for --episodes "
                    "installations per seed, and writes evaluation.csv. "
                    "Ctrl-C keeps the seeds done in evaluation.partial "
                    "beside it, for --resume (exit status 2).")
    evaluate.add_argument("run_dir", type=Path, metavar="RUN_DIR")
    evaluate.add_argument("--seeds", type=int, nargs="+", required=True,
                          metavar="SEED")
    evaluate.add_argument("--episodes", type=int, default=3,
                          help="installations per seed (default: "
                               "%(default)s)")
    evaluate.add_argument("--workers", type=int, default=2,
                          help="processes (default: %(default)s)")
    evaluate.add_argument("--out", type=Path, metavar="FILE",
                          help="default: RUN_DIR/evaluation.csv")
    evaluate.add_argument("--resume", action="store_true", help=RESUME)

    reproduce = commands.add_parser(
        "reproduce", help="rerun the paper's six claims (Figs. 8-13)",
        description="Runs a preset of seeds x operator variants and writes "
                    "the figures, their CSVs and the claims table "
                    "(docs/report.md, \"Time\": the measured "
                    "times). default: its oracles' searches are kept and "
                    "read back by the next run; sensitivity: longer; "
                    "full: hours; tiny: under a minute, for tests. "
                    "Ctrl-C keeps the runs completed in OUT/partial, for "
                    "--resume (exit status 2).")
    reproduce.add_argument("--preset", default="default",
                           choices=("tiny", "default", "sensitivity",
                                    "full"))
    reproduce.add_argument("--workers", type=int, default=2)
    reproduce.add_argument("--out", type=Path, default=Path("reproduction"))
    reproduce.add_argument("--resume", action="store_true", help=RESUME)
    oracle = commands.add_parser(
        "oracle", help="the room to win: the best phase schedule against "
                       "the best fixed role",
        description="Chooses the best fixed role and the best schedule of "
                    "one alpha_1 per task phase on training seeds, scores "
                    "both on held-out seeds, prints the table, the "
                    "search's cost per schedule and the wall time, and "
                    "writes oracle.json and oracle.md (docs/guide/bench.md). "
                    "one_dof: exhaustive over 216 schedules, about 20 min "
                    "on 2 cores the first time; a rerun reads the search "
                    "back from its result file (in $ROLEDRAKE_CACHE, "
                    "default ~/.cache/roledrake).")
    oracle.add_argument("--task", choices=sorted(TASKS), action="append",
                        help="task to search (repeatable; default: "
                             "one_dof)")
    oracle.add_argument("--workers", type=int, default=2)
    oracle.add_argument("--out", type=_path, default=Path("oracle"))
    live = commands.add_parser(
        "live", help="a person drives the operator from the browser, at "
                     "real time",
        description="Starts Meshcat on localhost and prints its URL; keys "
                    "(or a gamepad) set the operator hand's desired speed "
                    "along the task path, and the operator's arm turns it "
                    "into the force on the panel (docs/guide/live.md). The "
                    "allocator learns across trials. Enter starts a "
                    "trial, R resets it, Q quits; after each trial the "
                    "session is written to --out as roledrake run writes "
                    "a run. Refused when the machine simulates the loop "
                    "at less than 0.9 of real time.")
    _add_scenario_arguments(live)
    live.add_argument("--input", dest="source", default="keyboard",
                      choices=("keyboard", "gamepad"),
                      help="where the intent comes from (default: "
                           "%(default)s)")
    live.add_argument("--input-mode", dest="mode", default="velocity",
                      choices=("velocity", "force"),
                      help="velocity: the hand's desired speed (m/s), "
                           "through the operator's arm; force: the force "
                           "along the path (N), saturated at "
                           "operator.max_force, for experts (default: "
                           "%(default)s)")
    live.add_argument("--out", type=_path, default=Path("roledrake-live"),
                      help="session folder (default: %(default)s)")
    live.add_argument("--realtime-rate", type=float, default=1.0,
                      metavar="RATE",
                      help="target rate of simulated to wall time "
                           "(default: %(default)s; 0: as fast as "
                           "possible, for tests, and never refused)")
    live.add_argument("--trials", type=_integer, metavar="N",
                      help="end the session after N trials (default: "
                           "when Q is pressed)")
    live.add_argument("--verbose", action="store_true",
                      help="also Drake's informational lines")
    bench = commands.add_parser(
        "bench", help="every allocator against a population of operators: "
                      "a leaderboard",
        description="Chooses the oracle phase schedule, trains the "
                    "learning allocators on training operators, scores "
                    "every allocator frozen on held-out operators and "
                    "seeds, prints the leaderboard and its headline, and "
                    "writes runs.csv, leaderboard.csv, times.csv, "
                    "leaderboard.md and bench_*.png (docs/guide/bench.md). "
                    "tiny: seconds, for tests; default: see docs/guide/bench.md "
                    "for its measured time, with the oracle's search and "
                    "with its result file read back; --full: for a Dask "
                    "cluster (--scheduler), see its cost with --full "
                    "--estimate. Ctrl-C keeps the runs completed in "
                    "OUT/partial, for --resume (exit status 2).")
    bench.add_argument("--preset", default="default",
                       choices=("tiny", "default", "full", "arm"))
    bench.add_argument("--full", dest="preset", action="store_const",
                       const="full", help="the same as --preset full")
    bench.add_argument("--estimate", action="store_true",
                       help="only measure run times now (a few runs), or "
                            "read them from --timings, and print the "
                            "preset's estimated cost")
    bench.add_argument("--timings", type=_path, metavar="TIMES_CSV",
                       help="with --estimate: the times.csv of an earlier "
                            "bench instead of measuring")
    bench.add_argument("--allocator", action="append", default=[],
                       metavar="KIND", help="add an allocator (built-in "
                       "name, module:factory, or ppo: Stable-Baselines3 "
                       "PPO, the rl extra); repeatable")
    bench.add_argument("--set", dest="overrides", action="append",
                       default=[], metavar="FIELD=VALUE",
                       help="override under every run (e.g. "
                            "allocator.params.gain=2)")
    bench.add_argument("--workers", type=int, default=2)
    bench.add_argument("--scheduler", metavar="ADDRESS",
                       help="run on the Dask cluster at ADDRESS "
                            "(tcp://host:8786) instead of a local pool")
    bench.add_argument("--out", type=_path, default=Path("bench"))
    bench.add_argument("--resume", action="store_true", help=RESUME)
    bench.add_argument("--docs", type=_path, metavar="DIR",
                       help="write the figures to DIR/images instead "
                            "of OUT, for pages that show them "
                            "(docs/guide/bench.md)")
    return parser


def _version() -> str:
    from roledrake.output.provenance import version
    return f"roledrake {version('roledrake')} (drake {version('drake')})"


def _overrides(args) -> List[str]:
    """``--set`` and the options that stand for one field."""
    overrides = list(args.overrides)
    for field in ("episodes", "seed"):
        value = getattr(args, field, None)
        if value is not None:
            overrides.append(f"{field}={value}")
    if getattr(args, "no_record", False):
        overrides.append("visualization.record=false")
    return overrides


def _check_workers(args) -> None:
    """Refuses fewer than one worker."""
    if args.workers < 1:
        raise UsageError("--workers must be at least 1")


def _run(args) -> int:
    collision = path_collision(args.checkpoint, args.out)
    if collision:
        raise UsageError(collision)
    with claim_checkpoint(args.checkpoint):
        return _run_claimed(args)


def _run_claimed(args) -> int:
    scenario, saved = resolve_run(args.checkpoint, args.resume, args.config,
                                  _overrides(args), args.task)
    if args.checkpoint is not None and saved is None:
        check_writable(args.checkpoint.parent, "checkpoint folder")
    check_writable(args.out, "output folder")
    # Imported here so that `roledrake config` and `--help` stay quick.
    from roledrake.output.progress import Progress
    from roledrake.output.results import run_summary, summary_lines
    from roledrake.app.run import run
    from roledrake.output.visualization import start_meshcat

    meshcat = (start_meshcat(args.verbose) if scenario.visualization.record
               else None)
    total, started = scenario.episodes, time.perf_counter()
    bar = Progress(total, "run")
    bar.update(saved.episodes_done if saved is not None else 0)

    def progress(result):
        bar.update()
        if args.quiet:
            return
        ending = ("" if result.status in ("reached", "time limit")
                  else f"  STOPPED: {result.status}")
        bar.write(f"episode {result.episode + 1:3d}/{total}  "
                  f"OES {result.oes:10.1f}  THF "
                  f"{result.thf_integral:7.1f} N s  time "
                  f"{result.completion_time:6.2f} s  overshoot "
                  f"{1000 * result.overshoot:5.1f} mm  violations "
                  f"{result.violations}  mean alpha "
                  f"{result.mean_alpha:.2f}  "
                  f"[{time.perf_counter() - started:6.1f} s]{ending}")

    try:
        outcome = run(scenario, args.out, meshcat=meshcat,
                      checkpoint=args.checkpoint, on_episode=progress,
                      resume=saved, series=args.series,
                      reference_episodes=args.reference_episodes,
                      argv=args.argv)
    finally:
        bar.close()
    for line in summary_lines(run_summary(scenario, outcome.results,
                                          outcome.partial)):
        print(line)
    print(f"  wall time {time.perf_counter() - started:.1f} s")
    for name, path in outcome.files.items():
        print(f"  {name}: {path}")
    if outcome.removed:
        print(f"  removed from an earlier run in {args.out}: "
              + ", ".join(path.name for path in outcome.removed))
    if outcome.partial:
        print(f"roledrake: error: {outcome.stopped_by}; the "
              f"{len(outcome.results)} of {total} episodes completed are "
              f"written to {args.out}, marked partial", file=sys.stderr)
        return EXIT_FAILURE
    return 0


def _show(args) -> int:
    from roledrake.output.results import read_summary, summary_lines
    summary = read_summary(args.run_dir)   # checked: one line if bad
    for line in summary_lines(summary):
        print(line)
    origin = summary.get("provenance") or {}
    if origin:
        field = lambda key: origin.get(key) or "?"   # noqa: E731
        print(f"  made by: {' '.join(origin['command'])} (roledrake "
              f"{field('roledrake')}, drake {field('drake')}, commit "
              f"{field('git_commit')}), {field('started')} to "
              f"{field('ended')} on {field('cpu_count')} CPUs")
    return 0


def _evaluate(args) -> int:
    if args.episodes < 1 or args.workers < 1:
        raise UsageError("--episodes and --workers must be at least 1")
    out = args.run_dir / "evaluation.csv" if args.out is None else args.out
    if out.is_dir():
        raise UsageError(f"--out {str(out)!r} is a folder; give the file "
                         f"to write, e.g. {str(out / 'evaluation.csv')!r}")
    from roledrake.app.evaluate import evaluate_command
    return evaluate_command(args.run_dir, args.seeds, args.episodes,
                            args.workers, args.out, args.resume, args.argv)


def _live(args) -> int:
    import math
    if not math.isfinite(args.realtime_rate) or args.realtime_rate < 0:
        raise UsageError(f"--realtime-rate must be a number >= 0 (got "
                         f"{args.realtime_rate})")
    if args.trials is not None and args.trials < 1:
        raise UsageError(f"--trials must be at least 1 (got {args.trials})")
    scenario = load_scenario(args.config, args.overrides, task=args.task)
    check_writable(args.out, "output folder")
    from roledrake.app.live import LiveOptions, live_session
    return live_session(scenario, LiveOptions(
        source=args.source, mode=args.mode, out=args.out,
        realtime_rate=args.realtime_rate, trials=args.trials,
        argv=args.argv, verbose=args.verbose))


def _reproduce(args) -> int:
    _check_workers(args)
    from roledrake.experiments import PRESETS
    from roledrake.experiments.report import reproduce
    check_writable(args.out, "output folder")
    return reproduce(PRESETS[args.preset], args.workers, args.out,
                     f"roledrake reproduce --preset {args.preset}",
                     args.resume, args.argv)


def _bench(args) -> int:
    _check_workers(args)
    if args.timings is not None and not args.estimate:
        raise UsageError("--timings needs --estimate")
    from roledrake.experiments.bench_command import bench_command
    check_writable(args.out, "output folder")
    return bench_command(args.preset, args.allocator, args.overrides,
                         args.workers, args.out, args.docs, args.scheduler,
                         args.estimate, args.argv, args.timings,
                         args.resume)


def _oracle(args) -> int:
    _check_workers(args)
    from roledrake.experiments.oracle_command import oracle_command
    check_writable(args.out, "output folder")
    return oracle_command(list(dict.fromkeys(args.task or ["one_dof"])),
                          args.workers, args.out, " ".join(args.argv))


_COMMANDS = {"run": _run, "show": _show, "evaluate": _evaluate,
             "reproduce": _reproduce, "bench": _bench, "oracle": _oracle,
             "live": _live}


def run_command(argv: Optional[List[str]] = None) -> int:
    """Runs one command line; raises on failure (see :func:`main`)."""
    args = build_parser().parse_args(argv)
    args.argv = ["roledrake", *(sys.argv[1:] if argv is None else argv)]
    if args.command == "config":
        sys.stdout.write(dump_scenario(load_scenario(
            args.config, _overrides(args), task=args.task)))
        return 0
    return _COMMANDS[args.command](args)


def main(argv: Optional[List[str]] = None) -> int:
    """The command line in this process: any failure is one line on
    stderr and exit status 2 (:func:`roledrake.guard.guarded`)."""
    return guarded(lambda: run_command(argv))


if __name__ == "__main__":
    sys.exit(main())
