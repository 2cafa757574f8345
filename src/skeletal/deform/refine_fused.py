"""Optional compiled (numba) refinement in one call, for page maps given as data.

:func:`skeletal.deform.refine.refine` with a :class:`~skeletal.deform.refine.PlainMap`
(constant shear, the skeletal bend, rigid correction columns added after it) runs
here whole: first pieces, every halving round and the mapping of each round's
batch through the compiled serial bend kernel, without returning to Python. The
arithmetic is the numpy twin's in the same order (no fast-math), so the doubles
and the point order are the same; the bookkeeping loops are
:mod:`skeletal.deform.refine_jit`'s.

Work is charged as the numpy twin charges it, in the same order and before it is
allocated, against a copy of the budget's state (``state``: limit, used, count of
charges, unused, whether the budget is shared, then the bytes per point of each
kind of charge); every charge is logged
(``log``: kind, count) for the caller to replay into the real budget, and the call
stops at the first charge the budget refuses.

Points keep the numpy twin's order without sorting: every piece start is a node of
a list per edge, each midpoint linked in after its piece's start; the list order
is then checked against the twin's stable sort key (``vertex + t/2``, ties by
creation order) and, where rounding makes them differ, the nodes are sorted by it.
"""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np

from skeletal.deform.bend_jit import _serial
from skeletal.deform.bend_jit import kernel_frames as kernel_frames
from skeletal.deform.refine_bound_jit import uncertain
from skeletal.deform.refine_jit import (
    crossing_counts,
    crossings,
    cut_pieces,
    far_from_chord,
    floats,
    floats2,
    ints,
    ordered_cuts,
    piece_ends,
)

_jit = numba.njit(cache=True, fastmath=False, nogil=True, error_model="numpy")

#: Kinds of logged charges (:data:`skeletal.deform.refine.EDGES` …), in the order the
#: numpy twin makes them.
EDGES, SPLITS, FIXED, HALVING = 0, 1, 2, 3


@_jit
def page(rows: np.ndarray, sin_phi: float, cos_phi: float, frames: tuple[np.ndarray, ...],
         sc: Any = None) -> np.ndarray:  # pragma: no cover
    """Rows ``(n, k)`` to the page: ``X + Y·sin φ``, ``Y·cos φ`` bent along ``frames``
    (:func:`~skeletal.deform.bend_jit.kernel_frames` of the path), plus
    columns 3:5 where ``k ≥ 5``."""
    n = rows.shape[0]
    xs = floats(sc, n)
    ys = floats(sc, n)
    for i in range(n):
        xs[i] = rows[i, 0] + rows[i, 1] * sin_phi
        ys[i] = rows[i, 1] * cos_phi
    out = floats2(sc, n, 2)
    _serial(xs, ys, frames, out)
    if rows.shape[1] >= 5:
        for i in range(n):
            out[i, 0] += rows[i, 3]
            out[i, 1] += rows[i, 4]
    return out


@_jit
def _mapped_midpoints(ce: np.ndarray, c0: np.ndarray, c1: np.ndarray, a: np.ndarray,
                      b: np.ndarray, sin_phi: float, cos_phi: float,
                      frames: tuple[np.ndarray, ...],
                      sc: Any) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover
    """The middle fraction of every piece and its :func:`page` point, without building
    its row: the same lerps (``refine_jit.midpoints``) and the same mapping."""
    n = ce.shape[0]
    tm, xs, ys = floats(sc, n), floats(sc, n), floats(sc, n)
    for i in range(n):
        t = tm[i] = 0.5 * (c0[i] + c1[i])
        j = ce[i]
        x = a[j, 0] + t * (b[j, 0] - a[j, 0])
        y = a[j, 1] + t * (b[j, 1] - a[j, 1])
        xs[i] = x + y * sin_phi
        ys[i] = y * cos_phi
    out = floats2(sc, n, 2)
    _serial(xs, ys, frames, out)
    if a.shape[1] >= 5:
        for i in range(n):
            t, j = tm[i], ce[i]
            out[i, 0] += a[j, 3] + t * (b[j, 3] - a[j, 3])
            out[i, 1] += a[j, 4] + t * (b[j, 4] - a[j, 4])
    return tm, out


@numba.njit(cache=True, fastmath=False, nogil=True, error_model="numpy", inline="always")
def _charge(state: np.ndarray, log: np.ndarray, kind: int,
            count: int) -> bool:  # pragma: no cover
    """Log a charge of ``count`` points; false if the budget refuses it
    (:meth:`skeletal.limits.Budget.charge`'s test, on ``state``)."""
    k = int(state[2])
    log[k, 0] = kind
    log[k, 1] = count
    state[2] = k + 1
    cost = float(count) * state[5 + kind]
    used = state[1] if state[4] != 0.0 else 0.0
    if not math.isfinite(cost) or used + cost > state[0]:
        return False
    state[1] = used + cost
    return True


@_jit
def _edges(n: int, ring_offsets: np.ndarray, ring_closed: np.ndarray, ring_refine: np.ndarray,
           sc: Any) -> tuple[Any, ...]:  # pragma: no cover
    """Every vertex's ring and next vertex, whether it starts an edge, the edges' start
    vertices ``e`` and each vertex's edge (-1 for none), as ``refine._edges``."""
    ring, nxt, edge_of, e = ints(sc, n), ints(sc, n), ints(sc, n), ints(sc, n)
    ne = 0
    for r in range(ring_offsets.shape[0] - 1):
        lo, hi = ring_offsets[r], ring_offsets[r + 1]
        for v in range(lo, hi):
            ring[v] = r
            last = v + 1 == hi
            nxt[v] = lo if last else v + 1
            edge_of[v] = -1
            if ring_refine[r] and not (last and not ring_closed[r]) and hi - lo > 1:
                edge_of[v] = ne
                e[ne] = v
                ne += 1
    return ring, nxt, edge_of, e[:ne]


@_jit
def _fixed_cuts(xa: np.ndarray, xb: np.ndarray, pieces: int, length: float, state: np.ndarray,
                log: np.ndarray, sc: Any) -> tuple[Any, ...]:  # pragma: no cover
    """``refine.fixed_cuts`` (charged), or empty arrays and false if refused."""
    n = xa.shape[0]
    cnt = ints(sc, n)
    total = 0
    for i in range(n):
        lo = min(max(min(xa[i], xb[i]), 0.0), length)
        hi = min(max(max(xa[i], xb[i]), 0.0), length)
        share = (hi - lo) / length if length > 0 else 0.0
        cnt[i] = min(1 + int(math.floor(pieces * share)), pieces)
        total += cnt[i] - 1
    if not _charge(state, log, FIXED, total):
        return np.empty(0, np.int64), np.empty(0), False
    rep = ints(sc, total)
    t = floats(sc, total)
    m = 0
    for i in range(n):
        for k in range(1, cnt[i]):
            rep[m] = i
            t[m] = k / cnt[i]
            m += 1
    return rep, t, True


@_jit
def _cuts(xa: np.ndarray, xb: np.ndarray, partitions: np.ndarray, pieces: int, length: float,
          state: np.ndarray, log: np.ndarray, sc: Any) -> tuple[Any, ...]:  # pragma: no cover
    """Every edge's start, cuts (partition crossings, then fixed cuts) and end, in the order
    of ``refine._order`` (``edge + t/2``, stable), and whether the budget allowed them."""
    k0, cnt = crossing_counts(xa, xb, partitions, sc)
    total = 0
    for i in range(cnt.shape[0]):
        total += cnt[i]
    empty = (np.empty(0, np.int64), np.empty(0), False)
    if not _charge(state, log, SPLITS, total):
        return empty
    rep, tcut = crossings(xa, xb, partitions, k0, cnt, total, sc)
    if pieces >= 0:
        frep, ft, ok = _fixed_cuts(xa, xb, pieces, length, state, log, sc)
        if not ok:
            return empty
        rep, tcut = np.concatenate((rep, frep)), np.concatenate((tcut, ft))
    ne = xa.shape[0]
    edge_id, tval, ok = ordered_cuts(ne, rep, tcut, sc)
    if not ok:  # cuts not in one run per edge (fixed cuts added): sort them
        edge_id = np.concatenate((np.arange(ne), rep, np.arange(ne)))
        tval = np.concatenate((np.zeros(ne), tcut, np.ones(ne)))
        order = np.argsort(edge_id + 0.5 * tval, kind="mergesort")
        edge_id, tval = edge_id[order], tval[order]
    return edge_id, tval, True


@_jit
def _grown(a: np.ndarray, size: int, sc: Any) -> np.ndarray:  # pragma: no cover
    """``a`` (1-D int64) copied into the start of ``size`` items of scratch."""
    out = ints(sc, size)
    out[:a.shape[0]] = a
    return out


@_jit
def _grown_f(a: np.ndarray, size: int, sc: Any) -> np.ndarray:  # pragma: no cover
    """``a`` (1-D float64) copied into the start of ``size`` items of scratch."""
    out = floats(sc, size)
    out[:a.shape[0]] = a
    return out


@_jit
def _halving(pe: np.ndarray, t0: np.ndarray, t1: np.ndarray, q0: np.ndarray, q1: np.ndarray,
             a: np.ndarray, b: np.ndarray, tolerance: float, depth: int, sin_phi: float,
             cos_phi: float, frames: tuple[np.ndarray, ...], table: np.ndarray,
             state: np.ndarray, log: np.ndarray, sc: Any) -> tuple[Any, ...]:  # pragma: no cover
    """``refine._halved`` with the nodes linked in edge order: every node's edge ``ne_``,
    fraction ``nt``, mapped point ``nq`` (``x, y`` pairs) and next node ``nn`` (-1 at an
    edge's end), in the twin's order (first pieces, then each round's midpoints), the
    node count and whether the budget allowed every round."""
    m = pe.shape[0]
    cap = max(2 * m, 16)
    ne_, nt, nq, nn = ints(sc, cap), floats(sc, cap), floats(sc, 2 * cap), ints(sc, cap)
    cs = ints(sc, m)
    for i in range(m):
        ne_[i], nt[i], nq[2 * i], nq[2 * i + 1] = pe[i], t0[i], q0[i, 0], q0[i, 1]
        nn[i] = i + 1 if i + 1 < m and pe[i + 1] == pe[i] else -1
        cs[i] = i
    count = m
    ce, c0, c1, cq0, cq1 = pe, t0, t1, q0, q1
    for _ in range(depth):
        # pieces the closed-form bound puts within tolerance pass without a test
        keep = uncertain(ce, c0, c1, a, b, sin_phi, cos_phi, frames[1], table, tolerance, sc)
        ce, c0, c1, cq0, cq1, cs = _kept(keep, ce, c0, c1, cq0, cq1, cs, sc)
        k = ce.shape[0]
        if k == 0:
            break
        tm, qm = _mapped_midpoints(ce, c0, c1, a, b, sin_phi, cos_phi, frames, sc)
        bad = ints(sc, k)
        nb = far_from_chord(qm, cq0, cq1, tolerance, bad)
        if nb == 0:
            break
        if not _charge(state, log, HALVING, 3 * nb):
            return ne_, nt, nq, nn, count, False
        if count + nb > cap:
            cap = max(2 * cap, count + nb)
            ne_, nt, nq, nn = (_grown(ne_, cap, sc), _grown_f(nt, cap, sc),
                               _grown_f(nq, 2 * cap, sc), _grown(nn, cap, sc))
        ce, c0, c1, cq0, cq1, cs = _split(bad[:nb], ce, c0, c1, cq0, cq1, cs, tm, qm, count,
                                          ne_, nt, nq, nn, sc)
        count += nb
    return ne_, nt, nq, nn, count, True


@_jit
def _kept(keep: np.ndarray, ce: np.ndarray, c0: np.ndarray, c1: np.ndarray, cq0: np.ndarray,
          cq1: np.ndarray, cs: np.ndarray, sc: Any) -> tuple[Any, ...]:  # pragma: no cover
    """The pieces ``keep`` (indices, in order) of a round's pieces and their start nodes."""
    n = keep.shape[0]
    if n == ce.shape[0]:
        return ce, c0, c1, cq0, cq1, cs
    ke, k0, k1, ks = ints(sc, n), floats(sc, n), floats(sc, n), ints(sc, n)
    kq0, kq1 = floats2(sc, n, 2), floats2(sc, n, 2)
    for r in range(n):
        i = keep[r]
        ke[r], k0[r], k1[r], ks[r] = ce[i], c0[i], c1[i], cs[i]
        kq0[r, 0], kq0[r, 1], kq1[r, 0], kq1[r, 1] = cq0[i, 0], cq0[i, 1], cq1[i, 0], cq1[i, 1]
    return ke, k0, k1, kq0, kq1, ks


@_jit
def _split(bad: np.ndarray, ce: np.ndarray, c0: np.ndarray, c1: np.ndarray, cq0: np.ndarray,
           cq1: np.ndarray, cs: np.ndarray, tm: np.ndarray, qm: np.ndarray, count: int,
           ne_: np.ndarray, nt: np.ndarray, nq: np.ndarray, nn: np.ndarray,
           sc: Any) -> tuple[Any, ...]:  # pragma: no cover
    """The ``bad`` pieces halved: their midpoints become nodes ``count…`` (each linked in
    after its piece's start ``cs``), and the halves the next round's pieces, all left
    halves then all right halves, as the twin concatenates them."""
    nb = bad.shape[0]
    ne2, n0, n1, s2 = ints(sc, 2 * nb), floats(sc, 2 * nb), floats(sc, 2 * nb), ints(sc, 2 * nb)
    nq0, nq1 = floats2(sc, 2 * nb, 2), floats2(sc, 2 * nb, 2)
    for r in range(nb):
        i = bad[r]
        node = count + r
        ne_[node], nt[node], nq[2 * node], nq[2 * node + 1] = ce[i], tm[i], qm[i, 0], qm[i, 1]
        nn[node] = nn[cs[i]]
        nn[cs[i]] = node
        ne2[r], n0[r], n1[r], s2[r] = ce[i], c0[i], tm[i], cs[i]
        ne2[nb + r], n0[nb + r], n1[nb + r], s2[nb + r] = ce[i], tm[i], c1[i], node
        for c in range(2):
            nq0[r, c], nq1[r, c] = cq0[i, c], qm[i, c]
            nq0[nb + r, c], nq1[nb + r, c] = qm[i, c], cq1[i, c]
    return ne2, n0, n1, nq0, nq1, s2


@_jit
def _assemble(ring: np.ndarray, edge_of: np.ndarray, e: np.ndarray, head: np.ndarray,
              ne_: np.ndarray, nt: np.ndarray, nq: np.ndarray, nn: np.ndarray, count: int,
              mapped: np.ndarray, n_rings: int) -> tuple[Any, ...]:  # pragma: no cover
    """Output points in ring order (each edge's nodes, vertices that start no edge) and
    the point count per ring (both fresh arrays); sorted by the twin's key where the list
    order is not its."""
    n = ring.shape[0]
    n_lone = n - e.shape[0]
    out = np.empty((count + n_lone, 2))
    counts = np.zeros(n_rings, np.int64)
    w, lone, ok = 0, 0, True
    last_key, last_idx = -math.inf, -1
    for v in range(n):
        start = w
        node = head[edge_of[v]] if edge_of[v] >= 0 else -1
        if node < 0:
            out[w, 0], out[w, 1] = mapped[v, 0], mapped[v, 1]
            key, idx = float(v), count + lone
            ok = ok and (key > last_key or (key == last_key and idx > last_idx))
            last_key, last_idx = key, idx
            lone += 1
            w += 1
        while node >= 0:
            out[w, 0], out[w, 1] = nq[2 * node], nq[2 * node + 1]
            key = v + 0.5 * nt[node]
            ok = ok and (key > last_key or (key == last_key and node > last_idx))
            last_key, last_idx = key, node
            node = nn[node]
            w += 1
        counts[ring[v]] += w - start
    if not ok:
        out = _sorted(edge_of, e, ne_, nt, nq, count, mapped)
    return out, counts


@_jit
def _sorted(edge_of: np.ndarray, e: np.ndarray, ne_: np.ndarray, nt: np.ndarray,
            nq: np.ndarray, count: int, mapped: np.ndarray) -> np.ndarray:  # pragma: no cover
    """The nodes, then the vertices that start no edge, in the twin's order: a stable sort
    by ``vertex + t/2``."""
    n = edge_of.shape[0]
    n_lone = n - e.shape[0]
    key = np.empty(count + n_lone)
    q = np.empty((count + n_lone, 2))
    for i in range(count):
        key[i] = e[ne_[i]] + 0.5 * nt[i]
        q[i, 0], q[i, 1] = nq[2 * i], nq[2 * i + 1]
    w = count
    for v in range(n):
        if edge_of[v] < 0:
            key[w] = v + 0.5 * 0.0
            q[w] = mapped[v]
            w += 1
    return q[np.argsort(key, kind="mergesort")]


@_jit
def refine_plain(pts: np.ndarray, ring_offsets: np.ndarray, ring_closed: np.ndarray,
                 ring_refine: np.ndarray, partitions: np.ndarray, tolerance: float, depth: int,
                 pieces: int, length: float, sin_phi: float, cos_phi: float,
                 frames: tuple[np.ndarray, ...], table: np.ndarray, state: np.ndarray,
                 log: np.ndarray, sc: Any) -> tuple[Any, ...]:  # pragma: no cover
    """``refine.refine`` of finite rows ``pts`` mapped by :func:`page` (``pieces`` -1 for
    adaptive refinement), its working arrays taken from the scratch ``sc``
    (:func:`~skeletal.deform.refine_jit.floats`): page points, points per ring and
    whether the budget allowed the work (if not, the points are unusable)."""
    n, k = pts.shape
    ring, nxt, edge_of, e = _edges(n, ring_offsets, ring_closed, ring_refine, sc)
    ne = e.shape[0]
    refused = (np.empty((0, 2)), np.empty(0, np.int64), False)
    if not _charge(state, log, EDGES, n + ne):
        return refused
    a, b = floats2(sc, ne, k), floats2(sc, ne, k)
    xa, xb = floats(sc, ne), floats(sc, ne)
    for i in range(ne):
        for c in range(k):
            a[i, c] = pts[e[i], c]
            b[i, c] = pts[nxt[e[i]], c]
        # fixed cuts are placed by the unsheared straight frame, partitions by the sheared
        if pieces >= 0:
            xa[i], xb[i] = a[i, 0], b[i, 0]
        else:
            xa[i] = a[i, 0] + a[i, 1] * sin_phi
            xb[i] = b[i, 0] + b[i, 1] * sin_phi
    mapped = page(pts, sin_phi, cos_phi, frames, sc)
    edge_id, tval, ok = _cuts(xa, xb, partitions, pieces, length, state, log, sc)
    if not ok:
        return refused
    pe, t0, t1, inner, rows = cut_pieces(edge_id, tval, e, a, b, sc)
    q_inner = page(rows, sin_phi, cos_phi, frames, sc)
    q0, q1 = piece_ends(pe, t0, inner, q_inner, e, nxt, mapped, sc)
    ne_, nt, nq, nn, count, ok = _halving(pe, t0, t1, q0, q1, a, b, tolerance, depth, sin_phi,
                                          cos_phi, frames, table, state, log, sc)
    if not ok:
        return refused
    head = ints(sc, ne)
    head[:] = -1
    for i in range(pe.shape[0] - 1, -1, -1):
        head[pe[i]] = i
    out, counts = _assemble(ring, edge_of, e, head, ne_, nt, nq, nn, count, mapped,
                            ring_offsets.shape[0] - 1)
    return out, counts, True
