"""The run use case: a scenario's installations, run and written to a run
folder (``roledrake.run``; the ``roledrake run`` command only parses its
arguments and prints what this returns)."""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence

import numpy as np

from roledrake.app.checkpoint import RunState, run_state, save_checkpoint
from roledrake.app.evaluate import best_fixed_role
from roledrake.config import Scenario
from roledrake.guard import Terminated, interruption
from roledrake.output.provenance import now, provenance
from roledrake.output.results import EpisodeResult, write_run_set
from roledrake.runner import EpisodeRunner


@dataclasses.dataclass
class RunOutcome:
    """What :func:`run` did: every episode's figures (the resumed ones
    first), the learned state, the files it wrote (``"episodes"``,
    ``"summary"``, ``"policy"``, ... -> path in the run folder), the
    earlier run's files it removed, and ``stopped_by`` ("interrupted
    (Ctrl-C)" or "terminated (SIGTERM)") when the run was cut short, its
    completed episodes then written marked partial; ``wall_time`` (s)."""

    results: List[EpisodeResult]
    q_table: np.ndarray
    files: Dict[str, Path]
    removed: List[Path]
    wall_time: float
    stopped_by: str = ""

    @property
    def partial(self) -> bool:
        return bool(self.stopped_by)


def run(scenario: Scenario, out: Path, *, meshcat=None,
        checkpoint: Optional[Path] = None,
        on_episode: Optional[Callable[[EpisodeResult], None]] = None,
        resume: Optional[RunState] = None, series: Optional[bool] = None,
        reference_episodes: int = 0, argv: Optional[Sequence[str]] = None
        ) -> RunOutcome:
    """Runs ``scenario``'s installations and writes the run folder ``out``
    (episodes.csv, summary.json, policy.npz, the figures; as one set).

    Args:
        scenario: a validated scenario (:func:`roledrake.load_scenario`).
        out: the run folder.
        meshcat: a Meshcat to draw into; the episode
            ``visualization.record_episode`` is recorded to
            recording.html when given (and recording is enabled).
        checkpoint: a file to save the run's state to after every episode
            (:mod:`roledrake.app.checkpoint`).
        on_episode: called with each episode's figures as it ends.
        resume: a saved state to continue (its episodes come first).
        series: write series.csv.gz (None: when it is small enough).
        reference_episodes: installations of each fixed role drawn as the
            learning curve's best-fixed reference (0: none).
        argv: the command line, for the provenance (default: this
            process's).

    Ctrl-C or SIGTERM during the episodes: the episodes completed are
    written, marked partial (``RunOutcome.stopped_by``); with none
    completed the interrupt is raised.
    """
    started_at, started = now(), time.perf_counter()
    runner = EpisodeRunner(scenario, meshcat, q_table=(
        resume.q_table if resume is not None else None))
    results = resume.episode_results() if resume is not None else []
    resumed = len(results)

    def done(result: EpisodeResult) -> None:
        results.append(result)
        if checkpoint is not None:
            save_checkpoint(checkpoint,
                            run_state(scenario, results, runner.q_table))
        if on_episode is not None:
            on_episode(result)

    stopped_by = ""
    try:
        runner.run(progress=done, start=resumed)
    except (KeyboardInterrupt, Terminated) as signal_error:
        if len(results) == resumed:   # nothing new to write
            raise
        stopped_by = interruption(signal_error)
    recorded = scenario.visualization.record_episode % scenario.episodes
    reference, label = None, ""
    if reference_episodes > 0 and not stopped_by:
        role, reference = best_fixed_role(scenario, reference_episodes)
        label = (f"best fixed role, alpha_1 = {role:g} "
                 f"({reference_episodes} installations)")
    files, removed = write_run_set(
        out, scenario, results, runner.q_table,
        provenance(started_at, argv), bool(stopped_by), series,
        reference, label,
        meshcat if meshcat is not None and recorded < len(results) else None,
        runner.system.visualizer)
    return RunOutcome(results, runner.q_table, files, removed,
                      time.perf_counter() - started, stopped_by)
