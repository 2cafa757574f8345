"""Optional compiled bend kernel (numba): the same mapping as :func:`bend.bend`, one
loop per point, spread over the cores (``numba.prange``) for large inputs. Used
when numba is installed (``pip install skeletal[fast]``); it gives the numpy
kernel's doubles (the same arithmetic in the same order; serial
and parallel alike), so which kernel bends a batch never changes a drawing.

The compiled loop indexes arrays without bounds checks, so :func:`bend_jit`
checks its preconditions before the call (finite inputs of equal length,
frame arrays of consistent shapes, bucket entries that are segment indices),
and the loop itself clamps the bucket index before converting it to an
integer; division follows IEEE rules (``error_model="numpy"``), never raising.
"""

from __future__ import annotations

import math
import threading
import types
import weakref
from collections.abc import Callable
from typing import Any

import numba
import numpy as np

from skeletal.deform.bend import BEVEL, ROUND, BendPath
from skeletal.errors import GeometryError

#: Point count from which the points are bent on all of numba's threads.
PARALLEL_MIN_POINTS = 100_000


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


def _named(fn: Callable[..., Any], name: str) -> Callable[..., Any]:
    """A copy of ``fn`` under another name (numba's cache files are named after it)."""
    copy = types.FunctionType(fn.__code__, fn.__globals__, name, fn.__defaults__, fn.__closure__)
    copy.__qualname__ = name
    return copy


_serial = numba.njit(cache=True, fastmath=False, nogil=True, error_model="numpy")(_bend_points)
_parallel = numba.njit(cache=True, fastmath=False, nogil=True, parallel=True,
                       error_model="numpy")(
    _named(_bend_points, "_bend_points_parallel"))


def bend_jit(bp: BendPath, X: np.ndarray, Y: np.ndarray, *,
             parallel: bool | None = None) -> np.ndarray:
    """Compiled equivalent of :func:`skeletal.deform.bend.bend`.

    ``parallel`` spreads the points over numba's threads (``numba.prange``);
    by default it does so from ``PARALLEL_MIN_POINTS`` points on, and only on
    the main thread (numba's default thread pool must not be entered from
    several threads at once).
    """
    X = np.ascontiguousarray(X, dtype=np.float64).reshape(-1)
    Y = np.ascontiguousarray(Y, dtype=np.float64).reshape(-1)
    check_preconditions(bp, X, Y)
    out = np.empty((len(X), 2))
    if parallel is None:
        parallel = (len(X) >= PARALLEL_MIN_POINTS
                    and threading.current_thread() is threading.main_thread())
    kernel = _parallel if parallel else _serial
    kernel(X, Y, bp.points, bp.S, bp.B, bp.joint, bp.T, bp.L, bp.a0, bp.b0, bp.a1, bp.b1,
            bp.limit_pos, bp.limit_neg, bp.slope_pos, bp.slope_neg, bp.buckets, out)
    return out


def check_preconditions(bp: BendPath, X: np.ndarray, Y: np.ndarray) -> None:
    """What the compiled loop assumes (it indexes without bounds checks), checked in one
    pass over the inputs (the path's frames once per :class:`BendPath`: its arrays are
    read-only); :class:`GeometryError` if it does not hold."""
    if len(X) != len(Y):
        raise GeometryError(f"expected as many X as Y values, got {len(X)} and {len(Y)}",
                            "bend")
    if not (np.isfinite(X).all() and np.isfinite(Y).all()):
        raise GeometryError("the straight-frame coordinates are not all finite", "bend")
    if bp not in _CHECKED:
        _check_frames(bp)
        _CHECKED[bp] = True


#: Bend paths whose frames passed :func:`_check_frames`.
_CHECKED: weakref.WeakKeyDictionary[BendPath, bool] = weakref.WeakKeyDictionary()


def _check_frames(bp: BendPath) -> None:
    M = len(bp.L)
    per_vertex = (bp.points, bp.S, bp.B, bp.joint, bp.limit_pos, bp.limit_neg)
    per_segment = (bp.T, bp.L, bp.a0, bp.b0, bp.a1, bp.b1, bp.slope_pos, bp.slope_neg)
    if (M < 1 or any(len(a) != M + 1 for a in per_vertex)
            or any(len(a) != M for a in per_segment) or len(bp.buckets) < 1
            or bp.points.shape[1:] != (2,) or bp.B.shape[1:] != (2,) or bp.T.shape[1:] != (2,)
            or int(bp.buckets.min()) < 0 or int(bp.buckets.max()) > M - 1
            or not bp.S[-1] > 0):
        raise GeometryError("inconsistent path frames for the bend kernel", "bend")
