"""Result files of oracle searches, kept so that a search runs once.

A file is named by a key: the SHA-256 of what decides the search's
numbers (its training scenarios as YAML, the search and its actions) and
of roledrake's own code and Drake's version, so that a change of either
makes a new file instead of reusing a stale one. Files live in
``$ROLEDRAKE_CACHE/oracle/`` (default ``~/.cache/roledrake/oracle/``),
one strict JSON object each, written atomically; a file that cannot be
read as one is ignored and written anew.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Optional

from roledrake.output.io import atomic_write_text
from roledrake.output.provenance import code_fingerprint


def folder() -> Path:
    """Where the result files live."""
    root = os.environ.get("ROLEDRAKE_CACHE")
    base = (Path(root) if root else
            Path(os.path.expanduser("~")) / ".cache" / "roledrake")
    return base / "oracle"


def key(*parts) -> str:
    """The key of a search described by JSON-able ``parts``."""
    text = json.dumps([code_fingerprint(), *parts], sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def path(search_key: str) -> Path:
    """The file of ``search_key``."""
    return folder() / f"{search_key}.json"


def read(search_key: str) -> Optional[dict]:
    """The stored search, or None (no file, or not a search's file)."""
    try:
        stored = json.loads(path(search_key).read_text())
    except (OSError, ValueError):
        return None
    needed = ("train", "best_fixed", "oracle", "compute_time", "held_out")
    if not isinstance(stored, dict) or any(k not in stored for k in needed):
        return None
    return stored


def write(search_key: str, stored: dict) -> Path:
    """Keeps ``stored`` under ``search_key`` (atomically)."""
    target = path(search_key)
    target.parent.mkdir(parents=True, exist_ok=True)
    return atomic_write_text(target, json.dumps(stored, allow_nan=False,
                                                indent=1) + "\n")
