"""The figures of episodes and runs, their tables, summaries and files.

A run folder holds (see :data:`RUN_FILES`): ``episodes.csv``,
``last_episode.csv``, ``summary.json`` (strict JSON, null where a figure
is missing, with the run's provenance), ``scenario.yaml``, ``policy.npz``
(the learned Q-table, readable with plain numpy), ``series.csv.gz`` (every
episode's time series, when written), the figures, ``recording.html`` and
``evaluation.csv`` (from ``roledrake evaluate``). :func:`load` reads one
back.
"""

from __future__ import annotations

import csv
import dataclasses
import gzip
import io
import json
import math
import typing
from pathlib import Path
from typing import Dict, Iterable, List, Optional, Sequence

import numpy as np

from roledrake.config import Scenario, dump_scenario, load_scenario
from roledrake.io import atomic_write_bytes, atomic_write_text


@dataclasses.dataclass
class EpisodeResult:
    """Figures of one installation and its time series (sampled at 100 Hz).

    ``thf_integral`` is THF, the time integral of |f_h| (N s), and
    ``tjerk_integral`` TJerk, the integral of |jerk| (m/s^2); ``thf`` and
    ``tjerk`` are the paper-literal sums of |f_h| and |jerk| over the
    episode's ``ticks`` control ticks (the sum form of ``metrics.form``),
    which grow as the tick shrinks and so carry no unit. OES is Eq. 5
    with the scenario's scales, of the form ``metrics.form`` names; the
    files name each figure with its unit (:data:`COLUMN_OF`).
    ``completion_time`` (s)
    is NaN when the target was not reached within the time limit;
    ``max_tracking_error`` (m) is the largest distance between the panel
    and the admittance command over the 100 Hz samples.

    ``status`` says how the episode ended: "reached", "time limit",
    "non-finite: <system>.<input port> ..." or "diverged: ..." (and
    "unsafe: ..." / "invalid: ..." for a role or state index out of range).

    ``series`` holds ``time`` (s), ``alpha``, ``f_h`` (N), ``position`` (m),
    ``desired_position`` (m) and ``jerk`` (m/s^3), one row per sample.

    ``oscillation_index`` is the share of the force's power in 2-10 Hz,
    pooled over 1 s windows of the 100 Hz force series
    (:mod:`roledrake.oscillation`); NaN for an episode shorter than 1 s.
    """

    episode: int
    thf: float
    tjerk: float
    oes: float
    completion_time: float
    reached: bool
    violations: int
    mean_alpha: float
    ticks: int
    max_tracking_error: float
    status: str
    thf_integral: float
    tjerk_integral: float
    series: Dict[str, np.ndarray] = dataclasses.field(repr=False)
    oscillation_index: float = math.nan

    def summary(self) -> Dict[str, float]:
        """The per-episode figures without the time series."""
        return {field.name: getattr(self, field.name)
                for field in dataclasses.fields(self)
                if field.name != "series"}


@dataclasses.dataclass
class RunResult:
    """What one run returns: per-episode figures, the final Q-table, and
    the time series of the last ``keep_series`` episodes (see
    :class:`EpisodeResult`); ``wall_time`` (s) is the only field that
    depends on the machine.

    ``learning_log``, only when the run was asked for it, holds per
    episode ``signals`` (learning steps x 4: the fuzzy features at every
    learning step, the diagram's ``signals`` log) and ``alpha`` (the
    episode's 100 Hz alpha_1 series, the same instants); else None.
    """

    episodes: List[Dict[str, float]]
    q_table: np.ndarray
    series: List[Dict[str, np.ndarray]]
    wall_time: float
    learning_log: Optional[List[Dict[str, np.ndarray]]] = None

    @property
    def installations(self) -> int:
        """Episodes run."""
        return len(self.episodes)


# The name in the files (episodes.csv, summary.json, evaluation.csv, the
# bench's tables) of each EpisodeResult figure: the unit at the end of the
# name (N_s for N s, m_s2 for m/s^2, s, m, N); the paper-literal sums over
# control ticks are *_tick_sum, with no unit; the rest are pure numbers.
COLUMN_OF = {"episode": "episode", "thf_integral": "thf_N_s",
             "tjerk_integral": "tjerk_m_s2", "oes": "oes",
             "completion_time": "completion_time_s", "reached": "reached",
             "violations": "violations", "mean_alpha": "mean_alpha",
             "ticks": "ticks", "max_tracking_error": "max_tracking_error_m",
             "status": "status", "oscillation_index": "oscillation_index",
             "thf": "thf_tick_sum", "tjerk": "tjerk_tick_sum",
             "peak_force": "peak_force_N"}
# EpisodeResult fields in the order of the columns of episodes.csv.
EPISODE_FIELDS = ("episode", "thf_integral", "tjerk_integral", "oes",
                  "completion_time", "reached", "violations", "mean_alpha",
                  "ticks", "max_tracking_error", "status",
                  "oscillation_index", "thf", "tjerk")
EPISODE_COLUMNS = tuple(COLUMN_OF[name] for name in EPISODE_FIELDS)
# The figures the summary compares between the first and last windows.
SUMMARY_FIELDS = ("oes", "thf_integral", "tjerk_integral", "completion_time",
                  "mean_alpha")


def column(field: str) -> str:
    """The name in the files of the figure ``field`` (itself when it has
    none in :data:`COLUMN_OF`)."""
    return COLUMN_OF.get(field, field)


class OldFormatError(ValueError):
    """A results file written before its figures' names carried units."""


def _old_format(path: Path, name: str) -> OldFormatError:
    return OldFormatError(
        f"{path}: written by an older roledrake ({name!r} and no "
        f"'thf_N_s'; the figures' names now carry units): run "
        f"'roledrake run' again to rewrite it")


def comparison_window(episodes: int, window: int = 5) -> int:
    """Episodes in each of the first and last windows compared: ``window``,
    shrunk to half the run (at least 1) when the run is shorter than two
    windows."""
    return max(1, min(window, episodes // 2))


def learning_summary(results: Sequence[EpisodeResult],
                     window: int = 5) -> Dict[str, object]:
    """Did OES fall from the first ``window`` episodes to the last?

    Gives the mean OES, THF (N s), TJerk (m/s^2), completion time (s,
    reached episodes only) and mean alpha_1 over the first and the last
    ``window`` episodes, keyed by their names in the files
    (``thf_N_s_first_mean``, ...); with fewer than 2 * window episodes the
    window shrinks to half the run.
    """
    window = comparison_window(len(results), window)
    summary: Dict[str, object] = {"episodes": len(results), "window": window}
    for field in SUMMARY_FIELDS:
        values = np.array([getattr(r, field) for r in results], dtype=float)
        summary[f"{column(field)}_first_mean"] = _nanmean(values[:window])
        summary[f"{column(field)}_last_mean"] = _nanmean(values[-window:])
    first, last = summary["oes_first_mean"], summary["oes_last_mean"]
    summary["oes_change_percent"] = (100.0 * (last - first) / first
                                     if first else math.nan)
    summary["oes_fell"] = bool(last < first)
    summary["reached"] = int(sum(r.reached for r in results))
    summary["violations_total"] = int(sum(r.violations for r in results))
    summary["max_tracking_error_m"] = float(max(
        r.max_tracking_error for r in results))
    return summary


def _nanmean(values: np.ndarray) -> float:
    finite = values[np.isfinite(values)]
    return float(finite.mean()) if finite.size else math.nan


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


# Every file roledrake writes into a run folder; a run removes those of
# an earlier run in the same folder that it does not write itself.
RUN_FILES = ("episodes.csv", "last_episode.csv", "summary.json",
             "scenario.yaml", "policy.npz", "series.csv.gz",
             "learning_curve.png", "last_episode.png", "recording.html",
             "evaluation.csv")
# series.csv.gz is written by default when it holds at most this many
# values (the default run, 30 arm installations of about 7 s, holds about
# 0.33 million).
SERIES_AUTO_LIMIT = 2_000_000
POLICY_FORMAT = 1
# Vector series and their units, as in EpisodeResult.series.
_VECTOR_SERIES = (("f_h", "N"), ("position", "m"),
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
    for name, unit in _VECTOR_SERIES:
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
            *(series[name] for name, _ in _VECTOR_SERIES)])
        np.savetxt(stream, table, delimiter=",", fmt="%.9g")
    return gzip.compress(stream.getvalue().encode("utf-8"), mtime=0)


def policy_npz(scenario: Scenario, q_table: np.ndarray,
               episodes_done: int) -> bytes:
    """The learned policy as ``.npz`` bytes: ``q_table`` (fuzzy states x
    actions), ``actions`` (the alpha_1 of each action), ``algorithm``,
    ``episodes_done`` and ``format_version``; ``numpy.load`` reads it
    without roledrake."""
    buffer = io.BytesIO()
    np.savez_compressed(
        buffer, q_table=np.asarray(q_table, dtype=float),
        actions=np.asarray(scenario.learning.actions, dtype=float),
        algorithm=np.array(str(scenario.learning.algorithm)),
        episodes_done=np.array(episodes_done),
        format_version=np.array(POLICY_FORMAT))
    return buffer.getvalue()


def run_summary(scenario: Scenario, results: Sequence[EpisodeResult],
                partial: bool = False) -> Dict[str, object]:
    """:func:`learning_summary` with whether the run was interrupted
    (``partial``) and the episodes it planned."""
    return {**learning_summary(results), "partial": partial,
            "episodes_planned": scenario.episodes}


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
            :func:`roledrake.provenance.provenance`).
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


def clear_stale(out_dir: Path, written: Iterable[Path],
                names: Iterable[str] = RUN_FILES) -> List[Path]:
    """Removes the files ``names`` (by default :data:`RUN_FILES`) in
    ``out_dir`` that are not among ``written`` (left by an earlier run);
    returns those removed."""
    keep = {Path(path).name for path in written}
    removed = []
    for name in names:
        path = Path(out_dir) / name
        if name not in keep and path.is_file():
            path.unlink()
            removed.append(path)
    return removed


def summary_lines(summary: Dict[str, object]) -> List[str]:
    """The summary as the lines ``roledrake run`` and ``show`` print
    (missing figures, null in the JSON, as "n/a")."""
    def number(value, spec: str) -> str:
        if value is None or (isinstance(value, float)
                             and not math.isfinite(value)):
            return "n/a"
        return format(value, spec)

    total, window = summary["episodes"], summary["window"]
    verdict = "fell" if summary["oes_fell"] else "did not fall"
    lines = [
        f"OES {verdict}: mean {number(summary['oes_first_mean'], '.1f')} "
        f"over episodes 1-{window} -> "
        f"{number(summary['oes_last_mean'], '.1f')} over episodes "
        f"{total - window + 1}-{total} "
        f"({number(summary['oes_change_percent'], '+.1f')} %); "
        f"{summary['reached']}/{total} reached the target, "
        f"{summary['violations_total']} boundary violations",
        "  first -> last episodes: " + ", ".join(
            f"{label} {number(summary[f'{name}_first_mean'], fmt)} -> "
            f"{number(summary[f'{name}_last_mean'], fmt)}"
            for name, label, fmt in (
                ("thf_N_s", "THF (N s)", ".1f"),
                ("tjerk_m_s2", "TJerk (m/s^2)", ".1f"),
                ("completion_time_s", "time (s)", ".2f"),
                ("mean_alpha", "mean alpha", ".2f")))]
    if summary.get("partial"):
        lines.append(f"  PARTIAL: interrupted after {total} of "
                     f"{summary.get('episodes_planned', '?')} episodes")
    return lines


@dataclasses.dataclass
class SavedRun:
    """A run folder read back by :func:`load`.

    ``episodes`` are the rows of episodes.csv as :class:`EpisodeResult`,
    each with its time series when series.csv.gz holds it (else an empty
    dict); ``summary`` is summary.json (None for missing figures);
    ``q_table`` is the learned policy of policy.npz.
    """

    folder: Path
    scenario: Scenario
    episodes: List[EpisodeResult]
    summary: Dict[str, object]
    q_table: np.ndarray

    @property
    def series(self) -> Dict[int, Dict[str, np.ndarray]]:
        """The kept time series by episode number (1-based, as in the
        files)."""
        return {r.episode + 1: r.series for r in self.episodes if r.series}


def _read_episodes(path: Path) -> List[EpisodeResult]:
    types = typing.get_type_hints(EpisodeResult)
    reader = csv.DictReader(io.StringIO(path.read_text()))
    if "thf_N_s" not in (reader.fieldnames or ()) and "thf" in (
            reader.fieldnames or ()):
        raise _old_format(path, "thf")
    episodes = []
    for row in reader:
        values = {}
        for field in dataclasses.fields(EpisodeResult):
            if field.name == "series":
                continue
            kind, raw = types[field.name], row[column(field.name)]
            values[field.name] = (bool(int(raw)) if kind is bool
                                  else kind(raw))
        values["episode"] -= 1
        episodes.append(EpisodeResult(**values, series={}))
    return episodes


def _read_series(path: Path) -> Dict[int, Dict[str, np.ndarray]]:
    with gzip.open(path, "rt", encoding="utf-8") as stream:
        header = stream.readline().strip().split(",")
        table = np.loadtxt(stream, delimiter=",", ndmin=2)
    dim = (len(header) - 3) // 4
    if header != series_columns(dim):
        raise ValueError(f"{path}: unexpected columns {header}")
    found = {}
    for number in np.unique(table[:, 0]).astype(int):
        rows = table[table[:, 0] == number]
        series = {"time": rows[:, 1], "alpha": rows[:, 2]}
        for index, (name, _) in enumerate(_VECTOR_SERIES):
            start = 3 + index * dim
            series[name] = rows[:, start:start + dim]
        found[int(number)] = series
    return found


def load(run_dir: Path) -> SavedRun:
    """Reads a run folder written by ``roledrake run``.

    Raises:
        FileNotFoundError: the folder lacks scenario.yaml, episodes.csv,
            summary.json or policy.npz.
        OldFormatError: episodes.csv or summary.json was written before
            the figures' names carried units (its THF is ``thf``, a sum
            over ticks); the message names the file.
    """
    folder = Path(run_dir)
    episodes = _read_episodes(folder / "episodes.csv")
    if (folder / "series.csv.gz").is_file():
        series = _read_series(folder / "series.csv.gz")
        for result in episodes:
            result.series = series.get(result.episode + 1, {})
    with np.load(folder / "policy.npz", allow_pickle=False) as policy:
        q_table = policy["q_table"]
    return SavedRun(folder=folder,
                    scenario=load_scenario(folder / "scenario.yaml"),
                    episodes=episodes, summary=read_summary(folder),
                    q_table=q_table)


def read_summary(run_dir: Path) -> Dict[str, object]:
    """summary.json of a run folder.

    Raises:
        OldFormatError: it was written before the figures' names carried
            units.
    """
    path = Path(run_dir) / "summary.json"
    summary = json.loads(path.read_text())
    if "thf_first_mean" in summary and "thf_N_s_first_mean" not in summary:
        raise _old_format(path, "thf_first_mean")
    return summary
