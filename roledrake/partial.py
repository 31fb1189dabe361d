"""Work kept across interrupts: the completed runs of a bench, a
reproduction or an evaluation, kept in a partial folder that ``--resume``
continues.

A command runs its work on an executor wrapped by :meth:`PartialStore.
executor`. A *unit* is one call submitted to it; its identity is the
SHA-256 of the function's name and of its arguments (scenario YAML,
Q-tables, seeds: everything a run depends on, its randomness included),
so a kept result can stand only for the very call that made it. Each
result is written, as it arrives, to ``<identity>.npz`` in the folder
(``allow_pickle=False``; floats as JSON, which reads them back bit for
bit; arrays with their dtype and shape), and listed in the folder's
``manifest.json`` (:mod:`roledrake.output.io`'s format), which also marks the
folder partial and holds the command and its settings. A resumed command
makes the same calls: a kept one returns its stored result at once, so
the resumed output is the uninterrupted one's, bit for bit.
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib
import io
import json
import shlex
import sys
import threading
from concurrent.futures import Executor, Future
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence

import numpy as np

from roledrake.guard import EXIT_FAILURE, Terminated, interruption
from roledrake.output.io import (MANIFEST, MANIFEST_FORMAT, ResultFileError,
                                 atomic_write_bytes, atomic_write_text,
                                 check_listed, file_digest, read_manifest,
                                 signals_deferred)
from roledrake.output.provenance import code_fingerprint
from roledrake.sweep import pool_size

# The partial folder inside a bench's or a reproduction's output folder.
PARTIAL = "partial"
_MISSING = object()


class PartialError(ValueError):
    """A partial folder cannot be used as asked; one line saying why."""


def _plain(value, arrays: List[np.ndarray]):
    """``value`` as JSON-able data, its arrays appended to ``arrays``."""
    if isinstance(value, (np.ndarray, np.generic)):
        if value.dtype.hasobject:
            raise TypeError("an array of Python objects")
        arrays.append(np.asarray(value))
        return {"~a": len(arrays) - 1,
                "scalar": isinstance(value, np.generic)}
    if value is None or type(value) in (bool, int, float, str):
        return value
    if isinstance(value, (tuple, list)):
        items = [_plain(item, arrays) for item in value]
        return {"~t": items} if isinstance(value, tuple) else items
    if isinstance(value, dict):
        return {"~d": [[_plain(key, arrays), _plain(item, arrays)]
                       for key, item in value.items()]}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        kind = type(value)
        return {"~c": f"{kind.__module__}:{kind.__qualname__}",
                "fields": {field.name: _plain(getattr(value, field.name),
                                              arrays)
                           for field in dataclasses.fields(value)
                           if field.init}}
    raise TypeError(f"a {type(value).__name__}")


def _restore(data, arrays: Sequence[np.ndarray]):
    """The value :func:`_plain` made ``data`` of."""
    if isinstance(data, list):
        return [_restore(item, arrays) for item in data]
    if not isinstance(data, dict):
        return data
    if "~a" in data:
        array = arrays[data["~a"]]
        return array[()] if data["scalar"] else array
    if "~t" in data:
        return tuple(_restore(item, arrays) for item in data["~t"])
    if "~d" in data:
        return {_restore(key, arrays): _restore(item, arrays)
                for key, item in data["~d"]}
    module, name = data["~c"].split(":")
    kind = (getattr(importlib.import_module(module), name, None)
            if module.startswith("roledrake.") else None)
    if not dataclasses.is_dataclass(kind):
        raise ValueError(f"{data['~c']} is not a roledrake result")
    return kind(**{key: _restore(item, arrays)
                   for key, item in data["fields"].items()})


def unit_identity(fn: Callable, args: tuple, kwargs: dict
                  ) -> Optional[str]:
    """The identity of the call ``fn(*args, **kwargs)``, or None when it
    cannot be kept (a function without a name, an argument that is not
    plain data)."""
    name = getattr(fn, "__qualname__", None)
    if name is None:
        return None
    arrays: List[np.ndarray] = []
    try:
        text = json.dumps([f"{fn.__module__}.{name}",
                           _plain(args, arrays), _plain(kwargs, arrays)])
    except TypeError:
        return None
    digest = hashlib.sha256(text.encode())
    for array in arrays:
        digest.update(f"{array.dtype.str}{array.shape}".encode())
        digest.update(np.ascontiguousarray(array).tobytes())
    return digest.hexdigest()[:32]


def encode_unit(value) -> bytes:
    """The bytes of a unit file holding ``value``."""
    arrays: List[np.ndarray] = []
    text = json.dumps(_plain(value, arrays))
    buffer = io.BytesIO()
    np.savez(buffer, value=np.frombuffer(text.encode(), dtype=np.uint8),
             **{f"a{index}": array for index, array in enumerate(arrays)})
    return buffer.getvalue()


def decode_unit(data: bytes):
    """The value :func:`encode_unit` wrote."""
    with np.load(io.BytesIO(data), allow_pickle=False) as stored:
        arrays = [stored[f"a{index}"] for index in range(len(stored) - 1)]
        return _restore(json.loads(bytes(stored["value"]).decode()), arrays)


def _code() -> str:
    return code_fingerprint()[:16]


class PartialStore:
    """The partial folder of one command.

    Args:
        folder: the partial folder (made at the first kept unit).
        command: the command's name ("bench").
        settings: what the command computes, by option (JSON-able); a
            resume must give the same, and the same code.
        resume: continue the folder's units; else the folder must not
            hold any.

    Raises:
        PartialError: a fresh command on a folder holding units, a resume
            of nothing, or of another command, settings or code.
    """

    def __init__(self, folder: Path, command: str,
                 settings: Dict[str, object], resume: bool):
        self.folder, self.command = Path(folder), command
        self.settings, self.code = json.loads(json.dumps(settings)), _code()
        self._lock = threading.Lock()
        self._closed = False
        self._files: Dict[str, Dict[str, object]] = {}
        saved = self._saved()
        if saved is None:
            if resume:
                raise PartialError(f"nothing to resume: {str(self.folder)!r} "
                                   f"holds no interrupted {command}")
            return
        if not resume:
            raise PartialError(
                f"{str(self.folder)!r} holds the completed runs of an "
                f"interrupted {saved.get('command')}; continue it with "
                f"--resume, or delete that folder to start over")
        self._check(saved)
        self._files = dict(saved["files"])

    def _saved(self) -> Optional[dict]:
        files = read_manifest(self.folder)
        if files is None:
            return None
        saved = json.loads((self.folder / MANIFEST).read_text())
        if saved.get("partial") is not True:
            raise PartialError(f"{str(self.folder / MANIFEST)!r} is not a "
                               f"partial folder's; move it elsewhere")
        return {**saved, "files": files}

    def _check(self, saved: dict) -> None:
        where = f"resume mismatch: {str(self.folder)!r} holds"
        if saved.get("command") != self.command:
            raise PartialError(f"{where} an interrupted "
                               f"{saved.get('command')}, not {self.command}")
        before = saved.get("settings") or {}
        for key in dict.fromkeys([*self.settings, *before]):
            if before.get(key) != self.settings.get(key):
                raise PartialError(
                    f"{where} a {self.command} with {key} "
                    f"{before.get(key)!r}, not {self.settings.get(key)!r}")
        if saved.get("code") != self.code:
            raise PartialError(f"{where} runs made by another roledrake or "
                               f"Drake version; delete it to start over")

    def __len__(self) -> int:
        return len(self._files)

    def get(self, identity: str):
        """The kept result of a unit, or ``_MISSING``."""
        name = f"{identity}.npz"
        with self._lock:
            if not check_listed(self.folder, name, self._files):
                return _MISSING
        path = self.folder / name
        if not path.is_file():
            return _MISSING
        try:
            return decode_unit(path.read_bytes())
        except (ValueError, KeyError, TypeError, OSError) as error:
            raise ResultFileError(f"{path}: not a kept run ({error}); "
                                  f"delete it to run it again") from None

    def put(self, identity: str, value) -> None:
        """Keeps ``value`` as the result of a unit (ignored once closed)."""
        try:
            data = encode_unit(value)
        except TypeError:
            return   # not plain data: it runs again on a resume
        with self._lock:
            if self._closed:
                return
            try:
                path = atomic_write_bytes(self.folder / f"{identity}.npz",
                                          data)
                self._files[path.name] = file_digest(path)
                atomic_write_text(self.folder / MANIFEST, json.dumps(
                    {"format": MANIFEST_FORMAT, "partial": True,
                     "command": self.command, "settings": self.settings,
                     "code": self.code, "files": self._files},
                    indent=1, sort_keys=True) + "\n")
            except OSError:
                self._files.pop(f"{identity}.npz", None)
                # A full disk: the command goes on, keeping no more (this
                # runs in the executor's thread, which cannot report it).
                self._closed = True

    def close(self) -> int:
        """Keeps nothing more; returns the number of units kept."""
        with self._lock:
            self._closed = True
            return len(self._files)

    def discard(self) -> None:
        """Removes the folder's unit files that its manifest lists,
        unchanged, then the manifest, then the folder if nothing else is
        left in it (never a file it does not list)."""
        with signals_deferred(), self._lock:
            self._closed = True
            for name, entry in self._files.items():
                path = self.folder / name
                if path.is_file() and file_digest(path) == entry:
                    path.unlink()
            (self.folder / MANIFEST).unlink(missing_ok=True)
            try:
                self.folder.rmdir()
            except OSError:
                pass   # absent, or holding files of someone else's

    def executor(self, executor: Executor) -> Executor:
        """``executor``, keeping each unit's result and answering a kept
        unit from the folder."""
        return _KeepingExecutor(executor, self)

    def run(self, work: Callable[[], object], argv: Sequence[str]) -> int:
        """Runs the command's ``work``; 0 when it ends, and the folder is
        discarded. On Ctrl-C or SIGTERM with units kept, prints one line
        naming them and the command line ``argv`` that resumes, and
        returns the exit status 2."""
        try:
            work()
        except (KeyboardInterrupt, Terminated) as error:
            kept = self.close()
            if not kept:
                raise
            again = [*argv, *(["--resume"] if "--resume" not in argv
                              else [])]
            print(f"roledrake: error: {interruption(error)}; the {kept} "
                  f"runs completed are kept in {self.folder}, marked "
                  f"partial; continue with: {shlex.join(again)}",
                  file=sys.stderr, flush=True)
            return EXIT_FAILURE
        self.discard()
        return 0


class _KeepingExecutor(Executor):
    """Submits to ``executor`` the units the store does not hold and keeps
    their results; a kept unit's future is done at once."""

    def __init__(self, executor: Executor, store: PartialStore):
        self._executor, self._store = executor, store
        self._max_workers = pool_size(executor)

    def submit(self, fn, /, *args, **kwargs) -> Future:
        identity = unit_identity(fn, args, kwargs)
        if identity is not None:
            kept = self._store.get(identity)
            if kept is not _MISSING:
                future: Future = Future()
                future.set_result(kept)
                return future
        future = self._executor.submit(fn, *args, **kwargs)
        if identity is not None:
            future.add_done_callback(lambda done: _keep(self._store,
                                                        identity, done))
        return future


def _keep(store: PartialStore, identity: str, future: Future) -> None:
    if not future.cancelled() and future.exception() is None:
        store.put(identity, future.result())
