"""A plain-text progress bar on stderr, shown only on a terminal."""

from __future__ import annotations

import sys
import time
from typing import Optional, TextIO

__all__ = ["Progress"]


class Progress:
    """``with Progress(total, "detecting") as bar: ... bar.advance()``.

    Draws ``detecting [#####.....] 12/40  3.1 s`` on one line, redrawn in
    place; silent when ``quiet`` or when the stream is not a terminal."""

    WIDTH = 30

    def __init__(self, total: int, label: str, quiet: bool = False, stream: Optional[TextIO] = None) -> None:
        self.total, self.label, self.done = total, label, 0
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = not quiet and total > 0 and bool(getattr(self.stream, "isatty", lambda: False)())
        self.start = time.perf_counter()

    def _draw(self) -> None:
        filled = self.WIDTH * self.done // max(self.total, 1)
        bar = "#" * filled + "." * (self.WIDTH - filled)
        elapsed = time.perf_counter() - self.start
        self.stream.write(f"\r{self.label} [{bar}] {self.done}/{self.total}  {elapsed:.1f} s")
        self.stream.flush()

    def advance(self, n: int = 1) -> None:
        self.done += n
        if self.enabled:
            self._draw()

    def __enter__(self) -> "Progress":
        if self.enabled:
            self._draw()
        return self

    def __exit__(self, *exc) -> None:
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()
