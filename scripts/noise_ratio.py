"""Why is the arm's TJerk noise ratio (all noise on / off) higher than the
1-DOF model's? Decomposes the commanded jerk of fixed-role installations
by direction and sweeps the suspects (docs/report.md, issue 10).

For each task, role and setting it runs installations with every force
noise on and off (``roledrake.experiments.validity.NOISE_OFF``) and prints:

* TJerk (integral, m/s^2) as the metric counts it, on / off and the ratio;
* the same from the 100 Hz jerk log split into the component along the
  planned motion (the unit tangent of the admittance command's velocity)
  and the rest (the axes where the operator's intent has no force), with
  the ratio the metric would give if it counted the tangent only;
* the oscillation index of the force (share of its power in 2-10 Hz).

Run: python scripts/noise_ratio.py [--episodes 2] [--tasks one_dof arm]
                                   [--roles 0.4 1] [--settings ...]
"""

import argparse
import sys
import time

import numpy as np

from roledrake.experiments import validity
from roledrake.runner import LOG_PERIOD

# Settings swept beside the defaults: the arm's other IK (closed form, no
# joint velocity limits) and the filter off.
SETTINGS = {
    "defaults": (),
    "analytic IK": ("task.ik=analytic",),
    "filter off": validity.FILTER_OFF,
}


def split_jerk(series) -> dict:
    """Integral of |jerk| along the command's direction of motion and of
    the rest, from the 100 Hz log (rectangle rule)."""
    jerk = series["jerk"]
    velocity = np.gradient(series["desired_position"], LOG_PERIOD, axis=0)
    speed = np.linalg.norm(velocity, axis=1, keepdims=True)
    tangent = np.divide(velocity, speed, out=np.zeros_like(velocity),
                        where=speed > 1e-6)
    along = np.sum(jerk * tangent, axis=1)
    across = np.linalg.norm(jerk - along[:, None] * tangent, axis=1)
    return {"norm": float(np.linalg.norm(jerk, axis=1).sum() * LOG_PERIOD),
            "along": float(np.abs(along).sum() * LOG_PERIOD),
            "across": float(across.sum() * LOG_PERIOD)}


def figures(task: str, extra, role: float, episodes: int) -> dict:
    """Mean figures of ``episodes`` installations at a fixed role."""
    results = validity.run(validity.scenario_for(task, [], [
        *extra, *validity.fixed(role)]), episodes)
    parts = [split_jerk(r.series) for r in results]
    return {"tjerk": float(np.mean([r.tjerk_integral for r in results])),
            "oscillation": float(np.mean([r.oscillation_index
                                          for r in results])),
            **{name: float(np.mean([p[name] for p in parts]))
               for name in parts[0]}}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=2)
    parser.add_argument("--tasks", nargs="+", default=["one_dof", "arm"])
    parser.add_argument("--roles", nargs="+", type=float,
                        default=[0.4, 1.0])
    parser.add_argument("--settings", nargs="+", default=list(SETTINGS),
                        choices=list(SETTINGS))
    args = parser.parse_args()
    print("| task | setting | alpha_1 | TJerk on | TJerk off | on / off | "
          "log: norm on / off | along on / off | across on / off | "
          "on / off counting along only | oscillation index on / off |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for task in args.tasks:
        for label in args.settings:
            extra = SETTINGS[label]
            if task != "arm" and label == "analytic IK":
                continue
            for role in args.roles:
                started = time.perf_counter()
                on = figures(task, extra, role, args.episodes)
                off = figures(task, [*extra, *validity.NOISE_OFF], role,
                              args.episodes)
                print(f"| {task} | {label} | {role:g} | {on['tjerk']:.4g} "
                      f"| {off['tjerk']:.4g} | "
                      f"{on['tjerk'] / off['tjerk']:.2f} | "
                      f"{on['norm']:.4g} / {off['norm']:.4g} | "
                      f"{on['along']:.4g} / {off['along']:.4g} | "
                      f"{on['across']:.4g} / {off['across']:.4g} | "
                      f"{on['along'] / off['along']:.2f} | "
                      f"{on['oscillation']:.3f} / {off['oscillation']:.3f}"
                      f" |  ({time.perf_counter() - started:.0f} s)",
                      flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
