"""Ring preparation for curve fitting (step 1 of :mod:`skeletal.geometry.fit`): merged
repeats, corners, sharp kinks, long straight edges and tangent estimates.

Units are those of the points.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from skeletal.errors import InputError


class Ring(NamedTuple):
    """A ring ready for fitting: its points (a closed ring repeats its first point
    at the end), the length along it up to each, and its runs ``p[a..b]`` with
    end tangents (NaN: estimate)."""

    p: np.ndarray
    arc: np.ndarray
    closed: bool
    a: np.ndarray
    b: np.ndarray
    t0: np.ndarray
    t1: np.ndarray


def check_points(points: npt.ArrayLike) -> np.ndarray:
    """``points`` as a float ``(m, 2)`` array; :class:`InputError` if empty or not finite."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if not len(p):
        raise InputError("a ring needs at least one point", "points")
    if not np.all(np.isfinite(p)):
        raise InputError("ring points must be finite", "points")
    return p


def prepare_ring(points: npt.ArrayLike, closed: bool, tolerance: float,
                 corner_angle: float) -> Ring:
    p = check_points(points)
    p = _dedupe(p, closed, 1e-9 * tolerance)
    closed = bool(closed)
    if len(p) == 1:
        empty = np.zeros(0, np.intp)
        return Ring(p, np.zeros(1), closed, empty, empty, np.zeros((0, 2)), np.zeros((0, 2)))
    breaks, smooth_dir = _breaks(p, closed, np.radians(corner_angle), tolerance)
    if closed:
        if not len(breaks):
            t = mid_tangents(p[-1:], p[:1], p[1:2])
            p = np.vstack([p, p[:1]])
            return Ring(p, _arc(p), True, np.array([0]), np.array([len(p) - 1]), t, t.copy())
        shift = int(breaks[0])
        p = np.roll(p, -shift, axis=0)
        smooth_dir = np.roll(smooth_dir, -shift, axis=0)
        breaks = np.append(breaks - shift, len(p))
        p = np.vstack([p, p[:1]])
        smooth_dir = np.vstack([smooth_dir, smooth_dir[:1]])
    a, b = breaks[:-1], breaks[1:]
    return Ring(p, _arc(p), closed, a, b, smooth_dir[a], smooth_dir[b])


def _arc(p: np.ndarray) -> np.ndarray:
    d = np.diff(p, axis=0)
    return np.concatenate([[0.0], np.cumsum(np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]))])


def _dedupe(p: np.ndarray, closed: bool, eps: float) -> np.ndarray:
    keep = np.ones(len(p), bool)
    keep[1:] = np.hypot(*(p[1:] - p[:-1]).T) > eps
    p = p[keep]
    if closed:
        while len(p) > 1 and np.hypot(*(p[-1] - p[0])) <= eps:
            p = p[:-1]
    return p


def _breaks(p: np.ndarray, closed: bool, corner: float,
            tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Break vertices (sorted) and, per vertex, the tangent a curve must take there (or NaN)."""
    n = len(p)
    edges = (np.roll(p, -1, axis=0) - p) if closed else (p[1:] - p[:-1])
    length = np.hypot(*edges.T)
    unit = edges / length[:, None]
    e = len(edges)
    # turn[i]: angle between the edge into vertex i and the edge out of it.
    turn = np.zeros(n)
    if closed:
        turn = _angle(np.roll(unit, 1, axis=0), unit)
        neigh = np.maximum(np.roll(turn, 1), np.roll(turn, -1))
        # long[j]: edge j is much longer than one of its neighbours.
        nb = np.minimum(np.roll(length, 1), np.roll(length, -1))
        long_edge = length > 4.0 * nb if e > 2 else np.zeros(e, bool)
    else:
        neigh = np.full(n, np.inf)
        if n > 2:
            turn[1:-1] = _angle(unit[:-1], unit[1:])
            neigh[1:-1] = np.maximum(turn[:-2], turn[2:])
        nb = np.full(e, np.inf)
        if e > 1:
            nb[1:] = length[:-1]
            nb[:-1] = np.minimum(nb[:-1], length[1:])
        long_edge = length > 4.0 * nb
    is_corner = (turn > corner) | ((turn >= np.radians(15.0)) & (turn >= 3.0 * neigh))
    if not closed:
        is_corner[[0, -1]] = True
    # A long edge ends a run only where a curve leaving its end vertex along the
    # neighbouring edge, at the turn θ there, and bending back onto it would
    # stray from it by about L·θ/4 > tol (sin θ, capped at 90°, stands for θ).
    sin_turn = np.sin(np.minimum(turn, np.pi / 2))
    # vertex i starts edge i and ends edge i-1.
    starts_long = np.zeros(n, bool)
    ends_long = np.zeros(n, bool)
    starts_long[:e] = long_edge & (length * sin_turn[:e] > 4.0 * tol)
    if closed:
        ends_long = np.roll(long_edge, 1) & (np.roll(length, 1) * sin_turn > 4.0 * tol)
    else:
        ends_long[1:] = long_edge & (length * sin_turn[1:] > 4.0 * tol)
    brk = is_corner | starts_long | ends_long
    smooth_dir = np.full((n, 2), np.nan)
    soft = ~is_corner & (turn < np.radians(10.0))
    # A curve leaving vertex i after a long edge i-1 continues its direction;
    # a curve arriving at vertex i before a long edge i leaves along it.
    into = soft & ends_long & ~starts_long
    out = soft & starts_long & ~ends_long
    prev_unit = np.roll(unit, 1, axis=0) if closed else np.vstack([unit[:1], unit])[:n]
    smooth_dir[into] = prev_unit[into]
    smooth_dir[out] = unit[np.flatnonzero(out) % e]
    return np.flatnonzero(brk), smooth_dir


def _angle(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Unsigned angle (radians) between unit vectors ``u`` and ``v`` row by row."""
    cross = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    angle: np.ndarray = np.arctan2(np.abs(cross), np.einsum("ij,ij->i", u, v))
    return angle


def mid_tangents(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Unit tangents at ``b`` of the parabolas through ``a, b, c`` (chord-length parameters)."""
    ab, ac = b - a, c - a
    d1, d2 = np.hypot(*ab.T), np.hypot(*(c - b).T)
    t = ((d2 - d1) / (d1 * d2))[:, None] * ab + (d1 / (d2 * (d1 + d2)))[:, None] * ac
    return units(t, ac)


def end_tangents(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Unit tangents at ``a`` leaving towards ``b`` (parabolas through ``a, b, c``)."""
    ab, ac = b - a, c - a
    chord = units(ab, ab)
    d1, d2 = np.hypot(*ab.T), np.hypot(*(c - b).T)
    t = ((d1 + d2) / (d1 * d2))[:, None] * ab - (d1 / (d2 * (d1 + d2)))[:, None] * ac
    t = units(t, chord)
    # A parabola through a kinked triple can point far off; keep the chord then.
    keep = np.einsum("ij,ij->i", t, chord) > np.cos(np.radians(30.0))
    return np.where(keep[:, None], t, chord)


def units(v: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """Rows of ``v`` scaled to unit length (rows of ``fallback`` where ``v`` has none)."""
    with np.errstate(invalid="ignore", over="ignore"):
        n = np.hypot(*v.T)
        bad = ~(np.isfinite(n) & (n > 0))
        if bad.any():
            v = np.where(bad[:, None], fallback, v)
            n = np.hypot(*v.T)
        unit: np.ndarray = v / n[:, None]
        return unit
