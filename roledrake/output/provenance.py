"""Where a result came from: versions, commit, command line, times, CPUs,
and the fingerprint of the code that made it."""

from __future__ import annotations

import datetime
import functools
import hashlib
import importlib.metadata
import os
import platform
import subprocess
import sys
from pathlib import Path
from typing import Dict, Optional, Sequence

# The installed roledrake package.
PACKAGE_DIR = Path(__file__).resolve().parent.parent


def version(distribution: str) -> Optional[str]:
    """The installed version of ``distribution`` (e.g. "drake"), or None."""
    try:
        return importlib.metadata.version(distribution)
    except importlib.metadata.PackageNotFoundError:
        return None


def tree_digest(folder: Path, salt: str = "") -> str:
    """SHA-256 of ``salt`` and of every Python file and model under
    ``folder`` (their relative paths and bytes)."""
    digest = hashlib.sha256(salt.encode())
    for path in sorted(folder.rglob("*")):
        if path.suffix in (".py", ".urdf", ".sdf", ".xml") and path.is_file():
            digest.update(str(path.relative_to(folder)).encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()


@functools.lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """The :func:`tree_digest` of the installed package, salted with
    Drake's version."""
    return tree_digest(PACKAGE_DIR, str(version("drake")))


def git_commit(folder: Path = PACKAGE_DIR) -> Optional[str]:
    """The commit of the checkout holding ``folder``, with "-dirty" when
    tracked files differ from it; None outside a git checkout (e.g. an
    installed wheel) or without git."""
    def git(*args: str) -> str:
        return subprocess.run(["git", "-C", str(folder), *args],
                              capture_output=True, text=True, check=True,
                              timeout=10).stdout.strip()
    try:
        commit = git("rev-parse", "HEAD")
        dirty = git("status", "--porcelain", "--untracked-files=no")
    except (OSError, subprocess.SubprocessError):
        return None
    return commit + ("-dirty" if dirty else "")


def now() -> str:
    """The current UTC time, ISO 8601 to the second."""
    return datetime.datetime.now(datetime.timezone.utc).isoformat(
        timespec="seconds")


def provenance(started: str, argv: Optional[Sequence[str]] = None
               ) -> Dict[str, object]:
    """Provenance of a result made from ``started`` (:func:`now`) until
    now, by the command line ``argv`` (default: this process's)."""
    return {
        "roledrake": version("roledrake"),
        "drake": version("drake"),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "git_commit": git_commit(),
        "command": list(sys.argv if argv is None else argv),
        "started": started,
        "ended": now(),
        "cpu_count": os.cpu_count(),
    }
