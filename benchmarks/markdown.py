"""Markdown for the benchmark's report: the machine's lines, table cells,
and the block of docs/report.md that the output replaces."""

from __future__ import annotations

import contextlib
import os
import platform
import subprocess
from importlib.metadata import version
from pathlib import Path
from typing import List, Optional

import numpy as np

from roledrake.output.io import atomic_write_text

# The benchmark's part of docs/report.md lies between these lines.
BEGIN = "<!-- benchmark output begins -->"
END = "<!-- benchmark output ends -->"


def machine() -> List[str]:
    """Lines naming the machine and the software."""
    cpu = platform.processor() or "unknown CPU"
    with contextlib.suppress(OSError, subprocess.SubprocessError):
        for line in subprocess.run(["lscpu"], capture_output=True,
                                   text=True, check=True).stdout.splitlines():
            if line.startswith("Model name:"):
                cpu = line.split(":", 1)[1].strip()
    load = os.getloadavg()
    return [f"- CPU: {cpu}, {os.cpu_count()} logical CPUs "
            f"(load average at the end {load[0]:.2f}, {load[1]:.2f}, "
            f"{load[2]:.2f})",
            f"- Python {platform.python_version()}, drake "
            f"{version('drake')}, numpy {np.__version__}, roledrake "
            f"{version('roledrake')}"]


def cell(value: Optional[float]) -> str:
    return "–" if value is None else f"{value:.1f}"



def replace_between_markers(path: Path, text: str) -> None:
    """Puts ``text`` between the BEGIN and END lines of ``path``."""
    document = path.read_text()
    head, found, rest = document.partition(BEGIN)
    _, found_end, tail = rest.partition(END)
    if not (found and found_end):
        raise ValueError(f"{path}: needs the lines {BEGIN} and {END}")
    atomic_write_text(path, f"{head}{BEGIN}\n{text}\n{END}{tail}")
