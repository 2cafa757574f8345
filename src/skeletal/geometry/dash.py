"""Dashes: a polyline cut into the pieces SVG's ``stroke-dasharray`` draws.

Lengths are measured along the polyline (its arc length), in its own units.
The pattern alternates dash and gap lengths starting with a dash; an odd
count is repeated once (SVG); ``offset`` shifts the start into the pattern
(negative values shift it back). A closed ring is dashed from its first
vertex round to it again, and a dash crossing that point is two pieces, as
SVG renderers draw it.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from skeletal.errors import InputError

#: Most dashes one polyline may be cut into.
MAX_DASHES = 200_000


def normal_pattern(pattern: Iterable[float]) -> tuple[float, ...]:
    """The pattern as SVG uses it: ``()`` (solid) when it is empty, has a negative or
    non-finite value or sums to zero; an odd count repeated to an even one."""
    values = tuple(float(v) for v in pattern)
    if not values or any(not math.isfinite(v) or v < 0 for v in values) or sum(values) <= 0:
        return ()
    return values * 2 if len(values) % 2 else values


def dash_polyline(points: np.ndarray, closed: bool, pattern: Iterable[float],
                  offset: float = 0.0) -> list[np.ndarray]:
    """The dashes of ``points`` ``(n, 2)`` as open polylines (each at least two points).

    A zero-length dash is a two-point polyline of coincident points (drawn
    as a dot by round or square caps, as SVG does). Raises ``InputError``
    past :data:`MAX_DASHES` dashes.
    """
    dashes = normal_pattern(pattern)
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if closed and len(pts) > 1:
        pts = np.vstack([pts, pts[:1]])
    if not dashes:
        return [pts] if len(pts) > 1 else []
    if len(pts) < 2:
        return []
    seg = np.hypot(*np.diff(pts, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    total = float(s[-1])
    period = float(sum(dashes))
    phase = float(offset) % period
    count = (total + phase) / period * len(dashes) / 2
    if count > MAX_DASHES:
        raise InputError(f"stroke-dasharray cuts a path of length {total:g} into about "
                         f"{count:,.0f} dashes; at most {MAX_DASHES:,} are drawn",
                         "stroke-dasharray")
    ends = np.cumsum(dashes)  # ends of dash, gap, dash, gap, ... within one period
    starts = ends - np.asarray(dashes)
    reps = int(math.ceil((total + phase) / period)) + 1
    base = np.arange(reps)[:, None] * period - phase
    a = (base + starts[0::2]).ravel()
    b = (base + ends[0::2]).ravel()
    keep = (b >= 0) & (a <= total) & ~((a == total) & (b > a) & (total > 0))
    a, b = np.clip(a[keep], 0.0, total), np.clip(b[keep], 0.0, total)
    out = []
    for lo, hi in zip(a.tolist(), b.tolist(), strict=True):
        out.append(_piece(pts, s, lo, hi))
    return out


def _piece(pts: np.ndarray, s: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """The part of the polyline between arc lengths ``lo <= hi``."""
    inside = np.flatnonzero((s > lo) & (s < hi))
    ends = np.interp([lo, hi], s, pts[:, 0]), np.interp([lo, hi], s, pts[:, 1])
    first, last = np.array([ends[0][0], ends[1][0]]), np.array([ends[0][1], ends[1][1]])
    return np.vstack([first, pts[inside], last])
