"""Point runs laid end to end, for :mod:`skeletal.geometry.fit`: gathering the points of
many runs into one array, and the segmented reductions and polynomial evaluation
every fitting stage shares.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

#: A run whose fit misses by a factor ``f`` is cut into ``⌊SPLIT·f^(1/4)⌋`` pieces
#: of equal arc length when that is three or more, else at its worst point.
SPLIT = 0.8


class Gather(NamedTuple):
    """The points of runs ``a_r..b_r`` laid end to end.

    ``idx`` holds their indices into the point arrays, ``rid`` the run of each,
    and run ``r`` occupies positions ``start[r]`` to ``stop[r] - 1``.
    """

    idx: np.ndarray
    rid: np.ndarray
    start: np.ndarray
    stop: np.ndarray


def gather(a: np.ndarray, b: np.ndarray) -> Gather:
    size = b - a + 1
    stop = np.cumsum(size)
    start = stop - size
    idx = np.arange(stop[-1]) + np.repeat(a - start, size)
    return Gather(idx, np.repeat(np.arange(len(a)), size), start, stop)


class Points(NamedTuple):
    """All rings' points end to end: ``p`` ``(m, 2)``, its columns ``x`` and ``y``, and
    ``arc``, the length along the ring's polyline up to each point."""

    p: np.ndarray
    x: np.ndarray
    y: np.ndarray
    arc: np.ndarray


def argmax_by(v: np.ndarray, grp: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For ``grp`` sorted: its distinct values and, for each, the position of its largest ``v``."""
    head = np.flatnonzero(np.r_[True, grp[1:] != grp[:-1]])
    size = np.diff(np.r_[head, len(v)])
    top = np.maximum.reduceat(v, head)
    hit = np.flatnonzero(v >= np.repeat(top, size))
    which = np.repeat(np.arange(len(head)), size)[hit]
    firsts = np.r_[True, which[1:] != which[:-1]]
    pos = head.copy()
    pos[which[firsts]] = hit[firsts]
    return grp[head], pos


def horner(K: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Points ``(x, y)`` at ``t`` of the cubics with local power coefficients ``K``."""
    return (t * (K[0] + t * (K[2] + t * K[4])), t * (K[1] + t * (K[3] + t * K[5])))
