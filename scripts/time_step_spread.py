"""Time-step invariance over many episodes (docs/report.md):
integral THF and TJerk of one fixed role at h = 0.5, 1 and 2 ms, paired by
episode seed, with 95 % intervals; the same for learning runs, paired by
run seed; and the growth rate of the operator-admittance loop in a linear
continuous model, by role, phase stiffness and added lag.

    python scripts/time_step_spread.py [--task one_dof] [--role 0.2]
        [--episodes 16] [--learning-runs 0] [--learning-episodes 2]
        [--seed S]
"""

import argparse

from roledrake.experiments import validity
from roledrake.systems.human import resolve_variant

LAGS = (0.0, 0.0015, 0.003, 0.006, 0.01)  # s


def print_growth(scenario) -> None:
    operator = resolve_variant(scenario.operator)
    print("| alpha_1 | arm stiffness | "
          + " | ".join(f"lag {1000 * lag:g} ms" for lag in LAGS) + " |")
    print("|---" * (2 + len(LAGS)) + "|")
    for role in validity.FIXED_ROLES:
        for phase, stiffness in (("transport", operator.stiffness_transport),
                                 ("precision", operator.stiffness_precision)):
            cells = []
            for lag in LAGS:
                rate, frequency = validity.coupled_growth_rate(
                    scenario, role, stiffness, lag)
                cells.append(f"{rate:+.2f} /s at {frequency:.2f} Hz")
            print(f"| {role} | {stiffness:g} N/m ({phase}) | "
                  + " | ".join(cells) + " |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="one_dof")
    parser.add_argument("--role", type=float, default=0.2)
    parser.add_argument("--episodes", type=int, default=16)
    parser.add_argument("--learning-runs", type=int, default=0)
    parser.add_argument("--learning-episodes", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    scenario = validity.scenario_for(args.task, (), seed=args.seed)
    print(f"## Growth rate of the loop's slowest pole ({args.task} "
          f"defaults; positive: unstable)\n")
    print_growth(scenario)
    spread = validity.paired_spread(args.task, args.role, args.episodes,
                                 args.seed)
    print(f"\n## {args.task}, fixed alpha_1 {args.role}: {args.episodes} "
          f"episodes per time step, seed {args.seed}\n")
    print_spread(spread)
    if args.learning_runs:
        spread = validity.paired_learning_spread(
            args.task, args.learning_runs, args.learning_episodes, args.seed)
        print(f"\n## {args.task}, learning runs (defaults): "
              f"{args.learning_runs} runs of {args.learning_episodes} "
              f"episodes per time step, seeds {args.seed}-"
              f"{args.seed + args.learning_runs - 1}; one value per run, "
              f"its mean\n")
        print_spread(spread)


def print_spread(spread: validity.PairedSpread) -> None:
    print("| metric | h | mean [95 % CI] | paired ratio to 1 ms - 1 "
          "[95 % CI] | per episode or run |")
    print("|---|---|---|---|---|")
    for name, unit in (("thf", "N s"), ("tjerk", "m/s^2")):
        for h in validity.TIME_STEPS:
            ratio = ("" if h == 0.001 else
                     f"{100 * spread.ratio(name, h).mean:+.1f} % "
                     f"[{100 * spread.ratio(name, h).low:+.1f}, "
                     f"{100 * spread.ratio(name, h).high:+.1f}]")
            values = " ".join(f"{v:.3g}" for v in spread.values[name][h])
            print(f"| {name} ({unit}) | {1000 * h:g} ms | "
                  f"{spread.mean(name, h).text()} | {ratio} | {values} |")


if __name__ == "__main__":
    main()
