"""A run folder read back (:func:`load`), every file checked: shape,
finiteness, columns, row counts, the manifest."""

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

from roledrake.config import Scenario, load_scenario
from roledrake.output.io import (MANIFEST, ResultFileError, check_listed,
                                 read_manifest)
from roledrake.output.results.episode import (EPISODE_COLUMNS, EPISODE_FIELDS,
                                              SUMMARY_FIELDS, EpisodeResult, column)
from roledrake.output.results.writing import (POLICY_FORMAT, VECTOR_SERIES,
                                              series_columns)



class OldFormatError(ValueError):
    """A results file written before its figures' names carried units."""


def _old_format(path: Path, name: str) -> OldFormatError:
    return OldFormatError(
        f"{path}: written by an older roledrake ({name!r} and no "
        f"'thf_N_s'; the figures' names now carry units): run "
        f"'roledrake run' again to rewrite it")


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
POLICY_KEYS = ("q_table", "actions", "allocator", "episodes_done",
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
    from roledrake.config import (FEATURE_NAMES, AllocatorKind, allocator_kind,
                                  q_table_shape)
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
               "allocator": "U"}
    for key, kinds in scalars.items():
        if arrays[key].shape != () or arrays[key].dtype.kind not in kinds:
            _refuse(path, f"{key} must be a single "
                          f"{'text' if kinds == 'U' else 'whole number'}")
    if int(arrays["format_version"]) != POLICY_FORMAT:
        _refuse(path, f"is of format {int(arrays['format_version'])}, not "
                      f"{POLICY_FORMAT}")
    if str(arrays["allocator"]) != scenario.allocator.kind:
        _refuse(path, f"allocator {str(arrays['allocator'])!r} is not "
                      f"scenario.yaml's allocator.kind "
                      f"{scenario.allocator.kind!r}")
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
        for index, (name, _) in enumerate(VECTOR_SERIES):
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
