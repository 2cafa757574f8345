"""Subpaths to polylines within a tolerance, with the corners marked (DESIGN §2.3).

Straight segments stay exact (no interior points). Each cubic is cut into
``n = ceil(sqrt(max|B''| / (8 tolerance)))`` equal parameter pieces (see
:func:`skeletal.geometry.bezier.uniform_piece_counts`): the Hausdorff distance
between curve and polyline is then at most ``tolerance``, in coordinate units.
"""

from __future__ import annotations

import functools
import math
import os
import types
from collections.abc import Iterable

import numpy as np

from skeletal.compiled import NO_JIT, use_compiled
from skeletal.errors import GeometryError, InputError
from skeletal.geometry.bezier import MAX_PIECES, end_directions, uniform_piece_counts
from skeletal.geometry.path import LINE, Subpath
from skeletal.limits import charge

#: Junctions whose tangent directions differ by more than this (radians) are corners.
CORNER_ANGLE = 1e-4
#: Control-point differences below this fraction of the coordinates' magnitude are rounding noise.
DEGENERATE = 1e-13
#: Segment count from which the compiled flattening is used before numba is loaded
#: (:func:`skeletal.compiled.use_compiled`; once it is, every subpath is flattened
#: compiled, the same doubles).
JIT_MIN_SEGMENTS = 20_000


def check_tolerance(tolerance: object) -> float:
    """``tolerance`` as a positive finite float, else :class:`InputError`."""
    try:
        tol = float(tolerance)  # type: ignore[arg-type]  # any value: failures are caught
    except (TypeError, ValueError):
        tol = math.nan
    if not (math.isfinite(tol) and tol > 0):
        raise InputError(f"expected a positive number, got {tolerance!r}", "tolerance")
    return tol


def flatten(sp: Subpath, tolerance: float,
            per: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The polyline ``(points (m, 2), corner (m,) bool)`` of ``sp``, read-only arrays.

    Every point of the curve is within ``tolerance`` (coordinate units) of the
    polyline and every point of the polyline within ``tolerance`` of the curve.
    Consecutive duplicate points are removed; segments whose control points all
    coincide (up to rounding) are dropped. ``corner`` is True where the tangent
    direction jumps by more than :data:`CORNER_ANGLE` at a segment junction
    (using the first non-vanishing derivative where control points coincide
    with end points) and at both ends of an open subpath; points inside a curve
    are smooth. A closed subpath's points do not repeat the start, and
    ``corner[0]`` describes the join of the last segment into the first. A
    subpath without (non-degenerate) segments gives its start, a corner.
    The points are charged to the work budget before they are made, at ``per`` bytes
    each (default ``BYTES_PER["points"]``; a caller keeping more per point says so).
    """
    tol = check_tolerance(tolerance)
    cub, kinds, eps = kept_segments(sp)
    if len(cub) == 0:
        return _frozen(sp.start[None].copy()), _frozen(np.ones(1, bool))
    jit = _compiled() if use_compiled(len(cub), JIT_MIN_SEGMENTS) else None
    if jit is not None:
        pieces = jit.piece_counts(cub, kinds == LINE, tol, MAX_PIECES)
        _charge(int(pieces.sum()), tol, per)
        pts, corner = jit.polyline(cub, pieces, sp.closed, eps, CORNER_ANGLE)
        return _frozen(pts), _frozen(corner)
    pts, first = _segment_points(cub, kinds, tol, per)
    d_start, d_end = end_directions(cub, eps)
    corner = np.zeros(len(pts), bool)
    corner[first[1:]] = _turn(d_end[:-1], d_start[1:]) > CORNER_ANGLE
    if sp.closed:
        corner[0] = _turn(d_end[-1:], d_start[:1])[0] > CORNER_ANGLE
    else:
        pts = np.vstack([pts, cub[-1, 3][None]])
        corner = np.append(corner, True)
        corner[0] = True
    pts, corner = drop_repeats(pts, corner, sp.closed)
    return _frozen(pts), _frozen(corner)


def flatten_points(sp: Subpath, tolerance: float,
                   kept: tuple[np.ndarray, np.ndarray, float] | None = None) -> np.ndarray:
    """The points of :func:`flatten` (the same doubles), without the corner analysis;
    a subpath of straight segments only is read off its nodes. ``kept`` is
    :func:`kept_segments` of ``sp`` if the caller has it."""
    tol = check_tolerance(tolerance)
    cub, kinds, _ = kept_segments(sp) if kept is None else kept
    if len(cub) == 0:
        return _frozen(sp.start[None].copy())
    pts, _ = _segment_points(cub, kinds, tol)
    if not sp.closed:
        pts = np.vstack([pts, cub[-1, 3][None]])
    return _frozen(drop_repeated_points(pts, sp.closed))


def kept_segments(sp: Subpath) -> tuple[np.ndarray, np.ndarray, float]:
    """``sp``'s cubics ``(n, 4, 2)`` and kinds without those whose control points all
    coincide up to rounding, and the rounding-noise length ``eps``
    (:data:`DEGENERATE` of the largest coordinate); coordinates must be finite."""
    cubics = sp.cubics()
    jit = _compiled() if use_compiled(len(cubics), JIT_MIN_SEGMENTS) else None
    if jit is not None:
        finite, eps, keep = jit.kept(cubics, sp.start, DEGENERATE)
    else:
        finite = bool(np.all(np.isfinite(cubics)) and np.all(np.isfinite(sp.start)))
        eps = DEGENERATE * (float(np.abs(cubics).max()) if finite and len(cubics) else 0.0)
        keep = np.abs(cubics - cubics[:, :1]).max(axis=(1, 2), initial=0.0) > eps
    if not finite:
        raise GeometryError("subpath coordinates must be finite", "path")
    if keep.all():
        return cubics, sp.kinds, eps
    return cubics[keep], sp.kinds[keep], eps


def _segment_points(cub: np.ndarray, kinds: np.ndarray, tol: float,
                    per: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The points of every segment but its end (uniform pieces, see the module
    docstring), and the index of each segment's first point."""
    if np.all(kinds == LINE):
        # one piece each, at t = 0: the Bernstein sum below with s = 1, t = 0 (the same
        # doubles, signed zeros included)
        _charge(len(cub), tol, per)
        pts = cub[:, 0] * 1.0
        pts += 0.0 * cub[:, 1]
        pts += 0.0 * cub[:, 2]
        pts += 0.0 * cub[:, 3]
        return pts, np.arange(len(cub))
    pieces = np.where(kinds == LINE, 1, uniform_piece_counts(cub, tol))
    total = int(pieces.sum())
    _charge(total, tol, per)
    first = np.cumsum(pieces) - pieces
    seg = np.repeat(np.arange(len(cub)), pieces)
    t = ((np.arange(total) - first[seg]) / pieces[seg])[:, None]
    s = 1.0 - t
    pts = (s * s * s) * cub[seg, 0]
    pts += (3.0 * s * s * t) * cub[seg, 1]
    pts += (3.0 * s * t * t) * cub[seg, 2]
    pts += (t * t * t) * cub[seg, 3]
    return pts, first


def _charge(points: int, tol: float, per: float | None = None) -> None:
    charge(points, "points", "tolerance", f"flattening to tolerance {tol:g}; use a larger "
                                          "tolerance", per)


@functools.cache
def _compiled() -> types.ModuleType | None:
    """The compiled loops (:mod:`skeletal.geometry.flatten_jit`), if numba is installed."""
    if os.environ.get(NO_JIT):
        return None
    try:
        from skeletal.geometry import flatten_jit
    except ImportError:
        return None
    return flatten_jit


def flatten_path(subpaths: Iterable[Subpath],
                 tolerance: float) -> list[tuple[np.ndarray, np.ndarray]]:
    """:func:`flatten` applied to each subpath, in order."""
    return [flatten(sp, tolerance) for sp in subpaths]


def _turn(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angles (radians, in ``[0, π]``) between unit direction rows ``a`` and ``b``."""
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    dot = np.sum(a * b, axis=1)
    angle: np.ndarray = np.arctan2(np.abs(cross), dot)
    return angle


def drop_repeats(pts: np.ndarray, flags: np.ndarray,
                 closed: bool) -> tuple[np.ndarray, np.ndarray]:
    """``(pts, flags)`` without consecutive equal points (nor, if ``closed``, a last point
    equal to the first); the flags of each dropped run are or-ed into the kept point."""
    if len(pts) == 0:
        return pts, flags
    run_start = np.ones(len(pts), bool)
    run_start[1:] = np.any(pts[1:] != pts[:-1], axis=1)
    idx = np.flatnonzero(run_start)
    flags = np.logical_or.reduceat(flags, idx)
    pts = pts[idx]
    if closed and len(pts) > 1 and np.array_equal(pts[0], pts[-1]):
        flags[0] |= flags[-1]
        pts, flags = pts[:-1], flags[:-1]
    return pts, flags


def drop_repeated_points(pts: np.ndarray, closed: bool) -> np.ndarray:
    """The points of :func:`drop_repeats` alone."""
    if len(pts) == 0:
        return pts
    run_start = np.ones(len(pts), bool)
    run_start[1:] = np.any(pts[1:] != pts[:-1], axis=1)
    if not run_start.all():
        pts = pts[run_start]
    if closed and len(pts) > 1 and np.array_equal(pts[0], pts[-1]):
        pts = pts[:-1]
    return pts


def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a
