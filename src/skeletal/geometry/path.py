"""Path geometry: subpaths of straight lines and cubic Béziers.

Every segment is stored as a cubic (lines by exact degree elevation), so one
evaluation formula and one affine transform serve all segments, while the
``kinds`` flags keep straight parts exact when flattening.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

LINE = 0
CUBIC = 1


def _readonly(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Subpath:
    """One connected run of segments.

    ``start`` is ``(2,)``; ``kinds`` is ``(n,)`` int8 (``LINE`` or ``CUBIC``);
    ``ctrl`` is ``(n, 3, 2)`` holding each segment's ``(c1, c2, end)``; a line
    from ``p0`` to ``p1`` stores ``(p0 + d/3, p0 + 2d/3, p1)`` with ``d = p1 - p0``.
    A closed subpath ends exactly at ``start`` (the closing line is explicit).
    """

    start: np.ndarray
    kinds: np.ndarray
    ctrl: np.ndarray
    closed: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _readonly(np.array(self.start, dtype=np.float64)))
        object.__setattr__(self, "kinds", _readonly(np.array(self.kinds, dtype=np.int8)))
        ctrl = np.array(self.ctrl, dtype=np.float64).reshape(-1, 3, 2)
        object.__setattr__(self, "ctrl", _readonly(ctrl))

    @property
    def segment_count(self) -> int:
        return len(self.kinds)

    def nodes(self) -> np.ndarray:
        """The ``(n+1, 2)`` on-curve points: start, then every segment's end."""
        return np.vstack([self.start[None, :], self.ctrl[:, 2, :]])

    def cubics(self) -> np.ndarray:
        """All segments as ``(n, 4, 2)`` cubic control polygons."""
        p0 = self.nodes()[:-1]
        return np.concatenate([p0[:, None, :], self.ctrl], axis=1)

    def transformed(self, matrix: npt.ArrayLike) -> Subpath:
        """Apply a 2x3 affine ``[[a, c, e], [b, d, f]]`` (exact for lines and cubics)."""
        m = np.asarray(matrix, dtype=np.float64)
        lin, off = m[:, :2], m[:, 2]
        return Subpath(self.start @ lin.T + off, self.kinds, self.ctrl @ lin.T + off, self.closed)

    @staticmethod
    def polyline(points: npt.ArrayLike, closed: bool = False) -> Subpath:
        """A subpath of straight lines through ``points`` (``(n, 2)``, n ≥ 1)."""
        p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        if closed and len(p) > 1 and not np.array_equal(p[0], p[-1]):
            p = np.vstack([p, p[:1]])
        return Subpath(p[0], np.zeros(len(p) - 1, np.int8), line_ctrl(p[:-1], p[1:]), closed)


def line_ctrl(p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
    """Control points ``(n, 3, 2)`` of straight segments ``p0 → p1`` as exact cubics."""
    d = p1 - p0
    return np.stack([p0 + d / 3.0, p0 + 2.0 * d / 3.0, p1], axis=1)


Path = tuple[Subpath, ...]
