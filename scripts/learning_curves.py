"""Learning curves on the bench's training chain: each learner's OES per
training installation, beside the same allocator with learning off.

The default bench preset's chain (8 training operators, 2 per stratum, x
seed 0 x 3 installations = 24 installations; roledrake/experiments/
bench.py) runs once with learning on, the learned state carried from run
to run as on the bench, and once with learning off (``learning.frozen:
true`` from the initial state). Both meet the same operators, seeds
and installations, so each installation pairs the two. The table gives
the mean OES of the first and of the last 6 installations, and the
paired ratio on vs off over each (geometric mean, 95 % t interval of the
log ratios); the figure (docs/images/learning_curves.png) the curves.

Run: python scripts/learning_curves.py [--workers 2]
About 3 min on 2 idle cores.
"""

import argparse
import io
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.ticker  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from roledrake.config import load_scenario  # noqa: E402
from roledrake.experiments.bench import (BENCH_PRESETS, Job,  # noqa: E402
                                         common_overrides, run_jobs,
                                         training_links)
from roledrake.experiments.report import markdown_table  # noqa: E402
from roledrake.output.io import atomic_write_bytes  # noqa: E402
from roledrake.experiments.stats import bootstrap_ci, ratio_ci  # noqa: E402
from roledrake.sweep import worker_pool  # noqa: E402

LEARNERS = ("zone_bandit", "q_learning", "fuzzy_q", "role_learner")
WINDOW = 6  # installations


def chains(preset, allocator: str):
    """The jobs of the chain with learning on, and of the same runs with
    learning off."""
    jobs = {}
    for learning in ("on", "off"):
        parent = None
        for index, (operator, seed) in enumerate(training_links(preset)):
            mode = [] if learning == "on" else ["learning.frozen=true"]
            key = (allocator, learning, index)
            jobs[key] = Job(load_scenario(task=preset.task, overrides=[
                *common_overrides(preset, ()), f"allocator.kind={allocator}",
                *operator.overrides(), *mode, f"seed={seed}",
                f"episodes={preset.train_episodes}"]), False,
                parent if learning == "on" else None)
            parent = key
    return jobs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--figure", type=Path,
                        default=Path("docs/images/learning_curves.png"))
    args = parser.parse_args()
    started = time.perf_counter()
    preset = BENCH_PRESETS["default"]
    jobs = {}
    for allocator in LEARNERS:
        jobs.update(chains(preset, allocator))
    with worker_pool(args.workers) as pool:
        done = run_jobs(pool, jobs)
    links = len(training_links(preset))
    curves = {key: np.array([episode["oes"]
                             for index in range(links)
                             for episode in done[(*key, index)].episodes])
              for key in {(a, learning) for a, learning, _ in jobs}}
    rows = []
    figure, axes = plt.subplots(len(LEARNERS), 1, sharex=True,
                                figsize=(7, 2.2 * len(LEARNERS)),
                                layout="constrained")
    for ax, allocator in zip(axes, LEARNERS):
        on, off = curves[allocator, "on"], curves[allocator, "off"]
        first, last = slice(0, WINDOW), slice(on.size - WINDOW, on.size)
        rows.append({
            "allocator": allocator,
            f"OES on, first {WINDOW}": bootstrap_ci(on[first]).text(),
            f"OES on, last {WINDOW}": bootstrap_ci(on[last]).text(),
            f"OES off, last {WINDOW}": bootstrap_ci(off[last]).text(),
            f"on / off, first {WINDOW}": ratio_ci(on[first],
                                                  off[first]).text(),
            f"on / off, last {WINDOW}": ratio_ci(on[last], off[last]).text()})
        x = np.arange(1, on.size + 1)
        ax.plot(x, on, "o-", markersize=3, label="learning on")
        ax.plot(x, off, "s--", markersize=3, label="learning off (frozen "
                                                   "initial state)")
        for window in (first, last):
            ax.axvspan(window.start + 0.5, window.stop + 0.5, color="0.9",
                       zorder=0)
        ax.set_ylabel("OES (lower is better)")
        ax.set_ylim(bottom=0)
        ax.set_title(allocator, fontsize=9)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    axes[-1].set_xlabel(f"training installation (8 operators x 3, seed 0;"
                        f" shaded: the first and last {WINDOW} compared)")
    axes[-1].xaxis.set_major_locator(
        matplotlib.ticker.MaxNLocator(integer=True))
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=110)
    plt.close(figure)
    print(markdown_table(rows), end="")
    print(f"  figure: {atomic_write_bytes(args.figure, buffer.getvalue())}")
    print(f"total {time.perf_counter() - started:.0f} s wall with "
          f"{args.workers} workers")


if __name__ == "__main__":
    main()
