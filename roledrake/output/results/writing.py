"""The files of a run folder, written as one set (episodes.csv,
series, policy.npz, summary.json, the figures, the recording)."""

from __future__ import annotations

import csv
import gzip
import io
import json
import math
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import numpy as np

from roledrake.config import Scenario, dump_scenario
from roledrake.output.io import atomic_write_bytes, atomic_write_text
from roledrake.output.results.episode import (EPISODE_COLUMNS, EPISODE_FIELDS,
                                              EpisodeResult, run_summary)



def episodes_csv(results: Sequence[EpisodeResult]) -> str:
    """One row per episode (episode numbers start at 1)."""
    stream = io.StringIO()
    writer = csv.writer(stream)
    writer.writerow(EPISODE_COLUMNS)
    for result in results:
        row = result.summary()
        row["episode"] += 1
        row["reached"] = int(row["reached"])
        writer.writerow([row[name] for name in EPISODE_FIELDS])
    return stream.getvalue()


def series_csv(result: EpisodeResult) -> str:
    """The time series of one episode, one row per 10 ms sample."""
    series = result.series
    columns: List[str] = ["time", "alpha"]
    blocks = [series["time"][:, None], series["alpha"][:, None]]
    for name in ("f_h", "position", "desired_position", "jerk"):
        values = series[name]
        columns += [f"{name}_{axis}" for axis in "xyz"[:values.shape[1]]]
        blocks.append(values)
    table = np.hstack(blocks)
    stream = io.StringIO()
    stream.write(",".join(columns) + "\n")
    np.savetxt(stream, table, delimiter=",", fmt="%.9g")
    return stream.getvalue()


# Every file roledrake writes into a run folder, each listed in the
# folder's manifest.json when written (roledrake.output.io.ResultSet); a run
# removes only the files of an earlier run that its manifest lists.
RUN_FILES = ("episodes.csv", "last_episode.csv", "summary.json",
             "scenario.yaml", "policy.npz", "series.csv.gz",
             "learning_curve.png", "last_episode.png", "recording.html",
             "evaluation.csv")
# series.csv.gz is written by default when it holds at most this many
# values (the default run, 30 arm installations of about 7 s, holds about
# 0.33 million).
SERIES_AUTO_LIMIT = 2_000_000
POLICY_FORMAT = 2
# Vector series and their units, as in EpisodeResult.series.
VECTOR_SERIES = (("f_h", "N"), ("position", "m"),
                  ("desired_position", "m"), ("jerk", "m_s3"))


def strict_json(data) -> str:
    """``data`` as strict JSON (RFC 8259): NaN and infinities become null."""
    def clean(value):
        if isinstance(value, dict):
            return {key: clean(item) for key, item in value.items()}
        if isinstance(value, (list, tuple)):
            return [clean(item) for item in value]
        if isinstance(value, float) and not math.isfinite(value):
            return None
        return value
    return json.dumps(clean(data), indent=2, allow_nan=False) + "\n"


def series_columns(dim: int) -> List[str]:
    """Header of ``series.csv.gz`` for a task of ``dim`` coordinates,
    units in the names (s, N, m, m/s^3 written m_s3)."""
    columns = ["episode", "time_s", "alpha_1"]
    for name, unit in VECTOR_SERIES:
        columns += [f"{name}_{axis}_{unit}" for axis in "xyz"[:dim]]
    return columns


def series_values(results: Sequence[EpisodeResult]) -> int:
    """How many numbers ``series.csv.gz`` of ``results`` holds."""
    return sum(r.series["time"].size * (3 + 4 * r.series["f_h"].shape[1])
               for r in results if r.series)


def all_series_csv(results: Sequence[EpisodeResult]) -> bytes:
    """Every episode's time series in one long table, gzip-compressed
    (reproducible bytes): one row per episode (1-based) and 10 ms sample,
    9 significant digits; episodes without series (those before a resume)
    are left out."""
    kept = [r for r in results if r.series]
    dim = kept[0].series["f_h"].shape[1] if kept else 1
    stream = io.StringIO()
    stream.write(",".join(series_columns(dim)) + "\n")
    for result in kept:
        series = result.series
        table = np.hstack([
            np.full((series["time"].size, 1), result.episode + 1),
            series["time"][:, None], series["alpha"][:, None],
            *(series[name] for name, _ in VECTOR_SERIES)])
        np.savetxt(stream, table, delimiter=",", fmt="%.9g")
    return gzip.compress(stream.getvalue().encode("utf-8"), mtime=0)


def policy_npz(scenario: Scenario, q_table: np.ndarray,
               episodes_done: int) -> bytes:
    """The learned policy as ``.npz`` bytes: ``q_table`` (fuzzy states x
    actions), ``actions`` (the alpha_1 of each action), ``allocator``
    (``allocator.kind``), ``episodes_done`` and ``format_version``;
    ``numpy.load`` reads it without roledrake."""
    buffer = io.BytesIO()
    np.savez_compressed(
        buffer, q_table=np.asarray(q_table, dtype=float),
        actions=np.asarray(scenario.learning.actions, dtype=float),
        allocator=np.array(str(scenario.allocator.kind)),
        episodes_done=np.array(episodes_done),
        format_version=np.array(POLICY_FORMAT))
    return buffer.getvalue()


def write_results(out_dir: Path, scenario: Scenario,
                  results: Sequence[EpisodeResult],
                  q_table: Optional[np.ndarray] = None,
                  provenance: Optional[Dict[str, object]] = None,
                  partial: bool = False,
                  series: Optional[bool] = None) -> Dict[str, Path]:
    """Writes episodes.csv, last_episode.csv, summary.json, scenario.yaml
    and, when given ``q_table``, policy.npz.

    Args:
        out_dir: the run folder.
        scenario, results: the run.
        q_table: the learned Q-table after ``results``.
        provenance: goes into summary.json (see
            :func:`roledrake.output.provenance.provenance`).
        partial: the run was interrupted after ``results``.
        series: write series.csv.gz; None writes it when it holds at most
            :data:`SERIES_AUTO_LIMIT` values.

    Returns:
        The files written, by name.
    """
    out_dir = Path(out_dir)
    summary = run_summary(scenario, results, partial)
    if provenance is not None:
        summary["provenance"] = provenance
    files = {
        "episodes": atomic_write_text(out_dir / "episodes.csv",
                                      episodes_csv(results)),
        "last_episode": atomic_write_text(out_dir / "last_episode.csv",
                                          series_csv(results[-1])),
        "summary": atomic_write_text(out_dir / "summary.json",
                                     strict_json(summary)),
        "scenario": atomic_write_text(out_dir / "scenario.yaml",
                                      dump_scenario(scenario)),
    }
    if q_table is not None:
        files["policy"] = atomic_write_bytes(
            out_dir / "policy.npz",
            policy_npz(scenario, q_table, len(results)))
    if series or (series is None
                  and series_values(results) <= SERIES_AUTO_LIMIT):
        files["series"] = atomic_write_bytes(out_dir / "series.csv.gz",
                                             all_series_csv(results))
    return files


def write_run_set(out: Path, scenario: Scenario,
                  results: Sequence[EpisodeResult], q_table,
                  provenance: Dict[str, object], partial: bool = False,
                  series: Optional[bool] = None,
                  reference: Optional[Dict[str, float]] = None,
                  reference_label: str = "", meshcat=None,
                  visualizer=None):
    """The run folder ``roledrake run`` writes, as one set
    (:class:`roledrake.output.io.ResultSet`: an error or a second Ctrl-C
    while the files are written leaves the folder's previous set as it
    was): the files of :func:`write_results`, the learning curve (with
    the mean figures ``reference`` of a reference, e.g. the best fixed
    role's, drawn and labelled ``reference_label``), the last episode's
    plot and, given ``meshcat``, its animation as recording.html (with
    ``visualizer``'s overlay samples).

    Returns:
        (files written, by name, as paths in ``out``; the files of an
        earlier set there that this one removed).
    """
    from roledrake.output.io import ResultSet
    from roledrake.output.plots import plot_episode, plot_learning_curve
    from roledrake.task import TaskGeometry, phase_starts
    from roledrake.output.recording import save_recording
    out = Path(out)
    result_set = ResultSet(out)
    with result_set as staging:
        made = write_results(staging, scenario, results, q_table,
                             provenance, partial, series)
        made["learning_curve"] = plot_learning_curve(
            results, staging / "learning_curve.png", reference,
            reference_label)
        made["last_episode_plot"] = plot_episode(
            results[-1], staging / "last_episode.png", phase_starts(
                TaskGeometry(scenario.task), results[-1].series["time"],
                results[-1].series["position"]))
        if meshcat is not None:
            made["recording"] = save_recording(
                meshcat, staging / "recording.html",
                visualizer.roles.samples if visualizer is not None else ())
    files = {name: out / Path(path).name for name, path in made.items()}
    return files, result_set.removed
