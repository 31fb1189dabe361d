"""The figures of episodes and runs, their tables, summaries and files.

A run folder holds (see :data:`RUN_FILES`): ``episodes.csv``,
``last_episode.csv``, ``summary.json`` (strict JSON, null where a figure
is missing, with the run's provenance), ``scenario.yaml``, ``policy.npz``
(the learned Q-table, readable with plain numpy), ``series.csv.gz`` (every
episode's time series, when written), the figures, ``recording.html`` and
``evaluation.csv`` (from ``roledrake evaluate``), and ``manifest.json``
listing them with their sizes and SHA-256 (:class:`roledrake.io.ResultSet`).
:func:`load` reads one back, checking every file it reads.
"""

from __future__ import annotations

import csv
import dataclasses
import gzip
import io
import json
import math
import typing
import zipfile
import zlib
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import numpy as np

from roledrake.config import Scenario, dump_scenario, load_scenario
from roledrake.io import (MANIFEST, ResultFileError, atomic_write_bytes,
                          atomic_write_text, check_listed, read_manifest)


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
    ``completion_time`` (s) is when the panel first arrived within the
    target tolerance (the tick after), NaN when the episode did not end
    at the target (``reached``: settled there, or stayed
    ``task.max_dwell`` after arriving) within the time limit;
    ``overshoot`` (m) is the furthest the panel went past the target
    along the opening's axis, ``time_outside`` (s) its time outside the
    allowed region and ``settling_time`` (s) the time from its first
    arrival to the start of the stay within the tolerance that settled
    it (NaN when it did not settle);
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
    overshoot: float
    time_outside: float
    settling_time: float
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
             "peak_force": "peak_force_N", "overshoot": "overshoot_m",
             "time_outside": "time_outside_s",
             "settling_time": "settling_time_s"}
# EpisodeResult fields in the order of the columns of episodes.csv.
EPISODE_FIELDS = ("episode", "thf_integral", "tjerk_integral", "oes",
                  "overshoot", "time_outside", "settling_time",
                  "completion_time", "reached", "violations", "mean_alpha",
                  "ticks", "max_tracking_error", "status",
                  "oscillation_index", "thf", "tjerk")
EPISODE_COLUMNS = tuple(COLUMN_OF[name] for name in EPISODE_FIELDS)
# The figures the summary compares between the first and last windows.
SUMMARY_FIELDS = ("oes", "thf_integral", "tjerk_integral", "completion_time",
                  "overshoot", "mean_alpha")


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


# Every file roledrake writes into a run folder, each listed in the
# folder's manifest.json when written (roledrake.io.ResultSet); a run
# removes only the files of an earlier run that its manifest lists.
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


def write_run_set(out: Path, scenario: Scenario,
                  results: Sequence[EpisodeResult], q_table,
                  provenance: Dict[str, object], partial: bool = False,
                  series: Optional[bool] = None,
                  reference_episodes: int = 0, meshcat=None,
                  visualizer=None):
    """The run folder ``roledrake run`` writes, as one set
    (:class:`roledrake.io.ResultSet`: an error or a second Ctrl-C while the
    files are written leaves the folder's previous set as it was): the
    files of :func:`write_results`, the learning curve (with the best
    fixed role of ``reference_episodes`` installations, if > 0, unless
    ``partial``), the last episode's plot and, given ``meshcat``, its
    animation as recording.html (with ``visualizer``'s overlay samples).

    Returns:
        (files written, by name, as paths in ``out``; the files of an
        earlier set there that this one removed).
    """
    from roledrake.io import ResultSet
    from roledrake.plots import plot_episode, plot_learning_curve
    from roledrake.task import TaskGeometry, phase_starts
    from roledrake.recording import save_recording
    out = Path(out)
    result_set = ResultSet(out)
    with result_set as staging:
        made = write_results(staging, scenario, results, q_table,
                             provenance, partial, series)
        reference, label = None, ""
        if reference_episodes > 0 and not partial:
            from roledrake.evaluate import best_fixed_role
            role, reference = best_fixed_role(scenario, reference_episodes)
            label = (f"best fixed role, alpha_1 = {role:g} "
                     f"({reference_episodes} installations)")
        made["learning_curve"] = plot_learning_curve(
            results, staging / "learning_curve.png", reference, label)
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
                ("overshoot_m", "overshoot (m)", ".3f"),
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


# The figures that an episode which ended normally ("reached", "time
# limit") has finite; one stopped on a fault may hold NaN.
_FIGURES = ("thf", "tjerk", "oes", "mean_alpha", "max_tracking_error",
            "thf_integral", "tjerk_integral", "overshoot", "time_outside")
_NORMAL = ("reached", "time limit")
POLICY_KEYS = ("q_table", "actions", "algorithm", "episodes_done",
               "format_version")
# Bytes of one array of policy.npz at most: a Q-table holds at most 10^6
# entries (the config's bound), 8 MB of float64.
_POLICY_MEMBER_LIMIT = 16 << 20
_SUMMARY_COUNTS = ("episodes", "window", "reached", "violations_total",
                   "episodes_planned")
_SUMMARY_NUMBERS = tuple(
    f"{column(name)}_{end}_mean" for name in SUMMARY_FIELDS
    for end in ("first", "last")) + ("oes_change_percent",
                                     column("max_tracking_error"))


def _refuse(path: Path, problem: str) -> typing.NoReturn:
    raise ResultFileError(f"{path}: {problem}")


def _shown(value) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _read_bytes(path: Path, manifest) -> bytes:
    """The bytes of a run file, which the folder's manifest (if any) must
    list with these bytes."""
    if not check_listed(path.parent, path.name, manifest):
        _refuse(path, f"is not listed in {MANIFEST} (not written with the "
                      f"folder's other files)")
    data = path.read_bytes()
    if not data:
        _refuse(path, "is empty")
    return data


def _read_text(path: Path, manifest) -> str:
    data = _read_bytes(path, manifest)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as error:
        _refuse(path, f"is not UTF-8 text (byte {error.start})")


def _check_summary(path: Path, data) -> Dict[str, object]:
    if not isinstance(data, dict):
        _refuse(path, f"must hold a JSON object, not a "
                      f"{type(data).__name__}")
    if "thf_first_mean" in data and "thf_N_s_first_mean" not in data:
        raise _old_format(path, "thf_first_mean")
    for key in _SUMMARY_COUNTS:
        value = data.get(key)
        if type(value) is not int or value < 0:
            _refuse(path, f"{key} must be a whole number >= 0 (got "
                          f"{_shown(value)})")
    episodes = data["episodes"]
    if not (1 <= data["window"] <= episodes and data["reached"] <= episodes
            and data["episodes_planned"] >= episodes):
        _refuse(path, f"episodes {episodes}, window {data['window']}, "
                      f"reached {data['reached']} and episodes_planned "
                      f"{data['episodes_planned']} do not fit together")
    for key in ("oes_fell", "partial"):
        if type(data.get(key)) is not bool:
            _refuse(path, f"{key} must be true or false (got "
                          f"{_shown(data.get(key))})")
    for key in _SUMMARY_NUMBERS:
        value = data.get(key, "missing")
        if value is not None and (type(value) not in (int, float)
                                  or not math.isfinite(value)):
            _refuse(path, f"{key} must be a number or null (got "
                          f"{_shown(value)})")
    origin = data.get("provenance")
    if origin is not None:
        if not isinstance(origin, dict):
            _refuse(path, "provenance must be a JSON object")
        command = origin.get("command")
        if (not isinstance(command, list)
                or not all(isinstance(arg, str) for arg in command)):
            _refuse(path, "provenance.command must be a list of strings")
        for key in ("roledrake", "drake", "git_commit", "started", "ended"):
            if not isinstance(origin.get(key, ""), (str, type(None))):
                _refuse(path, f"provenance.{key} must be text or null")
        if origin.get("cpu_count") is not None and type(
                origin.get("cpu_count")) is not int:
            _refuse(path, "provenance.cpu_count must be a whole number")
    return data


def _read_summary(folder: Path, manifest) -> Dict[str, object]:
    path = folder / "summary.json"

    def no_constants(name):
        raise ValueError(f"{name} (strict JSON writes null)")

    text = _read_text(path, manifest)
    try:
        data = json.loads(text, parse_constant=no_constants)
    except RecursionError:
        _refuse(path, "is nested too deeply")
    except ValueError as error:
        _refuse(path, f"is not strict JSON ({str(error).splitlines()[0]})")
    return _check_summary(path, data)


def _read_episodes(path: Path, manifest) -> List[EpisodeResult]:
    """The rows of episodes.csv, each checked."""
    text = _read_text(path, manifest)
    try:
        rows = list(csv.reader(io.StringIO(text)))
    except csv.Error as error:
        _refuse(path, f"is not CSV ({error})")
    if rows and "thf" in rows[0] and "thf_N_s" not in rows[0]:
        raise _old_format(path, "thf")
    if not rows or tuple(rows[0]) != EPISODE_COLUMNS:
        _refuse(path, f"its header is not the columns "
                      f"{','.join(EPISODE_COLUMNS)} (got "
                      f"{_shown(','.join(rows[0]) if rows else '')}; "
                      f"truncated?)")
    types = typing.get_type_hints(EpisodeResult)
    episodes = []
    for number, row in enumerate(rows[1:], start=1):
        where = f"row {number}"
        if len(row) != len(EPISODE_COLUMNS):
            _refuse(path, f"{where} has {len(row)} fields, not "
                          f"{len(EPISODE_COLUMNS)} (truncated?)")
        values = {}
        for column_name, name, raw in zip(EPISODE_COLUMNS, EPISODE_FIELDS,
                                          row):
            kind = types[name]
            if kind is str:
                values[name] = raw
            elif kind in (int, bool):
                if not raw.isascii() or not raw.isdigit() or (
                        kind is bool and raw not in ("0", "1")):
                    _refuse(path, f"{where}: {column_name} must be "
                                  f"{'0 or 1' if kind is bool else 'a whole number >= 0'} "
                                  f"(got {_shown(raw)})")
                values[name] = kind(int(raw))
            else:
                try:
                    values[name] = float(raw)
                except ValueError:
                    _refuse(path, f"{where}: {column_name} is not a number (got "
                                  f"{_shown(raw)})")
                if math.isinf(values[name]):
                    _refuse(path, f"{where}: {column_name} is infinite")
        if values["episode"] != number:
            _refuse(path, f"{where}: episode is {values['episode']}, not "
                          f"{number}")
        if values["status"] in _NORMAL:
            bad = [column(name) for name in _FIGURES
                   if math.isnan(values[name])]
            if values["reached"] and math.isnan(values["completion_time"]):
                bad.append(column("completion_time"))
            if bad:
                _refuse(path, f"{where}: {', '.join(bad)} missing (NaN) in "
                              f"an episode that ended {values['status']!r}")
        values["episode"] -= 1
        episodes.append(EpisodeResult(**values, series={}))
    if not episodes:
        _refuse(path, "holds no episode rows (truncated?)")
    return episodes


def policy_shape(scenario: Scenario) -> Optional[typing.Tuple[int, int]]:
    """The shape of the learned state of ``scenario``'s allocator, the
    ``q_table`` of policy.npz: fuzzy states x actions for the tabular
    allocators, states x role moves for ``role_learner``, (0, 0) for the
    built-ins that learn nothing; None for a user's allocator (which
    checks it itself)."""
    from roledrake.checkpoint import q_table_shape
    from roledrake.config import FEATURE_NAMES, AllocatorKind, allocator_kind
    shape = q_table_shape(scenario)
    kind = allocator_kind(scenario)
    if shape is not None or kind not in AllocatorKind.values():
        return shape
    if kind == AllocatorKind.ROLE_LEARNER.value:
        from roledrake.systems.role_learner import MOVES
        return (scenario.role_learner.sets_per_signal ** len(FEATURE_NAMES)
                * len(scenario.learning.actions), len(MOVES))
    return (0, 0)


def _read_policy(path: Path, manifest, scenario: Scenario,
                 episodes: int) -> np.ndarray:
    """The Q-table of policy.npz, with every array of the file checked
    against the scenario and the episodes."""
    data = _read_bytes(path, manifest)
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as archive:
            sizes = {info.filename: info.file_size
                     for info in archive.infolist()}
    except (zipfile.BadZipFile, OSError, EOFError, ValueError):
        _refuse(path, "is not an .npz archive (truncated, or another kind "
                      "of file)")
    missing = [key for key in POLICY_KEYS if f"{key}.npy" not in sizes]
    if missing:
        _refuse(path, f"lacks {', '.join(missing)}")
    if max(sizes.values()) > _POLICY_MEMBER_LIMIT:
        _refuse(path, f"holds an array of more than "
                      f"{_POLICY_MEMBER_LIMIT} bytes")
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as policy:
            arrays = {key: policy[key] for key in POLICY_KEYS}
    except Exception as error:   # numpy and zipfile raise many kinds
        if "allow_pickle" in str(error):
            _refuse(path, "holds Python objects (pickled data), which "
                          "roledrake does not read")
        _refuse(path, f"is damaged ({type(error).__name__})")
    scalars = {"format_version": "iu", "episodes_done": "iu",
               "algorithm": "U"}
    for key, kinds in scalars.items():
        if arrays[key].shape != () or arrays[key].dtype.kind not in kinds:
            _refuse(path, f"{key} must be a single "
                          f"{'text' if kinds == 'U' else 'whole number'}")
    if int(arrays["format_version"]) != POLICY_FORMAT:
        _refuse(path, f"is of format {int(arrays['format_version'])}, not "
                      f"{POLICY_FORMAT}")
    if str(arrays["algorithm"]) != str(scenario.learning.algorithm):
        _refuse(path, f"algorithm {str(arrays['algorithm'])!r} is not "
                      f"scenario.yaml's {str(scenario.learning.algorithm)!r}")
    if int(arrays["episodes_done"]) != episodes:
        _refuse(path, f"episodes_done is {int(arrays['episodes_done'])}, "
                      f"but episodes.csv holds {episodes} episodes")
    actions = arrays["actions"]
    if (actions.dtype.kind not in "fiu"
            or actions.tolist() != list(scenario.learning.actions)):
        _refuse(path, f"actions {_shown(actions.tolist())} are not "
                      f"scenario.yaml's learning.actions")
    table = arrays["q_table"]
    if table.ndim != 2 or table.dtype.kind not in "fiu":
        _refuse(path, f"q_table must be a 2-D table of numbers (got shape "
                      f"{list(table.shape)}, dtype {table.dtype})")
    if not np.isfinite(table).all():
        _refuse(path, f"q_table holds {int(np.size(table) - np.isfinite(table).sum())} "
                      f"non-finite values of {table.size}")
    expected = policy_shape(scenario)
    if expected is not None and table.shape != expected:
        _refuse(path, f"q_table has shape {list(table.shape)}, not the "
                      f"{list(expected)} of scenario.yaml's allocator")
    return table.astype(float)


def _read_series(path: Path, manifest,
                 episodes: Sequence[EpisodeResult]
                 ) -> Dict[int, Dict[str, np.ndarray]]:
    data = _read_bytes(path, manifest)
    try:
        text = gzip.decompress(data).decode("utf-8")
    except (OSError, EOFError, zlib.error, UnicodeDecodeError):
        _refuse(path, "is not a whole gzip file of UTF-8 text (truncated?)")
    header, _, body = text.partition("\n")
    columns = header.strip().split(",")
    dim = (len(columns) - 3) // 4
    if dim not in (1, 3) or columns != series_columns(dim):
        _refuse(path, f"its header is not roledrake's series columns (got "
                      f"{_shown(header)})")
    table = np.empty((0, len(columns)))
    if body.strip():
        try:
            table = np.loadtxt(io.StringIO(body), delimiter=",", ndmin=2)
        except ValueError as error:
            _refuse(path, f"is damaged ({str(error).splitlines()[0][:80]})")
    if table.shape[1] != len(columns):
        _refuse(path, f"rows have {table.shape[1]} values, not "
                      f"{len(columns)}")
    numbers = table[:, 0]
    if not (np.isin(numbers, np.arange(1, len(episodes) + 1)).all()):
        _refuse(path, f"its episode column holds a number that is not an "
                      f"episode of episodes.csv (1 to {len(episodes)})")
    found = {}
    for number in np.unique(numbers).astype(int):
        rows = table[numbers == number]
        normal = episodes[number - 1].status in _NORMAL
        if (not np.isfinite(rows[:, 1]).all()
                or np.any(np.diff(rows[:, 1]) <= 0)
                or (normal and not np.isfinite(rows).all())):
            _refuse(path, f"episode {number}: its times do not increase or "
                          f"its values are not finite")
        series = {"time": rows[:, 1], "alpha": rows[:, 2]}
        for index, (name, _) in enumerate(_VECTOR_SERIES):
            start = 3 + index * dim
            series[name] = rows[:, start:start + dim]
        found[int(number)] = series
    return found


def load(run_dir: Path, series: bool = True) -> SavedRun:
    """Reads a run folder written by ``roledrake run``, checking every file
    it reads: each must be listed in the folder's manifest (when it has
    one) with its bytes; summary.json's fields, episodes.csv's columns and
    values, its row count against summary.json, policy.npz's arrays
    (finite, of the scenario's shape and actions) and series.csv.gz's
    columns and episodes. ``series=False`` reads no time series (only
    checks series.csv.gz against the manifest).

    Raises:
        ResultFileError: one line naming the file and what is wrong.
        ConfigError: scenario.yaml is not a valid scenario.
        FileNotFoundError: the folder lacks scenario.yaml, episodes.csv,
            summary.json or policy.npz.
        OldFormatError: episodes.csv or summary.json was written before
            the figures' names carried units (its THF is ``thf``, a sum
            over ticks); the message names the file.
    """
    folder = Path(run_dir)
    manifest = read_manifest(folder)
    summary = _read_summary(folder, manifest)
    _read_bytes(folder / "scenario.yaml", manifest)
    scenario = load_scenario(folder / "scenario.yaml")
    episodes = _read_episodes(folder / "episodes.csv", manifest)
    if len(episodes) != summary["episodes"]:
        _refuse(folder / "episodes.csv",
                f"holds {len(episodes)} episodes, but summary.json says "
                f"{summary['episodes']}")
    q_table = _read_policy(folder / "policy.npz", manifest, scenario,
                           len(episodes))
    path = folder / "series.csv.gz"
    if path.is_file() and check_listed(folder, path.name, manifest):
        if series:
            kept = _read_series(path, manifest, episodes)
            for result in episodes:
                result.series = kept.get(result.episode + 1, {})
    return SavedRun(folder=folder, scenario=scenario, episodes=episodes,
                    summary=summary, q_table=q_table)


def read_summary(run_dir: Path) -> Dict[str, object]:
    """summary.json of a run folder, checked (see :func:`load`)."""
    folder = Path(run_dir)
    return _read_summary(folder, read_manifest(folder))
