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
        ``start <= t < stop`` (defaults 0 and the duration). Raises ``ValueError``
        past :data:`MAX_FRAMES` frames."""
        fps = self.fps if fps is None else fps
        count = frame_count(self.duration, fps)
        if count > MAX_FRAMES:
            raise ValueError(f"{self.duration:g} s at {fps:g} fps is {count} frames, more "
                             f"than {MAX_FRAMES}")
        first = 0 if start is None else max(0, math.ceil(start * fps - _COUNT_SLACK))
        end = count if stop is None else min(count, math.ceil(stop * fps - _COUNT_SLACK))
        return [(k, k / fps) for k in range(first, end)]


def frame_count(duration: float, fps: float) -> int:
    """``⌊duration · fps⌋`` (with a little slack for rounding)."""
    return int(math.floor(duration * fps + _COUNT_SLACK))
