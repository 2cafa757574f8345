"""Fitting cubic Béziers back to point runs.

Schneider's algorithm ("An Algorithm for Automatically Fitting Digitized
Curves", Graphics Gems, 1990) in numpy, with its result *checked*:

1. The ring is split at corners (turning angle above ``corner_angle``, 35° by
   default) and at sharp local kinks (a turn of at least 15° that is at least
   three times the turn at both neighbouring vertices). An edge more than four
   times as long as one of its neighbours is kept as a straight segment of its
   own where that matters: where a curve leaving its end along the neighbouring
   edge (at the turn ``θ`` there) would stray from it by about ``L·θ/4 >
   tolerance``. A curve meeting such an edge at a turn below 10° takes its
   direction as tangent.
2. A run whose points all lie within ``tolerance`` of its chord becomes one
   straight segment. Otherwise a cubic is fitted with end tangents estimated
   from the run's first and last three points: least squares at chord-length
   parameters, then Newton–Raphson reparameterisation alternating with least
   squares along the curve's normals only (tangent distance minimisation,
   which converges in a few rounds). A run that fails the check is split at
   its worst point (tangent-continuous there), or, when the error says that
   several cubics are needed, at points of equal arc length. Neighbouring
   cubics of one run, and neighbouring straight segments, are then merged
   pairwise in rounds while the check allows.
3. The check, per cubic: (a) every input point ``p_i`` is within
   ``tolerance`` of the curve, measured as ``|B(u_i) − p_i|`` at its own
   parameter (an upper bound of the true distance); (b) every curve point is
   within ``tolerance`` of the input polyline. Between consecutive points the
   curve is within ``max(e_i, e_i+1) + h²·M/8`` of the polyline (``e`` the
   point errors, ``h`` the parameter step, ``M`` a bound of ``|B''|``; see
   :func:`_curve_gaps`); where that bound is too large the piece of curve is
   sampled so densely that its chords stay within ``ε ≤ tolerance/20`` of it,
   and each chord's distance to the polyline is bounded from above through
   the convexity of the distance to a segment (see :func:`_chord_bounds`); the
   bound must not exceed ``tolerance − ε``. Chords that fail only because they
   are long are resampled first. Two-point runs are exact straight lines, so
   the splitting always ends.
4. Straight segments are merged only while every input point they cover stays
   within ``tolerance`` of the merged segment, which keeps both directions of
   the bound (a polyline within ``d`` of a segment with the same ends also
   covers it within ``d``).

Every stage works on all runs of all rings at once: runs are index ranges into
one point array, laid end to end; per-run sums and maxima are segmented
reductions (``np.add.reduceat``, ``np.maximum.reduceat``); each level of
splitting and each round of merging is one vectorised pass over all runs.

Units are those of the points; ``tolerance`` is a distance in the same units.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from skeletal.errors import InputError
from skeletal.geometry.path import CUBIC, LINE, Subpath, line_ctrl

#: Largest number of pairwise point–segment distances computed in one block.
_CHUNK = 1 << 20
#: Least-squares solves per fit, each followed by ``_NEWTON`` reparameterisations.
_ROUNDS = 4
_NEWTON = 2
#: After solve ``r`` a fit goes on only while its error is above the tolerance but
#: at most ``_CUT[r]`` times it, and has fallen by 5 % at least (``_STALL``, squared).
_CUT = (50.0, 5.0, 1.5)
_STALL = 0.95**2
#: A run whose fit misses by a factor ``f`` is cut into ``⌊_SPLIT·f^(1/4)⌋`` pieces
#: of equal arc length when that is three or more, else at its worst point.
_SPLIT = 0.8


def fit_ring(
    points, closed: bool, tolerance: float, *, corner_angle: float = 35.0
) -> Subpath:
    """Lines and cubics through ``points`` ``(m, 2)``, checked to ``tolerance``.

    ``closed`` rings return a closed :class:`Subpath` that starts at a corner
    when there is one. Every input point lies within ``tolerance`` of the
    result and every point of the result within ``tolerance`` of the input
    polyline (consecutive points closer than ``1e-9·tolerance`` are merged
    first). ``corner_angle`` is the turning angle in degrees above which a
    vertex is kept sharp.
    """
    _check_tolerance(tolerance)
    return _fit_rings([_prepare(points, closed, tolerance, corner_angle)], tolerance)[0]


def fit_picture_rings(picture, tolerance: float) -> tuple[Subpath | None, ...]:
    """:func:`fit_ring` for every ring of the picture's ``path`` shapes (``None`` for others).

    All rings are fitted together, in one set of vectorised passes.
    """
    _check_tolerance(tolerance)
    kinds = [s.kind for s in picture.shapes]
    owner = picture.ring_shape()
    chosen = [r for r in range(picture.ring_count)
              if kinds[owner[r]] == "path" and len(picture.ring(r))]
    rings = [_prepare(picture.ring(r), bool(picture.ring_closed[r]), tolerance, 35.0)
             for r in chosen]
    out: list[Subpath | None] = [None] * picture.ring_count
    for r, sp in zip(chosen, _fit_rings(rings, tolerance), strict=True):
        out[r] = sp
    return tuple(out)


def _check_tolerance(tolerance) -> None:
    if not (np.isfinite(tolerance) and tolerance > 0):
        raise InputError(f"tolerance must be a positive number, got {tolerance!r}", "tolerance")


# -- ring preparation ---------------------------------------------------------


class _Ring(NamedTuple):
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


def _prepare(points, closed, tolerance, corner_angle) -> _Ring:
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if not len(p):
        raise InputError("a ring needs at least one point", "points")
    if not np.all(np.isfinite(p)):
        raise InputError("ring points must be finite", "points")
    p = _dedupe(p, closed, 1e-9 * tolerance)
    closed = bool(closed)
    if len(p) == 1:
        empty = np.zeros(0, np.intp)
        return _Ring(p, np.zeros(1), closed, empty, empty, np.zeros((0, 2)), np.zeros((0, 2)))
    breaks, smooth_dir = _breaks(p, closed, np.radians(corner_angle), tolerance)
    if closed:
        if not len(breaks):
            t = _mid_tangents(p[-1:], p[:1], p[1:2])
            p = np.vstack([p, p[:1]])
            return _Ring(p, _arc(p), True, np.array([0]), np.array([len(p) - 1]), t, t.copy())
        shift = int(breaks[0])
        p = np.roll(p, -shift, axis=0)
        smooth_dir = np.roll(smooth_dir, -shift, axis=0)
        breaks = np.append(breaks - shift, len(p))
        p = np.vstack([p, p[:1]])
        smooth_dir = np.vstack([smooth_dir, smooth_dir[:1]])
    a, b = breaks[:-1], breaks[1:]
    return _Ring(p, _arc(p), closed, a, b, smooth_dir[a], smooth_dir[b])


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


def _angle(u, v):
    """Unsigned angle (radians) between unit vectors ``u`` and ``v`` row by row."""
    cross = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    return np.arctan2(np.abs(cross), np.einsum("ij,ij->i", u, v))


def _mid_tangents(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Unit tangents at ``b`` of the parabolas through ``a, b, c`` (chord-length parameters)."""
    ab, ac = b - a, c - a
    d1, d2 = np.hypot(*ab.T), np.hypot(*(c - b).T)
    t = ((d2 - d1) / (d1 * d2))[:, None] * ab + (d1 / (d2 * (d1 + d2)))[:, None] * ac
    return _units(t, ac)


def _end_tangents(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Unit tangents at ``a`` leaving towards ``b`` (parabolas through ``a, b, c``)."""
    ab, ac = b - a, c - a
    chord = _units(ab, ab)
    d1, d2 = np.hypot(*ab.T), np.hypot(*(c - b).T)
    t = ((d1 + d2) / (d1 * d2))[:, None] * ab - (d1 / (d2 * (d1 + d2)))[:, None] * ac
    t = _units(t, chord)
    # A parabola through a kinked triple can point far off; keep the chord then.
    keep = np.einsum("ij,ij->i", t, chord) > np.cos(np.radians(30.0))
    return np.where(keep[:, None], t, chord)


def _units(v: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """Rows of ``v`` scaled to unit length (rows of ``fallback`` where ``v`` has none)."""
    with np.errstate(invalid="ignore", over="ignore"):
        n = np.hypot(*v.T)
        bad = ~(np.isfinite(n) & (n > 0))
        if bad.any():
            v = np.where(bad[:, None], fallback, v)
            n = np.hypot(*v.T)
        return v / n[:, None]


# -- all runs at once -------------------------------------------------------------


class _Gather(NamedTuple):
    """The points of runs ``a_r..b_r`` laid end to end.

    ``idx`` holds their indices into the point arrays, ``rid`` the run of each,
    and run ``r`` occupies positions ``start[r]`` to ``stop[r] - 1``.
    """

    idx: np.ndarray
    rid: np.ndarray
    start: np.ndarray
    stop: np.ndarray


def _gather(a: np.ndarray, b: np.ndarray) -> _Gather:
    size = b - a + 1
    stop = np.cumsum(size)
    start = stop - size
    idx = np.arange(stop[-1]) + np.repeat(a - start, size)
    return _Gather(idx, np.repeat(np.arange(len(a)), size), start, stop)


class _Points(NamedTuple):
    """All rings' points end to end: ``p`` ``(m, 2)``, its columns ``x`` and ``y``, and
    ``arc``, the length along the ring's polyline up to each point."""

    p: np.ndarray
    x: np.ndarray
    y: np.ndarray
    arc: np.ndarray


def _fit_rings(rings: list[_Ring], tol: float) -> list[Subpath]:
    if not rings:
        return []
    offset = np.cumsum([0] + [len(r.p) for r in rings])
    p = np.vstack([r.p for r in rings])
    pts = _Points(p, p[:, 0].copy(), p[:, 1].copy(), np.concatenate([r.arc for r in rings]))
    a = np.concatenate([r.a + o for r, o in zip(rings, offset[:-1], strict=True)])
    b = np.concatenate([r.b + o for r, o in zip(rings, offset[:-1], strict=True)])
    t0 = np.concatenate([r.t0 for r in rings]).reshape(-1, 2)
    t1 = np.concatenate([r.t1 for r in rings]).reshape(-1, 2)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        kind, start, end, ctrl, task, failed = _fit_runs(
            pts, a.astype(np.intp), b.astype(np.intp), t0, t1, np.arange(len(a)), tol)
        ring = np.searchsorted(offset, start, side="right") - 1
        kind, start, end, ctrl = _merge_pieces(pts, kind, start, end, ctrl, task, ring,
                                               failed, tol)
    ring = np.searchsorted(offset, start, side="right") - 1
    cut = np.searchsorted(ring, np.arange(len(rings) + 1))
    return [_assemble(p, r.p[0], kind[i:j], start[i:j], end[i:j], ctrl[i:j], r.closed)
            for r, i, j in zip(rings, cut[:-1], cut[1:], strict=True)]


def _fit_runs(pts, a, b, t0, t1, task, tol):
    """Pieces ``(kind, start, end, ctrl, task)`` covering every run, sorted by start,
    and the runs that failed, as ``start·len(p) + end``.

    All runs are processed together, level by level: straight ones are kept,
    the others get a checked cubic or are split.
    """
    none = np.zeros(0, np.intp)
    kinds, starts, ends = [np.zeros(0, np.int8)], [none], [none]
    ctrls, tasks, failed = [np.zeros((0, 4, 2))], [none], [none]

    def emit(kind, keep, c):
        kinds.append(np.full(len(c), kind, np.int8))
        starts.append(a[keep])
        ends.append(b[keep])
        ctrls.append(c)
        tasks.append(task[keep])

    p = pts.p
    while len(a):
        line = b - a == 1
        rest = np.flatnonzero(~line)
        if len(rest):
            line[rest] = _chord_deviation(pts, a[rest], b[rest]) <= tol
        emit(LINE, line, np.full((int(line.sum()), 4, 2), np.nan))
        keep = ~line
        a, b, t0, t1, task = a[keep], b[keep], t0[keep], t1[keep], task[keep]
        if not len(a):
            break
        need = np.isnan(t0[:, 0])
        if need.any():
            t0[need] = _end_tangents(p[a[need]], p[a[need] + 1], p[a[need] + 2])
        need = np.isnan(t1[:, 0])
        if need.any():
            t1[need] = -_end_tangents(p[b[need]], p[b[need] - 1], p[b[need] - 2])
        ok, ctrl, split, err = _fit_cubics(pts, a, b, t0, t1, tol)
        emit(CUBIC, ok, ctrl[ok])
        f = ~ok
        failed.append(a[f] * len(p) + b[f])
        a, b, t0, t1, task = _split_runs(p, pts.arc, a[f], b[f], t0[f], t1[f], task[f],
                                         split[f], err[f] / tol)
    start = np.concatenate(starts)
    order = np.argsort(start, kind="stable")
    return (np.concatenate(kinds)[order], start[order], np.concatenate(ends)[order],
            np.concatenate(ctrls)[order], np.concatenate(tasks)[order],
            np.unique(np.concatenate(failed)))


def _split_runs(p, arc, a, b, t0, t1, task, split, miss):
    """Runs ``a..b`` cut at ``split``, or into ``m = ⌊_SPLIT·miss^(1/4)⌋ ≥ 3`` pieces of
    equal arc length; new ends take the local tangent."""
    m = np.minimum(np.floor(_SPLIT * np.fmax(miss, 0.0) ** 0.25), b - a).astype(np.intp)
    m = np.where(m >= 3, m, 2)
    cuts = np.repeat(np.arange(len(a)), m - 1)
    j = np.arange(len(cuts)) - np.repeat(np.cumsum(m - 1) - (m - 1), m - 1) + 1
    k = split[cuts]
    even = np.flatnonzero(m[cuts] >= 3)
    if len(even):
        r = cuts[even]
        at = arc[a[r]] + (arc[b[r]] - arc[a[r]]) * (j[even] / m[r])
        k[even] = np.clip(_first_reaching(arc, a[r], b[r], at), a[r] + 1, b[r] - 1)
    # per run its nodes a, cuts, b in order; consecutive distinct nodes make the new runs
    node = np.concatenate([a, k, b])
    owner = np.concatenate([np.arange(len(a)), cuts, np.arange(len(a))])
    rank = np.concatenate([np.zeros(len(a)), j, np.full(len(a), np.inf)])
    order = np.lexsort((rank, owner))
    node, owner = node[order], owner[order]
    pair = np.flatnonzero((owner[1:] == owner[:-1]) & (node[1:] > node[:-1]))
    na, nb, own = node[pair], node[pair + 1], owner[pair]
    s0, s1 = t0[own], t1[own]
    inner = np.flatnonzero(na != a[own])
    s0[inner] = _mid_tangents(p[na[inner] - 1], p[na[inner]], p[na[inner] + 1])
    ends = np.flatnonzero(nb != b[own])  # the next run starts there
    s1[ends] = s0[ends + 1]
    return na, nb, s0, s1, task[own]


def _first_reaching(v, lo, hi, at):
    """Per row, the first index ``i`` in ``lo..hi`` with ``v[i] ≥ at`` (``v`` rising there,
    ``v[hi] ≥ at``), by bisection."""
    lo, hi = lo.copy(), hi.copy()
    while True:
        live = lo < hi
        if not live.any():
            return lo
        mid = (lo + hi) // 2
        up = v[mid] < at
        lo = np.where(live & up, mid + 1, lo)
        hi = np.where(live & ~up, mid, hi)


def _chord_deviation(pts, a, b):
    """Per run, the largest distance of its points ``a..b`` to the segment from ``a`` to ``b``."""
    g = _gather(a, b)
    rid = g.rid
    ax, ay = pts.x[a], pts.y[a]
    dx, dy = pts.x[b] - ax, pts.y[b] - ay
    den = dx * dx + dy * dy
    inv = np.where(den > 0, 1.0 / den, 0.0)
    px, py = pts.x[g.idx] - ax[rid], pts.y[g.idx] - ay[rid]
    dx, dy, inv = dx[rid], dy[rid], inv[rid]
    t = np.fmin(np.fmax((px * dx + py * dy) * inv, 0.0), 1.0)
    ex, ey = px - t * dx, py - t * dy
    return np.sqrt(np.maximum.reduceat(ex * ex + ey * ey, g.start))


def _fit_cubics(pts, a, b, t0, t1, tol):
    """Checked cubics for the runs ``a..b`` (three points or more) with end tangents.

    Returns ``(ok, ctrl, split, err)``: which runs passed the check, their
    control points ``(k, 4, 2)``, for the others an inner point to split at,
    and each run's largest point error. Each run is computed relative to its
    first point.
    """
    g = _gather(a, b)
    rid, first, last = g.rid, g.start, g.stop - 1
    k = len(a)
    ox, oy = pts.x[a], pts.y[a]
    qx, qy = pts.x[g.idx] - ox[rid], pts.y[g.idx] - oy[rid]
    ex, ey = pts.x[b] - ox, pts.y[b] - oy
    span = pts.arc[b] - pts.arc[a]
    u = (pts.arc[g.idx] - pts.arc[a][rid]) / span[rid]
    u[first], u[last] = 0.0, 1.0
    alpha, u = _refine(qx, qy, u, g, ex, ey, t0, t1, np.sqrt(ex * ex + ey * ey), span, tol)
    K = _local_power(alpha, ex, ey, t0, t1)
    err2 = _err2(K[:, rid], qx, qy, u)  # exactly at the parameters kept
    err = np.sqrt(np.maximum.reduceat(err2, g.start))
    bad = ~(err <= tol)
    split = np.zeros(k, np.intp)
    if bad.any():
        inner = err2.copy()
        inner[first], inner[last] = -1.0, -1.0
        sel = np.flatnonzero(bad[rid])
        runs, at = _argmax_by(inner[sel], rid[sel])
        split[runs] = g.idx[np.clip(sel[at], first[runs] + 1, last[runs] - 1)]
    good = np.flatnonzero(~bad)
    if len(good):
        worst = _curve_gaps(pts, a, b, K, ox, oy, good, g, u, np.sqrt(err2), tol)
        fail = worst >= 0
        if fail.any():
            runs = good[fail]
            split[runs] = g.idx[np.clip(worst[fail], first[runs] + 1, last[runs] - 1)]
            bad[runs] = True
    p0, p3 = pts.p[a], pts.p[b]
    ctrl = np.stack([p0, p0 + alpha[0][:, None] * t0, p3 - alpha[1][:, None] * t1, p3], axis=1)
    return ~bad, ctrl, split, err


def _refine(qx, qy, u, g, ex, ey, t0, t1, chord, span, tol):
    """Least-squares cubics for the point runs ``g`` (local coordinates ``qx, qy``,
    initial parameters ``u``), solves alternating with Newton steps of the
    parameters; returns the best ``(α1, α2)`` ``(2, k)`` per run and its parameters.

    The first solve minimises the distances to the points at their parameters,
    later ones the distances along the curve's normals there only. A run stops
    once its error is within ``tol``, when it stalls, or when it stays far
    above ``tol`` (``_CUT``).
    """
    k = len(g.start)
    tol2 = tol * tol
    alpha = np.zeros((2, k))
    best2 = np.full(k, np.inf)
    best_u = u.copy()
    active = np.ones(k, bool)
    tp = np.stack([t0[:, 0], t0[:, 1], t1[:, 0], t1[:, 1], ex, ey])[:, g.rid]
    t01 = t0[:, 0] * t1[:, 0] + t0[:, 1] * t1[:, 1]
    nx = ny = None
    for rnd in range(_ROUNDS):
        runs = np.flatnonzero(active)
        if len(runs) == k:
            sub, pos = g, slice(None)
        else:
            sub = _gather(g.start[runs], g.stop[runs] - 1)
            pos = sub.idx
        qxs, qys, us = qx[pos], qy[pos], u[pos]
        normal = None if nx is None else (nx[pos], ny[pos])
        al = _least_squares(qxs, qys, us, sub.start, tp[:, pos], t01[runs], chord[runs],
                            span[runs], normal)
        K = _local_power(al, ex[runs], ey[runs], t0[runs], t1[runs])[:, sub.rid]
        for _ in range(_NEWTON):
            us, err2, dx, dy = _newton(K, qxs, qys, us, sub.start, sub.stop - 1)
        inv = 1.0 / np.sqrt(dx * dx + dy * dy)
        inv[~np.isfinite(inv)] = 0.0
        if nx is None:
            nx, ny = np.zeros_like(u), np.zeros_like(u)
        nx[pos], ny[pos] = -dy * inv, dx * inv
        u[pos] = us
        e2 = np.maximum.reduceat(err2, sub.start)
        prev = best2[runs]
        better = e2 < prev
        won = runs[better]
        alpha[:, won] = al[:, better]
        best2[won] = e2[better]
        best_u[pos] = np.where(better[sub.rid], us, best_u[pos])
        cut = _CUT[rnd] ** 2 * tol2 if rnd < len(_CUT) else tol2
        active[runs[(e2 <= tol2) | (e2 > _STALL * prev) | (e2 > cut)]] = False
        if not active.any():
            break
    return alpha, best_u


def _argmax_by(v, grp):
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


def _least_squares(qx, qy, u, start, tp, t01, chord, span, normal=None):
    """``(α1, α2)`` ``(2, k)`` per run, for ``c1 = α1·t0`` and ``c2 = e − α2·t1``, the run
    starting at the origin and ending at ``e``; ``tp`` holds ``t0, t1, e`` by
    coordinate, per point.

    Without ``normal`` this is Schneider's 2×2 system: least squared distances
    to the points at their parameters. Given the current curve's unit normals
    at the parameters, only the distances along them count (tangent distance
    minimisation), which converges much faster once the parameters are near
    the points' feet. Degenerate or non-positive solutions fall back to a
    third of the chord (a quarter of the arc length for short chords).
    """
    t0x, t0y, t1x, t1y, ex, ey = tp
    s = 1.0 - u
    su = s * u
    b1, b2 = 3.0 * s * su, 3.0 * su * u
    w3 = u * u * (3.0 - 2.0 * u)  # b2 + b3
    cx, cy = w3 * ex - qx, w3 * ey - qy  # the curve's offset from the point, but for α1, α2
    if normal is None:
        ac = b1 * (t0x * cx + t0y * cy)
        bc = b2 * (t1x * cx + t1y * cy)
        sums = [np.add.reduceat(v, start) for v in (b1 * b1, b1 * b2, b2 * b2, ac, bc)]
        c12 = -t01 * sums[1]
    else:
        nx, ny = normal
        na = b1 * (nx * t0x + ny * t0y)
        nb = b2 * (nx * t1x + ny * t1y)
        nc = nx * cx + ny * cy
        sums = [np.add.reduceat(v, start) for v in (na * na, na * nb, nb * nb, na * nc, nb * nc)]
        c12 = -sums[1]
    c11, c22, r1, r2 = sums[0], sums[2], sums[3], -sums[4]
    det = c11 * c22 - c12 * c12
    alpha1 = (c12 * r2 - c22 * r1) / det
    alpha2 = (c12 * r1 - c11 * r2) / det
    eps = 1e-6 * span
    fine = ((np.abs(det) > 1e-12 * c11 * c22) & np.isfinite(alpha1) & np.isfinite(alpha2)
            & (alpha1 > eps) & (alpha2 > eps))
    guess = np.where(chord > 0.1 * span, chord, 0.25 * span) / 3.0
    return np.stack([np.where(fine, alpha1, guess), np.where(fine, alpha2, guess)])


def _local_power(alpha, ex, ey, t0, t1):
    """Power-basis coefficients ``(6, k)`` (of ``t, t², t³``, by coordinate) of the cubics
    ``0, α1·t0, e − α2·t1, e``."""
    c1x, c1y = alpha[0] * t0[:, 0], alpha[0] * t0[:, 1]
    c2x, c2y = ex - alpha[1] * t1[:, 0], ey - alpha[1] * t1[:, 1]
    return np.stack([3.0 * c1x, 3.0 * c1y, 3.0 * (c2x - 2.0 * c1x), 3.0 * (c2y - 2.0 * c1y),
                     ex + 3.0 * (c1x - c2x), ey + 3.0 * (c1y - c2y)])


def _horner(K, t):
    """Points ``(x, y)`` at ``t`` of the cubics with local power coefficients ``K``."""
    return (t * (K[0] + t * (K[2] + t * K[4])), t * (K[1] + t * (K[3] + t * K[5])))


def _err2(K, qx, qy, u):
    x, y = _horner(K, u)
    x, y = x - qx, y - qy
    return x * x + y * y


def _newton(K, qx, qy, u, first, last):
    """One Newton–Raphson step of every inner parameter towards its point's foot, kept if closer.

    Returns the parameters, their points' squared distances to the curve, and
    the curve's derivative at the parameters before the step.
    """
    k1x, k1y, k2x, k2y, k3x, k3y = K
    x, y = _horner(K, u)
    x, y = x - qx, y - qy
    dx = k1x + u * (2.0 * k2x + 3.0 * u * k3x)
    dy = k1y + u * (2.0 * k2y + 3.0 * u * k3y)
    ddx = 2.0 * k2x + 6.0 * u * k3x
    ddy = 2.0 * k2y + 6.0 * u * k3y
    num = x * dx + y * dy
    den = dx * dx + dy * dy + x * ddx + y * ddy
    v = np.fmin(np.fmax(u - num / den, 0.0), 1.0)  # NaN steps give 0 and are then refused
    v[first], v[last] = 0.0, 1.0
    err2 = x * x + y * y
    ev2 = _err2(K, qx, qy, v)
    closer = ev2 < err2
    return u + closer * (v - u), np.fmin(ev2, err2), dx, dy


def _curve_gaps(pts, a, b, K, ox, oy, runs, g, u, err, tol):
    """Per run in ``runs``: -1 if its cubic (local coefficients ``K``, origin ``ox, oy``)
    lies within ``tol`` of its polyline, else the gather position of a point next
    to the worst place found.

    Between consecutive points ``p_i, p_i+1`` with parameters ``u_i, u_i+1``
    (``h`` apart) the curve is within ``h²·M/8`` of its chord ``B(u_i)→B(u_i+1)``,
    ``M`` the larger ``|B''|`` at the two ends (``B''`` is affine), and that chord
    is within ``max(e_i, e_i+1)`` of the segment ``p_i→p_i+1`` (``e`` the point
    errors; the gap between the two chords is an affine vector). The intervals
    chain from ``u = 0`` to ``u = 1``, so they cover the whole curve. Intervals
    where this bound exceeds ``tol`` are sampled so that their chords stay within
    ``ε ≤ tol/20`` of the curve and bounded by :func:`_chord_bounds`; a chord
    whose bound exceeds ``tol − ε`` only because it is long is resampled
    eightfold, up to three times, before the cubic is rejected.
    """
    sub = _gather(g.start[runs], g.stop[runs] - 2)
    ip = sub.idx
    k2x, k2y, k3x, k3y = K[2:, runs[sub.rid]]
    u0, u1 = u[ip], u[ip + 1]
    a0x, a0y = 2.0 * k2x + 6.0 * u0 * k3x, 2.0 * k2y + 6.0 * u0 * k3y
    a1x, a1y = 2.0 * k2x + 6.0 * u1 * k3x, 2.0 * k2y + 6.0 * u1 * k3y
    bound = np.sqrt(np.maximum(a0x * a0x + a0y * a0y, a1x * a1x + a1y * a1y))
    h = np.abs(u1 - u0)
    worst = np.full(len(runs), -1, np.intp)
    weak = np.flatnonzero(np.maximum(err[ip], err[ip + 1]) + bound * h * h / 8.0 > tol)
    if not len(weak):
        return worst
    cr, pos, bound = sub.rid[weak], ip[weak], bound[weak]
    lo, hi = np.fmin(u0[weak], u1[weak]), np.fmax(u0[weak], u1[weak])
    n = np.clip(np.ceil((hi - lo) * np.sqrt(bound / (8.0 * tol / 20.0))), 1, 512).astype(np.intp)
    hopeless = bound * ((hi - lo) / n) ** 2 / 8.0 >= 0.5 * tol
    if hopeless.any():
        worst[cr[hopeless]] = pos[hopeless]
        keep = worst[cr] < 0
        cr, pos, bound, lo, hi, n = cr[keep], pos[keep], bound[keep], lo[keep], hi[keep], n[keep]
    j = np.arange(int(n.sum())) - np.repeat(np.cumsum(n) - n, n)
    cr, pos, bound = np.repeat(cr, n), np.repeat(pos, n), np.repeat(bound, n)
    step = np.repeat((hi - lo) / n, n)
    lo = np.repeat(lo, n) + j * step
    hi = lo + step
    gr = runs[cr]
    for rounds in range(4):
        if not len(cr):
            break
        gap, far = _chord_bounds(pts, K[:, gr], ox[gr], oy[gr], g.idx[pos], a[gr], b[gr] - 1,
                                 lo, hi)
        lim = tol - bound * (hi - lo) ** 2 / 8.0
        farbad = far > lim
        if farbad.any():
            # a sampled curve point itself is too far: no refinement helps
            out = np.zeros(len(runs), bool)
            out[cr[farbad]] = True
            sel = np.flatnonzero(out[cr])
            r, at = _argmax_by(far[sel], cr[sel])
            worst[r] = pos[sel[at]]
            keep = ~out[cr]
            cr, gr, pos, bound, lo, hi, gap, lim = (
                cr[keep], gr[keep], pos[keep], bound[keep], lo[keep], hi[keep], gap[keep],
                lim[keep])
        bad = gap > lim
        if not bad.any():
            break
        cr, gr, pos, bound, lo, hi, gap = (
            cr[bad], gr[bad], pos[bad], bound[bad], lo[bad], hi[bad], gap[bad])
        if rounds == 3:
            r, at = _argmax_by(gap, cr)
            worst[r] = pos[at]
            break
        t = lo[:, None] + (hi - lo)[:, None] * np.linspace(0.0, 1.0, 9)
        lo, hi = t[:, :-1].ravel(), t[:, 1:].ravel()
        cr, gr, pos, bound = (np.repeat(cr, 8), np.repeat(gr, 8), np.repeat(pos, 8),
                              np.repeat(bound, 8))
    return worst


def _chord_bounds(pts, K, ox, oy, centre, seg_lo, seg_hi, lo, hi, window=2):
    """Per chord ``B(lo)→B(hi)`` of a cubic (local coefficients ``K``, origin ``ox, oy``):
    an upper bound of its distance to the polyline through points ``seg_lo`` to
    ``seg_hi + 1``, and the larger distance of its two ends.

    Candidates are the ``2·window + 1`` segments around segment ``centre``; a
    subset can only raise a distance, so the bound stays an upper bound. The
    distance to one segment is convex along a chord, hence at most the line
    through its two end values; the distance to the union is at most the lower
    envelope of such lines, taken over three candidates (nearest to either end,
    and best for both ends) and maximised exactly.
    """
    j = np.clip(centre + np.arange(-window, window + 1)[:, None], seg_lo, seg_hi)
    sx, sy = pts.x[j] - ox, pts.y[j] - oy
    vx, vy = pts.x[j + 1] - pts.x[j], pts.y[j + 1] - pts.y[j]
    den = vx * vx + vy * vy
    inv = np.where(den > 0, 1.0 / den, 0.0)

    def dist(t):
        px, py = _horner(K, t)
        px, py = px - sx, py - sy
        f = np.fmin(np.fmax((px * vx + py * vy) * inv, 0.0), 1.0)
        px, py = px - f * vx, py - f * vy
        return np.sqrt(px * px + py * py)

    d0, d1 = dist(lo), dist(hi)
    cols = np.arange(len(lo))
    pick = (d0.argmin(0), d1.argmin(0), np.maximum(d0, d1).argmin(0))
    start = [d0[i, cols] for i in pick]  # line k runs from start[k] at x=0 to end[k] at x=1
    end = [d1[i, cols] for i in pick]
    rise = [e - s for s, e in zip(start, end, strict=True)]
    far = np.maximum(start[0], end[1])
    best = far
    for i, m in ((0, 1), (0, 2), (1, 2)):
        x = np.fmin(np.fmax((start[m] - start[i]) / (rise[i] - rise[m]), 0.0), 1.0)
        env = np.fmin(np.fmin(start[0] + x * rise[0], start[1] + x * rise[1]),
                      start[2] + x * rise[2])
        best = np.fmax(best, env)
    return best, far


# -- merging and assembly -----------------------------------------------------------


def _merge_pieces(pts, kind, start, end, ctrl, task, ring, failed, tol):
    """Merge neighbouring pieces pairwise, in rounds, while the check allows.

    Two cubics of one run are refitted as one cubic with the outer tangents
    (splitting at the worst point over-segments); two straight pieces of one
    ring become one line when every point they cover is within ``tol`` of it.
    Each round tries disjoint pairs only; a failed pair is not retried until
    one of its pieces changes, nor is a pair that covers a run found too much
    for one cubic while splitting (``failed``; the refit would be the same,
    with the same end tangents).
    """
    tried = np.zeros(len(kind), bool)  # tried[q]: merging q with q + 1 failed
    while len(kind) > 1:
        cand = (kind[1:] == kind[:-1]) & (ring[1:] == ring[:-1]) & ~tried[:-1]
        cand &= (kind[:-1] == LINE) | (task[1:] == task[:-1])
        cand[cand] = ~np.isin(start[:-1][cand] * len(pts.p) + end[1:][cand], failed)
        if not cand.any():
            break
        idx = np.arange(len(cand))
        head = np.maximum.accumulate(np.where(cand & ~np.r_[False, cand[:-1]], idx, 0))
        q = np.flatnonzero(cand & ((idx - head) % 2 == 0))
        ok = np.zeros(len(q), bool)
        new = np.full((len(q), 4, 2), np.nan)
        lines = kind[q] == LINE
        ql = q[lines]
        if len(ql):
            ok[lines] = _chord_deviation(pts, start[ql], end[ql + 1]) <= tol
        qc = q[~lines]
        if len(qc):
            left, right = ctrl[qc], ctrl[qc + 1]
            t0 = _units(left[:, 1] - left[:, 0], left[:, 2] - left[:, 0])
            t1 = _units(right[:, 3] - right[:, 2], right[:, 3] - right[:, 1])
            good, c, _, _ = _fit_cubics(pts, start[qc], end[qc + 1], t0, t1, tol)
            ok[~lines] = good
            new[~lines] = c
        tried[q[~ok]] = True
        m = q[ok]
        if not len(m):
            continue
        end[m] = end[m + 1]
        ctrl[m] = new[ok]
        tried[m] = False
        tried[m[m > 0] - 1] = False
        keep = np.ones(len(kind), bool)
        keep[m + 1] = False
        kind, start, end, ctrl, task, ring, tried = (
            kind[keep], start[keep], end[keep], ctrl[keep], task[keep], ring[keep], tried[keep])
    return kind, start, end, ctrl


def _assemble(p, p0, kind, start, end, ctrl, closed):
    out = np.where((kind == LINE)[:, None, None], line_ctrl(p[start], p[end]), ctrl[:, 1:])
    out[:, 2] = p[end]
    return Subpath(p0, kind, out, closed)


# -- distances ----------------------------------------------------------------------


def segment_distances(q: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances from points ``q`` to segments ``a→b`` (``(..., 2)`` arrays, broadcast)."""
    ab = b - a
    aq = q - a
    den = np.einsum("...j,...j->...", ab, ab)
    t = np.einsum("...j,...j->...", aq, ab)
    t = np.clip(np.divide(t, den, out=np.zeros_like(t), where=den > 0), 0.0, 1.0)
    d = aq - t[..., None] * ab
    return np.hypot(d[..., 0], d[..., 1])


def polyline_distances(q: np.ndarray, line: np.ndarray) -> np.ndarray:
    """Distance ``(n,)`` from each point ``q`` ``(n, 2)`` to the polyline ``line`` ``(k, 2)``.

    Points are processed in blocks so that at most about a million
    point–segment pairs are held at once.
    """
    q = np.asarray(q, dtype=np.float64).reshape(-1, 2)
    line = np.asarray(line, dtype=np.float64).reshape(-1, 2)
    if len(line) == 1:
        return np.hypot(*(q - line[0]).T)
    a, b = line[:-1], line[1:]
    rows = max(1, _CHUNK // len(a))
    out = np.empty(len(q))
    for k in range(0, len(q), rows):
        out[k : k + rows] = segment_distances(q[k : k + rows, None, :], a, b).min(axis=1)
    return out
