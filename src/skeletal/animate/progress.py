"""A progress bar on stderr, shown only when stderr is a terminal."""

from __future__ import annotations

import sys
import time

#: Characters of the bar itself.
WIDTH = 30
#: Least time between redraws, in seconds.
_REDRAW = 0.1


class Progress:
    """``with Progress(total) as bar: bar.advance()``; silent unless ``stream`` is a tty."""

    def __init__(self, total: int, label: str = "frames", stream=None):
        self.total, self.label, self.done = total, label, 0
        self.stream = sys.stderr if stream is None else stream
        isatty = getattr(self.stream, "isatty", None)
        self.shown = bool(isatty and isatty())
        self._last = 0.0

    def __enter__(self) -> Progress:
        self._draw(force=True)
        return self

    def advance(self, n: int = 1) -> None:
        self.done += n
        self._draw(force=self.done >= self.total)

    def _draw(self, force: bool = False) -> None:
        now = time.monotonic()
        if not self.shown or (not force and now - self._last < _REDRAW):
            return
        self._last = now
        filled = WIDTH * self.done // max(self.total, 1)
        bar = "#" * filled + "-" * (WIDTH - filled)
        self.stream.write(f"\r[{bar}] {self.done}/{self.total} {self.label}")
        self.stream.flush()

    def __exit__(self, *exc) -> None:
        if self.shown:
            self.stream.write("\n")
            self.stream.flush()
