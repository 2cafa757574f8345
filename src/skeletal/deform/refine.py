"""Extra points (DESIGN §2.4): refine flesh edges before bending.

Edges are refined in the anchored straight frame, where they are straight:
first split where they cross a partition boundary (the arc length of every
path vertex), then halved until the mapped midpoint of each piece lies within
``tolerance`` (page units) of the mapped chord.

The bookkeeping (cuts, ordering, halving) runs through compiled loops
(:mod:`skeletal.deform.refine_jit`) when :func:`skeletal.compiled.use_compiled`
says so; the numpy functions here are their twin, giving the same doubles. A
page map given as data (:class:`PlainMap`) lets the whole refinement run in one
compiled call (:mod:`skeletal.deform.refine_fused`), with the same doubles again.
With a page map given as data, pieces that a closed-form bound puts within the
tolerance (:mod:`skeletal.deform.refine_bound`) pass without their midpoint being
mapped: the same output, fewer points bent.
"""

from __future__ import annotations

import functools
import os
import threading
from collections.abc import Callable
from types import ModuleType
from typing import NamedTuple

import numpy as np

from skeletal.compiled import NO_JIT, read_only, use_compiled
from skeletal.deform.bend import BendPath
from skeletal.deform.refine_bound import chord_bounds, segment_table
from skeletal.limits import BYTES_PER, DEFAULT_LIMIT, POINT_BYTES, charge, open_budget

#: Halvings per edge are capped at this depth (a piece is then 2⁻¹⁶ of its edge).
MAX_DEPTH = 16
#: Edge count from which the bookkeeping runs through the compiled loops
#: (:mod:`skeletal.deform.refine_jit`, when numba is installed) even before numba is
#: loaded (:func:`skeletal.compiled.use_compiled`); the same doubles either way.
JIT_MIN_NUMBERS = 256
#: The charges refinement makes, in order (the codes :mod:`skeletal.deform.refine_fused`
#: logs them by): the edges and vertices, the partition splits, the fixed cuts and
#: each halving round.
EDGES, SPLITS, FIXED, HALVING = range(4)


class PlainMap(NamedTuple):
    """A page map of rows as data: ``X + Y·sin φ``, ``Y·cos φ`` (``sin_phi``, ``cos_phi``
    computed as :func:`skeletal.deform.frame.width_shear` computes them) bent along
    ``bp`` by the skeletal kernel, the rows' columns 3:5 (rigid correction) added when
    present. Its split ``X`` is the sheared ``X``."""

    bp: BendPath
    sin_phi: float
    cos_phi: float


def refine(pts: np.ndarray, ring_offsets: np.ndarray, ring_closed: np.ndarray,
           ring_refine: np.ndarray, mapping: Callable[[np.ndarray], np.ndarray],
           split_x: Callable[[np.ndarray], np.ndarray], partitions: np.ndarray,
           tolerance: float, *, pieces: int | None = None,
           length: float = 1.0, plain: PlainMap | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Refine and map rings; returns page coordinates ``(n, 2)`` and new ring offsets.

    With ``pieces``, edges are instead cut into equal pieces (see :func:`fixed_cuts`;
    ``length`` is the path's) besides the partition cuts, and not halved further;
    both are placed by the straight-frame ``X`` before shear, so the point
    structure depends only on the flesh's topology and its extent along the
    stroke, not on the bend, the shear or the flesh's lateral extent.

    ``pts`` ``(N, k)`` are straight-frame points (columns beyond the first two
    are interpolated too); ``mapping`` takes such rows to the page.
    ``split_x(rows)`` gives the bending arc length of rows (where partitions
    apply); ``partitions`` are sorted arc lengths. Rings with
    ``ring_refine[r] == False`` (dots) are mapped vertex by vertex. ``plain``, if
    given, is ``mapping`` (and ``split_x``) as data: with the compiled loops the
    whole refinement then runs in one compiled call.
    """
    if len(pts) == 0:
        return np.zeros((0, 2)), np.asarray(ring_offsets)
    if plain is not None:
        fused = _refined_fused(pts, ring_offsets, ring_closed, ring_refine, plain, partitions,
                               tolerance, pieces, length)
        if fused is not None:
            return fused
    edges = _edges(len(pts), ring_offsets, ring_closed, ring_refine)
    _charge(EDGES, len(pts) + len(edges.e), tolerance, pieces)
    a, b = pts[edges.e], pts[edges.nxt[edges.e]]
    mapped = mapping(pts)
    # fixed cuts are placed by the unsheared straight frame: alike in every master
    xa, xb = (a[:, 0], b[:, 0]) if pieces is not None else (split_x(a), split_x(b))
    loops = _compiled() if use_compiled(len(edges.e), JIT_MIN_NUMBERS) else None
    rep, tcut = (partition_cuts(xa, xb, partitions) if loops is None
                 else _partition_cuts_compiled(loops, xa, xb, partitions))
    if pieces is not None:
        frep, ft = fixed_cuts(xa, xb, pieces, length)
        rep, tcut = np.concatenate([rep, frep]), np.concatenate([tcut, ft])
    first_pieces, halved = (_first_pieces, _halved) if loops is None else (
        functools.partial(_first_pieces_compiled, loops),
        functools.partial(_halved_compiled, loops))
    start = first_pieces(edges, a, b, mapped, mapping, rep, tcut)
    pe, t, q = halved(start, a, b, mapping, tolerance, 0 if pieces is not None else MAX_DEPTH,
                      None if plain is None else _sure(plain, a, b, tolerance))
    # refined edge points, plus vertices that start no edge, in ring order
    lone = np.flatnonzero(~edges.has_edge)
    vert = np.concatenate([edges.e[pe], lone])
    qq = np.concatenate([q, mapped[lone]])[_order(vert, np.concatenate([t, np.zeros(len(lone))]))]
    counts = np.bincount(edges.ring[vert], minlength=len(ring_offsets) - 1)
    return qq, np.concatenate([[0], np.cumsum(counts)])


class _Edges(NamedTuple):
    """Every vertex's ``ring`` and next vertex ``nxt``; ``has_edge`` marks the vertices
    that start an edge (not the last of an open ring, not dots), ``e`` their indices."""

    ring: np.ndarray
    nxt: np.ndarray
    has_edge: np.ndarray
    e: np.ndarray


def _edges(n: int, ring_offsets: np.ndarray, ring_closed: np.ndarray,
           ring_refine: np.ndarray) -> _Edges:
    sizes = np.diff(ring_offsets)
    ring = np.repeat(np.arange(len(sizes)), sizes)
    start = ring_offsets[:-1][ring]
    nxt = np.arange(n) + 1
    last = nxt == ring_offsets[1:][ring]
    nxt[last] = start[last]
    has_edge = ring_refine[ring] & ~(last & ~ring_closed[ring]) & (sizes[ring] > 1)
    return _Edges(ring, nxt, has_edge, np.flatnonzero(has_edge))


class _Pieces(NamedTuple):
    """Pieces ``t0..t1`` of edges ``pe`` (fractions along the edge) with their mapped
    ends ``q0``, ``q1``, sorted by edge and fraction."""

    pe: np.ndarray
    t0: np.ndarray
    t1: np.ndarray
    q0: np.ndarray
    q1: np.ndarray


def _first_pieces(edges: _Edges, a: np.ndarray, b: np.ndarray, mapped: np.ndarray,
                  mapping: Callable[[np.ndarray], np.ndarray], rep: np.ndarray,
                  tcut: np.ndarray) -> _Pieces:
    """The edges cut at the fractions ``tcut`` of edges ``rep`` (partition boundaries,
    fixed cuts); repeated cuts are dropped, the first piece of an edge always kept."""
    e = edges.e
    edge_id = np.concatenate([np.arange(len(e)), rep, np.arange(len(e))])
    tval = np.concatenate([np.zeros(len(e)), tcut, np.ones(len(e))])
    order = _order(edge_id, tval)
    edge_id, tval = edge_id[order], tval[order]
    same = edge_id[1:] == edge_id[:-1]
    pe, t0, t1 = edge_id[:-1][same], tval[:-1][same], tval[1:][same]
    if len(pe):
        first = np.ones(len(pe), bool)
        first[1:] = pe[1:] != pe[:-1]
        keep = (t1 > t0) | first
        pe, t0, t1 = pe[keep], t0[keep], t1[keep]
    q0 = np.where((t0 == 0)[:, None], mapped[e[pe]], 0.0)
    inner = t0 > 0
    if inner.any():
        q0[inner] = mapping(_at(a, b, pe[inner], t0[inner]))
    q1 = np.empty_like(q0)
    if len(pe):
        q1[:-1] = q0[1:]
        lastp = np.ones(len(pe), bool)
        lastp[:-1] = pe[1:] != pe[:-1]
        q1[lastp] = mapped[edges.nxt[e[pe[lastp]]]]
    return _Pieces(pe, t0, t1, q0, q1)


#: Which pieces ``(edges, t0, t1)`` pass the halving test for certain (their midpoints
#: need not be mapped).
Sure = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]


def _sure(plain: PlainMap, a: np.ndarray, b: np.ndarray, tolerance: float) -> Sure:
    """The pieces of edges ``a → b`` that :func:`~skeletal.deform.refine_bound.chord_bounds`
    puts within ``tolerance`` under ``plain``."""
    def sure(ce: np.ndarray, c0: np.ndarray, c1: np.ndarray) -> np.ndarray:
        bounds = chord_bounds(plain.bp, segment_table(plain.bp), plain.sin_phi, plain.cos_phi,
                              a, b, ce, c0, c1)
        return np.asarray(bounds <= tolerance)

    return sure


def _halved(cur: _Pieces, a: np.ndarray, b: np.ndarray,
            mapping: Callable[[np.ndarray], np.ndarray], tolerance: float,
            depth: int, sure: Sure | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pieces halved (up to ``depth`` times) until every mapped midpoint is within
    ``tolerance`` of the mapped chord; returns the edge, fraction and mapped point of
    every piece start, unsorted. Pieces ``sure`` says pass are not tested."""
    out_e, out_t, out_q = [cur.pe], [cur.t0], [cur.q0]
    for _ in range(depth):
        if sure is not None:
            keep = ~sure(cur.pe, cur.t0, cur.t1)
            cur = _Pieces(*(v[keep] for v in cur))
        ce, c0, c1, cq0, cq1 = cur
        if not len(ce):
            break
        tm = 0.5 * (c0 + c1)
        qm = mapping(_at(a, b, ce, tm))
        bad = np.hypot(*(qm - 0.5 * (cq0 + cq1)).T) > tolerance
        if not bad.any():
            break
        _charge(HALVING, 3 * int(bad.sum()), tolerance)
        out_e.append(ce[bad])
        out_t.append(tm[bad])
        out_q.append(qm[bad])
        cur = _Pieces(np.concatenate([ce[bad], ce[bad]]), np.concatenate([c0[bad], tm[bad]]),
                      np.concatenate([tm[bad], c1[bad]]), np.concatenate([cq0[bad], qm[bad]]),
                      np.concatenate([qm[bad], cq1[bad]]))
    return np.concatenate(out_e), np.concatenate(out_t), np.concatenate(out_q)


def _first_pieces_compiled(loops: ModuleType, edges: _Edges, a: np.ndarray, b: np.ndarray,
                           mapped: np.ndarray, mapping: Callable[[np.ndarray], np.ndarray],
                           rep: np.ndarray, tcut: np.ndarray) -> _Pieces:
    """:func:`_first_pieces` through the compiled loops."""
    e = edges.e
    edge_id, tval, ok = loops.ordered_cuts(len(e), rep, tcut)
    if not ok:  # cuts not in one run per edge (fixed cuts added): sort them
        edge_id = np.concatenate([np.arange(len(e)), rep, np.arange(len(e))])
        tval = np.concatenate([np.zeros(len(e)), tcut, np.ones(len(e))])
        order = _order(edge_id, tval)
        edge_id, tval = edge_id[order], tval[order]
    pe, t0, t1, inner, rows = loops.cut_pieces(edge_id, tval, e, a, b)
    q_inner = mapping(rows) if len(inner) else np.zeros((0, 2))
    q0, q1 = loops.piece_ends(pe, t0, inner, q_inner, e, edges.nxt, mapped)
    return _Pieces(pe, t0, t1, q0, q1)


def _partition_cuts_compiled(loops: ModuleType, xa: np.ndarray, xb: np.ndarray,
                             partitions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`partition_cuts` (ends excluded) through the compiled loops; non-finite
    ends go to the numpy twin."""
    if not (np.isfinite(xa).all() and np.isfinite(xb).all() and np.isfinite(partitions).all()):
        return partition_cuts(xa, xb, partitions)
    # one compiled signature: contiguous ends, read-only partitions
    xa, xb = np.ascontiguousarray(xa, np.float64), np.ascontiguousarray(xb, np.float64)
    partitions = read_only(partitions, np.float64)
    k0, cnt = loops.crossing_counts(xa, xb, partitions)
    total = int(cnt.sum())
    _charge(SPLITS, total)
    rep, t = loops.crossings(xa, xb, partitions, k0, cnt, total)
    return rep, t


def _halved_compiled(loops: ModuleType, cur: _Pieces, a: np.ndarray, b: np.ndarray,
                     mapping: Callable[[np.ndarray], np.ndarray], tolerance: float,
                     depth: int, sure: Sure | None = None) -> tuple[np.ndarray, np.ndarray,
                                                                   np.ndarray]:
    """:func:`_halved` through the compiled loops."""
    out_e, out_t, out_q = [cur.pe], [cur.t0], [cur.q0]
    ce, c0, c1, cq0, cq1 = cur
    for _ in range(depth):
        if sure is not None:
            keep = ~sure(ce, c0, c1)
            ce, c0, c1, cq0, cq1 = ce[keep], c0[keep], c1[keep], cq0[keep], cq1[keep]
        if not len(ce):
            break
        tm, rows = loops.midpoints(ce, c0, c1, a, b)
        qm = mapping(rows)
        be, bt, bq, ce, c0, c1, cq0, cq1 = loops.halve(ce, c0, c1, cq0, cq1, tm, qm,
                                                        float(tolerance))
        if not len(be):
            break
        _charge(HALVING, 3 * len(be), tolerance)
        out_e.append(be)
        out_t.append(bt)
        out_q.append(bq)
    return np.concatenate(out_e), np.concatenate(out_t), np.concatenate(out_q)


#: Bytes per point of each kind of refinement charge (:data:`skeletal.limits.POINT_BYTES`),
#: indexed by ``EDGES`` … ``HALVING``; the fused compiled call charges by the same table.
KIND_BYTES = (BYTES_PER["points"], POINT_BYTES["split"], POINT_BYTES["split"],
              POINT_BYTES["halving"])


def _charge(kind: int, count: int, tolerance: float = 0.0, pieces: int | None = None,
            per: float | None = None) -> None:
    """Charge refinement's work of ``kind`` (``EDGES`` …) to the budget, at ``per`` bytes a
    point (default ``KIND_BYTES[kind]``)."""
    per = KIND_BYTES[kind] if per is None else per
    if kind == EDGES:
        charge(count, "points", "tolerance", "mapping the flesh", per)
    elif kind == SPLITS:
        charge(count, "points", "tolerance", "splitting edges at the path's vertices; "
                                             "use a larger tolerance", per)
    elif kind == FIXED:
        charge(count, "points", "subdivision", f"a fixed subdivision of {pieces}; use a "
                                               "smaller subdivision", per)
    else:
        charge(count, "points", "tolerance", f"refining edges to tolerance {tolerance:g}; "
                                             "use a larger tolerance or a smaller width", per)


def _refined_fused(pts: np.ndarray, ring_offsets: np.ndarray, ring_closed: np.ndarray,
                   ring_refine: np.ndarray, plain: PlainMap, partitions: np.ndarray,
                   tolerance: float, pieces: int | None,
                   length: float) -> tuple[np.ndarray, np.ndarray] | None:
    """:func:`refine` in one compiled call, or ``None`` where it does not apply (no compiled
    loops, non-finite input) or the budget refuses the work (the numpy twin then refuses
    it with its own message)."""
    # the threshold first: a small input must not load numba (and the loops) at all
    fused = _fused() if use_compiled(len(pts), JIT_MIN_NUMBERS) and _compiled() is not None \
        else None
    pts = np.ascontiguousarray(pts, dtype=np.float64)
    partitions = read_only(partitions, np.float64)
    if fused is None or not (np.isfinite(pts).all() and np.isfinite(partitions).all()
                             and np.isfinite(plain.sin_phi) and np.isfinite(plain.cos_phi)):
        return None
    frames = fused.kernel_frames(plain.bp)
    budget = open_budget()
    state = np.array([DEFAULT_LIMIT if budget is None else budget.limit,
                      0.0 if budget is None else budget.used, 0.0, 0.0,
                      0.0 if budget is None else 1.0, *KIND_BYTES])
    log = np.zeros((4 + MAX_DEPTH, 2), np.int64)
    scratch = _scratch()
    out, counts, ok = fused.refine_plain(
        pts, read_only(ring_offsets, np.int64), read_only(ring_closed, np.bool_),
        np.ascontiguousarray(ring_refine, np.bool_), partitions, float(tolerance),
        0 if pieces is not None else MAX_DEPTH, -1 if pieces is None else int(pieces),
        float(length), float(plain.sin_phi), float(plain.cos_phi), frames,
        segment_table(plain.bp), state, log, scratch)
    _keep_scratch(scratch)
    if not ok:
        return None
    for kind, count in log[:int(state[2])].tolist():
        _charge(kind, count, tolerance, pieces)
    return out, np.concatenate([[0], np.cumsum(counts)])


#: Most bytes of scratch space a thread keeps between fused refinements (a larger
#: refinement takes fresh memory for the rest).
SCRATCH_BYTES = 64 << 20
_threads = threading.local()

Scratch = tuple[np.ndarray, np.ndarray, np.ndarray]


def _scratch() -> Scratch:
    """This thread's scratch space for the fused refinement: float and integer arenas and
    their bump pointers (:func:`skeletal.deform.refine_jit.floats`), reset."""
    space: Scratch | None = getattr(_threads, "scratch", None)
    if space is None:
        space = (np.empty(0), np.empty(0, np.int64), np.zeros(4, np.int64))
        _threads.scratch = space
    space[2][:] = 0
    return space


def _keep_scratch(space: Scratch) -> None:
    """Grow this thread's scratch space to what the last call needed (a quarter more),
    within ``SCRATCH_BYTES``."""
    need_f, need_i = int(space[2][2]), int(space[2][3])
    if need_f <= len(space[0]) and need_i <= len(space[1]):
        return
    nf, ni = max(len(space[0]), need_f + need_f // 4), max(len(space[1]), need_i + need_i // 4)
    if 8 * (nf + ni) <= SCRATCH_BYTES:
        _threads.scratch = (np.empty(nf), np.empty(ni, np.int64), np.zeros(4, np.int64))


@functools.cache
def _fused() -> ModuleType | None:
    """The fused compiled refinement, or ``None`` without numba (or with ``SKELETAL_NO_JIT``)."""
    if os.environ.get(NO_JIT):
        return None
    try:
        from skeletal.deform import refine_fused
    except ImportError:
        return None
    return refine_fused


@functools.cache
def _compiled() -> ModuleType | None:
    """The compiled loops, or ``None`` without numba (or with ``SKELETAL_NO_JIT`` set)."""
    if os.environ.get(NO_JIT):
        return None
    try:
        from skeletal.deform import refine_jit
    except ImportError:
        return None
    return refine_jit


def _at(a: np.ndarray, b: np.ndarray, edges: np.ndarray, t: np.ndarray) -> np.ndarray:
    at: np.ndarray = a[edges] + t[:, None] * (b[edges] - a[edges])
    return at


def fixed_cuts(xa: np.ndarray, xb: np.ndarray, pieces: int,
               length: float) -> tuple[np.ndarray, np.ndarray]:
    """Equal cuts of the straight pieces ``xa[i] → xb[i]``: ``1 + ⌊pieces·f⌋`` pieces
    (at most ``pieces``), ``f`` the share of ``[0, length]`` (the bent part of the
    path) the piece spans. Returns piece indices and fractions, as
    :func:`partition_cuts` does."""
    lo = np.clip(np.minimum(xa, xb), 0.0, length)
    hi = np.clip(np.maximum(xa, xb), 0.0, length)
    share = (hi - lo) / length if length > 0 else np.zeros(len(xa))
    cnt = np.minimum(1 + np.floor(pieces * share).astype(np.int64), pieces)
    extra = cnt - 1
    _charge(FIXED, int(extra.sum()), pieces=pieces)
    rep = np.repeat(np.arange(len(xa)), extra)
    k = np.arange(extra.sum()) - np.repeat(np.cumsum(extra) - extra, extra) + 1
    return rep, k / cnt[rep]


def _order(major: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Indices sorting by integer ``major`` then ``t`` in [0, 1] (one float key, stable)."""
    return np.argsort(major + 0.5 * t, kind="stable")


def partition_cuts(xa: np.ndarray, xb: np.ndarray, partitions: np.ndarray, *,
                   at_ends: bool = False,
                   per: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Where the straight pieces ``xa[i] → xb[i]`` cross the sorted ``partitions``.

    Returns the piece index and the fraction ``t`` in [0, 1] of every crossing,
    pieces in order; a partition exactly at an end counts only if ``at_ends``.
    The crossings are charged as refinement's splits (pieces mapped to the page),
    or at ``per`` bytes each for a caller that keeps the crossings alone.
    """
    lo, hi = np.minimum(xa, xb), np.maximum(xa, xb)
    k0 = np.searchsorted(partitions, lo, side="left" if at_ends else "right")
    k1 = np.searchsorted(partitions, hi, side="right" if at_ends else "left")
    cnt = np.maximum(k1 - k0, 0)
    _charge(SPLITS, int(cnt.sum()), per=per)
    rep = np.repeat(np.arange(len(xa)), cnt)
    kk = np.arange(cnt.sum()) - np.repeat(np.cumsum(cnt) - cnt, cnt) + k0[rep]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (partitions[kk] - xa[rep]) / (xb[rep] - xa[rep])
    return rep, np.clip(np.nan_to_num(t, nan=0.5), 0.0, 1.0)
