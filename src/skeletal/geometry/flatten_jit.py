"""Optional compiled flattening (numba, ``pip install skeletal[fast]``): the loops of
:func:`skeletal.geometry.flatten.flatten` and :func:`skeletal.geometry.bezier.end_directions`
over a subpath's kept segments, with their numpy arithmetic in its order (the same
doubles, bit for bit; ``tests/geometry/test_flatten.py`` runs both).

A changed path (the editor's drag) is flattened in a few microseconds instead of the
numpy passes' ~0.4 ms, most of which is per-call overhead on small arrays.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True, nogil=True, error_model="numpy")
def kept(cub: np.ndarray, start: np.ndarray,
         degenerate: float) -> tuple[bool, float, np.ndarray]:  # pragma: no cover - compiled
    """As ``flatten.kept_segments``: whether every coordinate is finite, the rounding
    noise ``eps`` and which segments have a control point farther than it from their
    start."""
    n = cub.shape[0]
    finite = math.isfinite(start[0]) and math.isfinite(start[1])
    big = 0.0
    for i in range(n):
        for k in range(4):
            for e in range(2):
                v = cub[i, k, e]
                finite = finite and math.isfinite(v)
                big = max(big, abs(v))
    eps = degenerate * big
    keep = np.empty(n, np.bool_)
    for i in range(n):
        far = 0.0
        for k in range(4):
            for e in range(2):
                far = max(far, abs(cub[i, k, e] - cub[i, 0, e]))
        keep[i] = far > eps
    return finite, eps, keep


@numba.njit(cache=True, nogil=True, error_model="numpy")
def piece_counts(cub: np.ndarray, line: np.ndarray, tol: float,
                 max_pieces: float) -> np.ndarray:  # pragma: no cover - compiled
    """Uniform pieces per segment (1 for lines), as ``bezier.uniform_piece_counts``."""
    n = cub.shape[0]
    out = np.empty(n, np.int64)
    for i in range(n):
        if line[i]:
            out[i] = 1
            continue
        ax = cub[i, 0, 0] - 2.0 * cub[i, 1, 0] + cub[i, 2, 0]
        ay = cub[i, 0, 1] - 2.0 * cub[i, 1, 1] + cub[i, 2, 1]
        bx = cub[i, 1, 0] - 2.0 * cub[i, 2, 0] + cub[i, 3, 0]
        by = cub[i, 1, 1] - 2.0 * cub[i, 2, 1] + cub[i, 3, 1]
        a = math.sqrt(ax * ax + ay * ay)
        b = math.sqrt(bx * bx + by * by)
        bound = 6.0 * (a if a >= b else b)
        k = np.ceil(math.sqrt(bound / (8.0 * tol)) * (1.0 + 1e-12))
        if not math.isfinite(k):
            k = max_pieces
        out[i] = np.int64(min(max(k, 1.0), max_pieces))
    return out


@numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _first_long(x0: float, y0: float, x1: float, y1: float, x2: float, y2: float,
                eps: float) -> tuple[float, float]:  # pragma: no cover - compiled
    """The first of three vectors longer than ``eps``, normalised (else zero)."""
    L = math.sqrt(x0 * x0 + y0 * y0)
    if L > eps:
        return x0 / L, y0 / L
    L = math.sqrt(x1 * x1 + y1 * y1)
    if L > eps:
        return x1 / L, y1 / L
    L = math.sqrt(x2 * x2 + y2 * y2)
    if L > eps:
        return x2 / L, y2 / L
    return 0.0, 0.0


@numba.njit(cache=True, nogil=True, error_model="numpy")
def end_directions(c: np.ndarray, eps: float) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover
    """Unit start and end tangents ``(n, 2)`` of cubics ``(n, 4, 2)``."""
    n = c.shape[0]
    start = np.empty((n, 2))
    end = np.empty((n, 2))
    for i in range(n):
        start[i, 0], start[i, 1] = _first_long(
            c[i, 1, 0] - c[i, 0, 0], c[i, 1, 1] - c[i, 0, 1], c[i, 2, 0] - c[i, 0, 0],
            c[i, 2, 1] - c[i, 0, 1], c[i, 3, 0] - c[i, 0, 0], c[i, 3, 1] - c[i, 0, 1], eps)
        end[i, 0], end[i, 1] = _first_long(
            c[i, 3, 0] - c[i, 2, 0], c[i, 3, 1] - c[i, 2, 1], c[i, 3, 0] - c[i, 1, 0],
            c[i, 3, 1] - c[i, 1, 1], c[i, 3, 0] - c[i, 0, 0], c[i, 3, 1] - c[i, 0, 1], eps)
    return start, end


@numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _turn(ax: float, ay: float, bx: float, by: float) -> float:  # pragma: no cover
    return math.atan2(abs(ax * by - ay * bx), ax * bx + ay * by)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def polyline(cub: np.ndarray, pieces: np.ndarray, closed: bool, eps: float,
             corner_angle: float) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover
    """Points ``(m, 2)`` and corner flags ``(m,)`` of the kept segments ``cub``, each cut
    into ``pieces`` equal parameter steps, consecutive repeats dropped."""
    n = cub.shape[0]
    total = 0
    for i in range(n):
        total += pieces[i]
    m = total if closed else total + 1
    pts = np.empty((m, 2))
    flag = np.zeros(m, np.bool_)
    d_start, d_end = end_directions(cub, eps)
    k = 0
    for i in range(n):
        p = pieces[i]
        if i > 0:
            flag[k] = _turn(d_end[i - 1, 0], d_end[i - 1, 1], d_start[i, 0],
                            d_start[i, 1]) > corner_angle
        for q in range(p):
            t = q / p
            s = 1.0 - t
            for e in range(2):
                v = (s * s * s) * cub[i, 0, e]
                v += (3.0 * s * s * t) * cub[i, 1, e]
                v += (3.0 * s * t * t) * cub[i, 2, e]
                v += (t * t * t) * cub[i, 3, e]
                pts[k, e] = v
            k += 1
    if closed:
        flag[0] = _turn(d_end[n - 1, 0], d_end[n - 1, 1], d_start[0, 0],
                        d_start[0, 1]) > corner_angle
    else:
        pts[k, 0], pts[k, 1] = cub[n - 1, 3, 0], cub[n - 1, 3, 1]
        flag[k] = True
        flag[0] = True
    return _drop_repeats(pts, flag, closed)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _drop_repeats(pts: np.ndarray, flag: np.ndarray,
                  closed: bool) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover
    """As ``flatten.drop_repeats``: runs of equal points kept once, their flags or-ed."""
    m = pts.shape[0]
    keep = 0
    for i in range(m):
        if i == 0 or pts[i, 0] != pts[i - 1, 0] or pts[i, 1] != pts[i - 1, 1]:
            pts[keep, 0], pts[keep, 1] = pts[i, 0], pts[i, 1]
            flag[keep] = flag[i]
            keep += 1
        else:
            flag[keep - 1] = flag[keep - 1] or flag[i]
    if closed and keep > 1 and pts[0, 0] == pts[keep - 1, 0] and pts[0, 1] == pts[keep - 1, 1]:
        flag[0] = flag[0] or flag[keep - 1]
        keep -= 1
    return pts[:keep].copy(), flag[:keep].copy()
