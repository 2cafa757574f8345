"""Flesh curves and edges mapped directly to page cubics (Hermite cubics, checked).

The flesh is given as *runs* in definition coordinates: a run is either one
cubic segment or a chain of straight segments (a polyline between sharp
corners). A run's parameter ``u`` goes from 0 to its segment count ``m``:
segment ``k`` covers ``[k, k+1]``. ``D(u)`` is the engine's own point map of the
flesh point at ``u`` (the straight frame, width, shear and bend kernel the
application uses), so every image point is exactly what the kernel gives.

A piece ``[u0, u1]`` of a run becomes the Hermite cubic with ends ``D(u0)``,
``D(u1)`` and inner control points ``D ± D'·(u1−u0)/3``. ``D'`` is

- inside one segment (``u1 − u0 ≤ 1``): one-sided, along the piece;
- at a vertex of a piece spanning several straight segments: the mean of the
  one-sided derivatives along the segments on either side (one side at the
  ends of an open chain), so a dense polyline of a smooth curve becomes a few
  cubics.

A one-sided derivative is, given the map's :class:`Stages` and a smooth path, the
smooth map's Jacobian (:mod:`skeletal.deform.smooth_path`: the path's own curves,
continuous between its corners) times the straight frame's derivative
(second-order differences of the frame, width and shear, which have no kinks from
the path's flattening); elsewhere (next to a corner, past the path's ends, in the
clamp or a joint zone, or without a smooth map) second-order differences of ``D``
itself. Differences step ``1e-4`` of the piece's parameter span and stay inside it
(the map is only piecewise smooth).

Every cubic is checked against ``D`` at 13 or more interior parameters (every
vertex of a multi-segment piece, and on pieces of at most 8 segments every edge
midpoint); the distance at matching
parameters bounds the distance between the curves both ways. A piece whose
chord also passes the check becomes a straight segment. Failing pieces are
split, all of a round in one vectorised pass: where the kernel's smooth piece
changes between two samples (with :class:`Stages`; pieces crossing a corner are
cut there even if they pass), else where they cross a vertex of the path (without
stages), else multi-segment pieces at their middle vertex (at the vertex nearest a
change) and others in halves, down to ``2^-MAX_DEPTH`` of a segment, past which a
piece is written straight. End points are exact ``D`` values shared by
neighbouring pieces, so the output joins continuously.

The check compares with ``D``, the map along the flattened path, while the tangents
follow the smooth map ``F``; along the path ``|F − D|`` is at most the path's
flattening error, so the path must be flattened well inside the check's share
(``CHECK_SHARE·tolerance``) for pieces to pass across its vertices: the caller
flattens it accordingly
(:data:`skeletal.deform.mapping.CURVE_PATH_SHARE`).

Units: definition units in, page units out; ``tolerance`` is a page distance.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from skeletal.deform.bend import BendPath
from skeletal.deform.smooth_path import SmoothPath, kernel_regimes, kink_lengths
from skeletal.geometry.bezier import uniform_piece_counts
from skeletal.limits import charge

#: Pieces shorter than ``2^-MAX_DEPTH`` of a segment are written straight.
MAX_DEPTH = 16
#: Straight chains start as pieces of at most this many segments.
CHUNK = 16
#: Interior check samples of a piece within one segment (multi-segment pieces use
#: every vertex and edge midpoint, and at least as many).
SAMPLES = 13
#: Share of the tolerance the sampled error may reach: the rest covers the curves'
#: excursions between samples (kinks of the map at the path's vertices).
CHECK_SHARE = 0.5
#: A turn of the sampled image above this (degrees) counts as a possible kink.
KINK = 20.0
#: Difference step for derivatives inside a piece, as a share of its parameter span.
STEP = 1e-4
#: A change of the kernel's smooth piece between two samples is located in ``ROUNDS``
#: rounds, each cutting the bracket into ``SECTIONS`` (to ``16^-4 ≈ 1.5e-5`` of it, at
#: most ``1e-6`` of the piece's span).
SECTIONS = 16
ROUNDS = 4

#: Straight segments meeting at a turn above this (degrees) start a new chain.
CORNER_TURN = 35.0

#: ``point_map(points (n, 2), run (n,))`` → ``(page (n, 2), X (n,))``: page points and
#: the bending arc length of each (where the path's corners are).
PointMap = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


class Stages(NamedTuple):
    """The point map in its two steps: ``straight(points, run)`` gives straight-frame
    ``(X, Y)`` after width and shear, ``bend(X, Y)`` the page points along ``bp``
    (``point_map`` is their composition); ``path`` is the smooth map of the path's own
    curves under ``bp``, if there is one."""

    straight: Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]
    bend: Callable[[np.ndarray, np.ndarray], np.ndarray]
    bp: BendPath
    path: SmoothPath | None


class Runs(NamedTuple):
    """Flesh runs: segments ``ctrl`` ``(M, 4, 2)`` (cubic control polygons; straight
    segments where ``line``), run ``r`` holding segments ``offsets[r]:offsets[r+1]``
    in order; ``loop[r]`` marks a straight chain that is a whole closed ring without
    corners (its vertex neighbours wrap around)."""

    ctrl: np.ndarray
    line: np.ndarray
    offsets: np.ndarray
    loop: np.ndarray

    @property
    def runs(self) -> int:
        """How many runs there are."""
        return len(self.offsets) - 1


class Mapped(NamedTuple):
    """Page pieces sorted by run and parameter: run ``run``, parameters ``u0..u1``,
    control polygon ``ctrl`` ``(P, 4, 2)``; ``line`` marks straight pieces (their inner
    control points at thirds of the chord)."""

    run: np.ndarray
    u0: np.ndarray
    u1: np.ndarray
    ctrl: np.ndarray
    line: np.ndarray


class _Pieces(NamedTuple):
    run: np.ndarray
    u0: np.ndarray
    u1: np.ndarray
    q0: np.ndarray
    q1: np.ndarray
    x0: np.ndarray
    x1: np.ndarray


def map_runs(runs: Runs, point_map: PointMap, tolerance: float,
             partitions: np.ndarray, corners: np.ndarray | None = None,
             stages: Stages | None = None) -> Mapped:
    """Every run mapped to page cubics within ``tolerance`` of ``D`` (see the module
    docstring). ``partitions`` are the sorted arc lengths where the map has kinks (the
    path's corners): failing pieces are split there first. Pieces crossing one of the
    sorted ``corners`` (where a joint zone may reach out between samples, e.g. to a
    mitre's tip) are always split there. With the map's ``stages``, pieces are split
    where the kernel's smooth piece changes instead (:func:`kernel_regimes`, found by
    bisection), and the smooth path's Jacobian gives the tangents between the path's
    corners (else differences of ``D`` do)."""
    if runs.runs == 0:
        z = np.zeros(0)
        return Mapped(np.zeros(0, np.int64), z, z, np.zeros((0, 4, 2)), np.zeros(0, bool))
    sizes = np.diff(runs.offsets)
    diff = _Differences(runs, sizes, point_map, stages, CHECK_SHARE * tolerance)
    vq, vx, vg, vt, voff = _vertex_values(runs, sizes, diff)
    cur = _first_pieces(runs, sizes, vq, vx, voff)
    done: list[tuple[np.ndarray, ...]] = []
    partitions = np.asarray(partitions, dtype=np.float64)
    corners = np.zeros(0) if corners is None else np.asarray(corners, dtype=np.float64)
    while len(cur.run):
        charge(SAMPLES * len(cur.run), "points", "tolerance",
               f"mapping flesh curves to tolerance {tolerance:g}; use a larger tolerance")
        ctrl, ok, line, cross_u = _check(runs, sizes, cur, (vq, vx, vg, vt, voff), diff,
                                         tolerance, partitions, corners)
        tiny = (cur.u1 - cur.u0 <= 2.0**-MAX_DEPTH) & ~ok
        keep = ok | tiny
        done.append((cur.run[keep], cur.u0[keep], cur.u1[keep], ctrl[keep], (line | tiny)[keep]))
        bad = ~keep
        if not bad.any():
            break
        cur = _split(runs, sizes, _take(cur, bad), cross_u[bad], diff)
    run, u0, u1, ctrl, line = (np.concatenate(c) for c in zip(*done, strict=True))
    straight = ctrl[line]
    straight[:, 1] = (2.0 * straight[:, 0] + straight[:, 3]) / 3.0
    straight[:, 2] = (straight[:, 0] + 2.0 * straight[:, 3]) / 3.0
    ctrl[line] = straight
    order = np.lexsort((u0, run))
    return Mapped(run[order], u0[order], u1[order], ctrl[order], line[order])


class _Differences:
    """The map of runs' points, their kernel regimes and one-sided derivatives
    ``dD/du`` (see the module docstring)."""

    def __init__(self, runs: Runs, sizes: np.ndarray, point_map: PointMap,
                 stages: Stages | None, gap: float):
        self.runs, self.sizes, self.point_map, self.stages = runs, sizes, point_map, stages
        self.gap = gap
        self.kinks = None if stages is None else kink_lengths(stages.bp)

    def page(self, run: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, Any]:
        """``D``, ``X`` and the kernel regime (``None`` without stages) at ``u``."""
        pts = evaluate(self.runs, self.sizes, run, u)
        if self.stages is None:
            q, x = self.point_map(pts, run)
            return q, x, None
        X, Y = self.stages.straight(pts, run)
        return self.stages.bend(X, Y), X, self.regimes(X, Y)

    def regimes(self, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
        assert self.stages is not None and self.kinks is not None
        return kernel_regimes(self.stages.bp, self.kinks, X, Y)

    def __call__(self, run: np.ndarray, u: np.ndarray, q: np.ndarray, h: Any,
                 sign: float) -> tuple[np.ndarray, Any]:
        """Derivatives along ``+u`` at parameters ``u`` of runs ``run`` (``q = D(u)``),
        from steps ``h`` towards ``sign·u`` (inside the piece), and the kernel regime at
        the first step (``None`` without stages)."""
        h = np.broadcast_to(np.asarray(h, dtype=np.float64), u.shape)
        if not len(run):
            return np.zeros((0, 2)), None if self.stages is None else np.zeros(0, np.int64)
        if self.stages is None:
            pts = evaluate(self.runs, self.sizes, np.tile(run, 2),
                           np.concatenate([u + sign * h, u + 2.0 * sign * h]))
            f1, f2 = np.split(self.point_map(pts, np.tile(run, 2))[0], 2)
            return sign * (-3.0 * q + 4.0 * f1 - f2) / (2.0 * h[:, None]), None
        pts = evaluate(self.runs, self.sizes, np.tile(run, 3),
                       np.concatenate([u, u + sign * h, u + 2.0 * sign * h]))
        X, Y = self.stages.straight(pts, np.tile(run, 3))
        X0, X1, X2 = np.split(X, 3)
        Y0, Y1, Y2 = np.split(Y, 3)
        out = np.full((len(run), 2), np.nan)
        if self.stages.path is not None:
            sc = sign / (2.0 * h)
            out = self.stages.path.tangents(X0, Y0, sc * (-3.0 * X0 + 4.0 * X1 - X2),
                                            sc * (-3.0 * Y0 + 4.0 * Y1 - Y2), X1, q, self.gap)
        bad = np.flatnonzero(np.isnan(out[:, 0]))
        if len(bad):
            f1, f2 = np.split(self.stages.bend(np.concatenate([X1[bad], X2[bad]]),
                                               np.concatenate([Y1[bad], Y2[bad]])), 2)
            out[bad] = sign * (-3.0 * q[bad] + 4.0 * f1 - f2) / (2.0 * h[bad, None])
        return out, self.regimes(X1, Y1)

    def bisect(self, run: np.ndarray, ua: np.ndarray, ub: np.ndarray) -> np.ndarray:
        """A parameter within ``SECTIONS^-ROUNDS`` of ``ub − ua`` past a change of the
        kernel regime between ``ua`` and ``ub`` (where their regimes differ): each round
        looks at ``SECTIONS − 1`` points between them and keeps the first change."""
        assert self.stages is not None
        ga = self.page(run, ua)[2]
        f = np.arange(1, SECTIONS) / SECTIONS
        rr = np.repeat(run, SECTIONS - 1)
        for _ in range(ROUNDS):
            um = ua[:, None] + f * (ub - ua)[:, None]
            X, Y = self.stages.straight(evaluate(self.runs, self.sizes, rr, um.ravel()), rr)
            same = (self.regimes(X, Y) == np.repeat(ga, SECTIONS - 1)).reshape(um.shape)
            k = np.argmin(same, axis=1)  # the first point past the change
            k = np.where(same.all(axis=1), SECTIONS - 1, k)
            full = np.column_stack([ua, um, ub])
            ua, ub = full[np.arange(len(ua)), k], full[np.arange(len(ua)), k + 1]
        return ub


def evaluate(runs: Runs, sizes: np.ndarray, run: np.ndarray, u: np.ndarray) -> Any:
    """Definition points of runs ``run`` at parameters ``u`` ``(n, 2)``; exact at vertices."""
    k = np.clip(np.floor(u), 0, sizes[run] - 1).astype(np.int64)
    t = (u - k)[:, None]
    row = runs.offsets[run] + k
    lin = runs.line[row]
    s = 1.0 - t
    out = s * runs.ctrl[row, 0] + t * runs.ctrl[row, 3]  # straight segments
    cub = np.flatnonzero(~lin)
    if len(cub):
        c, tc, sc = runs.ctrl[row[cub]], t[cub], s[cub]
        out[cub] = (sc * sc * sc) * c[:, 0] + (3.0 * sc * sc * tc) * c[:, 1] + (
            3.0 * sc * tc * tc) * c[:, 2] + (tc * tc * tc) * c[:, 3]
    return out


def _vertex_values(runs: Runs, sizes: np.ndarray, diff: _Differences) -> Any:
    """``D``, ``X``, the kernel regime (or ``None``) and the tangent ``dD/du`` at every
    vertex (``m + 1`` per run), and each run's first vertex row. The tangent is the
    mean of the one-sided derivatives along the segments on either side (one side at
    the ends of an open chain; a loop wraps around)."""
    voff = np.concatenate([[0], np.cumsum(sizes + 1)])
    V = int(voff[-1])
    vrun = np.repeat(np.arange(runs.runs), sizes + 1)
    k = (np.arange(V) - voff[vrun]).astype(np.float64)
    m = sizes[vrun]
    right, left = np.flatnonzero(k < m), np.flatnonzero(k > 0)
    vq, vx, vg = diff.page(vrun, k)
    dr = np.full((V, 2), np.nan)
    dl = np.full((V, 2), np.nan)
    dr[right] = diff(vrun[right], k[right], vq[right], STEP, 1.0)[0]
    dl[left] = diff(vrun[left], k[left], vq[left], STEP, -1.0)[0]
    loop = np.flatnonzero(runs.loop)
    first, last = voff[loop], voff[loop + 1] - 1
    dl[first], dr[last] = dl[last], dr[first]
    vt = np.where(np.isnan(dl), dr, np.where(np.isnan(dr), dl, 0.5 * (dl + dr)))
    return vq, vx, vg, np.nan_to_num(vt), voff


def _first_pieces(runs: Runs, sizes: Any, vq: Any, vx: Any, voff: Any) -> _Pieces:
    """Every run cut into pieces of at most ``CHUNK`` segments, at vertices."""
    chunks = np.where(runs.line[runs.offsets[:-1]], -(-sizes // CHUNK), 1)
    run = np.repeat(np.arange(runs.runs), chunks)
    j = np.arange(len(run)) - np.repeat(np.cumsum(chunks) - chunks, chunks)
    n = chunks[run]
    k0 = np.round(j * sizes[run] / n).astype(np.int64)
    k1 = np.round((j + 1) * sizes[run] / n).astype(np.int64)
    a, b = voff[run] + k0, voff[run] + k1
    return _Pieces(run, k0.astype(float), k1.astype(float), vq[a], vq[b], vx[a], vx[b])


def _take(p: _Pieces, m: np.ndarray) -> _Pieces:
    return _Pieces(*(a[m] for a in p))


def _multi(runs: Runs, p: _Pieces) -> Any:
    """Pieces spanning more than one straight segment (vertex-aligned)."""
    return runs.line[runs.offsets[p.run]] & (p.u1 - p.u0 > 1.0)


def _check(runs: Runs, sizes: Any, p: _Pieces, verts: tuple[Any, ...], diff: _Differences,
           tol: float, partitions: np.ndarray, corners: np.ndarray) -> Any:
    """Hermite cubics of pieces ``p`` and their check: control polygons, whether the
    cubic (or its chord: ``line``) is within ``tol``, and where to cut the piece if it
    fails: parameters ``(n, 2)`` bracketing a change of the kernel regime, or twice the
    parameter where it crosses a corner (NaN if none)."""
    vq, vx, vg, vt, voff = verts
    n = len(p.run)
    multi = _multi(runs, p)
    span = p.u1 - p.u0
    # samples: vertices (and on short pieces edge midpoints) of multi-segment pieces,
    # else SAMPLES uniform
    wide = np.maximum(span, 1.0)
    sub = np.where(wide <= 8, 2.0, 1.0)
    per = np.where(multi, wide * sub * np.ceil((SAMPLES + 1) / (wide * sub)), SAMPLES + 1)
    per = per.astype(np.int64)
    cnt = per - 1
    owner = np.repeat(np.arange(n), cnt)
    j = np.arange(cnt.sum()) - np.repeat(np.cumsum(cnt) - cnt, cnt) + 1
    s = j / per[owner]
    us = p.u0[owner] + s * span[owner]
    at_vertex = multi[owner] & (us == np.round(us))
    vi = np.flatnonzero(at_vertex)
    ei = np.flatnonzero(~at_vertex)
    q, x, g = diff.page(p.run[owner[ei]], us[ei])
    qs, xs = np.empty((len(us), 2)), np.empty(len(us))
    qs[ei], xs[ei] = q, x
    vrow = voff[p.run[owner[vi]]] + np.round(us[vi]).astype(np.int64)
    qs[vi], xs[vi] = vq[vrow], vx[vrow]
    # derivatives inside single-segment pieces
    single = np.flatnonzero(~multi)
    h = STEP * span[single]
    T0 = np.empty((n, 2))
    T1 = np.empty((n, 2))
    T0[single], g0 = diff(p.run[single], p.u0[single], p.q0[single], h, 1.0)
    T1[single], g1 = diff(p.run[single], p.u1[single], p.q1[single], h, -1.0)
    mi = np.flatnonzero(multi)
    base = voff[p.run[mi]]
    r0, r1 = base + np.round(p.u0[mi]).astype(np.int64), base + np.round(p.u1[mi]).astype(np.int64)
    T0[mi], T1[mi] = vt[r0], vt[r1]
    third = (span / 3.0)[:, None]
    ctrl = np.stack([p.q0, p.q0 + T0 * third, p.q1 - T1 * third, p.q1], axis=1)
    c = ctrl[owner]
    ss = s[:, None]
    r = 1.0 - ss
    bez = (r * r * r) * c[:, 0] + (3.0 * r * r * ss) * c[:, 1]
    bez += (3.0 * r * ss * ss) * c[:, 2] + (ss * ss * ss) * c[:, 3]
    chord = r * c[:, 0] + ss * c[:, 3]
    starts = np.cumsum(cnt) - cnt
    worst_cubic = np.maximum.reduceat(np.hypot(*(bez - qs).T), starts)
    worst_line = np.maximum.reduceat(np.hypot(*(chord - qs).T), starts)
    kinked = _kinks(p, owner, qs, starts, cnt, tol)
    line = (worst_line <= CHECK_SHARE * tol) & ~kinked
    ok = line | (worst_cubic <= CHECK_SHARE * tol) & ~kinked & np.all(np.isfinite(ctrl),
                                                                     axis=(1, 2))
    if g is not None:
        gs = np.empty(len(us), np.int64)
        gs[ei], gs[vi] = g, vg[vrow]
        ends = (np.concatenate([single, mi]), np.concatenate([single, mi]))
        lo = (np.concatenate([p.u0[single] + h, p.u0[mi]]), np.concatenate([g0, vg[r0]]))
        hi = (np.concatenate([p.u1[single] - h, p.u1[mi]]), np.concatenate([g1, vg[r1]]))
        cut, must = _regime_cut(p, owner, us, gs, ends, lo, hi)
        return ctrl, ok & ~must, line & ~must, cut
    cross = _corner_crossing(p, owner, us, xs, partitions, n)
    at_corner = _corner_crossing(p, owner, us, xs, corners, n)
    must = (at_corner > p.u0 + 1e-6 * span) & (at_corner < p.u1 - 1e-6 * span)
    cut = np.where(must, at_corner, cross)
    return ctrl, ok & ~must, line & ~must, np.stack([cut, cut], axis=1)


def _regime_cut(p: _Pieces, owner: Any, us: Any, gs: Any, ends: Any, lo: Any,
                hi: Any) -> tuple[np.ndarray, np.ndarray]:
    """Per piece, the two consecutive samples nearest its middle whose kernel regimes
    differ (NaN if none), and whether the piece crosses one of the kernel's kinks (a
    corner: it is cut there even if it passed). ``lo``/``hi`` are ``(u, regime)`` just
    inside the pieces ``ends``."""
    n = len(p.run)
    u = np.concatenate([us, lo[0], hi[0]])
    g = np.concatenate([gs, lo[1], hi[1]])
    grp = np.concatenate([owner, ends[0], ends[1]])
    order = np.lexsort((u, grp))
    u, g, grp = u[order], g[order], grp[order]
    a = np.flatnonzero((grp[1:] == grp[:-1]) & (g[1:] != g[:-1]))
    cut = np.full((n, 2), np.nan)
    must = np.zeros(n, bool)
    if not len(a):
        return cut, must
    pa = grp[a]
    must[pa[g[a] // 8 != g[a + 1] // 8]] = True
    off = np.abs(u[a] + u[a + 1] - p.u0[pa] - p.u1[pa])
    pick = np.lexsort((off, pa))
    first = np.ones(len(pick), bool)
    first[1:] = pa[pick][1:] != pa[pick][:-1]
    chosen = a[pick][first]
    cut[grp[chosen], 0], cut[grp[chosen], 1] = u[chosen], u[chosen + 1]
    return cut, must


def _kinks(p: _Pieces, owner: Any, qs: Any, starts: Any, cnt: Any, tol: float) -> Any:
    """Pieces whose sampled image turns by more than :data:`KINK` across a chord longer
    than ``tol/2`` (from the chord before it to the one after it): the map may have a
    kink inside that chord (the clamp envelope, a joint zone's edge) whose tip the
    samples miss by up to half the chord."""
    n = len(p.run)
    first = starts + 2 * np.arange(n)
    pos = np.arange(len(qs)) + 2 * owner + 1
    pts = np.empty((len(qs) + 2 * n, 2))
    pts[pos] = qs
    pts[first] = p.q0
    pts[first + cnt + 1] = p.q1
    chord = pts[1:] - pts[:-1]  # chord j of a piece starts at its point j
    inside = np.ones(len(chord), bool)
    inside[first[1:] - 1] = False  # from one piece's end to the next piece's start
    lead = np.zeros(len(chord), bool)
    lead[first] = True
    tail = np.zeros(len(chord), bool)
    tail[first + cnt] = True
    idx = np.arange(len(chord))
    before = chord[np.where(lead, idx, idx - 1)]
    after = chord[np.where(tail, idx, np.minimum(idx + 1, len(chord) - 1))]
    cross = before[:, 0] * after[:, 1] - before[:, 1] * after[:, 0]
    turn = np.arctan2(np.abs(cross), np.sum(before * after, axis=1))
    flag = (turn > np.radians(KINK)) & (np.hypot(*chord.T) > 0.5 * tol) & inside
    return np.logical_or.reduceat(flag, first)


def _corner_crossing(p: _Pieces, owner: Any, us: Any, xs: Any, corners: Any, n: int) -> Any:
    """For each piece, the parameter where ``X`` crosses a partition (a path vertex),
    linearly interpolated between the samples around it: of all crossings the one
    nearest the piece's middle. NaN where there is none."""
    out = np.full(n, np.nan)
    if not len(corners) or not len(us):
        return out
    # samples in order along each piece, with its ends
    u = np.concatenate([p.u0, us, p.u1])
    x = np.concatenate([p.x0, xs, p.x1])
    grp = np.concatenate([np.arange(n), owner, np.arange(n)])
    order = np.lexsort((u, grp))
    u, x, grp = u[order], x[order], grp[order]
    bucket = np.searchsorted(corners, x)
    a = np.flatnonzero((bucket[1:] != bucket[:-1]) & (grp[1:] == grp[:-1]))
    if not len(a):
        return out
    b = a + 1
    k = np.minimum(bucket[a], bucket[b])
    c = corners[np.clip(k, 0, len(corners) - 1)]
    with np.errstate(divide="ignore", invalid="ignore"):
        f = np.clip(np.nan_to_num((c - x[a]) / (x[b] - x[a]), nan=0.5), 0.0, 1.0)
    cu = u[a] + f * (u[b] - u[a])
    g = grp[a]
    off = np.abs(cu - 0.5 * (p.u0[g] + p.u1[g]))
    pick = np.lexsort((off, g))
    first = np.ones(len(pick), bool)
    first[1:] = g[pick][1:] != g[pick][:-1]
    out[g[pick][first]] = cu[pick][first]
    return out


def _split(runs: Runs, sizes: Any, p: _Pieces, cut: Any, diff: _Differences) -> _Pieces:
    """Failing pieces in two: at a change of the kernel regime bracketed by ``cut``
    (found by bisection; multi-segment pieces at the vertex nearest it), else at the
    corner crossing ``cut`` gives (without stages), else multi-segment pieces at their
    middle vertex and others in halves."""
    multi = _multi(runs, p)
    span = p.u1 - p.u0
    mid = 0.5 * (p.u0 + p.u1)
    a, b = cut[:, 0], cut[:, 1]
    inner = (a > p.u0 + 1e-6 * span) & (b < p.u1 - 1e-6 * span)
    um = np.where(inner, a, mid)
    kink = np.flatnonzero(inner & (a != b) & ~multi)
    if len(kink):
        um[kink] = diff.bisect(p.run[kink], a[kink], b[kink])
    vertex = np.clip(np.round(np.where(inner, 0.5 * (a + b), mid)), p.u0 + 1.0, p.u1 - 1.0)
    um = np.where(multi, vertex, um)
    qm, xm, _ = diff.page(p.run, um)
    return _Pieces(np.concatenate([p.run, p.run]), np.concatenate([p.u0, um]),
                   np.concatenate([um, p.u1]), np.concatenate([p.q0, qm]),
                   np.concatenate([qm, p.q1]), np.concatenate([p.x0, xm]),
                   np.concatenate([xm, p.x1]))


def segment_runs(ctrl: np.ndarray, line: np.ndarray, ring_offsets: np.ndarray,
                 closed: np.ndarray) -> tuple[Runs, np.ndarray]:
    """Runs of rings of segments (ring ``r`` holds segments
    ``ring_offsets[r]:ring_offsets[r+1]`` in order, ``closed[r]`` if it ends at its
    start): every cubic alone, straight segments chained between turns above
    :data:`CORNER_TURN`. Returns the runs and the ring of every run."""
    ctrl = np.asarray(ctrl, dtype=np.float64).reshape(-1, 4, 2)
    line = np.asarray(line, bool)
    n = len(line)
    sizes = np.diff(ring_offsets)
    ring = np.repeat(np.arange(len(sizes)), sizes)
    d = ctrl[:, 3] - ctrl[:, 0]
    first = np.ones(n, bool)
    if n > 1:
        a, b = d[:-1], d[1:]
        cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
        turn = np.degrees(np.arctan2(np.abs(cross), np.sum(a * b, axis=1)))
        chained = line[:-1] & line[1:] & (turn <= CORNER_TURN) & (ring[:-1] == ring[1:])
        first[1:] = ~chained
    first[ring_offsets[:-1][sizes > 0]] = True
    starts = np.flatnonzero(first)
    offsets = np.append(starts, n)
    run_ring = ring[starts] if n else np.zeros(0, np.int64)
    whole = (np.bincount(run_ring, minlength=len(sizes)) == 1)[run_ring]
    loop = whole & np.asarray(closed, bool)[run_ring] & line[starts] if n else whole
    if n:
        end = ctrl[offsets[1:] - 1, 3] - ctrl[offsets[1:] - 1, 0]
        beg = d[starts]
        cross = end[:, 0] * beg[:, 1] - end[:, 1] * beg[:, 0]
        seam = np.degrees(np.arctan2(np.abs(cross), np.sum(end * beg, axis=1)))
        loop &= seam <= CORNER_TURN
    return Runs(ctrl, line, offsets, loop), run_ring


def ring_polylines(ctrl: np.ndarray, line: np.ndarray, offsets: np.ndarray,
                   closed: np.ndarray, tolerance: float) -> tuple[np.ndarray, np.ndarray]:
    """Rings of segments flattened: every cubic cut into equal parameter pieces within
    ``tolerance`` of it (:func:`~skeletal.geometry.bezier.uniform_piece_counts`), lines
    kept whole. Ring ``r`` holds segments ``offsets[r]:offsets[r+1]``; a closed ring does
    not repeat its start, an open one ends at its last segment's end. Returns the
    points and the ring offsets."""
    n = np.where(line, 1, uniform_piece_counts(ctrl, tolerance) if len(ctrl) else 0)
    charge(int(n.sum()), "points", "tolerance", "flattening the mapped curves")
    seg = np.repeat(np.arange(len(ctrl)), n)
    t = (np.arange(len(seg)) - np.repeat(np.cumsum(n) - n, n)) / n[seg]
    c = ctrl[seg]
    s, tt = 1.0 - t[:, None], t[:, None]
    pts = (s * s * s) * c[:, 0] + (3.0 * s * s * tt) * c[:, 1]
    pts += (3.0 * s * tt * tt) * c[:, 2] + (tt * tt * tt) * c[:, 3]
    sizes = np.diff(offsets)
    cs = np.concatenate([[0], np.cumsum(n)])
    counts = cs[offsets[1:]] - cs[offsets[:-1]]
    ends = ~np.asarray(closed, bool) & (sizes > 0)
    ring = np.repeat(np.arange(len(sizes)), counts)
    extra = np.flatnonzero(ends)
    all_pts = np.concatenate([pts, ctrl[offsets[1:][extra] - 1, 3]])
    key = np.concatenate([ring, extra]).astype(np.float64)
    key[len(pts):] += 0.5
    order = np.argsort(key, kind="stable")
    total = counts + ends
    return all_pts[order], np.concatenate([[0], np.cumsum(total)])
