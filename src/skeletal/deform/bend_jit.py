"""Optional compiled bend kernel (numba): the same mapping as :func:`bend.bend`, one
loop per point. Used for large point sets when numba is installed
(``pip install skeletal[fast]``); results agree with the numpy kernel to 1e-9.

The compiled loop indexes arrays without bounds checks, so :func:`bend_jit`
checks its preconditions before the call (finite inputs of equal length,
frame arrays of consistent shapes, bucket entries that are segment indices),
and the loop itself clamps the bucket index before converting it to an
integer; division follows IEEE rules (``error_model="numpy"``), never raising.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from skeletal.deform.bend import BEVEL, ROUND, BendPath
from skeletal.errors import GeometryError


@numba.njit(cache=True, fastmath=False, nogil=True, error_model="numpy")
def _kernel(X, Y, P, S, B, joint, T, Lseg, a0s, b0s, a1s, b1s, lpos, lneg, table,
            out):  # pragma: no cover
    M = Lseg.shape[0]
    nb = table.shape[0]
    scale = nb / S[M]
    for i in range(X.shape[0]):
        x = X[i]
        y = Y[i]
        # bucket lookup, then a short forward scan: S[j] <= x < S[j+1]
        f = x * scale
        if not f > 0.0:  # also NaN
            j = 0
        elif f >= nb:
            j = table[nb - 1]
            while j < M - 1 and S[j + 1] <= x:
                j += 1
        else:
            j = table[min(int(f), nb - 1)]
            while j < M - 1 and S[j + 1] <= x:
                j += 1
        L = Lseg[j]
        xi = (x - S[j]) / L
        xc = min(max(xi, 0.0), 1.0)
        a0, b0, a1, b1 = a0s[j], b0s[j], a1s[j], b1s[j]
        D = (1.0 - xc) * b0 + xc * b1
        A = (1.0 - xc) * a0 + xc * a1
        c = a1 * b0 - a0 * b1
        lim = math.inf
        if y * c < 0.0:
            lim = L * D * D / abs(c)
        if y >= 0.0:
            lim = min(lim, lpos[j] + xc * L, lpos[j + 1] + (1.0 - xc) * L)
        else:
            lim = min(lim, lneg[j] + xc * L, lneg[j + 1] + (1.0 - xc) * L)
        if abs(y) > lim:
            y = math.copysign(lim, y)
        tx, ty = T[j, 0], T[j, 1]
        ypx = (1.0 - xc) * B[j, 0] + xc * B[j + 1, 0]
        ypy = (1.0 - xc) * B[j, 1] + xc * B[j + 1, 1]
        bx = P[j, 0] + (x - S[j]) * tx
        by = P[j, 1] + (x - S[j]) * ty
        k = 0.0 if D <= 1e-12 else y / D
        qx = bx + k * ypx
        qy = by + k * ypy
        jf, jn = joint[j + 1], joint[j]
        v = -1
        if jf >= BEVEL and y * a1 > 0.0 and y * A > (1.0 - xi) * L * D:
            v, kind, bc = j + 1, jf, b1
        elif jn >= BEVEL and y * a0 < 0.0 and y * A < -xi * L * D:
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


def bend_jit(bp: BendPath, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """Compiled equivalent of :func:`skeletal.deform.bend.bend`; :class:`GeometryError`
    if the kernel's preconditions do not hold (see the module docstring)."""
    X = np.ascontiguousarray(X, dtype=np.float64).reshape(-1)
    Y = np.ascontiguousarray(Y, dtype=np.float64).reshape(-1)
    check_preconditions(bp, X, Y)
    out = np.empty((len(X), 2))
    _kernel(X, Y, bp.points, bp.S, bp.B, bp.joint, bp.T, bp.L, bp.a0, bp.b0, bp.a1, bp.b1,
            bp.limit_pos, bp.limit_neg, bp.buckets, out)
    return out


def check_preconditions(bp: BendPath, X: np.ndarray, Y: np.ndarray) -> None:
    """What the compiled loop assumes, checked (one pass over the inputs)."""
    M = len(bp.L)
    if len(X) != len(Y):
        raise GeometryError(f"expected as many X as Y values, got {len(X)} and {len(Y)}",
                            "bend")
    if not (np.isfinite(X).all() and np.isfinite(Y).all()):
        raise GeometryError("the straight-frame coordinates are not all finite", "bend")
    per_vertex = (bp.points, bp.S, bp.B, bp.joint, bp.limit_pos, bp.limit_neg)
    per_segment = (bp.T, bp.L, bp.a0, bp.b0, bp.a1, bp.b1)
    if (M < 1 or any(len(a) != M + 1 for a in per_vertex)
            or any(len(a) != M for a in per_segment) or len(bp.buckets) < 1
            or bp.points.shape[1:] != (2,) or bp.B.shape[1:] != (2,) or bp.T.shape[1:] != (2,)
            or int(bp.buckets.min()) < 0 or int(bp.buckets.max()) > M - 1
            or not bp.S[-1] > 0):
        raise GeometryError("inconsistent path frames for the bend kernel", "bend")
