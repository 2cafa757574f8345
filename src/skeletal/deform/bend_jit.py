"""Optional compiled bend kernel (numba): the same mapping as :func:`bend.bend`, one
loop per point, spread over the cores (``numba.prange``) for large inputs. Used
when numba is installed (``pip install skeletal[fast]``); it gives the numpy
kernel's doubles (the same arithmetic in the same order; serial
and parallel alike), so which kernel bends a batch never changes a drawing.

The loop reads a table built once per path (:func:`kernel_frames`): a 128-byte row
per segment with what every point needs, including an offset below which the
no-fold clamp cannot bind, so most points skip the clamp's arithmetic. It works in
blocks of points: their segments first (a bucket lookup), then the mitre mapping,
then the few points past an end normal, gathered so that the joint-zone branch does
not mispredict in the main pass.

The compiled loop indexes arrays without bounds checks: :func:`kernel_frames` checks
the path's arrays (consistent shapes, bucket entries that are segment indices), the
loop clamps the bucket index before converting it to an integer and stays in bounds
on non-finite input, which it counts (:func:`bend_jit` then refuses the call);
division follows IEEE rules (``error_model="numpy"``), never raising.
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


#: Points per block of the loop: each block finds its points' segments first, then maps
#: them, then revisits those past an end normal (the branches that mispredict, gathered).
BLOCK = 256
#: Columns of a segment's row in :func:`kernel_frames`' table (one 128-byte row).
_S, _L, _B0, _B1, _A0, _A1, _PX, _PY, _TX, _TY, _N0X, _N0Y, _N1X, _N1Y, _SAFE = range(15)
_ROW = 16


def _bend_points(X: np.ndarray, Y: np.ndarray, frames: tuple[np.ndarray, ...],
                 out: np.ndarray) -> int:  # pragma: no cover
    """Page positions of ``X``, ``Y`` into ``out``; returns how many inputs are not finite
    (their outputs are then meaningless, but every index stays in bounds)."""
    n = X.shape[0]
    bad = 0
    for blk in numba.prange((n + BLOCK - 1) // BLOCK):  # a plain range where not parallel
        i0 = blk * BLOCK
        m = min(BLOCK, n - i0)
        js = np.empty(BLOCK, np.intp)
        zone = np.empty(BLOCK, np.intp)
        bad += _segments(X, Y, i0, m, frames[1], frames[2], frames[3], js)
        nz = _mitre(X, Y, i0, m, frames[0], js, zone, out)
        _slow(X, Y, i0, nz, zone, js, frames, out)
    return bad


_jit = numba.njit(cache=True, fastmath=False, nogil=True, error_model="numpy")


@_jit
def _segments(X: np.ndarray, Y: np.ndarray, i0: int, m: int, S: np.ndarray,
              table: np.ndarray, snext: np.ndarray, js: np.ndarray) -> int:  # pragma: no cover
    """Segment ``js[q]`` of each point ``i0 + q`` (``q < m``): a bucket lookup (past the
    end: the last bucket; NaN: segment 0), its usual single step without a branch, then
    scans either way until ``S[j] <= x < S[j+1]``. Returns how many points are not
    finite."""
    M = S.shape[0] - 1
    nb = table.shape[0]
    scale = nb / S[M]
    nonfinite = 0
    for q in range(m):
        x = X[i0 + q]
        nonfinite += 0 if (abs(x) < math.inf) & (abs(Y[i0 + q]) < math.inf) else 1
        f = x * scale
        j = 0
        if f > 0.0:
            b = min(int(min(f, nb)), nb - 1)
            j = table[b] + (snext[b] <= x)
            while j < M - 1 and S[j + 1] <= x:
                j += 1
            while j > 0 and S[j] > x:
                j -= 1
        js[q] = j
    return nonfinite


@_jit
def _mitre(X: np.ndarray, Y: np.ndarray, i0: int, m: int, hot: np.ndarray, js: np.ndarray,
           zone: np.ndarray, out: np.ndarray) -> int:  # pragma: no cover
    """The mitre mapping of points ``i0 + q`` into ``out``, without a branch; the offsets
    ``q`` of those it does not finish (the clamp may bind, or past an end normal) into
    ``zone``, in order; returns their count."""
    flag = np.empty(m, np.bool_)
    for q in range(m):
        i, j, y = i0 + q, js[q], Y[i0 + q]
        xi, D, A, bx, by, ypx, ypy = _frame(
            X[i], hot[j, _S], hot[j, _L], hot[j, _B0], hot[j, _B1], hot[j, _A0],
            hot[j, _A1], hot[j, _PX], hot[j, _PY], hot[j, _TX], hot[j, _TY],
            hot[j, _N0X], hot[j, _N0Y], hot[j, _N1X], hot[j, _N1Y])
        k = 0.0 if D <= 1e-12 else y / D
        out[i, 0] = bx + k * ypx
        out[i, 1] = by + k * ypy
        L = hot[j, _L]
        flag[q] = ((not abs(y) <= hot[j, _SAFE + (y < 0.0)])
                   | (y * A > (1.0 - xi) * L * D) | (y * A < -xi * L * D))
    nz = 0
    for q in range(m):
        zone[nz] = q
        nz += flag[q]
    return nz


@_jit
def _slow(X: np.ndarray, Y: np.ndarray, i0: int, nz: int, zone: np.ndarray, js: np.ndarray,
          frames: tuple[np.ndarray, ...], out: np.ndarray) -> None:  # pragma: no cover
    """Points ``i0 + zone[:nz]`` again, with the clamp and the joint zones."""
    hot, P, joint = frames[0], frames[4], frames[5]
    for r in range(nz):
        i, j = i0 + zone[r], js[zone[r]]
        y = Y[i]
        xi, D, A, bx, by, ypx, ypy = _frame(
            X[i], hot[j, _S], hot[j, _L], hot[j, _B0], hot[j, _B1], hot[j, _A0],
            hot[j, _A1], hot[j, _PX], hot[j, _PY], hot[j, _TX], hot[j, _TY],
            hot[j, _N0X], hot[j, _N0Y], hot[j, _N1X], hot[j, _N1Y])
        L, a0, b0, a1, b1 = hot[j, _L], hot[j, _A0], hot[j, _B0], hot[j, _A1], hot[j, _B1]
        if not abs(y) <= hot[j, _SAFE + (y < 0.0)]:
            y = _clamped(y, j, xi, L, D, a0, b0, a1, b1, frames[6], frames[7], frames[8],
                         frames[9])
        k = 0.0 if D <= 1e-12 else y / D
        qx, qy = bx + k * ypx, by + k * ypy
        jf, jn = joint[j + 1], joint[j]
        if y * A > (1.0 - xi) * L * D and jf >= BEVEL and y * a1 > 0.0:
            qx, qy = _joint_point(bx, by, P[j + 1, 0], P[j + 1, 1], hot[j, _N1X],
                                  hot[j, _N1Y], ypx, ypy, y, b1, jf == ROUND)
        elif y * A < -xi * L * D and jn >= BEVEL and y * a0 < 0.0:
            qx, qy = _joint_point(bx, by, P[j, 0], P[j, 1], hot[j, _N0X], hot[j, _N0Y],
                                  ypx, ypy, y, b0, jn == ROUND)
        out[i, 0] = qx
        out[i, 1] = qy


@_jit
def _frame(x: float, s: float, L: float, b0: float, b1: float, a0: float,
           a1: float, px: float, py: float, tx: float, ty: float, n0x: float, n0y: float,
           n1x: float, n1y: float) -> tuple[float, ...]:  # pragma: no cover
    """Where ``x`` falls on its segment (start ``s``, length ``L``, end projections ``a``,
    ``b``, start point ``p``, tangent ``t``, end bisectors ``n0``, ``n1``): ``y``, the
    fraction ``xi``, the normal scales ``D`` and ``A``, the point on the path and the
    interpolated offset direction (:func:`bend.bend`'s arithmetic)."""
    dx = x - s
    xi = dx / L
    xc = min(max(xi, 0.0), 1.0)
    D = (1.0 - xc) * b0 + xc * b1
    A = (1.0 - xc) * a0 + xc * a1
    ypx = (1.0 - xc) * n0x + xc * n1x
    ypy = (1.0 - xc) * n0y + xc * n1y
    return xi, D, A, px + dx * tx, py + dx * ty, ypx, ypy


@_jit
def _clamped(y: float, j: int, xi: float, L: float, D: float, a0: float, b0: float,
             a1: float, b1: float, lpos: np.ndarray, lneg: np.ndarray, spos: np.ndarray,
             sneg: np.ndarray) -> float:  # pragma: no cover
    """``y`` within the no-fold limits (:func:`bend.clamp_terms`): the vertex limits plus
    slope × distance, and ``L·D·min(b0, b1)/|c|`` where ``y·c < 0``, divided only where it
    may bind (``|y|·|c|`` within 1e-6 of ``L·D·min(b0, b1)``, or tiny): the same doubles
    as always dividing."""
    xc = min(max(xi, 0.0), 1.0)
    c = a1 * b0 - a0 * b1
    pos = y >= 0.0
    slope = spos[j] if pos else sneg[j]
    lim = min((lpos[j] if pos else lneg[j]) + xc * L * slope,
              (lpos[j + 1] if pos else lneg[j + 1]) + (1.0 - xc) * L * slope)
    LDB = L * D * min(b0, b1)
    if (y * c < 0.0) & ((abs(y) * abs(c) > LDB * 0.999999) | (LDB < 1e-280)):
        lim = min(LDB / abs(c), lim)
    if abs(y) > lim:
        y = math.copysign(lim, y)
    return y


@_jit
def _joint_point(bx: float, by: float, cx: float, cy: float, nx: float, ny: float,
                 ypx: float, ypy: float, y: float, bc: float,
                 rnd: bool) -> tuple[float, float]:  # pragma: no cover
    """A point in a joint zone (:func:`bend.joint_zone_points`): from ``(bx, by)`` on the
    path along ``yp`` to the arc of radius ``|y|`` about the corner ``c`` (round) or to
    the bevel line ``(Q − C)·n = y·bc`` (``n`` the corner's bisector)."""
    dx, dy = bx - cx, by - cy
    if rnd:
        alpha = ypx * ypx + ypy * ypy
        beta = ypx * dx + ypy * dy
        gamma = dx * dx + dy * dy - y * y
        disc = math.sqrt(max(beta * beta - alpha * gamma, 0.0))
        lam = (-beta + math.copysign(disc, y)) / alpha if y != 0.0 else -beta / alpha
    else:
        den = ypx * nx + ypy * ny
        if abs(den) < 1e-12:
            den = 1e-12
        lam = (y * bc - (dx * nx + dy * ny)) / den
    qx = bx + lam * ypx
    qy = by + lam * ypy
    ox, oy = qx - cx, qy - cy
    dist = math.sqrt(ox * ox + oy * oy)
    if dist > abs(y):
        qx = cx + ox * abs(y) / dist
        qy = cy + oy * abs(y) / dist
    return qx, qy


def _named(fn: Callable[..., Any], name: str) -> Callable[..., Any]:
    """A copy of ``fn`` under another name (numba's cache files are named after it)."""
    copy = types.FunctionType(fn.__code__, fn.__globals__, name, fn.__defaults__, fn.__closure__)
    copy.__qualname__ = name
    return copy


_serial = _jit(_bend_points)
_parallel = numba.njit(cache=True, fastmath=False, nogil=True, parallel=True,
                       error_model="numpy")(_named(_bend_points, "_bend_points_parallel"))


def bend_jit(bp: BendPath, X: np.ndarray, Y: np.ndarray, *,
             parallel: bool | None = None) -> np.ndarray:
    """Compiled equivalent of :func:`skeletal.deform.bend.bend`; :class:`GeometryError`
    where ``X`` and ``Y`` differ in length or are not all finite.

    ``parallel`` spreads the points over numba's threads (``numba.prange``);
    by default it does so from ``PARALLEL_MIN_POINTS`` points on, and only on
    the main thread (numba's default thread pool must not be entered from
    several threads at once).
    """
    out = bend_finite(bp, X, Y, parallel=parallel)
    if out is None:
        raise GeometryError("the straight-frame coordinates are not all finite", "bend")
    return out


def bend_finite(bp: BendPath, X: np.ndarray, Y: np.ndarray, *,
                parallel: bool | None = None) -> np.ndarray | None:
    """:func:`bend_jit`, or ``None`` where ``X`` or ``Y`` is not all finite (found by the
    loop itself, which stays in bounds on any input: no separate pass over the points)."""
    X = np.ascontiguousarray(X, dtype=np.float64).reshape(-1)
    Y = np.ascontiguousarray(Y, dtype=np.float64).reshape(-1)
    if len(X) != len(Y):
        raise GeometryError(f"expected as many X as Y values, got {len(X)} and {len(Y)}",
                            "bend")
    frames = kernel_frames(bp)
    out = np.empty((len(X), 2))
    if parallel is None:
        parallel = (len(X) >= PARALLEL_MIN_POINTS
                    and threading.current_thread() is threading.main_thread())
    kernel = _parallel if parallel else _serial
    if kernel(X, Y, frames, out):
        return None
    return out


def kernel_frames(bp: BendPath) -> tuple[np.ndarray, ...]:
    """``bp``'s arrays as the compiled loop reads them (:func:`_bend_points`' ``frames``):
    a row per segment of what every point needs, contiguous, then the bucket table and
    what the rarer branches read. Checked (:class:`GeometryError` if inconsistent) and
    built once per :class:`BendPath` (its arrays are read-only)."""
    frames = _FRAMES.get(bp)
    if frames is None:
        _check_frames(bp)
        M = len(bp.L)
        buf = np.empty(M * _ROW + 8)  # rows aligned on 64 bytes: two cache lines each
        start = (-buf.ctypes.data % 64) // 8
        hot = buf[start:start + M * _ROW].reshape(M, _ROW)
        snext = np.empty(len(bp.buckets))
        _hot_rows(bp.points, bp.S, bp.B, bp.T, bp.L, bp.a0, bp.b0, bp.a1, bp.b1,
                  bp.limit_pos, bp.limit_neg, bp.slope_pos, bp.slope_neg, bp.buckets, hot,
                  snext)
        hot.flags.writeable = False
        snext.flags.writeable = False
        frames = (hot, bp.S, bp.buckets, snext, bp.points, bp.joint, bp.limit_pos,
                  bp.limit_neg, bp.slope_pos, bp.slope_neg)
        _FRAMES[bp] = frames
    return frames


@_jit
def _hot_rows(P: np.ndarray, S: np.ndarray, B: np.ndarray, T: np.ndarray, Lseg: np.ndarray,
              a0: np.ndarray, b0: np.ndarray, a1: np.ndarray, b1: np.ndarray,
              lpos: np.ndarray, lneg: np.ndarray, spos: np.ndarray, sneg: np.ndarray,
              table: np.ndarray, hot: np.ndarray, snext: np.ndarray) -> None:  # pragma: no cover
    """Fill ``hot`` (a row per segment: the ``_S`` … ``_N1Y`` columns, then for each side
    an offset below which the clamp cannot bind) and ``snext`` (the end of each bucket's
    first segment, ``inf`` for the last segment)."""
    M = Lseg.shape[0]
    for j in range(M):
        row = (S[j], Lseg[j], b0[j], b1[j], a0[j], a1[j], P[j, 0], P[j, 1], T[j, 0],
               T[j, 1], B[j, 0], B[j, 1], B[j + 1, 0], B[j + 1, 1])
        for k in range(_SAFE):
            hot[j, k] = row[k]
        c = a1[j] * b0[j] - a0[j] * b1[j]
        hot[j, _SAFE] = _safe(lpos[j], lpos[j + 1], spos[j], c < 0.0, Lseg[j], b0[j], b1[j], c)
        hot[j, _SAFE + 1] = _safe(lneg[j], lneg[j + 1], sneg[j], c > 0.0, Lseg[j], b0[j],
                                  b1[j], c)
    for b in range(table.shape[0]):
        snext[b] = S[table[b] + 1] if table[b] < M - 1 else math.inf


@_jit
def _safe(l0: float, l1: float, slope: float, folds: bool, L: float, b0: float, b1: float,
          c: float) -> float:  # pragma: no cover
    """An offset ``s`` with ``|y| ≤ s`` ⇒ :func:`_clamped` leaves ``y`` as it is, anywhere
    on the segment (−1 where no such bound is sure): the vertex limits only grow along it
    (``slope ≥ 0``), and where the side folds (``folds``: ``y·c < 0``),
    ``L·D·min(b0, b1)/|c| ≥ L·min(b0, b1)²/|c|`` within a few rounding errors
    (``D ≥ min(b0, b1)``), taken 1e-9 lower and only far from under- and overflow."""
    if math.isnan(l0) or math.isnan(l1) or not slope >= 0.0:
        return -1.0
    s = l0 if l0 < l1 else l1
    if folds:
        m = min(b0, b1)
        t = L * m * m
        bound = t / abs(c) * (1.0 - 1e-9)
        if not (t > 1e-250 and 1e-250 < bound < 1e250):
            bound = 0.0
        s = s if s < bound else bound
    return s


#: Frames of the bend paths seen by :func:`kernel_frames`, built once per path.
_FRAMES: weakref.WeakKeyDictionary[BendPath, tuple[np.ndarray, ...]] = \
    weakref.WeakKeyDictionary()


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
