"""The bend kernel's loop as it was before its per-segment table (one point at a time,
its frames read from the separate :class:`~skeletal.deform.bend.BendPath` arrays), kept
for ``bench_bend.py`` to time beside the current one in the same run."""

from __future__ import annotations

import math

import numba
import numpy as np

from skeletal.deform.bend import BEVEL, ROUND, BendPath


def _bend_points(X: np.ndarray, Y: np.ndarray, P: np.ndarray, S: np.ndarray, B: np.ndarray,
                 joint: np.ndarray, T: np.ndarray, Lseg: np.ndarray, a0s: np.ndarray,
                 b0s: np.ndarray, a1s: np.ndarray, b1s: np.ndarray, lpos: np.ndarray,
                 lneg: np.ndarray, spos: np.ndarray, sneg: np.ndarray, table: np.ndarray,
                 out: np.ndarray) -> None:  # pragma: no cover
    M = Lseg.shape[0]
    nb = table.shape[0]
    scale = nb / S[M]
    for i in numba.prange(X.shape[0]):  # a plain range where not compiled in parallel
        x = X[i]
        y = Y[i]
        # bucket lookup (past the end: the last bucket; NaN: j = 0), then a short forward
        # scan, its usual single step without a branch: S[j] <= x < S[j+1]
        f = x * scale
        j = 0
        if f > 0.0:
            j = table[min(int(min(f, nb)), nb - 1)]
            j += (j < M - 1) & (S[j + 1] <= x)
            while j < M - 1 and S[j + 1] <= x:
                j += 1
        L = Lseg[j]
        xi = (x - S[j]) / L
        xc = min(max(xi, 0.0), 1.0)
        a0, b0, a1, b1 = a0s[j], b0s[j], a1s[j], b1s[j]
        D = (1.0 - xc) * b0 + xc * b1
        A = (1.0 - xc) * a0 + xc * a1
        c = a1 * b0 - a0 * b1
        # clamp: vertex limits plus slope × distance, and L·D·min(b0, b1)/|c| where y·c < 0,
        # divided only where it may bind (|y|·|c| within 1e-6 of L·D·min(b0, b1), or tiny):
        # the same doubles as always dividing, without unpredictable branches
        pos = y >= 0.0
        slope = spos[j] if pos else sneg[j]
        lim = min((lpos[j] if pos else lneg[j]) + xc * L * slope,
                  (lpos[j + 1] if pos else lneg[j + 1]) + (1.0 - xc) * L * slope)
        LDB = L * D * min(b0, b1)
        if (y * c < 0.0) & ((abs(y) * abs(c) > LDB * 0.999999) | (LDB < 1e-280)):
            lim = min(LDB / abs(c), lim)
        if abs(y) > lim:
            y = math.copysign(lim, y)
        tx, ty = T[j, 0], T[j, 1]
        ypx = (1.0 - xc) * B[j, 0] + xc * B[j + 1, 0]
        ypy = (1.0 - xc) * B[j, 1] + xc * B[j + 1, 1]
        bx = P[j, 0] + (x - S[j]) * tx
        by = P[j, 1] + (x - S[j]) * ty
        k = y / D
        k = 0.0 if D <= 1e-12 else k
        qx = bx + k * ypx
        qy = by + k * ypy
        jf, jn = joint[j + 1], joint[j]
        v = -1
        # past an end normal (a few per cent of points: a predictable branch), which zone
        past_far = y * A > (1.0 - xi) * L * D
        past_near = y * A < -xi * L * D
        if past_far or past_near:
            if past_far and jf >= BEVEL and y * a1 > 0.0:
                v, kind, bc = j + 1, jf, b1
            elif past_near and jn >= BEVEL and y * a0 < 0.0:
                v, kind, bc = j, jn, b0
        if v >= 0:
            dx, dy = bx - P[v, 0], by - P[v, 1]
            if kind == ROUND:
                alpha = ypx * ypx + ypy * ypy
                beta = ypx * dx + ypy * dy
                gamma = dx * dx + dy * dy - y * y
                disc = math.sqrt(max(beta * beta - alpha * gamma, 0.0))
                lam = (-beta + math.copysign(disc, y)) / alpha if y != 0.0 else -beta / alpha
            else:
                den = ypx * B[v, 0] + ypy * B[v, 1]
                if abs(den) < 1e-12:
                    den = 1e-12
                lam = (y * bc - (dx * B[v, 0] + dy * B[v, 1])) / den
            qx = bx + lam * ypx
            qy = by + lam * ypy
            ox, oy = qx - P[v, 0], qy - P[v, 1]
            dist = math.sqrt(ox * ox + oy * oy)
            if dist > abs(y):
                qx = P[v, 0] + ox * abs(y) / dist
                qy = P[v, 1] + oy * abs(y) / dist
        out[i, 0] = qx
        out[i, 1] = qy


_serial = numba.njit(fastmath=False, nogil=True, error_model="numpy")(_bend_points)
_parallel = numba.njit(fastmath=False, nogil=True, parallel=True, error_model="numpy")(
    _bend_points)


def bend_before(bp: BendPath, X: np.ndarray, Y: np.ndarray, parallel: bool) -> np.ndarray:
    """The former ``bend_jit``: its finiteness pass over the inputs, then the loop."""
    X = np.ascontiguousarray(X, dtype=np.float64).reshape(-1)
    Y = np.ascontiguousarray(Y, dtype=np.float64).reshape(-1)
    if not (np.isfinite(X).all() and np.isfinite(Y).all()):
        raise ValueError("not finite")
    out = np.empty((len(X), 2))
    (_parallel if parallel else _serial)(
        X, Y, bp.points, bp.S, bp.B, bp.joint, bp.T, bp.L, bp.a0, bp.b0, bp.a1, bp.b1,
        bp.limit_pos, bp.limit_neg, bp.slope_pos, bp.slope_neg, bp.buckets, out)
    return out
