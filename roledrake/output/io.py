"""Files written whole or not at all, and sets of files written as one
(:class:`ResultSet`, with the folder's :data:`MANIFEST`)."""

from __future__ import annotations

import contextlib
import csv
import hashlib
import io
import json
import os
import shutil
import signal
import tempfile
import threading
from pathlib import Path
from typing import Dict, List, Optional, Union


def atomic_write_bytes(path: Union[str, Path], data: bytes) -> Path:
    """Writes ``data`` to a temporary file beside ``path``, fsyncs it,
    renames it over ``path`` and fsyncs the folder: a reader sees the old
    file or the new one, never a half-written one, and after a crash or a
    kill the old file is still there if the new one is not."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=path.parent,
                                         prefix=f".{path.name}.")
    try:
        # mkstemp makes the file private; give it the usual permissions.
        os.chmod(temporary, 0o666 & ~_umask())
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, path)
    except BaseException as error:
        os.unlink(temporary)
        if isinstance(error, OSError) and error.filename is None:
            # A failed write (ENOSPC, EIO) names no file: name the target.
            raise OSError(error.errno, error.strerror, str(path)) from None
        raise
    _fsync_folder(path.parent)
    return path


def _fsync_folder(folder: Path) -> None:
    """Makes a rename in ``folder`` durable."""
    handle = os.open(folder, os.O_RDONLY)
    try:
        os.fsync(handle)
    finally:
        os.close(handle)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def check_writable(folder: Union[str, Path], what: str) -> None:
    """Makes ``folder`` and refuses it, before anything runs, when a file
    cannot be written in it (``what`` names it in the message).

    Raises:
        ResultFileError: naming ``what``, the folder and the reason.
    """
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as error:
        raise ResultFileError(f"{what} {str(folder)!r} cannot be written "
                              f"({error.strerror})") from None


def atomic_write_text(path: Union[str, Path], text: str) -> Path:
    """:func:`atomic_write_bytes` for UTF-8 text."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def write_csv(path: Union[str, Path], rows: List[Dict[str, object]]) -> Path:
    """Rows of equal keys as CSV, with :func:`atomic_write_text`."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)
    return atomic_write_text(path, buffer.getvalue())


# The file of a result folder that lists the files roledrake wrote there.
MANIFEST = "manifest.json"
MANIFEST_FORMAT = 1
_STAGING_PREFIX = ".roledrake-set-"


class ResultFileError(ValueError):
    """A result file cannot be used; one line naming the file and why."""


def file_digest(path: Union[str, Path]) -> Dict[str, object]:
    """The manifest entry of a file: its size in bytes and SHA-256."""
    digest = hashlib.sha256()
    size = 0
    with open(path, "rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            digest.update(block)
            size += len(block)
    return {"bytes": size, "sha256": digest.hexdigest()}


def read_manifest(folder: Union[str, Path]
                  ) -> Optional[Dict[str, Dict[str, object]]]:
    """The files that :data:`MANIFEST` in ``folder`` lists, by name, each
    with its ``bytes`` and ``sha256``; None when the folder has no
    manifest (a folder roledrake did not write, or an older one's).

    Raises:
        ResultFileError: the manifest is not one roledrake wrote.
    """
    path = Path(folder) / MANIFEST
    if not path.is_file():
        return None

    def refuse(problem: str):
        raise ResultFileError(f"{path}: {problem}")

    try:
        data = json.loads(path.read_bytes().decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError) as error:
        refuse(f"is not JSON ({type(error).__name__})")
    if not isinstance(data, dict) or data.get("format") != MANIFEST_FORMAT:
        refuse(f"is not a roledrake manifest of format {MANIFEST_FORMAT}")
    files = data.get("files")
    if not isinstance(files, dict):
        refuse("has no 'files' mapping")
    for name, entry in files.items():
        if (not _plain_name(name) or not isinstance(entry, dict)
                or not isinstance(entry.get("sha256"), str)
                or type(entry.get("bytes")) is not int):
            refuse(f"entry {str(name)[:60]!r} is not a file name with its "
                   f"bytes and sha256")
    return files


def check_listed(folder: Union[str, Path], name: str,
                 manifest: Optional[Dict[str, Dict[str, object]]]) -> bool:
    """Whether ``folder/name`` is to be read: True when there is no
    manifest or it lists the file, False when the manifest does not list
    it (a file roledrake did not write with this set).

    Raises:
        ResultFileError: a listed file whose bytes differ from the
            manifest's (changed since, or left by an interrupted write).
    """
    if manifest is None:
        return True
    if name not in manifest:
        return False
    path = Path(folder) / name
    if path.is_file() and file_digest(path) != _digest_of(manifest[name]):
        raise ResultFileError(
            f"{path}: differs from the file {MANIFEST} lists (changed "
            f"since roledrake wrote it, or a write was cut off); rerun, or "
            f"delete {MANIFEST} to read the folder as it is")
    return True


def _digest_of(entry: Dict[str, object]) -> Dict[str, object]:
    return {"bytes": entry["bytes"], "sha256": entry["sha256"]}


def _plain_name(name) -> bool:
    return (isinstance(name, str) and name not in ("", ".", "..")
            and "/" not in name and "\0" not in name)


class ResultSet:
    """Writes the files of one result set into ``folder`` as one set.

    ::

        result_set = ResultSet(folder)
        with result_set as staging:          # a fresh temporary folder
            write_csv(staging / "runs.csv", rows)
            ...
        result_set.written    # the files in folder, by name
        result_set.removed    # the previous set's files removed

    The block writes into ``staging``, a new hidden folder inside
    ``folder`` (on the same file system, so that the files move by
    renaming). When the block ends normally, the set is committed: each
    file is renamed into ``folder`` (replacing a file of the same name),
    then :data:`MANIFEST` is written, listing every file of the folder's
    set with its size and SHA-256, then the files that the previous
    manifest listed and the new set does not hold are removed, unless
    they changed since (a file no manifest lists is never removed). The
    commit holds Ctrl-C and SIGTERM back until it is done, and a rename or
    the manifest's write that fails puts the previous files back (they
    are moved aside first). Only a kill (SIGKILL, power loss) inside the
    commit can leave new files beside the previous manifest; readers
    (:func:`check_listed`) then refuse them, as differing from it. When the block
    raises (an error, Ctrl-C), the staging folder is deleted and
    ``folder`` is left as it was: a command that keeps its completed work
    on Ctrl-C catches the interrupt and writes that work as a set of its
    own, marked partial in its files (``summary.json``). A failed write
    names the file in ``folder``, not the staging one.

    Args:
        folder: where the set goes (made if missing).
        add: add the files to the folder's set (replacing those of the same
            names) instead of replacing the whole set: what the previous
            manifest lists stays listed and is not removed
            (``roledrake evaluate`` adding its files to a run folder).
    """

    def __init__(self, folder: Union[str, Path], add: bool = False):
        self.folder = Path(folder)
        self.add = add
        self.staging: Optional[Path] = None
        self.written: Dict[str, Path] = {}
        self.removed: List[Path] = []

    def __enter__(self) -> Path:
        self.folder.mkdir(parents=True, exist_ok=True)
        self.staging = Path(tempfile.mkdtemp(dir=self.folder,
                                             prefix=_STAGING_PREFIX))
        return self.staging

    def __exit__(self, kind, error, trace) -> None:
        try:
            if error is None:
                with signals_deferred():
                    self._commit()
        except OSError as failure:
            raise self._as_target(failure) from None
        finally:
            shutil.rmtree(self.staging, ignore_errors=True)
        if isinstance(error, OSError) and self._as_target(error) is not error:
            raise self._as_target(error) from None

    def _as_target(self, error: OSError) -> OSError:
        """``error``, naming the file in ``folder`` rather than its staging
        copy."""
        name = error.filename
        if name is None or Path(name).parent != self.staging:
            return error
        return OSError(error.errno, error.strerror,
                       str(self.folder / Path(name).name))

    def _commit(self) -> None:
        try:
            previous = read_manifest(self.folder) or {}
        except ResultFileError:
            previous = {}   # unknown ownership: remove nothing
        entries = {}
        for path in sorted(self.staging.iterdir()):
            if not path.is_file() or path.name == MANIFEST:
                raise ValueError(f"{path.name}: a result set holds files "
                                 f"only, and not {MANIFEST}")
            _fsync_file(path)
            entries[path.name] = file_digest(path)
        # The previous files of the same names are moved aside first, so
        # that a failed rename or manifest write puts them back: the
        # folder then holds its previous set, whole.
        backup = Path(tempfile.mkdtemp(dir=self.folder,
                                       prefix=_STAGING_PREFIX + "old-"))
        moved = []   # (name, whether a previous file was moved aside)
        try:
            for name in entries:
                target = self.folder / name
                had = os.path.lexists(target)
                if had:
                    os.replace(target, backup / name)
                moved.append((name, had))
                os.replace(self.staging / name, target)
            _fsync_folder(self.folder)
            listed = ({name: _digest_of(entry)
                       for name, entry in previous.items()
                       if (self.folder / name).is_file()}
                      if self.add else {})
            listed.update(entries)
            atomic_write_text(self.folder / MANIFEST, json.dumps(
                {"format": MANIFEST_FORMAT, "files": listed}, indent=1,
                sort_keys=True) + "\n")
        except BaseException:
            for name, had in reversed(moved):
                target = self.folder / name
                if not (self.staging / name).exists() and os.path.lexists(
                        target):
                    os.unlink(target)       # the new file, moved in
                if had:
                    os.replace(backup / name, target)
            _fsync_folder(self.folder)
            raise
        finally:
            shutil.rmtree(backup, ignore_errors=True)
        self.written = {name: self.folder / name for name in entries}
        for name, entry in sorted(previous.items()):
            path = self.folder / name
            if (name not in listed and path.is_file()
                    and file_digest(path) == _digest_of(entry)):
                path.unlink()
                self.removed.append(path)
        if self.removed:
            _fsync_folder(self.folder)


def _fsync_file(path: Path) -> None:
    with open(path, "rb") as stream:
        os.fsync(stream.fileno())


_HELD = (signal.SIGINT, signal.SIGTERM)


@contextlib.contextmanager
def signals_deferred():
    """SIGINT and SIGTERM held back inside the block and handed, when it
    ends, to the handlers in place before (in the main thread; other
    threads cannot set handlers).

    Both handlers are put back before a held signal is acted on, and the
    signal is handed to its handler by calling it rather than raised again
    through the operating system (``signal.raise_signal``): where the
    handler before was not a Python one (SIG_DFL), re-raising kills the
    process by the signal; and a signal arriving while the handlers were
    put back one by one raised inside that loop, leaving the other
    signal's hold in place.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    received = []

    def hold(signum, frame):
        received.append(signum)

    previous = {}
    try:
        for signum in _HELD:
            previous[signum] = signal.signal(signum, hold)
        yield
    finally:
        for signum, handler in previous.items():
            # None: a handler installed outside Python; the default action
            # is the nearest Python can put back.
            signal.signal(signum, signal.SIG_DFL if handler is None
                          else handler)
    if received:
        signum = received[0]
        handler = previous.get(signum)
        if callable(handler):
            handler(signum, None)   # guard's: raises KeyboardInterrupt ...
        elif handler != signal.SIG_IGN:
            signal.raise_signal(signum)   # the default action, as unheld
