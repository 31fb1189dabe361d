"""What ``admittance.role_transition`` does to the paper's learner on the
1-DOF model (docs/guide/allocators.md, "Role transitions").

For each transition setting and seed: the paper's crisp Q-learner
(``q_learning``, nominal operator) learns for ``--train`` installations
under that setting, then its final Q-table runs greedy (``learning.frozen:
true``) for ``--eval`` installations of the same seed. Beside it, the
fixed role 0.2 runs ``--eval`` installations under the same setting, as a
check that a fixed role is unchanged (its episodes.csv is compared byte for
byte with the one under ``step``). Nothing is tuned: every other setting is
the default.

Prints one markdown table: the greedy OES (dimensionless) with its 95 % t
interval over seeds, its ratio to ``step`` paired by seed, the integrals
of THF (N s) and TJerk (m/s^2), the allocator's mean alpha_1 (as it gives
it, before the transition), the mean OES of the first and
the last five learning installations, and fixed 0.2's OES.

Run: python scripts/role_transition.py [--seeds 0 1 2] [--train 30]
                                       [--eval 3]
About 11 min on a 2-core machine with the defaults.
"""

import argparse
import sys
import time

import numpy as np

from roledrake.config import load_scenario
from roledrake.output.results import episodes_csv
from roledrake.runner import EpisodeRunner
from roledrake.experiments.stats import bootstrap_ci

SETTINGS = {
    "step": ("admittance.role_transition=step",),
    "rate_limit 1 /s": ("admittance.role_transition=rate_limit",
                        "admittance.role_rate_limit=1"),
    "rate_limit 5 /s": ("admittance.role_transition=rate_limit",
                        "admittance.role_rate_limit=5"),
    "first_order 0.1 s": ("admittance.role_transition=first_order",
                          "admittance.role_time_constant=0.1"),
    "first_order 0.5 s": ("admittance.role_transition=first_order",
                          "admittance.role_time_constant=0.5"),
}


def _scenario(setting, seed: int, episodes: int, *extra):
    return load_scenario(task="one_dof", overrides=[
        f"seed={seed}", f"episodes={episodes}", "operator.variant=nominal",
        "visualization.record=false", "allocator.kind=q_learning",
        *SETTINGS[setting], *extra])


def learned(setting: str, seed: int, train: int, evaluate: int) -> dict:
    """The learning run and the greedy run of its final Q-table."""
    runner = EpisodeRunner(_scenario(setting, seed, train))
    curve = [r.oes for r in runner.run()]
    greedy = EpisodeRunner(_scenario(setting, seed, evaluate,
                                     "learning.frozen=true"),
                           q_table=runner.q_table).run()
    return {"oes": np.mean([r.oes for r in greedy]),
            "thf": np.mean([r.thf_integral for r in greedy]),
            "tjerk": np.mean([r.tjerk_integral for r in greedy]),
            "alpha": np.mean([r.mean_alpha for r in greedy]),
            "first": np.mean(curve[:5]), "last": np.mean(curve[-5:])}


def fixed(setting: str, seed: int, evaluate: int):
    """(mean OES, episodes.csv) of fixed 0.2 under ``setting``."""
    results = EpisodeRunner(_scenario(
        setting, seed, evaluate, "allocator.kind=fixed",
        "learning.fixed_role=0.2")).run()
    return np.mean([r.oes for r in results]), episodes_csv(results)


def _interval(values) -> str:
    estimate = bootstrap_ci(values)  # OES: positive
    if estimate.n < 2:
        return f"{estimate.mean:.2f}"
    return f"{estimate.mean:.2f} [{estimate.low:.2f}, {estimate.high:.2f}]"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    parser.add_argument("--train", type=int, default=30)
    parser.add_argument("--eval", type=int, default=3)
    parser.add_argument("--settings", nargs="+", default=list(SETTINGS),
                        choices=list(SETTINGS))
    args = parser.parse_args()
    start = time.time()
    rows, fixed_texts = {}, {}
    for setting in args.settings:
        runs = []
        for seed in args.seeds:
            runs.append(learned(setting, seed, args.train, args.eval))
            oes, text = fixed(setting, seed, args.eval)
            runs[-1]["fixed"] = oes
            fixed_texts[setting, seed] = text
            print(f"{setting}, seed {seed}: greedy OES "
                  f"{runs[-1]['oes']:.3f}, fixed 0.2 OES {oes:.3f} "
                  f"({time.time() - start:.0f} s)", file=sys.stderr)
        rows[setting] = runs
    steps = rows.get("step")
    print(f"1-DOF, nominal operator, seeds {args.seeds}: q_learning "
          f"{args.train} learning installations, then {args.eval} greedy; "
          f"fixed 0.2: {args.eval} installations. OES is dimensionless; "
          f"95 % t intervals over seeds.\n")
    print("| role_transition | greedy OES | ratio to step | THF (N s) | "
          "TJerk (m/s^2) | mean alpha_1 | learning OES, first 5 -> last 5 "
          "| fixed 0.2 OES | fixed 0.2 as under step |")
    print("|---|---|---|---|---|---|---|---|---|")
    for setting, runs in rows.items():
        def column(name):
            return [run[name] for run in runs]
        ratio = ("—" if steps is None else _interval(
            np.array(column("oes")) / np.array([r["oes"] for r in steps])))
        same = all(fixed_texts[setting, seed] == fixed_texts.get(
            ("step", seed), fixed_texts[setting, seed])
            for seed in args.seeds)
        print(f"| {setting} | {_interval(column('oes'))} | {ratio} | "
              f"{np.mean(column('thf')):.1f} | "
              f"{np.mean(column('tjerk')):.1f} | "
              f"{np.mean(column('alpha')):.2f} | "
              f"{np.mean(column('first')):.2f} -> "
              f"{np.mean(column('last')):.2f} | "
              f"{np.mean(column('fixed')):.2f} | "
              f"{'byte for byte' if same else 'DIFFERS'} |")
    print(f"\n({time.time() - start:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
