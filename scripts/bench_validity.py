"""Prints the bench-validity figures of docs/report.md, before (the readings
of PREVIOUS_READINGS) and after (the defaults): integral THF and TJerk at
h = 0.5, 1 and 2 ms; TJerk with all force noise on and off; the visitation
report of a learning run; and, for the defaults, the ticks from a step of
the panel's position to each stage of the loop.

    python scripts/bench_validity.py [--tasks one_dof arm] [--fixed-episodes
        N] [--learning-episodes N] [--arm-fixed-episodes N]
        [--arm-learning-episodes N] [--seed S] [--set FIELD=VALUE]
"""

import argparse
import time

from roledrake.experiments import validity
from roledrake.experiments.readings import PREVIOUS_READINGS



def print_time_steps(rows) -> None:
    header = "".join(f" | {name} {1000 * h:g} ms" for name in ("THF", "TJerk")
                     for h in validity.TIME_STEPS)
    print(f"| policy{header} | THF spread | TJerk spread |")
    print("|---" * (2 + 2 * len(validity.TIME_STEPS) + 1) + "|")
    for row in rows:
        cells = "".join(f" | {row.thf[h]:.4g}" for h in validity.TIME_STEPS)
        cells += "".join(f" | {row.tjerk[h]:.4g}" for h in validity.TIME_STEPS)
        print(f"| {row.policy}{cells} | {row.spread('thf'):.1f} % | "
              f"{row.spread('tjerk'):.1f} % |")


def print_loop_lag(task: str) -> None:
    lags = {h: validity.loop_lag(task, h) for h in validity.TIME_STEPS}
    stages = list(lags[validity.TIME_STEPS[0]])
    print("| h | " + " | ".join(stages) + " |")
    print("|---" * (len(stages) + 1) + "|")
    for h, row in lags.items():
        print(f"| {1000 * h:g} ms | "
              + " | ".join(str(row[stage]) for stage in stages) + " |")


def print_noise(table, scenario) -> None:
    sensing = scenario.sensing
    own = (f"{sensing.filter} order {sensing.filter_order}, "
           f"{sensing.filter_cutoff:g} Hz"
           if sensing.filter == "butterworth" else sensing.filter)
    columns = ("noise on", "operator noise only", "sensor noise only",
               "noise off")
    print("| filter | " + " | ".join(f"TJerk {c}" for c in columns)
          + " | on / off |")
    print("|---" * (len(columns) + 2) + "|")
    for label, row in table.items():
        name = own if label == "readings' filter" else label
        print(f"| {name} | " + " | ".join(f"{row[c]:.4g}" for c in columns)
              + f" | {row['ratio']:.2f} |")


def print_visitation(report) -> None:
    print(f"steps {report['steps']}, states visited "
          f"{report['states_visited']}, states holding 90 % of steps "
          f"{report['states_holding_90_percent']}, crisp state changes at "
          f"{100 * report['state_change_rate']:.1f} % of steps\n")
    print("| feature | out of range | set changes per step | p1 | p2.5 | p50 |"
          " p97.5 | p99 |")
    print("|---" * 8 + "|")
    for name, row in report["features"].items():
        cells = " | ".join(f"{v:.3g}" for v in row["percentiles"])
        print(f"| {name} | {100 * row['out_of_range']:.1f} % | "
              f"{100 * row['set_change_rate']:.1f} % | {cells} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", nargs="+", default=["one_dof", "arm"])
    parser.add_argument("--fixed-episodes", type=int, default=5)
    parser.add_argument("--learning-episodes", type=int, default=5)
    parser.add_argument("--arm-fixed-episodes", type=int, default=3)
    parser.add_argument("--arm-learning-episodes", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--set", dest="overrides", action="append",
                        default=[], metavar="FIELD=VALUE",
                        help="overrides of the 'after' reading (e.g. "
                             "task.settle_time=0)")
    args = parser.parse_args()
    for task in args.tasks:
        print(f"\n## {task}, after: ticks from a 1 mm (1-DOF) or 1 mrad "
              f"(arm, first joint) step of the plant's position at 1 s to "
              f"the first change of each stage (noise off, alpha_1 0.2)")
        print_loop_lag(task)
        arm = task == "arm"
        fixed = args.arm_fixed_episodes if arm else args.fixed_episodes
        learning = (args.arm_learning_episodes if arm
                    else args.learning_episodes)
        for label, readings in (("before", PREVIOUS_READINGS),
                                ("after", tuple(args.overrides))):
            start = time.time()
            learned = {}
            print(f"\n## {task}, {label}: integral THF (N s) and TJerk "
                  f"(m/s^2), mean over {fixed} episode(s) per fixed role")
            print_time_steps(validity.time_step_table(
                task, readings, fixed, learning, args.seed, keep=learned))
            print(f"\n## {task}, {label}: TJerk (m/s^2), fixed role 0.4, "
                  f"{fixed} episode(s), force noise on / off")
            print_noise(validity.noise_table(task, readings, fixed,
                                          seed=args.seed),
                        validity.scenario_for(task, readings))
            print(f"\n## {task}, {label}: visitation, learning run of "
                  f"{learning} episode(s) at h = 1 ms")
            print_visitation(validity.visitation(
                learned[0.001],
                validity.scenario_for(task, readings, seed=args.seed)))
            print(f"\n({time.time() - start:.0f} s)")


if __name__ == "__main__":
    main()
