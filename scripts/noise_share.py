"""Issue 10's noise-share line over many installations
(docs/report.md): integral TJerk of a fixed role with every force
noise on over TJerk with it off, the ratio of the means over the same
installations with its 95 % bootstrap interval, with the default filter
and with it off, and where the interval lies against the 3x line.

    python scripts/noise_share.py [--task one_dof] [--episodes 40]
        [--role 0.4] [--seed S]
"""

import argparse
import time

from roledrake.experiments import validity
from roledrake.experiments.claims import sign_test

LINE = 3.0  # issue 10: noise on at most 3x noise off


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="one_dof")
    parser.add_argument("--episodes", type=int, default=40)
    parser.add_argument("--role", type=float, default=0.4)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    start = time.time()
    print(f"## {args.task}, fixed alpha_1 {args.role}: TJerk (m/s^2) with "
          f"every force noise on and off, {args.episodes} installations, "
          f"seed {args.seed}\n")
    print("| filter | mean TJerk noise on | mean TJerk noise off | "
          f"on / off [95 % CI] | at most {LINE:g}x |")
    print("|---|---|---|---|---|")
    for label, extra in (("default", ()), ("filter off", validity.FILTER_OFF)):
        share = validity.noise_share(args.task, (), args.episodes, extra,
                                  args.role, args.seed)
        on, off = (sum(v) / len(v) for v in (share.on, share.off))
        print(f"| {label} | {on:.4g} | {off:.4g} | {share.ratio.text()} | "
              f"{sign_test(share.ratio, LINE, above=False)} |")
    print(f"\n({time.time() - start:.0f} s)")


if __name__ == "__main__":
    main()
