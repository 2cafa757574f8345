"""Fitting cubic Béziers back to point runs.

Schneider's algorithm ("An Algorithm for Automatically Fitting Digitized
Curves", Graphics Gems, 1990) in numpy, with its result *checked*:

1. The ring is split at corners (turning angle above ``corner_angle``, 35° by
   default) and at sharp local kinks (a turn of at least 15° that is at least
   three times the turn at both neighbouring vertices). An edge more than four
   times as long as one of its neighbours is kept as a straight segment of its
   own; a curve meeting it at a turn below 10° takes its direction as tangent.
   For that length comparison a vertex that splits an almost straight edge
   unevenly (it lies within ``tolerance/16`` of its neighbours' chord and one
   of its edges is over four times the other) does not end an edge: the edges
   on both sides count as one.
2. A run whose points all lie within ``tolerance`` of its chord becomes one
   straight segment. Otherwise a cubic is fitted by least squares with
   chord-length parameters and end tangents estimated from the run's first and
   last three points, refined by Newton–Raphson reparameterisation, and split
   at the worst point (tangent-continuous there) until it passes the check.
   Neighbouring cubics of one run, and neighbouring straight segments, are then
   merged pairwise in rounds while the check allows.
3. The check, per cubic: (a) every input point ``p_i`` is within
   ``tolerance`` of the curve, measured as ``|B(u_i) − p_i|`` at its own
   parameter (an upper bound of the true distance); (b) every curve point is
   within ``tolerance`` of the input polyline: the cubic is sampled so densely
   that its chords stay within ``ε ≤ tolerance/20`` of it (second-derivative
   bound), and each chord's distance to the polyline is bounded from above
   through the convexity of the distance to a segment (see
   :func:`_chord_bounds`); the bound must not exceed ``tolerance − ε``.
   Chords that fail only because they are long are resampled first. Two-point
   runs are exact straight lines, so the recursion always ends.
4. Straight segments are merged only while every input point they cover stays
   within ``tolerance`` of the merged segment, which keeps both directions of
   the bound (a polyline within ``d`` of a segment with the same ends also
   covers it within ``d``).

Every stage works on all runs of all rings at once: runs are concatenated
index ranges into one point array, per-run sums and maxima are segmented
reductions (``np.add.reduceat``, ``np.maximum.reduceat``), and each round of
splitting or merging is one vectorised pass.

Units are those of the points; ``tolerance`` is a distance in the same units.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from skeletal.errors import InputError
from skeletal.geometry.path import CUBIC, LINE, Subpath, line_ctrl

#: Largest number of pairwise point–segment distances computed in one block.
_CHUNK = 1 << 20
#: Least-squares rounds per fit (each followed by Newton steps), at most.
_ROUNDS = 12
#: Newton–Raphson reparameterisation steps after each least-squares solve.
_NEWTON = 2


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
    at the end) and its runs ``p[a..b]`` with end tangents (NaN: estimate)."""

    p: np.ndarray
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
    empty = np.zeros(0, np.intp)
    if len(p) == 1:
        return _Ring(p, bool(closed), empty, empty, np.zeros((0, 2)), np.zeros((0, 2)))
    closed = bool(closed)
    breaks, smooth_dir = _breaks(p, closed, np.radians(corner_angle), tolerance)
    if closed:
        if len(breaks):
            shift = int(breaks[0])
            p = np.roll(p, -shift, axis=0)
            smooth_dir = np.roll(smooth_dir, -shift, axis=0)
            breaks = np.append(breaks - shift, len(p))
            p = np.vstack([p, p[:1]])
            smooth_dir = np.vstack([smooth_dir, smooth_dir[:1]])
        else:
            t = _mid_tangents(p[-1:], p[:1], p[1:2])
            p = np.vstack([p, p[:1]])
            return _Ring(p, True, np.array([0]), np.array([len(p) - 1]), t, t.copy())
    a, b = breaks[:-1], breaks[1:]
    return _Ring(p, closed, a, b, smooth_dir[a], smooth_dir[b])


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
    else:
        if n > 2:
            turn[1:-1] = _angle(unit[:-1], unit[1:])
        neigh = np.full(n, np.inf)
        if n > 2:
            neigh[1:-1] = np.maximum(turn[:-2], turn[2:])
    is_corner = (turn > corner) | ((turn >= np.radians(15.0)) & (turn >= 3.0 * neigh))
    if not closed:
        is_corner[[0, -1]] = True
    # long[j]: edge j is much longer than one of its neighbours.
    if closed:
        nb = np.minimum(np.roll(length, 1), np.roll(length, -1))
        long_edge = length > 4.0 * nb if e > 2 else np.zeros(e, bool)
    else:
        nb = np.full(e, np.inf)
        if e > 1:
            nb[1:] = length[:-1]
            nb[:-1] = np.minimum(nb[:-1], length[1:])
        long_edge = length > 4.0 * nb
    # A long edge ends a run only where it matters: a curve leaving its end
    # vertex along the neighbouring edge (at the turn θ there) and bending back
    # onto the edge strays from it by about L·θ/4, so that must exceed tol.
    bent = lambda length, theta: length * np.sin(np.minimum(theta, np.pi / 2)) > 4.0 * tol
    # vertex i starts edge i and ends edge i-1.
    starts_long = np.zeros(n, bool)
    ends_long = np.zeros(n, bool)
    starts_long[:e] = long_edge & bent(length, turn[:e])
    if closed:
        ends_long = np.roll(long_edge, 1) & bent(np.roll(length, 1), turn)
    else:
        ends_long[1:] = long_edge & bent(length, turn[1:])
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
    """The points of runs ``P[a_r..b_r]`` laid end to end.

    ``idx`` holds their indices into ``P``, ``rid`` the run of each, and run
    ``r`` occupies positions ``start[r]`` to ``stop[r] - 1``.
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


def _fit_rings(rings: list[_Ring], tol: float) -> list[Subpath]:
    if not rings:
        return []
    offset = np.cumsum([0] + [len(r.p) for r in rings])
    P = np.vstack([r.p for r in rings])
    # C[i]: arc length along P up to point i (only differences within a ring matter).
    C = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(P, axis=0).T))])
    a = np.concatenate([r.a + o for r, o in zip(rings, offset, strict=False)])
    b = np.concatenate([r.b + o for r, o in zip(rings, offset, strict=False)])
    t0 = np.concatenate([r.t0 for r in rings]).reshape(-1, 2)
    t1 = np.concatenate([r.t1 for r in rings]).reshape(-1, 2)
    task = np.arange(len(a))
    kind, start, end, ctrl, task = _fit_runs(P, C, a.astype(np.intp), b.astype(np.intp),
                                             t0, t1, task, tol)
    ring = np.searchsorted(offset, start, side="right") - 1
    kind, start, end, ctrl = _merge_pieces(P, C, kind, start, end, ctrl, task, ring, tol)
    ring = np.searchsorted(offset, start, side="right") - 1
    cut = np.searchsorted(ring, np.arange(len(rings) + 1))
    out = []
    for r, ring_ in enumerate(rings):
        s = slice(cut[r], cut[r + 1])
        out.append(_assemble(P, ring_.p[0], kind[s], start[s], end[s], ctrl[s], ring_.closed))
    return out


def _fit_runs(P, C, a, b, t0, t1, task, tol):
    """Pieces ``(kind, start, end, ctrl, task)`` covering every run, sorted by start.

    All runs are processed together: straight ones are kept, the others get a
    checked cubic or are split at their worst point, level by level.
    """
    none = np.zeros(0, np.intp)
    kinds, starts, ends = [np.zeros(0, np.int8)], [none], [none]
    ctrls, tasks = [np.zeros((0, 4, 2))], [none]

    def emit(kind, i, j, c, tk):
        kinds.append(np.full(len(i), kind, np.int8))
        starts.append(i)
        ends.append(j)
        ctrls.append(c)
        tasks.append(tk)

    while len(a):
        line = b - a == 1
        rest = np.flatnonzero(~line)
        if len(rest):
            line[rest] = _chord_deviation(P, a[rest], b[rest]) <= tol
        emit(LINE, a[line], b[line], np.full((int(line.sum()), 4, 2), np.nan), task[line])
        keep = ~line
        a, b, t0, t1, task = a[keep], b[keep], t0[keep], t1[keep], task[keep]
        if not len(a):
            break
        need = np.isnan(t0[:, 0])
        if need.any():
            t0[need] = _end_tangents(P[a[need]], P[a[need] + 1], P[a[need] + 2])
        need = np.isnan(t1[:, 0])
        if need.any():
            t1[need] = -_end_tangents(P[b[need]], P[b[need] - 1], P[b[need] - 2])
        ok, ctrl, split = _fit_cubics(P, C, a, b, t0, t1, tol)
        emit(CUBIC, a[ok], b[ok], ctrl[ok], task[ok])
        f = ~ok
        k = split[f]
        tm = _mid_tangents(P[k - 1], P[k], P[k + 1])
        a, b = np.concatenate([a[f], k]), np.concatenate([k, b[f]])
        t0, t1 = np.concatenate([t0[f], tm]), np.concatenate([tm, t1[f]])
        task = np.concatenate([task[f], task[f]])
    start = np.concatenate(starts)
    order = np.argsort(start, kind="stable")
    return (np.concatenate(kinds)[order], start[order], np.concatenate(ends)[order],
            np.concatenate(ctrls)[order], np.concatenate(tasks)[order])


def _chord_deviation(P, a, b):
    """Per run, the largest distance of its points ``P[a..b]`` to the segment ``P[a]→P[b]``."""
    g = _gather(a, b)
    d = segment_distances(P[g.idx], P[a][g.rid], P[b][g.rid])
    return np.maximum.reduceat(d, g.start)


def _fit_cubics(P, C, a, b, t0, t1, tol):
    """Checked cubics for the runs ``P[a..b]`` (three points or more) with end tangents.

    Returns ``(ok, ctrl, split)``: which runs passed the check, their control
    points ``(k, 4, 2)``, and for the others an inner point to split at.
    """
    g = _gather(a, b)
    q = P[g.idx]
    span = C[b] - C[a]
    u = (C[g.idx] - C[a][g.rid]) / span[g.rid]
    first, last = g.start, g.stop - 1
    u[first], u[last] = 0.0, 1.0
    p0, p3 = P[a], P[b]
    chord = np.hypot(*(p3 - p0).T)
    k = len(a)
    best = np.zeros((k, 4, 2))
    best_e = np.full(k, np.inf)
    best_u, best_err = u.copy(), np.full(len(u), np.inf)
    active = np.ones(k, bool)
    for _ in range(_ROUNDS):
        runs = np.flatnonzero(active)
        if len(runs) == k:
            pos, sub = slice(None), g
        else:
            sub = _gather(g.start[runs], g.stop[runs] - 1)
            pos = sub.idx
        qs, us = q[pos], u[pos]
        ctrl = _least_squares(qs, us, sub, p0[runs], p3[runs], t0[runs], t1[runs],
                              chord[runs], span[runs])
        coef = _power(ctrl)[sub.rid]
        err = _point_errors(coef, qs, us)
        for _ in range(_NEWTON):
            us, err = _newton(coef, qs, us, err, sub.start, sub.stop - 1)
        u[pos] = us
        e = np.maximum.reduceat(err, sub.start)
        better = e < best_e[runs]
        stalled = e > 0.95 * best_e[runs]
        best[runs[better]] = ctrl[better]
        best_e[runs[better]] = e[better]
        on = better[sub.rid]
        best_u[pos] = np.where(on, us, best_u[pos])
        best_err[pos] = np.where(on, err, best_err[pos])
        active[runs[(e <= tol) | stalled | (e > 50.0 * tol)]] = False
        if not active.any():
            break
    split = np.zeros(k, np.intp)
    bad = ~(best_e <= tol)
    if bad.any():
        inner = best_err.copy()
        inner[first], inner[last] = -1.0, -1.0
        sel = np.flatnonzero(bad[g.rid])
        runs, pos = _argmax_by(inner[sel], g.rid[sel])
        pos = np.clip(sel[pos], first[runs] + 1, last[runs] - 1)
        split[runs] = g.idx[pos]
    good = np.flatnonzero(~bad)
    if len(good):
        worst = _curve_gaps(P, a, b, best, good, g, best_u, best_err, tol)
        fail = worst >= 0
        if fail.any():
            runs = good[fail]
            split[runs] = g.idx[np.clip(worst[fail], g.start[runs] + 1, g.stop[runs] - 2)]
            bad[runs] = True
    return ~bad, best, split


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


def _least_squares(q, u, g, p0, p3, t0, t1, chord, span):
    """Control points with ``c1 = p0 + α1·t0``, ``c2 = p3 − α2·t1`` (Schneider's 2×2 system)."""
    s = 1.0 - u
    b1, b2 = 3.0 * s * s * u, 3.0 * s * u * u
    w0 = s * s * (s + 3.0 * u)  # b0 + b1
    w3 = 1.0 - w0  # b2 + b3
    rid = g.rid
    r = q - w0[:, None] * p0[rid] - w3[:, None] * p3[rid]
    tr0, tr1 = t0[rid], t1[rid]
    rt0 = r[:, 0] * tr0[:, 0] + r[:, 1] * tr0[:, 1]
    rt1 = r[:, 0] * tr1[:, 0] + r[:, 1] * tr1[:, 1]
    sums = np.add.reduceat(np.stack([b1 * b1, b1 * b2, b2 * b2, b1 * rt0, b2 * rt1], axis=1),
                           g.start, axis=0)
    c11, c22 = sums[:, 0], sums[:, 2]
    c12 = -sums[:, 1] * np.einsum("ij,ij->i", t0, t1)
    x1, x2 = sums[:, 3], -sums[:, 4]
    det = c11 * c22 - c12 * c12
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        alpha1 = (x1 * c22 - x2 * c12) / det
        alpha2 = (c11 * x2 - c12 * x1) / det
    eps = 1e-6 * span
    fine = ((np.abs(det) > 1e-12 * c11 * c22) & np.isfinite(alpha1) & np.isfinite(alpha2)
            & (alpha1 > eps) & (alpha2 > eps))
    guess = np.where(chord > 0.1 * span, chord, 0.25 * span) / 3.0
    alpha1, alpha2 = np.where(fine, alpha1, guess), np.where(fine, alpha2, guess)
    return np.stack([p0, p0 + alpha1[:, None] * t0, p3 - alpha2[:, None] * t1, p3], axis=1)


def _newton(coef, q, u, err, first, last):
    """One Newton–Raphson step of every inner parameter towards its point's foot, kept if closer.

    Returns the parameters and their points' distances to the curve.
    """
    t = u[:, None]
    k1, k2, k3 = coef[:, 1], coef[:, 2], coef[:, 3]
    d = coef[:, 0] + t * (k1 + t * (k2 + t * k3)) - q
    d1 = k1 + t * (2.0 * k2 + 3.0 * t * k3)
    d2 = 2.0 * k2 + 6.0 * t * k3
    num = d[:, 0] * d1[:, 0] + d[:, 1] * d1[:, 1]
    den = d1[:, 0] ** 2 + d1[:, 1] ** 2 + d[:, 0] * d2[:, 0] + d[:, 1] * d2[:, 1]
    step = np.divide(num, den, out=np.zeros_like(num), where=np.abs(den) > 1e-300)
    v = np.clip(u - step, 0.0, 1.0)
    v[first], v[last] = 0.0, 1.0
    ev = _point_errors(coef, q, v)
    closer = ev < err
    return np.where(closer, v, u), np.where(closer, ev, err)


def _curve_gaps(P, a, b, ctrl, runs, g, u, err, tol):
    """Per run in ``runs``: -1 if its cubic lies within ``tol`` of its polyline, else the
    gather position of a point next to the worst place found.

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
    ip, ir = sub.idx, sub.rid
    coef = _power(ctrl[runs])
    k2, k3 = coef[ir, 2], coef[ir, 3]
    u0, u1 = u[ip], u[ip + 1]
    acc0 = 2.0 * k2 + 6.0 * u0[:, None] * k3
    acc1 = 2.0 * k2 + 6.0 * u1[:, None] * k3
    bound = np.maximum(np.hypot(acc0[:, 0], acc0[:, 1]), np.hypot(acc1[:, 0], acc1[:, 1]))
    h = np.abs(u1 - u0)
    worst = np.full(len(runs), -1, np.intp)
    weak = np.flatnonzero(np.maximum(err[ip], err[ip + 1]) + bound * h * h / 8.0 > tol)
    if not len(weak):
        return worst
    cr, pos, bound = ir[weak], ip[weak], bound[weak]
    lo, hi = np.minimum(u0[weak], u1[weak]), np.maximum(u0[weak], u1[weak])
    n = np.clip(np.ceil((hi - lo) * np.sqrt(bound / (8.0 * tol / 20.0))), 1, 512).astype(np.intp)
    hopeless = bound * ((hi - lo) / n) ** 2 / 8.0 >= 0.5 * tol
    if hopeless.any():
        worst[cr[hopeless]] = pos[hopeless]
        keep = ~np.isin(cr, cr[hopeless])
        cr, pos, bound, lo, hi, n = cr[keep], pos[keep], bound[keep], lo[keep], hi[keep], n[keep]
    j = np.arange(int(n.sum())) - np.repeat(np.cumsum(n) - n, n)
    cr, pos, bound = np.repeat(cr, n), np.repeat(pos, n), np.repeat(bound, n)
    step = np.repeat((hi - lo) / n, n)
    lo = np.repeat(lo, n) + j * step
    hi = lo + step
    seg_lo, seg_hi = a[runs] , b[runs] - 1
    for rounds in range(4):
        if not len(cr):
            break
        gap, far = _chord_bounds(P, coef[cr], g.idx[pos], seg_lo[cr], seg_hi[cr], lo, hi)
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
            cr, pos, bound, lo, hi, gap, lim = (
                cr[keep], pos[keep], bound[keep], lo[keep], hi[keep], gap[keep], lim[keep])
        bad = gap > lim
        if not bad.any():
            break
        cr, pos, bound, lo, hi, gap = cr[bad], pos[bad], bound[bad], lo[bad], hi[bad], gap[bad]
        if rounds == 3:
            r, at = _argmax_by(gap, cr)
            worst[r] = pos[at]
            break
        t = lo[:, None] + (hi - lo)[:, None] * np.linspace(0.0, 1.0, 9)
        lo, hi = t[:, :-1].ravel(), t[:, 1:].ravel()
        cr, pos, bound = np.repeat(cr, 8), np.repeat(pos, 8), np.repeat(bound, 8)
    return worst


def _chord_bounds(P, coef, centre, seg_lo, seg_hi, lo, hi, window=2):
    """Per chord ``B(lo)→B(hi)`` of the cubic ``coef``: an upper bound of its distance to
    the polyline ``P[seg_lo..seg_hi + 1]``, and the larger distance of its two ends.

    Candidates are the ``2·window + 1`` segments around segment ``centre``; a
    subset can only raise a distance, so the bound stays an upper bound. The
    distance to one segment is convex along a chord, hence at most the line
    through its two end values; the distance to the union is at most the lower
    envelope of such lines, taken over three candidates (nearest to either end,
    and best for both ends) and maximised exactly.
    """
    j = np.clip(centre[:, None] + np.arange(-window, window + 1),
                seg_lo[:, None], seg_hi[:, None])
    sa, sb = P[j], P[j + 1]
    d0 = segment_distances(_horner(coef, lo)[:, None, :], sa, sb)
    d1 = segment_distances(_horner(coef, hi)[:, None, :], sa, sb)
    r = np.arange(len(d0))[:, None]
    pick = np.stack([d0.argmin(1), d1.argmin(1), np.maximum(d0, d1).argmin(1)], axis=1)
    lo_d, hi_d = d0[r, pick], d1[r, pick]  # (c, 3): each line from lo_d at x=0 to hi_d at x=1
    i, m = np.array([0, 0, 1]), np.array([1, 2, 2])
    rise = hi_d - lo_d
    slope = rise[:, i] - rise[:, m]
    x = np.divide(lo_d[:, m] - lo_d[:, i], slope, out=np.zeros_like(slope),
                  where=np.abs(slope) > 1e-300)
    ones = np.ones((len(x), 1))
    x = np.concatenate([np.clip(x, 0.0, 1.0), 0 * ones, ones], axis=1)
    env = (lo_d[:, None, :] + x[:, :, None] * rise[:, None, :]).min(axis=2)
    return env.max(axis=1), np.maximum(d0.min(axis=1), d1.min(axis=1))


# -- merging and assembly -----------------------------------------------------------


def _merge_pieces(P, C, kind, start, end, ctrl, task, ring, tol):
    """Merge neighbouring pieces pairwise, in rounds, while the check allows.

    Two cubics of one run are refitted as one cubic with the outer tangents
    (splitting at the worst point over-segments); two straight pieces of one
    ring become one line when every point they cover is within ``tol`` of it.
    Each round tries disjoint pairs only; a failed pair is not retried until
    one of its pieces changes.
    """
    tried = np.zeros(len(kind), bool)  # tried[q]: merging q with q + 1 failed
    while len(kind) > 1:
        same = (kind[1:] == kind[:-1]) & (ring[1:] == ring[:-1])
        same &= (kind[:-1] == LINE) | (task[1:] == task[:-1])
        cand = same & ~tried[:-1]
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
            ok[lines] = _chord_deviation(P, start[ql], end[ql + 1]) <= tol
        qc = q[~lines]
        if len(qc):
            left, right = ctrl[qc], ctrl[qc + 1]
            t0 = _units(left[:, 1] - left[:, 0], left[:, 2] - left[:, 0])
            t1 = _units(right[:, 3] - right[:, 2], right[:, 3] - right[:, 1])
            good, c, _ = _fit_cubics(P, C, start[qc], end[qc + 1], t0, t1, tol)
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


def _assemble(P, p0, kind, start, end, ctrl, closed):
    out = np.where((kind == LINE)[:, None, None], line_ctrl(P[start], P[end]), ctrl[:, 1:])
    out[:, 2] = P[end]
    return Subpath(p0, kind, out, closed)


# -- numpy kernels ----------------------------------------------------------------


def _power(ctrl):
    """Power-basis coefficients ``(k, 4, 2)`` of ``1, t, t², t³`` for cubics ``(k, 4, 2)``."""
    c0, c1, c2, c3 = ctrl[:, 0], ctrl[:, 1], ctrl[:, 2], ctrl[:, 3]
    return np.stack([c0, 3.0 * (c1 - c0), 3.0 * (c2 - 2.0 * c1 + c0),
                     c3 - c0 + 3.0 * (c1 - c2)], axis=1)


def _horner(coef, t):
    """Points ``(n, 2)`` of the cubics with coefficients ``coef`` ``(n, 4, 2)`` at ``t`` ``(n,)``."""
    t = t[:, None]
    return coef[:, 0] + t * (coef[:, 1] + t * (coef[:, 2] + t * coef[:, 3]))


def _point_errors(coef, q, u):
    d = _horner(coef, u) - q
    return np.hypot(d[:, 0], d[:, 1])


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
