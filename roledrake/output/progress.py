"""A progress bar with ETA on a terminal, and nothing when the output is
not one (a log file, a pipe, a test); lines printed through it are kept
either way."""

from __future__ import annotations

import sys
from typing import Optional, TextIO

from tqdm import tqdm


class Progress:
    """A tqdm bar of ``total`` ``unit`` on ``stream`` (default stderr),
    shown only when ``stream`` is a terminal; a context manager.

    Args:
        total: the amount of work (episodes, or seconds of estimated
            compute).
        description: the label before the bar.
        unit: what ``total`` counts.
        stream: where the bar and the lines go.
    """

    def __init__(self, total: float, description: str,
                 unit: str = "episode", stream: Optional[TextIO] = None):
        self.stream = sys.stderr if stream is None else stream
        self.bar = tqdm(total=total, desc=description, unit=unit,
                        file=self.stream, disable=not self.stream.isatty(),
                        dynamic_ncols=True, leave=False)

    @property
    def shown(self) -> bool:
        """Whether the bar is drawn (the stream is a terminal)."""
        return not self.bar.disable

    def update(self, amount: float = 1) -> None:
        """Advances the bar by ``amount`` of ``unit``."""
        self.bar.update(amount)

    def write(self, line: str, stream: Optional[TextIO] = None) -> None:
        """Prints ``line`` on ``stream`` (default the bar's), above the bar
        (or alone when there is none)."""
        stream = self.stream if stream is None else stream
        if self.shown:
            self.bar.write(line, file=stream)
        else:
            print(line, file=stream, flush=True)

    def close(self) -> None:
        """Removes the bar."""
        self.bar.close()

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
