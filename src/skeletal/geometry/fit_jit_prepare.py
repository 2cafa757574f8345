"""Compiled twin (numba) of :func:`skeletal.geometry.fit_corners.prepare_ring` for many rings
in one call: merged repeats, corners and kinks, long straight edges, tangents, the
rings laid end to end as :func:`skeletal.geometry.fit_jit.fit_runs` reads them.

The arithmetic is the numpy path's; the turning angles and their sines come from
libm here and may differ from numpy's in the last bit, which can only matter at an
exact tie of a corner or long-edge threshold. Units are those of the points.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from skeletal.geometry.fit_jit_cubic import _typed, maximum, mid_tangent

_JIT = numba.njit(cache=True, nogil=True, error_model="numpy")


@_JIT
def _prev(i: int, n: int) -> int:  # pragma: no cover - compiled
    """``(i - 1) % n`` for ``0 ≤ i < n`` (without the division)."""
    return i - 1 if i > 0 else n - 1


@_JIT
def _next(i: int, n: int) -> int:  # pragma: no cover - compiled
    """``(i + 1) % n`` for ``0 ≤ i < n``."""
    return i + 1 if i + 1 < n else 0


@_typed("(float64[::1], float64[::1], int64, int64, boolean, float64, float64[::1], "
        "float64[::1], int64)")
def _dedupe(x: np.ndarray, y: np.ndarray, lo: int, hi: int, closed: bool, eps: float,
            px: np.ndarray, py: np.ndarray, at: int) -> int:  # pragma: no cover - compiled
    """``fit_corners._dedupe`` of the ring ``lo..hi - 1`` written from ``px[at]``; returns
    its length (a point is dropped when within ``eps`` of the one before it, and a
    closed ring's last points when within ``eps`` of its first)."""
    m = 0
    for i in range(lo, hi):
        dx, dy = x[i] - x[i - 1], y[i] - y[i - 1]  # the hypot is at least either
        if i == lo or abs(dx) > eps or abs(dy) > eps or math.hypot(dx, dy) > eps:
            px[at + m], py[at + m] = x[i], y[i]
            m += 1
    if closed:
        while m > 1 and math.hypot(px[at + m - 1] - px[at], py[at + m - 1] - py[at]) <= eps:
            m -= 1
    return m


@_typed("(float64[::1], float64[::1], int64, int64, boolean, float64[::1], float64[::1], "
        "float64[::1], float64[::1], float64[::1], float64)")
def _turns(px: np.ndarray, py: np.ndarray, at: int, n: int, closed: bool, ux: np.ndarray,
           uy: np.ndarray, length: np.ndarray, turn: np.ndarray, cross: np.ndarray,
           small: float) -> int:  # pragma: no cover - compiled
    """Unit edges, edge lengths and turning angles per vertex of the ring ``px[at:at + n]``
    (``fit_corners._breaks``); returns the edge count.

    A turn whose sine is below ``small`` at a positive cosine is left NaN (it is then
    below every angle threshold; :func:`_turn` computes it where it is needed) and its
    cross product kept in ``cross``: arctan2 is most of the cost here."""
    e = n if closed else n - 1
    for j in range(e):
        k = at + _next(j, n)
        dx, dy = px[k] - px[at + j], py[k] - py[at + j]
        length[j] = math.hypot(dx, dy)
        ux[j], uy[j] = dx / length[j], dy / length[j]
    for i in range(n):
        turn[i] = 0.0
        cross[i] = 0.0
    for i in range(n):
        if closed or 0 < i < n - 1:
            j = _prev(i, e) if closed else i - 1
            c = ux[j] * uy[i] - uy[j] * ux[i]
            d = ux[j] * ux[i] + uy[j] * uy[i]
            if d > 0.0 and abs(c) < small:
                turn[i] = math.nan
                cross[i] = c
            else:
                turn[i] = math.atan2(abs(c), d)
    return e


@_JIT
def _turn(turn: np.ndarray, ux: np.ndarray, uy: np.ndarray, i: int, j: int,
          cross: np.ndarray) -> float:  # pragma: no cover - compiled
    """The turning angle at vertex ``i`` (edges ``j`` in, ``i`` out), computed if left out."""
    t = float(turn[i])
    if t != t:
        t = math.atan2(abs(cross[i]), ux[j] * ux[i] + uy[j] * uy[i])
        turn[i] = t
    return t


@_JIT
def _neigh(closed: bool, n: int, e: int, i: int, turn: np.ndarray, ux: np.ndarray,
           uy: np.ndarray, cross: np.ndarray) -> float:  # pragma: no cover - compiled
    """The larger turn at the two vertices next to ``i`` (infinite at an open end)."""
    if closed:
        p, q = _prev(i, n), _next(i, n)
        return maximum(_turn(turn, ux, uy, p, _prev(p, e), cross),
                       _turn(turn, ux, uy, q, _prev(q, e), cross))
    if 0 < i < n - 1:
        return maximum(_turn(turn, ux, uy, i - 1, i - 2, cross),
                       _turn(turn, ux, uy, i + 1, i, cross))
    return math.inf


@_JIT
def _long_edges(closed: bool, e: int, length: np.ndarray,
                long_edge: np.ndarray) -> None:  # pragma: no cover - compiled
    """Edges more than four times as long as a neighbouring one."""
    for j in range(e):
        if closed:
            nb = min(length[_prev(j, e)], length[_next(j, e)])
            long_edge[j] = length[j] > 4.0 * nb if e > 2 else False
        else:
            nb = math.inf
            if j > 0:
                nb = length[j - 1]
            if j < e - 1:
                nb = min(nb, length[j + 1])
            long_edge[j] = length[j] > 4.0 * nb


@_JIT
def _breaks(closed: bool, n: int, e: int, ux: np.ndarray, uy: np.ndarray, length: np.ndarray,
            turn: np.ndarray, cross: np.ndarray, long_edge: np.ndarray, angles: np.ndarray,
            tol: float, brk: np.ndarray, sx: np.ndarray,
            sy: np.ndarray) -> None:  # pragma: no cover - compiled
    """Break vertices ``brk`` and the tangents ``sx, sy`` a curve must take there (NaN:
    none), as ``fit_corners._breaks``; ``angles`` holds the corner angle, 15° and 10°
    in radians. A turn left out by :func:`_turns` is below all three."""
    corner, kink, soft_turn = angles[0], angles[1], angles[2]
    for i in range(n):
        t = turn[i]
        j = _prev(i, e) if closed else i - 1
        if t != t:
            is_corner = False
            soft = True
        else:
            is_corner = t > corner or (t >= kink and t >= 3.0 * _neigh(closed, n, e, i, turn,
                                                                      ux, uy, cross))
            soft = not is_corner and t < soft_turn
        if not closed and (i == 0 or i == n - 1):
            is_corner = True
            soft = False
        # the sine only where a long edge needs it (the numpy path takes every one)
        prev_long = (closed or i > 0) and long_edge[j]
        next_long = i < e and long_edge[i]
        sin_turn = 0.0
        if prev_long or next_long:
            reach = maximum(length[i] if next_long else 0.0, length[j] if prev_long else 0.0)
            # a turn left out has sin(turn) ≤ |cross|·(1 + 1e-6): no need for it when
            # even that keeps both long-edge tests false
            if t == t or not reach * abs(cross[i]) * (1.0 + 1e-6) < 4.0 * tol:
                sin_turn = math.sin(min(_turn(turn, ux, uy, i, j, cross), math.pi / 2))
        starts_long = next_long and length[i] * sin_turn > 4.0 * tol
        ends_long = prev_long and length[j] * sin_turn > 4.0 * tol
        brk[i] = is_corner or starts_long or ends_long
        sx[i] = sy[i] = math.nan
        if soft and ends_long and not starts_long:
            j = _prev(i, e) if closed else max(i - 1, 0)
            sx[i], sy[i] = ux[j], uy[j]
        elif soft and starts_long and not ends_long:
            k = i if i < e else i - e
            sx[i], sy[i] = ux[k], uy[k]


@_JIT
def prepare_rings(x: np.ndarray, y: np.ndarray, offset: np.ndarray, closed: np.ndarray,
                  tol: float, angles: np.ndarray, px: np.ndarray, py: np.ndarray,
                  arc: np.ndarray, start: np.ndarray, runs: np.ndarray,
                  tangents: np.ndarray) -> int:  # pragma: no cover - compiled
    """Every ring ``offset[r]..offset[r + 1] - 1`` of ``x, y`` prepared as ``prepare_ring``
    does, laid end to end: points ``px, py`` (a closed ring repeats its first point,
    starting at a corner when it has one), ``arc`` the length along each ring, ``start``
    ``(R + 1,)`` where each ring begins, and per run its ``a, b, ring`` (``runs``) and
    end tangents (``tangents``, NaN: estimate). Returns the run count."""
    size = 1
    for r in range(offset.shape[0] - 1):
        size = max(size, offset[r + 1] - offset[r] + 1)
    ux, uy, length = np.empty(size), np.empty(size), np.empty(size)
    turn, cross = np.empty(size), np.empty(size)
    small = math.sin(min(angles[0], angles[1], angles[2])) * (1.0 - 1e-6)
    long_edge, brk = np.zeros(size, np.bool_), np.zeros(size, np.bool_)
    sx, sy, tmp = np.empty(size), np.empty(size), np.empty(size)
    at = k = 0
    for r in range(offset.shape[0] - 1):
        start[r] = at
        c = closed[r]
        m = _dedupe(x, y, offset[r], offset[r + 1], c, 1e-9 * tol, px, py, at)
        if m > 1:
            e = _turns(px, py, at, m, c, ux, uy, length, turn, cross, small)
            _long_edges(c, e, length, long_edge)
            _breaks(c, m, e, ux, uy, length, turn, cross, long_edge, angles, tol, brk, sx, sy)
            k = _runs(px, py, at, m, c, brk, sx, sy, tmp, r, runs, tangents, k)
            m += 1 if c else 0
        arc[at] = 0.0
        for i in range(at + 1, at + m):
            dx, dy = px[i] - px[i - 1], py[i] - py[i - 1]
            arc[i] = arc[i - 1] + math.sqrt(dx * dx + dy * dy)
        at += m
    start[offset.shape[0] - 1] = at
    return k


@_typed("(float64[::1], float64[::1], int64, int64, boolean, boolean[::1], float64[::1], "
        "float64[::1], float64[::1], int64, int64[:, ::1], float64[:, ::1], int64)")
def _runs(px: np.ndarray, py: np.ndarray, at: int, m: int, closed: bool, brk: np.ndarray,
          sx: np.ndarray, sy: np.ndarray, tmp: np.ndarray, ring: int, runs: np.ndarray,
          tangents: np.ndarray, k: int) -> int:  # pragma: no cover - compiled
    """The runs between the breaks of one ring (rows from ``k`` on); a closed ring is
    turned to start at its first break and gets its first point again at the end."""
    first = -1
    for i in range(m):
        if brk[i]:
            first = i
            break
    if closed and first < 0:  # smooth all round: one run from point 0 back to it
        tx, ty = mid_tangent(px[at + m - 1], py[at + m - 1], px[at], py[at], px[at + 1],
                             py[at + 1])
        px[at + m], py[at + m] = px[at], py[at]
        runs[k, 0], runs[k, 1], runs[k, 2] = at, at + m, ring
        tangents[k, 0], tangents[k, 1], tangents[k, 2], tangents[k, 3] = tx, ty, tx, ty
        return k + 1
    if closed:  # turned to start at the first break: ``a[i] = a[(i + first) % m]``
        rest = m - first
        for arr in (px, py):
            tmp[:m] = arr[at:at + m]
            arr[at:at + rest] = tmp[first:m]
            arr[at + rest:at + m] = tmp[:first]
            arr[at + m] = arr[at]
        for arr in (sx, sy):
            tmp[:m] = arr[:m]
            arr[:rest] = tmp[first:m]
            arr[rest:m] = tmp[:first]
            arr[m] = arr[0]
        marks = brk[:m].copy()
        brk[:rest] = marks[first:m]
        brk[rest:m] = marks[:first]
        brk[m] = True
    last = 0
    for i in range(1, m + 1 if closed else m):
        if brk[i]:
            runs[k, 0], runs[k, 1], runs[k, 2] = at + last, at + i, ring
            tangents[k, 0], tangents[k, 1] = sx[last], sy[last]
            tangents[k, 2], tangents[k, 3] = sx[i], sy[i]
            k += 1
            last = i
    return k
