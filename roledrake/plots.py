"""Matplotlib figures of a run: the learning curve and the last episode."""

from __future__ import annotations

import io
from pathlib import Path
from typing import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from roledrake.io import atomic_write_bytes  # noqa: E402
from roledrake.runner import EpisodeResult  # noqa: E402


def _save(figure, path: Path) -> Path:
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=120)
    plt.close(figure)
    return atomic_write_bytes(path, buffer.getvalue())


def plot_learning_curve(results: Sequence[EpisodeResult], path: Path) -> Path:
    """OES and completion time per episode (the paper's Figs. 8 and 9)."""
    episodes = np.arange(1, len(results) + 1)
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    top.plot(episodes, [r.oes for r in results], "o-", color="tab:purple")
    top.set_ylabel("OES (normalised)")
    top.set_title("Learning curve")
    top.grid(alpha=0.3)
    bottom.plot(episodes, [r.completion_time for r in results], "s-",
                color="tab:green")
    bottom.set_ylabel("completion time (s)")
    bottom.set_xlabel("installation (episode)")
    bottom.grid(alpha=0.3)
    figure.tight_layout()
    return _save(figure, path)


def plot_episode(result: EpisodeResult, path: Path) -> Path:
    """alpha_1 and |f_h| over time in one episode (Figs. 10 and 11)."""
    series = result.series
    time = series["time"]
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    top.step(time, series["alpha"], where="post", color="tab:orange")
    top.set_ylabel(r"human role $\alpha_1$")
    top.set_ylim(0, 1.05)
    top.set_title(f"Episode {result.episode + 1}")
    top.grid(alpha=0.3)
    bottom.plot(time, np.linalg.norm(series["f_h"], axis=1),
                color="tab:blue")
    bottom.set_ylabel(r"$|f_h|$ (N)")
    bottom.set_xlabel("time (s)")
    bottom.grid(alpha=0.3)
    figure.tight_layout()
    return _save(figure, path)
