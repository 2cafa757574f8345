"""Compiled twin (numba) of the fitting passes of :mod:`skeletal.geometry.fit`: every run
of every ring fitted, split and merged in one call, without Python per run.

Runs are taken one at a time, depth first (a run that fails is cut and its
pieces are fitted left to right), which yields the pieces in the order the
numpy path sorts them into; the merging pass then repeats the numpy path's
rounds of disjoint pairs exactly. With the bit-identical cubics of
:mod:`skeletal.geometry.fit_jit_cubic`, the output is the numpy path's, segment
for segment and bit for bit. Used by :func:`skeletal.geometry.fit.fit_picture_rings`
and :func:`~skeletal.geometry.fit.fit_ring` for large inputs when numba is
installed (``pip install skeletal[fast]``).

Units are those of the points; ``tol`` is a distance in the same units.
"""

from __future__ import annotations

import math
import time

import numba
import numpy as np

from skeletal.geometry.fit_cubic import SAMPLES
from skeletal.geometry.fit_jit_cubic import (
    WORK_ROWS,
    chord_within,
    fit_cubic,
    fmax,
    mid_tangent,
    sampled_miss,
    units,
)
from skeletal.geometry.fit_jit_prepare import prepare_rings
from skeletal.geometry.fit_runs import SPLIT
from skeletal.geometry.path import CUBIC, LINE

_JIT = numba.njit(cache=True, nogil=True, error_model="numpy")
_COS_30 = float(np.cos(np.radians(30.0)))


@_JIT
def _end_tangent(x: np.ndarray, y: np.ndarray, i: int, j: int,
                 k: int) -> tuple[float, float]:  # pragma: no cover - compiled
    """``fit_corners.end_tangents`` at ``i`` towards ``j`` (parabola through ``i, j, k``)."""
    abx, aby = x[j] - x[i], y[j] - y[i]
    acx, acy = x[k] - x[i], y[k] - y[i]
    cx, cy = units(abx, aby, abx, aby)
    d1 = math.hypot(abx, aby)
    d2 = math.hypot(x[k] - x[j], y[k] - y[j])
    f, g = (d1 + d2) / (d1 * d2), d1 / (d2 * (d1 + d2))
    tx, ty = units(f * abx - g * acx, f * aby - g * acy, cx, cy)
    if tx * cx + ty * cy > _COS_30:
        return tx, ty
    return cx, cy


@_JIT
def _first_reaching(v: np.ndarray, lo: int, hi: int, at: float) -> int:  # pragma: no cover
    """The first index in ``lo..hi`` with ``v[i] ≥ at``, by bisection (``fit._first_reaching``)."""
    while lo < hi:
        mid = (lo + hi) // 2
        if v[mid] < at:
            lo = mid + 1
        else:
            hi = mid
    return lo


@_JIT
def _cuts(arc: np.ndarray, a: int, b: int, split: int, miss: float,
          nodes: np.ndarray) -> np.ndarray:  # pragma: no cover - compiled
    """The nodes ``a < … < b`` that cut a failed run (``fit._split_runs``), written into
    ``nodes`` (at least ``b - a + 1`` long) and returned as its first ones."""
    m = int(min(np.floor(SPLIT * fmax(miss, 0.0) ** 0.25), float(b - a)))
    if m < 3:
        m = 2
    nodes[0] = a
    count = 1
    for j in range(1, m):
        k = split
        if m >= 3:
            at = arc[a] + (arc[b] - arc[a]) * (j / m)
            k = min(max(_first_reaching(arc, a, b, at), a + 1), b - 1)
        if k > nodes[count - 1]:
            nodes[count] = k
            count += 1
    nodes[count] = b
    return nodes[:count + 1]


@_JIT
def _fit_runs(x: np.ndarray, y: np.ndarray, arc: np.ndarray, ra: np.ndarray, rb: np.ndarray,
              rt: np.ndarray, tol: float, ws: np.ndarray,
              out: np.ndarray, ctrl: np.ndarray) -> tuple[int, np.ndarray]:  # pragma: no cover
    """Every run ``ra..rb`` (end tangents ``rt`` ``(k, 4)``, NaN: estimate) fitted, in order:
    rows ``kind, start, end, task`` of ``out`` and the cubics' ``ctrl``; returns the
    piece count and the runs that failed (sorted, as ``start·len(x) + end``)."""
    n_pts = x.shape[0]
    stack = np.empty((n_pts + ra.shape[0], 7))  # a, b, t0x, t0y, t1x, t1y, task
    failed = np.empty(n_pts, np.int64)
    cut_buffer = np.empty(n_pts + 1, np.int64)
    n_failed = 0
    count = 0
    top = 0
    for r in range(ra.shape[0] - 1, -1, -1):
        top = _push(stack, top, ra[r], rb[r], rt[r, 0], rt[r, 1], rt[r, 2], rt[r, 3], r)
    while top:
        top -= 1
        a, b = int(stack[top, 0]), int(stack[top, 1])
        t0x, t0y, t1x, t1y = stack[top, 2], stack[top, 3], stack[top, 4], stack[top, 5]
        task = int(stack[top, 6])
        if b - a == 1 or chord_within(x, y, a, b, tol):
            count = _emit(out, count, LINE, a, b, task)
            continue
        if t0x != t0x:
            t0x, t0y = _end_tangent(x, y, a, a + 1, a + 2)
        if t1x != t1x:
            t1x, t1y = _end_tangent(x, y, b, b - 1, b - 2)
            t1x, t1y = -t1x, -t1y
        ok, split, err, a1, a2 = _fit_or_estimate(x, y, arc, a, b, t0x, t0y, t1x, t1y, tol,
                                                  ws)
        if ok:
            _store(ctrl[count], x, y, a, b, a1, a2, t0x, t0y, t1x, t1y)
            count = _emit(out, count, CUBIC, a, b, task)
            continue
        failed[n_failed] = a * n_pts + b
        n_failed += 1
        nodes = _cuts(arc, a, b, split, err / tol, cut_buffer)
        # pieces pushed right to left, each inner node taking the local tangent
        sx, sy = t1x, t1y
        for i in range(nodes.shape[0] - 2, -1, -1):
            na, nb = nodes[i], nodes[i + 1]
            if i:
                ux, uy = mid_tangent(x[na - 1], y[na - 1], x[na], y[na], x[na + 1], y[na + 1])
            else:
                ux, uy = t0x, t0y
            top = _push(stack, top, na, nb, ux, uy, sx, sy, task)
            sx, sy = ux, uy
    return count, np.sort(failed[:n_failed])


@_JIT
def _fit_or_estimate(x: np.ndarray, y: np.ndarray, arc: np.ndarray, a: int, b: int,
                     t0x: float, t0y: float, t1x: float, t1y: float, tol: float,
                     ws: np.ndarray) -> tuple[bool, int, float, float, float]:  # pragma: no cover
    """``fit._fit_or_estimate`` for one run: ``fit_cubic``, unless the run has more than
    ``2·SAMPLES`` points and its sampled fit misses already."""
    if b - a + 1 > 2 * SAMPLES:
        miss, split = sampled_miss(x, y, arc, a, b, t0x, t0y, t1x, t1y, tol, ws)
        if not miss <= tol:
            return False, split, miss, 0.0, 0.0
    return fit_cubic(x, y, arc, a, b, t0x, t0y, t1x, t1y, tol, ws)


@_JIT
def _store(c: np.ndarray, x: np.ndarray, y: np.ndarray, a: int, b: int, a1: float, a2: float,
           t0x: float, t0y: float, t1x: float, t1y: float) -> None:  # pragma: no cover
    """The control points ``p_a, p_a + α1·t0, p_b − α2·t1, p_b`` into ``c`` ``(4, 2)``."""
    c[0, 0], c[0, 1] = x[a], y[a]
    c[1, 0], c[1, 1] = x[a] + a1 * t0x, y[a] + a1 * t0y
    c[2, 0], c[2, 1] = x[b] - a2 * t1x, y[b] - a2 * t1y
    c[3, 0], c[3, 1] = x[b], y[b]


@numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _push(stack: np.ndarray, top: int, a: int, b: int, t0x: float, t0y: float, t1x: float,
          t1y: float, task: int) -> int:  # pragma: no cover - compiled
    row = stack[top]
    row[0], row[1], row[2], row[3], row[4], row[5], row[6] = a, b, t0x, t0y, t1x, t1y, task
    return top + 1


@numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _emit(out: np.ndarray, count: int, kind: int, a: int, b: int,
          task: int) -> int:  # pragma: no cover - compiled
    row = out[count]
    row[0], row[1], row[2], row[3] = kind, a, b, task
    return count + 1


@_JIT
def _merge(x: np.ndarray, y: np.ndarray, arc: np.ndarray, out: np.ndarray, ctrl: np.ndarray,
           count: int, run_ring: np.ndarray, failed: np.ndarray, tol: float,
           ws: np.ndarray) -> int:  # pragma: no cover - compiled
    """``fit._merge_pieces`` in place on the pieces ``out[:count]``: the same rounds of
    disjoint pairs; returns the new piece count."""
    n_pts = x.shape[0]
    tried = np.zeros(count, np.bool_)  # tried[q]: merging q with q + 1 failed
    cand = np.zeros(count, np.bool_)
    merged = np.zeros(count, np.bool_)
    while count > 1:
        found = False
        for q in range(count - 1):
            kind, task, later = out[q, 0], out[q, 3], out[q + 1, 3]
            c = (out[q + 1, 0] == kind and run_ring[later] == run_ring[task] and not tried[q]
                 and (kind == LINE or later == task))
            if c:
                key = out[q, 1] * n_pts + out[q + 1, 2]
                i = np.searchsorted(failed, key)
                c = not (i < failed.shape[0] and failed[i] == key)
            cand[q] = c
            found = found or c
        if not found:
            break
        head = 0
        lowest = count  # the first piece merged with the next in this round
        for q in range(count - 1):
            merged[q] = False
            if not cand[q]:
                continue
            if q == 0 or not cand[q - 1]:
                head = q
            if (q - head) % 2:
                continue
            if _merge_pair(x, y, arc, out, ctrl, q, tol, ws):
                merged[q] = True
                lowest = min(lowest, q)
                tried[q] = False
                if q > 0:
                    tried[q - 1] = False
            else:
                tried[q] = True
        count = _drop_merged(out, ctrl, tried, merged, count, lowest)
    return count


@_JIT
def _drop_merged(out: np.ndarray, ctrl: np.ndarray, tried: np.ndarray, merged: np.ndarray,
                 count: int, lowest: int) -> int:  # pragma: no cover - compiled
    """The pieces after a merged one (``merged[q - 1]``) removed, in place, element by
    element from the first merge on (``lowest``); returns the new count."""
    kept = lowest + 1
    for q in range(lowest + 1, count):
        if merged[q - 1]:
            continue
        for j in range(4):
            out[kept, j] = out[q, j]
        for i in range(4):
            ctrl[kept, i, 0], ctrl[kept, i, 1] = ctrl[q, i, 0], ctrl[q, i, 1]
        tried[kept] = tried[q]
        kept += 1
    return min(kept, count)


@_JIT
def _merge_pair(x: np.ndarray, y: np.ndarray, arc: np.ndarray, out: np.ndarray,
                ctrl: np.ndarray, q: int, tol: float,
                ws: np.ndarray) -> bool:  # pragma: no cover - compiled
    """Piece ``q`` and ``q + 1`` as one, if the check allows: lines within ``tol`` of
    their chord, cubics refitted with the outer tangents."""
    a, b = out[q, 1], out[q + 1, 2]
    if out[q, 0] == LINE:
        ok = chord_within(x, y, a, b, tol)
    else:
        left, right = ctrl[q], ctrl[q + 1]
        t0x, t0y = units(left[1, 0] - left[0, 0], left[1, 1] - left[0, 1],
                          left[2, 0] - left[0, 0], left[2, 1] - left[0, 1])
        t1x, t1y = units(right[3, 0] - right[2, 0], right[3, 1] - right[2, 1],
                          right[3, 0] - right[1, 0], right[3, 1] - right[1, 1])
        ok, _, _, a1, a2 = _fit_or_estimate(x, y, arc, a, b, t0x, t0y, t1x, t1y, tol, ws)
        if ok:
            _store(ctrl[q], x, y, a, b, a1, a2, t0x, t0y, t1x, t1y)
    if ok:
        out[q, 2] = b
    return ok


@_JIT
def _segments(x: np.ndarray, y: np.ndarray, out: np.ndarray, ctrl: np.ndarray, count: int,
              first: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # pragma: no cover
    """The pieces as :class:`~skeletal.geometry.path.Subpath` rows (``fit._assemble``): kinds,
    ``(c1, c2, end)`` ``(count, 3, 2)`` (a line as ``line_ctrl`` makes it), and where each
    ring's pieces begin ``(R + 1,)``."""
    kind = np.empty(count, np.int8)
    seg = np.empty((count, 3, 2))
    for q in range(count):
        kind[q] = out[q, 0]
        a, b = out[q, 1], out[q, 2]
        if out[q, 0] == LINE:
            dx, dy = x[b] - x[a], y[b] - y[a]
            seg[q, 0, 0], seg[q, 0, 1] = x[a] + dx / 3.0, y[a] + dy / 3.0
            seg[q, 1, 0], seg[q, 1, 1] = x[a] + 2.0 * dx / 3.0, y[a] + 2.0 * dy / 3.0
        else:
            seg[q, 0, 0], seg[q, 0, 1] = ctrl[q, 1, 0], ctrl[q, 1, 1]
            seg[q, 1, 0], seg[q, 1, 1] = ctrl[q, 2, 0], ctrl[q, 2, 1]
        seg[q, 2, 0], seg[q, 2, 1] = x[b], y[b]
    cut = np.empty(first.shape[0], np.int64)
    q = 0
    for r in range(first.shape[0]):
        while q < count and out[q, 1] < first[r]:
            q += 1
        cut[r] = q
    return kind, seg, cut


def fit_rings(points: list[np.ndarray], closed: list[bool], tol: float, corner_angle: float,
              stages: dict[str, float] | None = None) -> tuple[
                  np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The rings ``points`` (finite ``(m, 2)`` arrays, one point or more) prepared and
    fitted as :mod:`skeletal.geometry.fit` does: ``(x, y, first, kind, seg, cut)``, the
    prepared points end to end and where each ring begins in them ``(R + 1,)``, the
    pieces' kinds and ``(c1, c2, end)`` ``(k, 3, 2)`` sorted by start, and where each
    ring's pieces begin ``(R + 1,)``.

    ``stages``, if given, gets the seconds of each compiled stage added to it
    (``prepare``, ``fit``, ``merge``; for benchmarks)."""
    clock = time.perf_counter
    t0 = clock()
    sizes = np.array([len(q) for q in points], np.int64)
    offset = np.zeros(len(points) + 1, np.int64)
    np.cumsum(sizes, out=offset[1:])
    raw = np.concatenate(points) if points else np.zeros((0, 2))
    n = int(offset[-1]) + len(points)
    px, py, arc = np.empty(n), np.empty(n), np.empty(n)
    first = np.empty(len(points) + 1, np.int64)
    runs = np.empty((n, 3), np.int64)
    tangents = np.empty((n, 4))
    angles = np.radians(np.array([corner_angle, 15.0, 10.0], np.float64))
    k = prepare_rings(np.ascontiguousarray(raw[:, 0]), np.ascontiguousarray(raw[:, 1]), offset,
                      np.array(closed, np.bool_), tol, angles, px, py, arc, first, runs,
                      tangents)
    t1 = clock()
    m = int(first[-1])
    x, y, arc = px[:m], py[:m], arc[:m]
    widest = int((runs[:k, 1] - runs[:k, 0]).max()) + 1 if k else 0
    ws = np.empty((WORK_ROWS, max(widest, 256)))
    out = np.empty((max(m, 1), 4), np.int64)
    ctrl = np.empty((max(m, 1), 4, 2))
    count, failed = _fit_runs(x, y, arc, runs[:k, 0].copy(), runs[:k, 1].copy(), tangents[:k],
                              tol, ws, out, ctrl)
    t2 = clock()
    count = _merge(x, y, arc, out, ctrl, count, runs[:k, 2].copy(), failed, tol, ws)
    kind, seg, cut = _segments(x, y, out, ctrl, count, first)
    if stages is not None:
        for name, seconds in (("prepare", t1 - t0), ("fit", t2 - t1), ("merge", clock() - t2)):
            stages[name] = stages.get(name, 0.0) + seconds
    return x, y, first, kind, seg, cut
