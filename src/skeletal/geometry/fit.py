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
   which converges in a few rounds; no second Newton step where the first
   leaves every point within ``tolerance``). A run of more than 24 points is
   first fitted the same way through 12 of its points only (evenly spaced by
   index); where that already misses, the run is treated as failed without a
   full fit, with the sampled fit's error, split where the sampled cubic is
   farthest from the points between the samples either side of its worst one.
   A run that fails the check is split at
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
   :mod:`skeletal.geometry.fit_check`); where that bound is too large the piece
   of curve is sampled so densely that its chords stay within ``ε ≤
   tolerance/20`` of it, and each chord's distance to the polyline is bounded
   from above through the convexity of the distance to a segment; the
   bound must not exceed ``tolerance − ε``. Chords that fail only because they
   are long are resampled first. Two-point runs are exact straight lines, so
   the splitting always ends.
4. Straight segments are merged only while every input point they cover stays
   within ``tolerance`` of the merged segment, which keeps both directions of
   the bound (a polyline within ``d`` of a segment with the same ends also
   covers it within ``d``).

Modules: :mod:`~skeletal.geometry.fit_corners` (step 1),
:mod:`~skeletal.geometry.fit_cubic` (step 2), :mod:`~skeletal.geometry.fit_check`
(step 3) and :mod:`~skeletal.geometry.fit_runs` (the shared run arrays); this
one drives them and merges the pieces (step 4).

Every stage works on all runs of all rings at once: runs are index ranges into
one point array, laid end to end; per-run sums and maxima are segmented
reductions (``np.add.reduceat``, ``np.maximum.reduceat``); each level of
splitting and each round of merging is one vectorised pass over all runs.

Units are those of the points; ``tolerance`` is a distance in the same units.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from typing import Protocol

import numpy as np
import numpy.typing as npt

from skeletal.compiled import use_compiled
from skeletal.errors import InputError
from skeletal.geometry.fit_corners import (
    Ring,
    check_points,
    end_tangents,
    mid_tangents,
    prepare_ring,
    units,
)
from skeletal.geometry.fit_cubic import (
    SAMPLES,
    chord_deviation,
    fit_cubics,
    sampled_misses,
)
from skeletal.geometry.fit_runs import SPLIT, Points
from skeletal.geometry.path import CUBIC, LINE, Subpath, line_ctrl

#: Coordinates per call from which the compiled passes (if numba is installed) are used
#: in a process that has not imported numba yet (:func:`skeletal.compiled.use_compiled`).
JIT_MIN_NUMBERS = 20_000


def fit_ring(
    points: npt.ArrayLike, closed: bool, tolerance: float, *, corner_angle: float = 35.0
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
    return _fit([points], [closed], tolerance, corner_angle)[0]


class _Shape(Protocol):
    @property
    def kind(self) -> str: ...


class RingSource(Protocol):
    """What :func:`fit_picture_rings` reads of a picture (see ``model.picture.Picture``)."""

    @property
    def shapes(self) -> Sequence[_Shape]: ...
    @property
    def ring_count(self) -> int: ...
    @property
    def ring_closed(self) -> np.ndarray: ...
    def ring_shape(self) -> np.ndarray: ...
    def ring(self, r: int) -> np.ndarray: ...


def fit_picture_rings(picture: RingSource, tolerance: float,
                      skip: np.ndarray | None = None) -> tuple[Subpath | None, ...]:
    """:func:`fit_ring` for every ring of the picture's ``path`` shapes (``None`` for others,
    and for rings where the optional ``(R,)`` mask ``skip`` is true).

    All rings are fitted together, in one set of vectorised passes.
    """
    _check_tolerance(tolerance)
    kinds = [s.kind for s in picture.shapes]
    owner = picture.ring_shape()
    chosen = [r for r in range(picture.ring_count)
              if kinds[owner[r]] == "path" and len(picture.ring(r))
              and (skip is None or not skip[r])]
    fitted = _fit([picture.ring(r) for r in chosen],
                  [bool(picture.ring_closed[r]) for r in chosen], tolerance, 35.0)
    out: list[Subpath | None] = [None] * picture.ring_count
    for r, sp in zip(chosen, fitted, strict=True):
        out[r] = sp
    return tuple(out)


def _check_tolerance(tolerance: float) -> None:
    if not (np.isfinite(tolerance) and tolerance > 0):
        raise InputError(f"tolerance must be a positive number, got {tolerance!r}", "tolerance")


# -- all runs at once -------------------------------------------------------------


def _fit(points: Sequence[npt.ArrayLike], closed: Sequence[bool], tol: float,
         corner_angle: float) -> list[Subpath]:
    """The rings fitted together: by the compiled passes where
    :func:`skeletal.compiled.use_compiled` says so (numba loaded, or from
    ``JIT_MIN_NUMBERS`` coordinates on), else by the numpy passes."""
    arrays = [check_points(p) for p in points]
    size = 2 * sum(len(p) for p in arrays)
    compiled = _compiled() if use_compiled(size, JIT_MIN_NUMBERS) else None
    if compiled is None:
        return _fit_rings([prepare_ring(p, c, tol, corner_angle)
                           for p, c in zip(arrays, closed, strict=True)], tol)
    if not arrays:
        return []
    flags = [bool(c) for c in closed]
    x, y, first, kind, seg, cut = compiled(arrays, flags, tol, corner_angle)
    at, cut = first[:-1].tolist(), cut.tolist()
    return [Subpath(np.array([x[f], y[f]]), kind[cut[r]:cut[r + 1]], seg[cut[r]:cut[r + 1]],
                    c) for r, (f, c) in enumerate(zip(at, flags, strict=True))]


def _fit_rings(rings: list[Ring], tol: float) -> list[Subpath]:
    if not rings:
        return []
    offset = np.cumsum([0] + [len(r.p) for r in rings])
    p = np.vstack([r.p for r in rings])
    pts = Points(p, p[:, 0].copy(), p[:, 1].copy(), np.concatenate([r.arc for r in rings]))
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


_Compiled = Callable[[list[np.ndarray], list[bool], float, float],
                     tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]]


@functools.cache
def _compiled() -> _Compiled | None:
    """The compiled passes of :mod:`skeletal.geometry.fit_jit`, or ``None`` without numba."""
    try:
        from skeletal.geometry.fit_jit import fit_rings
    except ImportError:
        return None
    return fit_rings


def _fit_runs(pts: Points, a: np.ndarray, b: np.ndarray, t0: np.ndarray, t1: np.ndarray,
              task: np.ndarray, tol: float) -> tuple[np.ndarray, ...]:
    """Pieces ``(kind, start, end, ctrl, task)`` covering every run, sorted by start,
    and the runs that failed, as ``start·len(p) + end``.

    All runs are processed together, level by level: straight ones are kept,
    the others get a checked cubic or are split.
    """
    none = np.zeros(0, np.intp)
    kinds, starts, ends = [np.zeros(0, np.int8)], [none], [none]
    ctrls, tasks, failed = [np.zeros((0, 4, 2))], [none], [none]

    def emit(kind: int, keep: np.ndarray, c: np.ndarray) -> None:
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
            line[rest] = chord_deviation(pts, a[rest], b[rest]) <= tol
        emit(LINE, line, np.full((int(line.sum()), 4, 2), np.nan))
        keep = ~line
        a, b, t0, t1, task = a[keep], b[keep], t0[keep], t1[keep], task[keep]
        if not len(a):
            break
        need = np.isnan(t0[:, 0])
        if need.any():
            t0[need] = end_tangents(p[a[need]], p[a[need] + 1], p[a[need] + 2])
        need = np.isnan(t1[:, 0])
        if need.any():
            t1[need] = -end_tangents(p[b[need]], p[b[need] - 1], p[b[need] - 2])
        ok, ctrl, split, err = _fit_or_estimate(pts, a, b, t0, t1, tol)
        emit(CUBIC, ok, ctrl[ok])
        f = ~ok
        failed.append(a[f] * len(p) + b[f])
        a, b, t0, t1, task = _split_runs(p, pts.arc, a[f], b[f], t0[f], t1[f], task[f],
                                         split[f], err[f] / tol)
    start = np.concatenate(starts)
    order = np.argsort(start, kind="stable")
    return (np.concatenate(kinds)[order], start[order], np.concatenate(ends)[order],
            np.concatenate(ctrls)[order], np.concatenate(tasks)[order],
            _unique(np.concatenate(failed)))


def _fit_or_estimate(pts: Points, a: np.ndarray, b: np.ndarray, t0: np.ndarray,
                     t1: np.ndarray, tol: float) -> tuple[np.ndarray, ...]:
    """:func:`fit_cubics`, but a run of more than ``2·SAMPLES`` points whose sampled fit
    (:func:`sampled_misses`) misses already fails without one, with the sampled fit's
    error and split point."""
    ok = np.zeros(len(a), bool)
    ctrl = np.full((len(a), 4, 2), np.nan)
    split = np.zeros(len(a), np.intp)
    err = np.zeros(len(a))
    full = b - a + 1 <= 2 * SAMPLES
    long = np.flatnonzero(~full)
    if len(long):
        miss, worst = sampled_misses(pts, a[long], b[long], t0[long], t1[long], tol)
        hopeless = ~(miss <= tol)
        split[long[hopeless]], err[long[hopeless]] = worst[hopeless], miss[hopeless]
        full[long[~hopeless]] = True
    runs = np.flatnonzero(full)
    if len(runs):
        ok[runs], ctrl[runs], split[runs], err[runs] = fit_cubics(
            pts, a[runs], b[runs], t0[runs], t1[runs], tol)
    return ok, ctrl, split, err


def _unique(a: np.ndarray) -> np.ndarray:
    """``np.unique(a)`` of a 1-d array, without numpy 2.4's import of ``numpy.ma``
    (about 0.1 s: a third of a small document's whole command-line run)."""
    a = np.sort(a)
    return a[np.concatenate([[True], a[1:] != a[:-1]])] if len(a) else a


def _member(x: np.ndarray, table: np.ndarray) -> np.ndarray:
    """``np.isin(x, table)`` for a sorted ``table`` without duplicates (see :func:`_unique`)."""
    if not len(table):
        return np.zeros(len(x), bool)
    i = np.minimum(np.searchsorted(table, x), len(table) - 1)
    member: np.ndarray = table[i] == x
    return member


def _split_runs(p: np.ndarray, arc: np.ndarray, a: np.ndarray, b: np.ndarray, t0: np.ndarray,
                t1: np.ndarray, task: np.ndarray, split: np.ndarray,
                miss: np.ndarray) -> tuple[np.ndarray, ...]:
    """Runs ``a..b`` cut at ``split``, or into ``m = ⌊SPLIT·miss^(1/4)⌋ ≥ 3`` pieces of
    equal arc length; new ends take the local tangent."""
    m = np.minimum(np.floor(SPLIT * np.fmax(miss, 0.0) ** 0.25), b - a).astype(np.intp)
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
    s0[inner] = mid_tangents(p[na[inner] - 1], p[na[inner]], p[na[inner] + 1])
    ends = np.flatnonzero(nb != b[own])  # the next run starts there
    s1[ends] = s0[ends + 1]
    return na, nb, s0, s1, task[own]


def _first_reaching(v: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                    at: np.ndarray) -> np.ndarray:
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


# -- merging and assembly -----------------------------------------------------------


def _merge_pieces(pts: Points, kind: np.ndarray, start: np.ndarray, end: np.ndarray,
                  ctrl: np.ndarray, task: np.ndarray, ring: np.ndarray, failed: np.ndarray,
                  tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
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
        cand[cand] = ~_member(start[:-1][cand] * len(pts.p) + end[1:][cand], failed)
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
            ok[lines] = chord_deviation(pts, start[ql], end[ql + 1]) <= tol
        qc = q[~lines]
        if len(qc):
            left, right = ctrl[qc], ctrl[qc + 1]
            t0 = units(left[:, 1] - left[:, 0], left[:, 2] - left[:, 0])
            t1 = units(right[:, 3] - right[:, 2], right[:, 3] - right[:, 1])
            good, c, _, _ = _fit_or_estimate(pts, start[qc], end[qc + 1], t0, t1, tol)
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


def _assemble(p: np.ndarray, p0: np.ndarray, kind: np.ndarray, start: np.ndarray,
              end: np.ndarray, ctrl: np.ndarray, closed: bool) -> Subpath:
    out = np.where((kind == LINE)[:, None, None], line_ctrl(p[start], p[end]), ctrl[:, 1:])
    out[:, 2] = p[end]
    return Subpath(p0, kind, out, closed)


# -- distances ----------------------------------------------------------------------


