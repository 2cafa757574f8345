"""Fitting cubic Béziers back to point runs.

Schneider's algorithm ("An Algorithm for Automatically Fitting Digitized
Curves", Graphics Gems, 1990) in numpy, with its result *checked*:

1. The ring is split at corners (turning angle above ``corner_angle``, 35° by
   default) and at sharp local kinks (a turn of at least 15° that is at least
   three times the turn at both neighbouring vertices). An edge more than four
   times as long as one of its neighbours is kept as a straight segment of its
   own; a curve meeting it at a turn below 10° takes its direction as tangent.
2. A run whose points all lie within ``tolerance`` of its chord becomes one
   straight segment. Otherwise a cubic is fitted by least squares with
   chord-length parameters and end tangents estimated from the run's first and
   last three points, refined by Newton–Raphson reparameterisation, and split
   at the worst point (tangent-continuous there) until it passes the check;
   neighbouring cubics are then refitted as one where the check allows.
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
4. Neighbouring straight segments are merged while every input point they
   cover stays within ``tolerance`` of the merged segment, which keeps both
   directions of the bound (a polyline within ``d`` of a segment with the same
   ends also covers it within ``d``).

Units are those of the points; ``tolerance`` is a distance in the same units.
"""

from __future__ import annotations

import numpy as np

from skeletal.errors import InputError
from skeletal.geometry.path import CUBIC, LINE, Subpath, line_ctrl

#: Largest number of pairwise point–segment distances computed in one block.
_CHUNK = 1 << 20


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
    if not (np.isfinite(tolerance) and tolerance > 0):
        raise InputError(f"tolerance must be a positive number, got {tolerance!r}", "tolerance")
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if not len(p):
        raise InputError("a ring needs at least one point", "points")
    if not np.all(np.isfinite(p)):
        raise InputError("ring points must be finite", "points")
    p = _dedupe(p, closed, 1e-9 * tolerance)
    if len(p) == 1:
        return Subpath(p[0], np.zeros(0, np.int8), np.zeros((0, 3, 2)), bool(closed))
    closed = bool(closed) and len(p) >= 2
    breaks, smooth_dir = _breaks(p, closed, np.radians(corner_angle))
    if closed:
        if len(breaks):
            shift = int(breaks[0])
            p = np.roll(p, -shift, axis=0)
            smooth_dir = np.roll(smooth_dir, -shift, axis=0)
            breaks = np.append(breaks - shift, len(p))
            p = np.vstack([p, p[:1]])
            smooth_dir = np.vstack([smooth_dir, smooth_dir[:1]])
            tasks = [(int(a), int(b), None, None) for a, b in zip(breaks[:-1], breaks[1:],
                                                                  strict=True)]
        else:
            t = _mid_tangent(p[-1], p[0], p[1])
            p = np.vstack([p, p[:1]])
            smooth_dir = np.full_like(p, np.nan)
            tasks = [(0, len(p) - 1, t, t)]
    else:
        tasks = [(int(a), int(b), None, None) for a, b in zip(breaks[:-1], breaks[1:],
                                                              strict=True)]
    pieces: list[tuple[int, int, int, np.ndarray | None]] = []
    for a, b, t0, t1 in tasks:
        if t0 is None:
            t0 = smooth_dir[a] if np.isfinite(smooth_dir[a, 0]) else None
            t1 = smooth_dir[b] if np.isfinite(smooth_dir[b, 0]) else None
        pieces.extend(_fit_run(p, a, b, t0, t1, tolerance))
    return _assemble(p, _merge_lines(p, pieces, tolerance), closed)


def fit_picture_rings(picture, tolerance: float) -> tuple[Subpath | None, ...]:
    """:func:`fit_ring` for every ring of the picture's ``path`` shapes (``None`` for others)."""
    kinds = [s.kind for s in picture.shapes]
    owner = picture.ring_shape()
    return tuple(
        fit_ring(picture.ring(r), bool(picture.ring_closed[r]), tolerance)
        if kinds[owner[r]] == "path" and len(picture.ring(r))
        else None
        for r in range(picture.ring_count)
    )


# -- ring preparation ---------------------------------------------------------


def _dedupe(p: np.ndarray, closed: bool, eps: float) -> np.ndarray:
    keep = np.ones(len(p), bool)
    keep[1:] = np.hypot(*(p[1:] - p[:-1]).T) > eps
    p = p[keep]
    if closed:
        while len(p) > 1 and np.hypot(*(p[-1] - p[0])) <= eps:
            p = p[:-1]
    return p


def _breaks(p: np.ndarray, closed: bool, corner: float) -> tuple[np.ndarray, np.ndarray]:
    """Break vertices (sorted) and, per vertex, the tangent a curve must take there (or NaN)."""
    n = len(p)
    edges = (np.roll(p, -1, axis=0) - p) if closed else (p[1:] - p[:-1])
    length = np.hypot(*edges.T)
    unit = edges / length[:, None]
    e = len(edges)
    # turn[i]: angle between the edge into vertex i and the edge out of it.
    turn = np.zeros(n)
    if closed:
        prev = np.roll(unit, 1, axis=0)
        turn = _angle(prev, unit)
        # long[j]: edge j is much longer than one of its neighbours.
        nb = np.minimum(np.roll(length, 1), np.roll(length, -1))
        long_edge = length > 4.0 * nb if e > 2 else np.zeros(e, bool)
    else:
        if n > 2:
            turn[1:-1] = _angle(unit[:-1], unit[1:])
        nb = np.full(e, np.inf)
        if e > 1:
            nb[1:] = length[:-1]
            nb[:-1] = np.minimum(nb[:-1], length[1:])
        long_edge = length > 4.0 * nb
    if closed:
        neigh = np.maximum(np.roll(turn, 1), np.roll(turn, -1))
    else:
        neigh = np.full(n, np.inf)
        if n > 2:
            neigh[1:-1] = np.maximum(turn[:-2], turn[2:])
    is_corner = (turn > corner) | ((turn >= np.radians(15.0)) & (turn >= 3.0 * neigh))
    if not closed:
        is_corner[[0, -1]] = True
    # vertex i starts edge i and ends edge i-1.
    starts_long = np.zeros(n, bool)
    ends_long = np.zeros(n, bool)
    starts_long[:e] = long_edge
    if closed:
        ends_long = np.roll(long_edge, 1)
    else:
        ends_long[1:] = long_edge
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


def _mid_tangent(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Unit tangent at ``b`` of the parabola through ``a, b, c`` (chord-length parameters)."""
    d1, d2 = np.hypot(*(b - a)), np.hypot(*(c - b))
    t = -d2 / (d1 * (d1 + d2)) * a + (d2 - d1) / (d1 * d2) * b + d1 / (d2 * (d1 + d2)) * c
    return _unit(t, c - a)


def _end_tangent(a: np.ndarray, b: np.ndarray, c: np.ndarray | None) -> np.ndarray:
    """Unit tangent at ``a`` leaving towards ``b`` (parabola through ``a, b, c`` if given)."""
    chord = _unit(b - a, b - a)
    if c is None:
        return chord
    d1, d2 = np.hypot(*(b - a)), np.hypot(*(c - b))
    t = -(1 / d1 + 1 / (d1 + d2)) * a + (d1 + d2) / (d1 * d2) * b - d1 / (d2 * (d1 + d2)) * c
    t = _unit(t, chord)
    # A parabola through a kinked triple can point far off; keep the chord then.
    return t if float(t @ chord) > np.cos(np.radians(30.0)) else chord


def _unit(v: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    n = float(np.hypot(*v))
    if not np.isfinite(n) or n <= 0:
        v, n = fallback, float(np.hypot(*fallback))
    return v / n


# -- one run ------------------------------------------------------------------


def _fit_run(p, a, b, t0, t1, tol):
    """Pieces ``(kind, start, end, ctrl)`` covering ``p[a..b]`` (indices inclusive)."""
    out = []
    stack = [(a, b, t0, t1)]
    while stack:
        i, j, s0, s1 = stack.pop()
        run = p[i : j + 1]
        if j - i == 1 or _max_segment_distance(run, run[0], run[-1]) <= tol:
            out.append((LINE, i, j, None))
            continue
        if s0 is None:
            s0 = _end_tangent(run[0], run[1], run[2] if len(run) > 2 else None)
        if s1 is None:
            s1 = -_end_tangent(run[-1], run[-2], run[-3] if len(run) > 2 else None)
        ctrl, split = _fit_cubic(run, s0, s1, tol)
        if ctrl is not None:
            out.append((CUBIC, i, j, ctrl))
            continue
        k = i + split
        t = _mid_tangent(p[k - 1], p[k], p[k + 1])
        stack.append((k, j, t, s1))
        stack.append((i, k, s0, t))
    return _merge_cubics(p, out, tol)


def _merge_cubics(p, pieces, tol):
    """Refit neighbouring cubics as one where the check allows (splitting over-segments)."""
    out = []
    for piece in pieces:
        prev = out[-1] if out else None
        if piece[0] == CUBIC and prev is not None and prev[0] == CUBIC:
            t0 = _unit(prev[3][1] - prev[3][0], prev[3][2] - prev[3][0])
            t1 = _unit(piece[3][3] - piece[3][2], piece[3][3] - piece[3][1])
            ctrl, _ = _fit_cubic(p[prev[1] : piece[2] + 1], t0, t1, tol)
            if ctrl is not None:
                out[-1] = (CUBIC, prev[1], piece[2], ctrl)
                continue
        out.append(piece)
    return out


def _fit_cubic(run, t0, t1, tol):
    """A checked cubic for ``run`` or ``(None, split index)``."""
    u = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(run, axis=0).T))])
    u /= u[-1]
    best, best_err, best_u = None, np.inf, u
    for _ in range(12):
        ctrl = _least_squares(run, t0, t1, u)
        for _ in range(3):
            u = _reparameterise(ctrl, run, u)
        e = float(np.hypot(*(_bezier(ctrl, u) - run).T).max())
        stalled = e > 0.95 * best_err
        if e < best_err:
            best, best_err, best_u = ctrl, e, u
        if e <= tol or stalled or e > 50.0 * tol:
            break
    err = np.hypot(*(_bezier(best, best_u) - run).T)
    if float(err.max()) > tol:
        return None, int(np.clip(np.argmax(err[1:-1]) + 1, 1, len(run) - 2))
    worst_t = _curve_gap(best, run, best_u, tol)
    if worst_t is None:
        return best, 0
    inner = best_u[1:-1]
    return None, int(np.argmin(np.abs(inner - worst_t)) + 1)


def _least_squares(run, t0, t1, u):
    """Control points with ``c1 = p0 + α1·t0``, ``c2 = p3 − α2·t1`` (Schneider's 2×2 system)."""
    p0, p3 = run[0], run[-1]
    b = _bernstein(u)
    a1 = b[:, 1, None] * t0
    a2 = -b[:, 2, None] * t1
    r = run - np.outer(b[:, 0] + b[:, 1], p0) - np.outer(b[:, 2] + b[:, 3], p3)
    c11, c12, c22 = np.sum(a1 * a1), np.sum(a1 * a2), np.sum(a2 * a2)
    x1, x2 = np.sum(a1 * r), np.sum(a2 * r)
    det = c11 * c22 - c12 * c12
    chord = float(np.hypot(*(p3 - p0)))
    span = float(np.hypot(*np.diff(run, axis=0).T).sum())
    alpha1 = alpha2 = np.nan
    if abs(det) > 1e-12 * c11 * c22:
        alpha1 = (x1 * c22 - x2 * c12) / det
        alpha2 = (c11 * x2 - c12 * x1) / det
    eps = 1e-6 * span
    if not (alpha1 > eps and alpha2 > eps):
        alpha1 = alpha2 = (chord if chord > 0.1 * span else 0.25 * span) / 3.0
    return np.array([p0, p0 + alpha1 * t0, p3 - alpha2 * t1, p3])


def _reparameterise(ctrl, run, u):
    """One Newton–Raphson step of every inner parameter towards its point's foot, kept if closer."""
    d = _bezier(ctrl, u) - run
    d1 = _bezier_d1(ctrl, u)
    d2 = _bezier_d2(ctrl, u)
    num = np.einsum("ij,ij->i", d, d1)
    den = np.einsum("ij,ij->i", d1, d1) + np.einsum("ij,ij->i", d, d2)
    safe = np.abs(den) > 1e-300
    step = np.divide(num, den, out=np.zeros_like(num), where=safe)
    v = np.clip(u - step, 0.0, 1.0)
    v[[0, -1]] = 0.0, 1.0
    better = np.hypot(*(_bezier(ctrl, v) - run).T) < np.hypot(*d.T)
    return np.where(better, v, u)


def _curve_gap(ctrl, run, u, tol):
    """``None`` if the cubic lies within ``tol`` of the polyline ``run``, else the worst parameter.

    Chords of the sampled cubic stay within ``eps`` of it (second-derivative
    bound); a chord whose bound exceeds ``tol − eps`` only because it is long
    is resampled eightfold, up to three times, before the cubic is rejected.
    """
    second = np.array([ctrl[0] - 2 * ctrl[1] + ctrl[2], ctrl[1] - 2 * ctrl[2] + ctrl[3]])
    bound = 6.0 * float(np.hypot(*second.T).max())
    eps = tol / 20.0
    n = int(np.clip(max(np.ceil(np.sqrt(bound / (8.0 * eps))), len(run)), 8, 4096))
    eps = bound / (8.0 * n * n)
    if eps >= 0.5 * tol:
        return 0.5
    t = np.linspace(0.0, 1.0, n + 1)
    lo, hi = t[:-1], t[1:]
    umono = np.maximum.accumulate(u)
    for rounds in range(4):
        gap, far = _chord_bounds(ctrl, lo, hi, run, umono)
        if far.max() > tol - eps:  # a sampled curve point itself is too far: no refinement helps
            worst = int(np.argmax(far))
            return 0.5 * (lo[worst] + hi[worst])
        bad = gap > tol - eps
        if not bad.any():
            return None
        if rounds == 3:
            break
        lo, hi = lo[bad], hi[bad]
        t = lo[:, None] + (hi - lo)[:, None] * np.linspace(0.0, 1.0, 9)
        lo, hi = t[:, :-1].ravel(), t[:, 1:].ravel()
    worst = int(np.argmax(gap))
    return 0.5 * (lo[worst] + hi[worst])


def _chord_bounds(ctrl, lo, hi, run, u, window=4):
    """Per chord ``B(lo)→B(hi)``: an upper bound of its distance to the polyline ``run``,
    and the larger distance of its two ends.

    Candidates are the ``2·window + 1`` input segments around the chord's
    parameter (``u`` holds the points' parameters); a subset can only raise a
    distance, so the bound stays an upper bound. The distance to one segment
    is convex along a chord, hence at most the line through its two end
    values; the distance to the union is at most the lower envelope of such
    lines, taken over three candidates (nearest to either end, and best for
    both ends) and maximised exactly.
    """
    m = len(run) - 1
    centre = np.clip(np.searchsorted(u, 0.5 * (lo + hi), side="right") - 1, 0, m - 1)
    j = np.clip(centre[:, None] + np.arange(-window, window + 1), 0, m - 1)
    a, b = run[j], run[j + 1]
    d0 = segment_distances(_bezier(ctrl, lo)[:, None, :], a, b)
    d1 = segment_distances(_bezier(ctrl, hi)[:, None, :], a, b)
    r = np.arange(len(d0))[:, None]
    pick = np.stack([d0.argmin(1), d1.argmin(1), np.maximum(d0, d1).argmin(1)], axis=1)
    lo_d, hi_d = d0[r, pick], d1[r, pick]  # (c, 3): each line from lo_d at x=0 to hi_d at x=1
    i, k = np.array([0, 0, 1]), np.array([1, 2, 2])
    rise = hi_d - lo_d
    slope = rise[:, i] - rise[:, k]
    x = np.divide(lo_d[:, k] - lo_d[:, i], slope, out=np.zeros_like(slope),
                  where=np.abs(slope) > 1e-300)
    ones = np.ones((len(x), 1))
    x = np.concatenate([np.clip(x, 0.0, 1.0), 0 * ones, ones], axis=1)
    env = (lo_d[:, None, :] + x[:, :, None] * rise[:, None, :]).min(axis=2)
    return env.max(axis=1), np.maximum(d0.min(axis=1), d1.min(axis=1))


# -- assembly -------------------------------------------------------------------


def _merge_lines(p, pieces, tol):
    """Replace every maximal chain of straight pieces by as few lines as the tolerance allows."""
    out, i = [], 0
    while i < len(pieces):
        if pieces[i][0] != LINE:
            out.append(pieces[i])
            i += 1
            continue
        j = i
        while j + 1 < len(pieces) and pieces[j + 1][0] == LINE:
            j += 1
        nodes = [pieces[i][1]] + [q[2] for q in pieces[i : j + 1]]
        s = 0
        while s < len(nodes) - 1:
            e = _longest_line(p, nodes, s, tol)
            out.append((LINE, nodes[s], nodes[e], None))
            s = e
        i = j + 1
    return out


def _longest_line(p, nodes, s, tol):
    """Largest ``e`` (by doubling, then bisection) with ``p[nodes[s]..nodes[e]]`` within ``tol``."""

    def ok(e):
        run = p[nodes[s] : nodes[e] + 1]
        return _max_segment_distance(run, run[0], run[-1]) <= tol

    good, step = s + 1, 1
    last = len(nodes) - 1
    while good < last:
        trial = min(last, good + step)
        if not ok(trial):
            lo, hi = good, trial
            while hi - lo > 1:
                mid = (lo + hi) // 2
                lo, hi = (mid, hi) if ok(mid) else (lo, mid)
            return lo
        good, step = trial, step * 2
    return good


def _assemble(p, pieces, closed):
    kinds = np.array([q[0] for q in pieces], np.int8)
    ctrl = np.empty((len(pieces), 3, 2))
    for k, (kind, i, j, c) in enumerate(pieces):
        ctrl[k] = line_ctrl(p[i : i + 1], p[j : j + 1])[0] if kind == LINE else c[1:]
        ctrl[k, 2] = p[j]
    return Subpath(p[0], kinds, ctrl, closed)


# -- numpy kernels ----------------------------------------------------------------


def _bernstein(t):
    s = 1.0 - t
    return np.stack([s**3, 3 * s * s * t, 3 * s * t * t, t**3], axis=1)


def _bezier(ctrl, t):
    return _bernstein(t) @ ctrl


def _bezier_d1(ctrl, t):
    d = 3.0 * np.diff(ctrl, axis=0)
    s = 1.0 - t
    return np.outer(s * s, d[0]) + np.outer(2 * s * t, d[1]) + np.outer(t * t, d[2])


def _bezier_d2(ctrl, t):
    d = 6.0 * np.diff(ctrl, n=2, axis=0)
    return np.outer(1.0 - t, d[0]) + np.outer(t, d[1])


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


def _max_segment_distance(q, a, b) -> float:
    """Largest distance from points ``q`` to the single segment ``a→b``."""
    return float(segment_distances(q, a, b).max())
