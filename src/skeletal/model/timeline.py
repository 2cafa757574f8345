"""A document's timeline (DESIGN §7): how long it runs and how many frames a second."""

from __future__ import annotations

import math
from dataclasses import dataclass

#: Most frames one timeline may hold (an hour at 60 frames a second is 216,000).
MAX_FRAMES = 100_000
#: Slack when counting frames, so that 2.1 s at 10 fps is 21 frames despite rounding.
_COUNT_SLACK = 1e-9


@dataclass(frozen=True)
class Timeline:
    """``duration`` in seconds (> 0) and ``fps`` frames per second (> 0).

    Frame ``k`` shows time ``t = k / fps``; there are ``⌊duration · fps⌋``
    frames (``t`` from 0 up to, not including, ``duration``, so that a looping
    animation does not show its first picture twice).
    """

    duration: float
    fps: float

    @property
    def frame_count(self) -> int:
        return frame_count(self.duration, self.fps)

    def frames(self, fps: float | None = None, start: float | None = None,
               stop: float | None = None) -> list[tuple[int, float]]:
        """``(k, t)`` of every frame at ``fps`` (default the timeline's) with
        ``start <= t < stop`` (defaults 0 and the duration)."""
        fps = self.fps if fps is None else fps
        stop = self.duration if stop is None else min(stop, self.duration)
        start = 0.0 if start is None else start
        out = []
        for k in range(frame_count(self.duration, fps)):
            t = k / fps
            if t >= stop - _COUNT_SLACK / fps:
                break
            if t >= start - _COUNT_SLACK / fps:
                out.append((k, t))
        return out


def frame_count(duration: float, fps: float) -> int:
    """``⌊duration · fps⌋`` (with a little slack for rounding)."""
    return int(math.floor(duration * fps + _COUNT_SLACK))
