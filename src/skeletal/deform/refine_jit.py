"""Optional compiled (numba) loops of :mod:`skeletal.deform.refine`'s bookkeeping.

Each loop does in one pass what the numpy twin does with a dozen array
operations, with the same arithmetic in the same order (no fast-math), so the
two give identical doubles; the mapping of points to the page stays a call
back into Python between the loops, with the same batches of points as the
numpy twin. Used when numba is installed (``pip install skeletal[fast]``)
and ``SKELETAL_NO_JIT`` is unset.

Loops that take ``scratch`` (``None``, or the float and integer arenas and their
bump pointers of :func:`floats`) take their outputs from it: a caller running many
loops in one compiled call reuses the same memory from call to call instead of
paging in fresh arrays (which, for arrays of megabytes, costs more than the loops).

The loops index without bounds checks: their callers pass edge indices into
``a``/``b``/``e`` that the numpy twin would index too (built by
:func:`skeletal.deform.refine._edges` and the cut functions, never from input).
"""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np

_jit = numba.njit(cache=True, fastmath=False, nogil=True, error_model="numpy")
#: The type of a :data:`Scratch` (or ``None``): the arena helpers below are compiled for
#: these at import, so callers whose counters type inference first sees as
#: ``Literal[int](0)`` do not compile them again for each literal.
_SCRATCH = ("Tuple((float64[::1], int64[::1], int64[::1]))", "none")

#: Scratch space: float and integer arenas and their bump pointers (see :func:`floats`).
Scratch = tuple[np.ndarray, np.ndarray, np.ndarray]


@numba.njit([f"({s}, int64)" for s in _SCRATCH], cache=True, fastmath=False, nogil=True,
           error_model="numpy")
def floats(scratch: Scratch | None, n: int) -> np.ndarray:  # pragma: no cover
    """``n`` float64 from ``scratch`` (``(floats, ints, top)``: ``top`` holds the next free
    float and int, then the floats and ints needed so far), fresh where it has no room
    (or is ``None``). Valid until the caller's scratch is reset."""
    if scratch is None:
        return np.empty(n)
    arena, _, top = scratch
    p = top[0]
    top[0] = p + n
    top[2] = max(top[2], p + n)
    if p + n <= arena.shape[0]:
        return arena[p:p + n]
    return np.empty(n)


@numba.njit([f"({s}, int64)" for s in _SCRATCH], cache=True, fastmath=False, nogil=True,
           error_model="numpy")
def ints(scratch: Scratch | None, n: int) -> np.ndarray:  # pragma: no cover
    """``n`` int64 from ``scratch``, as :func:`floats`."""
    if scratch is None:
        return np.empty(n, np.int64)
    _, arena, top = scratch
    p = top[1]
    top[1] = p + n
    top[3] = max(top[3], p + n)
    if p + n <= arena.shape[0]:
        return arena[p:p + n]
    return np.empty(n, np.int64)


@numba.njit([f"({s}, int64, int64)" for s in _SCRATCH], cache=True, fastmath=False,
           nogil=True, error_model="numpy")
def floats2(scratch: Scratch | None, n: int, k: int) -> np.ndarray:  # pragma: no cover
    """An ``(n, k)`` float64 array from ``scratch``, as :func:`floats`."""
    return floats(scratch, n * k).reshape((n, k))


@_jit
def cut_pieces(edge_id: np.ndarray, tval: np.ndarray, e: np.ndarray, a: np.ndarray,
               b: np.ndarray, scratch: Any = None) -> tuple[np.ndarray, ...]:  # pragma: no cover
    """Pieces between consecutive sorted cuts of one edge (a repeated cut dropped, the
    first piece of an edge kept): ``(pe, t0, t1, inner, rows)``, ``inner`` the pieces
    starting inside their edge and ``rows`` the straight-frame rows of those starts."""
    n = edge_id.shape[0]
    pe = ints(scratch, max(n - 1, 0))
    t0 = floats(scratch, max(n - 1, 0))
    t1 = floats(scratch, max(n - 1, 0))
    m = 0
    for i in range(n - 1):
        if edge_id[i + 1] == edge_id[i]:
            first = m == 0 or pe[m - 1] != edge_id[i]
            if tval[i + 1] > tval[i] or first:
                pe[m] = edge_id[i]
                t0[m] = tval[i]
                t1[m] = tval[i + 1]
                m += 1
    inner = ints(scratch, m)
    k = 0
    for i in range(m):
        if t0[i] > 0.0:
            inner[k] = i
            k += 1
    rows = floats2(scratch, k, a.shape[1])
    for r in range(k):
        i = inner[r]
        _lerp(a, b, pe[i], t0[i], rows, r)
    return pe[:m], t0[:m], t1[:m], inner[:k], rows


@_jit
def piece_ends(pe: np.ndarray, t0: np.ndarray, inner: np.ndarray, q_inner: np.ndarray,
               e: np.ndarray, nxt: np.ndarray, mapped: np.ndarray,
               scratch: Any = None) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover
    """Mapped start ``q0`` and end ``q1`` of every piece: an edge's vertex where the
    piece starts (ends) at it, else ``q_inner`` (the mapped inner cuts)."""
    m = pe.shape[0]
    q0 = floats2(scratch, m, 2)
    for i in range(m):
        if t0[i] == 0.0:
            v = e[pe[i]]
            q0[i, 0] = mapped[v, 0]
            q0[i, 1] = mapped[v, 1]
        else:
            q0[i, 0] = 0.0
            q0[i, 1] = 0.0
    for r in range(inner.shape[0]):
        q0[inner[r], 0] = q_inner[r, 0]
        q0[inner[r], 1] = q_inner[r, 1]
    q1 = floats2(scratch, m, 2)
    for i in range(m):
        if i == m - 1 or pe[i + 1] != pe[i]:
            v = nxt[e[pe[i]]]
            q1[i, 0] = mapped[v, 0]
            q1[i, 1] = mapped[v, 1]
        else:
            q1[i, 0] = q0[i + 1, 0]
            q1[i, 1] = q0[i + 1, 1]
    return q0, q1


@_jit
def midpoints(ce: np.ndarray, c0: np.ndarray, c1: np.ndarray, a: np.ndarray, b: np.ndarray,
              scratch: Any = None) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover
    """The middle fraction ``tm`` of every piece and its straight-frame row."""
    n = ce.shape[0]
    tm = floats(scratch, n)
    rows = floats2(scratch, n, a.shape[1])
    for i in range(n):
        tm[i] = 0.5 * (c0[i] + c1[i])
        _lerp(a, b, ce[i], tm[i], rows, i)
    return tm, rows


@_jit
def halve(ce: np.ndarray, c0: np.ndarray, c1: np.ndarray, cq0: np.ndarray, cq1: np.ndarray,
          tm: np.ndarray, qm: np.ndarray,
          tolerance: float) -> tuple[np.ndarray, ...]:  # pragma: no cover
    """The pieces whose mapped midpoint ``qm`` is further than ``tolerance`` from their
    mapped chord, halved: ``(bad_e, bad_t, bad_q, ce, c0, c1, cq0, cq1)``, the edge,
    middle fraction and mapped middle of each, then the halves (all left halves,
    then all right halves, as the numpy twin concatenates them)."""
    bad = np.empty(ce.shape[0], np.int64)
    k = far_from_chord(qm, cq0, cq1, tolerance, bad)
    be, bt, bq = np.empty(k, np.int64), np.empty(k), np.empty((k, 2))
    ne, n0, n1 = np.empty(2 * k, np.int64), np.empty(2 * k), np.empty(2 * k)
    nq0, nq1 = np.empty((2 * k, 2)), np.empty((2 * k, 2))
    for r in range(k):
        i = bad[r]
        be[r], bt[r] = ce[i], tm[i]
        ne[r], ne[k + r] = ce[i], ce[i]
        n0[r], n0[k + r] = c0[i], tm[i]
        n1[r], n1[k + r] = tm[i], c1[i]
        for c in range(2):
            bq[r, c] = qm[i, c]
            nq0[r, c], nq0[k + r, c] = cq0[i, c], qm[i, c]
            nq1[r, c], nq1[k + r, c] = qm[i, c], cq1[i, c]
    return be, bt, bq, ne, n0, n1, nq0, nq1


@numba.njit(inline="always")
def far_from_chord(qm: np.ndarray, cq0: np.ndarray, cq1: np.ndarray, tolerance: float,
                   bad: np.ndarray) -> int:  # pragma: no cover
    """The pieces whose mapped midpoint ``qm`` is further than ``tolerance`` from the
    middle of their mapped chord ``cq0 → cq1``: their indices written to the front of
    ``bad`` (as long as ``qm``), in order; returns how many.

    The numpy twin's test is ``hypot(dx, dy) > tolerance``; the squared distance
    (within a few ulps of ``hypot``², a fifth of its cost) decides wherever it is
    further than a relative 1e-9 from ``tolerance``² and in the normal range, and
    ``hypot`` itself decides the rest: the same decisions."""
    k = 0
    t2 = tolerance * tolerance
    lo, hi = t2 * (1.0 - 1e-9), t2 * (1.0 + 1e-9)
    normal = t2 > 1e-290
    for i in range(qm.shape[0]):
        dx = qm[i, 0] - 0.5 * (cq0[i, 0] + cq1[i, 0])
        dy = qm[i, 1] - 0.5 * (cq0[i, 1] + cq1[i, 1])
        d2 = dx * dx + dy * dy
        if normal and d2 < lo:
            continue
        if (normal and hi < d2 < 1e300) or math.hypot(dx, dy) > tolerance:
            bad[k] = i
            k += 1
    return k


@numba.njit(inline="always")
def _lerp(a: np.ndarray, b: np.ndarray, edge: int, t: float, out: np.ndarray,
          row: int) -> None:  # pragma: no cover
    """``out[row] = a[edge] + t·(b[edge] − a[edge])``, as the numpy twin computes it."""
    for c in range(a.shape[1]):
        out[row, c] = a[edge, c] + t * (b[edge, c] - a[edge, c])


@_jit
def crossing_counts(xa: np.ndarray, xb: np.ndarray, partitions: np.ndarray,
                    scratch: Any = None) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover
    """First partition index strictly inside each piece ``xa[i] → xb[i]`` and how many
    lie strictly inside (finite inputs)."""
    n = xa.shape[0]
    k0 = ints(scratch, n)
    cnt = ints(scratch, n)
    guess = 0
    for i in range(n):
        lo, hi = min(xa[i], xb[i]), max(xa[i], xb[i])
        # neighbouring edges cross nearby partitions: search from the last answer
        guess = k0[i] = _searched(partitions, lo, True, guess)
        cnt[i] = max(_searched(partitions, hi, False, guess) - k0[i], 0)
    return k0, cnt


@numba.njit(inline="always")
def _before(p: float, x: float, right: bool) -> bool:  # pragma: no cover
    return p <= x if right else p < x


@numba.njit(cache=True, fastmath=False, nogil=True, error_model="numpy", inline="always")
def _searched(p: np.ndarray, x: float, right: bool, guess: int) -> int:  # pragma: no cover
    """``np.searchsorted(p, x, side="right" if right else "left")`` for sorted ``p`` and a
    finite ``x``: galloping from index ``guess``, then bisecting."""
    n = p.shape[0]
    g = min(max(guess, 0), n)
    if g < n and _before(p[g], x, right):
        lo, probe, step = g + 1, g + 1, 1
        while probe < n and _before(p[probe], x, right):
            lo = probe + 1
            probe = lo + step
            step *= 2
        hi = min(probe, n)
    else:
        hi, probe, step = g, g - 1, 1
        while probe >= 0 and not _before(p[probe], x, right):
            hi = probe
            probe = hi - step
            step *= 2
        lo = max(probe + 1, 0)
    while lo < hi:
        mid = (lo + hi) // 2
        if _before(p[mid], x, right):
            lo = mid + 1
        else:
            hi = mid
    return int(lo)


@_jit
def crossings(xa: np.ndarray, xb: np.ndarray, partitions: np.ndarray, k0: np.ndarray,
              cnt: np.ndarray, total: int,
              scratch: Any = None) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover
    """The piece index and fraction of every crossing counted by :func:`crossing_counts`
    (a NaN fraction is 0.5, fractions clipped to [0, 1], as the numpy twin does)."""
    rep = ints(scratch, total)
    t = floats(scratch, total)
    m = 0
    for i in range(xa.shape[0]):
        for c in range(cnt[i]):
            v = (partitions[k0[i] + c] - xa[i]) / (xb[i] - xa[i])
            if v != v:
                v = 0.5
            elif v < 0.0:
                v = 0.0
            elif v > 1.0:
                v = 1.0
            rep[m] = i
            t[m] = v
            m += 1
    return rep, t


@_jit
def ordered_cuts(n_edges: int, rep: np.ndarray, tcut: np.ndarray,
                 scratch: Any = None) -> tuple[np.ndarray, np.ndarray, bool]:  # pragma: no cover
    """Every edge's start (``t = 0``), its cuts and its end (``t = 1``) in the order of a
    stable sort by ``edge + t/2`` (:func:`skeletal.deform.refine._order`), without
    sorting: ``rep`` must list edges in order, and each edge's cut keys must run one way
    (partition crossings do: fractions are monotone in the partition). Equal keys keep
    their given order. ``ok`` is false (and the arrays unusable) if an edge's cut keys
    do not run one way."""
    m = rep.shape[0]
    edge_id = ints(scratch, 2 * n_edges + m)
    tval = floats(scratch, 2 * n_edges + m)
    key = floats(scratch, m)
    for i in range(m):
        key[i] = rep[i] + 0.5 * tcut[i]
    w = 0
    c = 0
    for e in range(n_edges):
        edge_id[w] = e
        tval[w] = 0.0
        w += 1
        start = c
        while c < m and rep[c] == e:
            c += 1
        up = True
        down = True
        for i in range(start + 1, c):
            if key[i] < key[i - 1]:
                up = False
            elif key[i] > key[i - 1]:
                down = False
        if up:
            for i in range(start, c):
                edge_id[w] = e
                tval[w] = tcut[i]
                w += 1
        elif down:
            # descending keys: runs of equal keys from the last, each in its given order
            hi = c
            while hi > start:
                lo = hi - 1
                while lo > start and key[lo - 1] == key[hi - 1]:
                    lo -= 1
                for i in range(lo, hi):
                    edge_id[w] = e
                    tval[w] = tcut[i]
                    w += 1
                hi = lo
        else:
            return edge_id, tval, False
        edge_id[w] = e
        tval[w] = 1.0
        w += 1
    return edge_id, tval, c == m
