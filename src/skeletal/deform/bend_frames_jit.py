"""Optional compiled framing (numba, ``pip install skeletal[fast]``): the arithmetic of
:func:`skeletal.deform.bend.prepare` after its input checks, one pass per quantity in
its order (the same doubles, bit for bit; ``tests/deform/test_bend_frames.py``), in
one call (:func:`frames`): a 1,000-vertex path is framed in ~0.1 ms against the numpy
passes' ~0.5 ms, most of which is per-call overhead on small arrays.

Joint codes come in as arguments (this module imports nothing of the project, so that
:mod:`skeletal.deform.bend` can call it without an import cycle).
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True, nogil=True, error_model="numpy")
def drop_short(p: np.ndarray, c: np.ndarray,
               zero: float) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover - compiled
    """Points without those closer than ``zero`` times their scale to the previous kept
    one (as measured from the previous input point), their corner flags or-ed on."""
    m = p.shape[0]
    scale = 1.0
    for i in range(m):
        scale = max(scale, abs(p[i, 0]), abs(p[i, 1]))
    q = np.empty((m, 2))
    f = np.empty(m, np.bool_)
    k = 0
    z = zero * scale
    for i in range(m):
        dx, dy = abs(p[i, 0] - p[i - 1, 0]), abs(p[i, 1] - p[i - 1, 1])
        # hypot ≥ max(|dx|, |dy|): past 2z the point is kept without computing it
        if i == 0 or max(dx, dy) > 2.0 * z or math.hypot(dx, dy) > z:
            q[k, 0], q[k, 1] = p[i, 0], p[i, 1]
            f[k] = c[i]
            k += 1
        else:
            f[k - 1] = f[k - 1] or c[i]
    return q[:k], f[:k]


@numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _positive(x: float) -> float:  # pragma: no cover - compiled
    """``np.maximum(x, 0.0)`` (``+0.0`` for ``-0.0``; inputs are finite)."""
    return x if x > 0.0 else 0.0


@numba.njit(cache=True, nogil=True, error_model="numpy")
def frames(p: np.ndarray, c: np.ndarray, ends: np.ndarray, kind: int, mitre: int, bevel: int,
           mitre_limit: float, zero: float, cusp: float, cos_end: float
           ) -> tuple[np.ndarray, ...]:  # pragma: no cover - compiled
    """``bend.prepare``'s arrays, in :class:`~skeletal.deform.bend.BendPath`'s order, of
    points ``p`` with corner flags ``c`` and end tangents ``ends`` (``(2, 2)``, NaN rows
    where none are given); a single point (``len(points) < 2``) if the path has zero
    length."""
    q, f = drop_short(p, c, zero)
    M = q.shape[0] - 1
    if M < 1:
        e, e2 = np.empty(0), np.empty((0, 2))
        return q, e, e2, np.empty(0, np.int8), f, e2, e2, e, e, e, e, e, e, e, e, e, \
            np.empty(0, np.int64)
    B = np.empty((M + 1, 2))
    B[0, 0], B[0, 1] = end_normal(q[1, 0] - q[0, 0], q[1, 1] - q[0, 1], ends[0], cos_end)
    B[M, 0], B[M, 1] = end_normal(q[M, 0] - q[M - 1, 0], q[M, 1] - q[M - 1, 1], ends[1],
                                  cos_end)
    S, T, N, L, a0, b0, a1, b1 = segment_frames(q, B, cusp)
    code = joint_codes(f, b1, kind, mitre, bevel, mitre_limit)
    spos = leg_slopes(a1, b1, code, 1.0)
    sneg = leg_slopes(a1, b1, code, -1.0)
    lpos = vertex_limits(L, a0, b0, a1, b1, code, bevel, 1.0, spos)
    lneg = vertex_limits(L, a0, b0, a1, b1, code, bevel, -1.0, sneg)
    return q, S, B, code, f, T, N, L, a0, b0, a1, b1, lpos, lneg, spos, sneg, buckets(S)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def end_normal(dx: float, dy: float, t: np.ndarray,
               cos_end: float) -> tuple[float, float]:  # pragma: no cover - compiled
    """The normal at an end whose segment is ``(dx, dy)``: the segment's own, or the unit
    tangent ``t``'s turned by +90° where it is within the end angle of the segment."""
    L = math.hypot(dx, dy)
    tx, ty = dx / L, dy / L
    if math.isfinite(t[0]) and math.isfinite(t[1]) and abs(math.hypot(t[0], t[1]) - 1.0) < 1e-6 \
            and t[0] * tx + t[1] * ty > cos_end:
        return -t[1], t[0]
    return -ty, tx


@numba.njit(cache=True, nogil=True, error_model="numpy")
def segment_frames(p: np.ndarray, B: np.ndarray, cusp: float
                   ) -> tuple[np.ndarray, ...]:  # pragma: no cover - compiled
    """``S``, ``T``, ``N``, ``L`` of the segments of ``p`` and the interior bisectors
    (into ``B``, whose end rows the caller sets), then ``a0, b0, a1, b1``."""
    M = p.shape[0] - 1
    L = np.empty(M)
    T = np.empty((M, 2))
    N = np.empty((M, 2))
    S = np.empty(M + 1)
    S[0] = 0.0
    for j in range(M):
        dx, dy = p[j + 1, 0] - p[j, 0], p[j + 1, 1] - p[j, 1]
        L[j] = math.hypot(dx, dy)
        T[j, 0], T[j, 1] = dx / L[j], dy / L[j]
        N[j, 0], N[j, 1] = -T[j, 1], T[j, 0]
        S[j + 1] = S[j] + L[j]
    for k in range(1, M):
        sx, sy = N[k - 1, 0] + N[k, 0], N[k - 1, 1] + N[k, 1]
        n = math.hypot(sx, sy)
        if n < cusp:
            B[k, 0], B[k, 1] = T[k - 1, 0], T[k - 1, 1]
        else:
            B[k, 0], B[k, 1] = sx / n, sy / n
    a0 = np.empty(M)
    b0 = np.empty(M)
    a1 = np.empty(M)
    b1 = np.empty(M)
    for j in range(M):
        a0[j] = B[j, 0] * T[j, 0] + B[j, 1] * T[j, 1]
        b0[j] = _positive(B[j, 0] * N[j, 0] + B[j, 1] * N[j, 1])
        a1[j] = B[j + 1, 0] * T[j, 0] + B[j + 1, 1] * T[j, 1]
        b1[j] = _positive(B[j + 1, 0] * N[j, 0] + B[j + 1, 1] * N[j, 1])
    return S, T, N, L, a0, b0, a1, b1


@numba.njit(cache=True, nogil=True, error_model="numpy")
def joint_codes(c: np.ndarray, b1: np.ndarray, kind: int, mitre: int, bevel: int,
                mitre_limit: float) -> np.ndarray:  # pragma: no cover - compiled
    """Per-vertex joint codes (0, smooth, at the ends and unflagged vertices); ``c``'s
    end flags are cleared."""
    M = b1.shape[0]
    code = np.zeros(M + 1, np.int8)
    c[0] = False
    c[M] = False
    for k in range(1, M):
        if c[k]:
            code[k] = bevel if kind == mitre and b1[k - 1] * mitre_limit < 1.0 - 1e-12 \
                else kind
    return code


@numba.njit(cache=True, nogil=True, error_model="numpy")
def leg_slopes(a1: np.ndarray, b1: np.ndarray, code: np.ndarray,
               sign: float) -> np.ndarray:  # pragma: no cover - compiled
    """One side's per-segment clamp slopes (``bend._leg_slopes``), ``sign`` +1 for
    ``Y > 0``: ``tan α`` of the nearest sharp corner behind or ahead where this side is
    its concave one, else 1."""
    M = a1.shape[0]
    own = np.ones(M + 1)
    sharp = np.zeros(M + 1, np.bool_)
    for k in range(1, M):
        a, b = a1[k - 1], b1[k - 1]
        if code[k] != 0 and b < abs(a):
            sharp[k] = True
            if a < 0.0 if sign > 0.0 else a > 0.0:
                own[k] = b / abs(a)
    out = np.empty(M)
    last = 1.0
    for j in range(M):  # the sharp corner at or before j
        if sharp[j]:
            last = own[j]
        out[j] = last
    last = 1.0
    for j in range(M - 1, -1, -1):  # the sharp corner after j
        if sharp[j + 1]:
            last = own[j + 1]
        out[j] = min(out[j], last)
    return out


@numba.njit(cache=True, nogil=True, error_model="numpy")
def vertex_limits(L: np.ndarray, a0: np.ndarray, b0: np.ndarray, a1: np.ndarray,
                  b1: np.ndarray, code: np.ndarray, bevel: int, sign: float,
                  slope: np.ndarray) -> np.ndarray:  # pragma: no cover - compiled
    """One side's per-vertex clamp (``bend._vertex_limits``), ``sign`` +1 for ``Y > 0``,
    Lipschitz at the side's ``slope`` per segment."""
    M = L.shape[0]
    m = np.full(M + 1, math.inf)
    for j in range(M):
        c = a1[j] * b0[j] - a0[j] * b1[j]
        concave = c < 0.0 if sign > 0.0 else c > 0.0
        same = a0[j] * a1[j] > 0.0
        if concave and c != 0.0:
            m[j] = min(m[j], L[j] * b0[j] * min(b0[j], b1[j]) / abs(c))
            m[j + 1] = min(m[j + 1], L[j] * b1[j] * min(b0[j], b1[j]) / abs(c))
        if same and code[j] >= bevel and sign * a0[j] < 0.0:
            m[j + 1] = min(m[j + 1], L[j] * b1[j] / abs(a1[j]))
        if same and code[j + 1] >= bevel and sign * a1[j] > 0.0:
            m[j] = min(m[j], L[j] * b0[j] / abs(a0[j]))
    W = np.empty(M + 1)
    W[0] = 0.0
    for j in range(M):
        W[j + 1] = W[j] + L[j] * slope[j]
    run = math.inf
    for k in range(M + 1):
        run = min(run, m[k] - W[k])
        m[k] = min(m[k], W[k] + run)
    run = math.inf
    for k in range(M, -1, -1):
        run = min(run, m[k] + W[k])
        m[k] = min(m[k], run - W[k])
    return m


@numba.njit(cache=True, nogil=True, error_model="numpy")
def buckets(S: np.ndarray) -> np.ndarray:  # pragma: no cover - compiled
    """The segment at the start of each of ``4·M`` equal arc-length buckets."""
    M = S.shape[0] - 1
    nb = 4 * M
    q = S[M] / nb
    out = np.empty(nb, np.int64)
    j = 0
    for k in range(nb):
        v = k * q
        while j < M and S[j + 1] <= v:
            j += 1
        out[k] = min(j, M - 1)
    return out
