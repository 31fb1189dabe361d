"""Learning that survives: the learned state and run state in one checked
file. The learned state is the allocator's (roledrake.systems.contract; the
Q-table of the tabular allocators, empty for allocators that learn
nothing); the file keeps the name Q-table for it.

File layout (format version 1; all integers little-endian)::

    offset  size  content
    0       8     magic b"RDCKPT\\r\\n" (a text-mode copy breaks it)
    8       4     format version, uint32
    12      8     manifest length m in bytes, uint64
    20      8     Q-table length q in bytes, uint64
    28      m     manifest: UTF-8 JSON {"episodes_done", "results",
                  "scenario" (YAML text), "q_shape" [rows, columns]}
    28+m    q     Q-table, float64 little-endian, row-major
    28+m+q  32    SHA-256 of every byte before it

:func:`save_checkpoint` writes it atomically (:mod:`roledrake.output.io`: a
temporary file beside it, fsync, rename, fsync of the folder), so a process
killed mid-write leaves the previous checkpoint intact. :func:`load_checkpoint`
refuses an empty, truncated, overlong, bit-flipped, foreign, wrong-version or
wrong-shape file with a :class:`CheckpointError` naming the problem.
:func:`resolve_run` is the resume policy: which scenario a run uses and
which saved state it continues.
"""

from __future__ import annotations

import contextlib
import dataclasses
import fcntl
import hashlib
import os
import json
import struct
import typing
from pathlib import Path
from typing import Dict, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np

from roledrake.config import (TASKS, ConfigError, Scenario, dump_scenario,
                              load_scenario, load_scenario_text,
                              q_table_shape, scenario_fields)
from roledrake.config.validation import MAX_Q_ENTRIES
from roledrake.output.io import atomic_write_bytes
from roledrake.output.results import EpisodeResult

MAGIC = b"RDCKPT\r\n"
FORMAT_VERSION = 1
_HEADER = struct.Struct("<8sIQQ")
_DIGEST_SIZE = hashlib.sha256().digest_size
_MANIFEST_KEYS = {"episodes_done", "results", "scenario", "q_shape"}
# Fields a resumed run may change: how many episodes, and what to record.
RESUMABLE_FIELDS = ("episodes", "visualization")


class CheckpointError(ValueError):
    """A checkpoint cannot be used; the message names the file and why."""


@dataclasses.dataclass
class RunState:
    """What a run needs to continue: the scenario, how many episodes are
    done, their per-episode figures (:meth:`EpisodeResult.summary`) and the
    Q-table."""

    scenario: Scenario
    episodes_done: int
    results: List[Dict[str, object]]
    q_table: np.ndarray

    def episode_results(self) -> List[EpisodeResult]:
        """The episodes done, without time series."""
        return [EpisodeResult(**summary, series={})
                for summary in self.results]


def encode(state: RunState) -> bytes:
    """The checkpoint file's bytes for ``state``."""
    q_table = np.ascontiguousarray(state.q_table, dtype="<f8")
    manifest = json.dumps({
        "episodes_done": int(state.episodes_done),
        "results": state.results,
        "scenario": dump_scenario(state.scenario),
        "q_shape": list(q_table.shape),
    }, sort_keys=True).encode("utf-8")
    payload = q_table.tobytes()
    body = (_HEADER.pack(MAGIC, FORMAT_VERSION, len(manifest), len(payload))
            + manifest + payload)
    return body + hashlib.sha256(body).digest()


def decode(data: bytes, origin: str = "checkpoint") -> RunState:
    """Reads :func:`encode`'s bytes back, checking everything.

    Raises:
        CheckpointError: naming ``origin`` and the problem.
    """
    def refuse(problem: str):
        raise CheckpointError(f"{origin}: {problem}")

    if not data:
        refuse("is empty")
    if data[:len(MAGIC)] != MAGIC[:len(data)]:
        refuse("is not a roledrake checkpoint (bad magic bytes)")
    if len(data) < _HEADER.size + _DIGEST_SIZE:
        refuse(f"is truncated ({len(data)} bytes, shorter than a header)")
    _, version, manifest_size, payload_size = _HEADER.unpack_from(data)
    if version != FORMAT_VERSION:
        refuse(f"has format version {version}; this roledrake reads "
               f"version {FORMAT_VERSION}")
    size = _HEADER.size + manifest_size + payload_size + _DIGEST_SIZE
    if len(data) < size:
        refuse(f"is truncated ({len(data)} of {size} bytes)")
    if len(data) > size:
        refuse(f"has {len(data) - size} bytes past its end (corrupt)")
    body, digest = data[:-_DIGEST_SIZE], data[-_DIGEST_SIZE:]
    if hashlib.sha256(body).digest() != digest:
        refuse("checksum mismatch: the file is corrupt")
    start = _HEADER.size
    try:
        manifest = json.loads(data[start:start + manifest_size])
    except (ValueError, RecursionError) as error:
        refuse(f"manifest is not valid JSON ({str(error)[:100]})")
    if not isinstance(manifest, dict) or set(manifest) != _MANIFEST_KEYS:
        refuse(f"manifest must hold exactly {sorted(_MANIFEST_KEYS)}")
    shape = manifest["q_shape"]
    if not (isinstance(shape, list) and len(shape) == 2
            and all(_is_int(n) and 0 <= n <= MAX_Q_ENTRIES for n in shape)
            and (min(shape) > 0 or shape == [0, 0])):
        refuse(f"manifest q_shape must be two positive integers [states, "
               f"actions], or [0, 0] for an allocator that learns nothing "
               f"(got {str(shape)[:60]})")
    shape = tuple(shape)
    if 8 * shape[0] * shape[1] != payload_size:
        refuse(f"Q-table of {payload_size} bytes does not have the shape "
               f"{list(shape)} its manifest gives")
    q_table = np.frombuffer(data, dtype="<f8", count=shape[0] * shape[1],
                            offset=start + manifest_size).reshape(shape)
    if not np.isfinite(q_table).all():
        refuse("Q-table holds non-finite values")
    if not isinstance(manifest["scenario"], str):
        refuse("manifest scenario must be YAML text")
    try:
        scenario = load_scenario_text(manifest["scenario"],
                                      origin=f"{origin} scenario")
    except ConfigError as error:
        refuse(f"holds an invalid scenario ({error})")
    if q_table_shape(scenario) not in (None, shape):
        refuse(f"Q-table shape {list(shape)} does not match its scenario's "
               f"{list(q_table_shape(scenario))} (states x actions)")
    done, results = manifest["episodes_done"], manifest["results"]
    if not (_is_int(done) and 0 <= done <= scenario.episodes):
        refuse(f"manifest episodes_done must be an integer in [0, "
               f"{scenario.episodes}] (got {str(done)[:40]})")
    if not isinstance(results, list) or done != len(results):
        refuse(f"manifest results hold "
               f"{len(results) if isinstance(results, list) else 0} "
               f"episodes but episodes_done says {done}")
    for index, entry in enumerate(results):
        problem = result_problem(index, entry)
        if problem:
            refuse(f"result {index}: {problem}")
    return RunState(scenario=scenario, episodes_done=done, results=results,
                    q_table=q_table.astype(float))


def _is_int(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


# The type of each field of a result entry, from EpisodeResult.
_RESULT_TYPES = {name: kind for name, kind in
                 typing.get_type_hints(EpisodeResult).items()
                 if name != "series"}


def result_problem(index: int, entry) -> Optional[str]:
    """What is wrong with a saved result entry (an
    :meth:`EpisodeResult.summary` of episode ``index``), or None: exactly
    its fields, each of its type (integers >= 0, the status one line), and
    ``episode`` equal to ``index``."""
    if not isinstance(entry, dict) or set(entry) != set(_RESULT_TYPES):
        return f"must hold exactly {sorted(_RESULT_TYPES)}"
    for name, kind in _RESULT_TYPES.items():
        value = entry[name]
        if kind is float:
            good = (isinstance(value, (int, float))
                    and not isinstance(value, bool))
        elif kind is int:
            good = _is_int(value) and value >= 0
        elif kind is bool:
            good = isinstance(value, bool)
        else:
            good = (isinstance(value, str) and "\n" not in value
                    and len(value) <= 1000)
        if not good:
            return (f"{name} is not a valid {kind.__name__} (got "
                    f"{str(value)[:40]!r})")
    if entry["episode"] != index:
        return f"episode is {entry['episode']}, expected {index}"
    return None


def save_checkpoint(path: Union[str, Path], state: RunState) -> Path:
    """Writes ``state`` to ``path`` atomically (see the module doc)."""
    return atomic_write_bytes(path, encode(state))


def load_checkpoint(path: Union[str, Path],
                    scenario: Optional[Scenario] = None) -> RunState:
    """Reads and checks a checkpoint.

    Args:
        path: the file.
        scenario: if given, the Q-table must have its states x actions.

    Raises:
        CheckpointError: the file is missing, unreadable or unusable.
    """
    path = Path(path)
    origin = f"checkpoint {str(path)!r}"
    if not path.exists():
        raise CheckpointError(f"{origin}: does not exist")
    if not path.is_file():
        raise CheckpointError(f"{origin}: is not a file")
    try:
        data = path.read_bytes()
    except OSError as error:
        raise CheckpointError(f"{origin}: cannot be read "
                              f"({error.strerror})") from None
    state = decode(data, origin)
    if scenario is not None:
        check_q_table_shape(state, scenario, origin)
    return state


def check_q_table_shape(state: RunState, scenario: Scenario,
                        origin: str = "checkpoint") -> None:
    """Raises CheckpointError unless the saved Q-table has ``scenario``'s
    states x actions."""
    if q_table_shape(scenario) not in (None, state.q_table.shape):
        raise CheckpointError(
            f"{origin}: Q-table shape {list(state.q_table.shape)} does not "
            f"match the scenario's {list(q_table_shape(scenario))} "
            f"(states x actions)")


def resume_mismatch(state: RunState, scenario: Scenario) -> Optional[str]:
    """The first field other than :data:`RESUMABLE_FIELDS` in which
    ``scenario`` differs from the checkpoint's, as a sentence; or None."""
    saved_task = type(state.scenario.task).__name__
    if saved_task != type(scenario.task).__name__:
        return (f"task is {type(scenario.task).__name__} here but "
                f"{saved_task} in the checkpoint")
    saved = scenario_fields(state.scenario)
    for field, value in scenario_fields(scenario).items():
        if field.split(".")[0] not in RESUMABLE_FIELDS and (
                value != saved.get(field)):
            return (f"{field} is {value!r} here but {saved.get(field)!r} "
                    f"in the checkpoint")
    return None


@contextlib.contextmanager
def claim_checkpoint(path: Optional[Path]) -> Iterator[None]:
    """Holds ``PATH.lock`` (beside the checkpoint) exclusively while the
    block runs, so that no two runs save into one checkpoint; no-op for
    None. The lock file stays; the lock goes with the process.

    Raises:
        CheckpointError: another process holds it, or the folder cannot
            hold it.
    """
    if path is None:
        yield
        return
    lock = path.with_name(path.name + ".lock")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        handle = os.open(lock, os.O_RDWR | os.O_CREAT, 0o666)
    except OSError as error:
        raise CheckpointError(f"checkpoint folder {str(path.parent)!r} "
                              f"cannot be written ({error.strerror})"
                              ) from None
    try:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise CheckpointError(f"checkpoint {str(path)!r} is in use by "
                                  f"another run (it holds {str(lock)!r})"
                                  ) from None
        yield
    finally:
        os.close(handle)


def path_collision(checkpoint: Optional[Path], out: Path) -> Optional[str]:
    """Why ``checkpoint`` and the output folder ``out`` cannot be used
    together (a run rewrites the files in ``out``), or None."""
    if checkpoint is None:
        return None
    saved, folder = checkpoint.resolve(), out.resolve()
    if saved == folder:
        return (f"--checkpoint {str(checkpoint)!r} is the output folder "
                f"--out {str(out)!r}")
    if folder in saved.parents:
        return (f"--checkpoint {str(checkpoint)!r} is inside the output "
                f"folder {str(out)!r}, whose files each run rewrites; keep "
                f"it elsewhere")
    if saved in folder.parents:
        return (f"--out {str(out)!r} is inside --checkpoint "
                f"{str(checkpoint)!r}")
    return None


def resolve_run(checkpoint: Optional[Path], resume: bool,
                config: Optional[Path] = None, overrides: Sequence[str] = (),
                task: Optional[str] = None
                ) -> Tuple[Scenario, Optional[RunState]]:
    """The resume policy: a run's scenario and the state it continues.

    Without ``resume`` the run is fresh: the scenario of ``config``,
    ``overrides`` and ``task`` (as :func:`~roledrake.config.load_scenario`
    reads them), and a ``checkpoint`` to save into must not exist yet. With
    ``resume`` the checkpoint's scenario, with ``config`` and ``overrides``
    on top, continues its saved state: refused if the task or a field other
    than :data:`RESUMABLE_FIELDS` differs, or no episode is left.

    Returns:
        (scenario, saved state or None for a fresh run).

    Raises:
        CheckpointError: the checkpoint cannot be used so.
        ConfigError: the scenario is invalid.
    """
    if resume and checkpoint is None:
        raise CheckpointError("--resume needs --checkpoint PATH")
    if not resume:
        if checkpoint is not None and checkpoint.exists():
            raise CheckpointError(f"checkpoint {str(checkpoint)!r} exists; "
                                  f"pass --resume to continue it, or "
                                  f"remove it")
        return load_scenario(config, overrides, task=task), None
    state = load_checkpoint(checkpoint)
    saved_task = type(state.scenario.task)
    if task is not None and TASKS[task] is not saved_task:
        raise CheckpointError(f"resume mismatch: --task {task}, but the "
                              f"checkpoint's task is {saved_task.__name__}")
    scenario = load_scenario(config, overrides, base=state.scenario)
    mismatch = resume_mismatch(state, scenario)
    if mismatch:
        raise CheckpointError(f"resume mismatch: {mismatch}")
    check_q_table_shape(state, scenario, f"checkpoint {str(checkpoint)!r}")
    if state.episodes_done >= scenario.episodes:
        raise CheckpointError(f"nothing to resume: checkpoint "
                              f"{str(checkpoint)!r} has "
                              f"{state.episodes_done} of {scenario.episodes} "
                              f"episodes (pass --episodes N to run more)")
    return scenario, state


def run_state(scenario: Scenario, results: Sequence[EpisodeResult],
              q_table: np.ndarray) -> RunState:
    """The state of a run after ``results``."""
    return RunState(scenario=scenario,
                    episodes_done=len(results),
                    results=[result.summary() for result in results],
                    q_table=np.asarray(q_table, dtype=float))
