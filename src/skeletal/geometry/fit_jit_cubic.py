"""Compiled twin (numba) of :mod:`skeletal.geometry.fit_cubic` and
:mod:`skeletal.geometry.fit_check`: one checked cubic for one point run, in loops.

Every value is computed with the numpy path's operations in the numpy path's
order, and every sum in numpy's pairwise order (``np.add.reduceat`` adds a
segment's first value to the pairwise sum of the others, in blocks of eight
up to 128 values, halving above), so the cubics, errors and split points are
bit-identical (``tests/geometry/test_fit.py`` runs every fitter test through
both). Used by :mod:`skeletal.geometry.fit_jit`.

A workspace ``ws`` ``(WORK_ROWS, n)`` holds the per-point values of the run
being fitted, so no array is allocated per fit except the sampled chords of
the check. Units are those of the points; ``tol`` is a distance in the same
units.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, TypeVar, cast

import numba
import numpy as np

from skeletal.geometry.fit_cubic import CUT, NEWTON, ROUNDS, SAMPLES, STALL

_F = TypeVar("_F", bound=Callable[..., Any])
_JIT = numba.njit(cache=True, nogil=True, error_model="numpy")
_INLINE = numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")


def _typed(signature: str) -> Callable[[_F], _F]:
    """``_JIT`` compiled for ``signature`` only, at import: a helper a compiled caller calls
    with a counter still typed ``Literal[int](0)`` (type inference's first pass over a loop)
    is then not compiled a second time for that literal."""
    return cast(Callable[[_F], _F],
                numba.njit(signature, cache=True, nogil=True, error_model="numpy"))


#: Rows of the workspace (at least 256 wide): local x, y, parameters, best parameters,
#: the curve's derivative x, y (the normals come from it), squared errors, the points'
#: offsets from the curve x, y, five products to sum, the stack of the pairwise sums,
#: the sampled points x, y and their arc lengths.
WORK_ROWS = 18
_QX, _QY, _U, _BEST, _NX, _NY, _ERR2, _RX, _RY, _P0 = range(10)
_STACK, _SX, _SY, _SARC = 14, 15, 16, 17

#: Chord bounds are taken over this many segments either side of the chord's own.
_WINDOW = 2


@_typed("(float64[::1], int64, int64)")
def _block(v: np.ndarray, lo: int, n: int) -> float:  # pragma: no cover - compiled
    """numpy's pairwise sum of at most 128 values: plain below 8, else eight lanes."""
    if n < 8:
        res = 0.0
        for i in range(n):
            res += v[lo + i]
        return res
    r0, r1, r2, r3 = float(v[lo]), float(v[lo + 1]), float(v[lo + 2]), float(v[lo + 3])
    r4, r5, r6, r7 = float(v[lo + 4]), float(v[lo + 5]), float(v[lo + 6]), float(v[lo + 7])
    i = 8
    top = n - n % 8
    while i < top:
        r0 += v[lo + i]
        r1 += v[lo + i + 1]
        r2 += v[lo + i + 2]
        r3 += v[lo + i + 3]
        r4 += v[lo + i + 4]
        r5 += v[lo + i + 5]
        r6 += v[lo + i + 6]
        r7 += v[lo + i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += v[lo + i]
        i += 1
    return res


@_JIT
def pairwise(v: np.ndarray, lo: int, n: int,
             stack: np.ndarray) -> float:  # pragma: no cover - compiled
    """numpy's pairwise sum of ``v[lo:lo + n]`` (same blocks, same order): above 128
    values the halves (the first a multiple of 8) are summed apart and added. An
    explicit stack (``stack``, 256 values) instead of recursion: a cached recursive
    function does not load."""
    if n <= 128:
        return _block(v, lo, n)
    depth = 0
    stack[0], stack[64], stack[128] = lo, n, 0.0
    ret = 0.0
    while depth >= 0:
        start, m = int(stack[depth]), int(stack[64 + depth])
        if m <= 128:
            ret = _block(v, start, m)
            depth -= 1
            continue
        half = m // 2
        half -= half % 8
        stage = stack[128 + depth]
        if stage == 0.0:
            stack[128 + depth] = 1.0
            stack[depth + 1], stack[65 + depth], stack[129 + depth] = start, half, 0.0
            depth += 1
        elif stage == 1.0:
            stack[192 + depth] = ret
            stack[128 + depth] = 2.0
            stack[depth + 1], stack[65 + depth], stack[129 + depth] = start + half, m - half, 0.0
            depth += 1
        else:
            ret = stack[192 + depth] + ret
            depth -= 1
    return ret


@_JIT
def total(v: np.ndarray, n: int, stack: np.ndarray) -> float:  # pragma: no cover - compiled
    """``np.add.reduceat`` of the segment ``v[:n]`` (``n ≥ 1``)."""
    return float(v[0]) + pairwise(v, 1, n - 1, stack)


@_JIT
def maximum(a: float, b: float) -> float:  # pragma: no cover - compiled
    """``np.maximum``: NaN if either is NaN."""
    if a != a or b != b:
        return math.nan
    return a if a >= b else b


@_JIT
def fmax(a: float, b: float) -> float:  # pragma: no cover - compiled
    """``np.fmax``: the other value where one is NaN."""
    if a != a:
        return b
    if b != b:
        return a
    return a if a >= b else b


@_JIT
def fmin(a: float, b: float) -> float:  # pragma: no cover - compiled
    """``np.fmin``: the other value where one is NaN."""
    if a != a:
        return b
    if b != b:
        return a
    return a if a <= b else b


@_INLINE
def first_max(v: np.ndarray, n: int) -> int:  # pragma: no cover - compiled
    """Position of the first largest of ``v[:n]`` (0 if one is NaN), as ``argmax_by``."""
    top = v[0]
    for i in range(1, n):
        top = maximum(top, v[i])
    if top != top:
        return 0
    for i in range(n):
        if v[i] >= top:
            return i
    return 0


@_JIT
def chord_deviation(x: np.ndarray, y: np.ndarray, a: int,
                    b: int) -> float:  # pragma: no cover - compiled
    """Largest distance of the points ``a..b`` to the segment from ``a`` to ``b``."""
    ax, ay = x[a], y[a]
    dx, dy = x[b] - ax, y[b] - ay
    den = dx * dx + dy * dy
    inv = 1.0 / den if den > 0 else 0.0
    worst = 0.0
    for i in range(a, b + 1):
        px, py = x[i] - ax, y[i] - ay
        t = fmin(fmax((px * dx + py * dy) * inv, 0.0), 1.0)
        ex, ey = px - t * dx, py - t * dy
        e = ex * ex + ey * ey
        worst = e if i == a else maximum(worst, e)
    return math.sqrt(worst)


@_JIT
def chord_within(x: np.ndarray, y: np.ndarray, a: int, b: int,
                 tol: float) -> bool:  # pragma: no cover - compiled
    """``chord_deviation(x, y, a, b) <= tol``, stopping at the first point farther (the
    middle point first: on a curved run the farthest are there)."""
    ax, ay = x[a], y[a]
    dx, dy = x[b] - ax, y[b] - ay
    den = dx * dx + dy * dy
    inv = 1.0 / den if den > 0 else 0.0
    mid = (a + b) // 2
    for k in range(a - 1, b + 1):
        i = mid if k < a else k
        px, py = x[i] - ax, y[i] - ay
        t = fmin(fmax((px * dx + py * dy) * inv, 0.0), 1.0)
        ex, ey = px - t * dx, py - t * dy
        if not math.sqrt(ex * ex + ey * ey) <= tol:
            return False
    return True


@_JIT
def _least_squares(ws: np.ndarray, n: int, t0x: float, t0y: float, t1x: float, t1y: float,
                   ex: float, ey: float, t01: float, chord: float, span: float,
                   normal: bool) -> tuple[float, float]:  # pragma: no cover - compiled
    """``(α1, α2)`` of ``fit_cubic._least_squares`` for the run in ``ws``."""
    qx, qy, u, nx, ny = ws[_QX], ws[_QY], ws[_U], ws[_NX], ws[_NY]
    s0, s1, s2, s3, s4 = ws[_P0], ws[_P0 + 1], ws[_P0 + 2], ws[_P0 + 3], ws[_P0 + 4]
    for i in range(n):
        ui = u[i]
        s = 1.0 - ui
        su = s * ui
        b1 = 3.0 * s * su
        b2 = 3.0 * su * ui
        w3 = ui * ui * (3.0 - 2.0 * ui)
        cx, cy = w3 * ex - qx[i], w3 * ey - qy[i]
        if normal:  # the unit normal from the derivative the last Newton step left
            dx, dy = nx[i], ny[i]
            inv = 1.0 / math.sqrt(dx * dx + dy * dy)
            if not math.isfinite(inv):
                inv = 0.0
            nxi, nyi = -dy * inv, dx * inv
            na = b1 * (nxi * t0x + nyi * t0y)
            nb = b2 * (nxi * t1x + nyi * t1y)
            nc = nxi * cx + nyi * cy
            s0[i], s1[i], s2[i], s3[i], s4[i] = na * na, na * nb, nb * nb, na * nc, nb * nc
        else:
            s0[i], s1[i], s2[i] = b1 * b1, b1 * b2, b2 * b2
            s3[i] = b1 * (t0x * cx + t0y * cy)
            s4[i] = b2 * (t1x * cx + t1y * cy)
    stack = ws[_STACK]
    c11, c22 = total(s0, n, stack), total(s2, n, stack)
    r1, r2 = total(s3, n, stack), -total(s4, n, stack)
    c12 = -total(s1, n, stack) if normal else -t01 * total(s1, n, stack)
    det = c11 * c22 - c12 * c12
    alpha1 = (c12 * r2 - c22 * r1) / det
    alpha2 = (c12 * r1 - c11 * r2) / det
    eps = 1e-6 * span
    fine = (abs(det) > 1e-12 * c11 * c22 and math.isfinite(alpha1) and math.isfinite(alpha2)
            and alpha1 > eps and alpha2 > eps)
    if fine:
        return alpha1, alpha2
    guess = (chord if chord > 0.1 * span else 0.25 * span) / 3.0
    return guess, guess


@_JIT
def local_power(a1: float, a2: float, ex: float, ey: float, t0x: float, t0y: float, t1x: float,
                t1y: float) -> tuple[float, float, float, float, float, float]:  # pragma: no cover
    """Power-basis coefficients of the cubic ``0, α1·t0, e − α2·t1, e`` (``_local_power``)."""
    c1x, c1y = a1 * t0x, a1 * t0y
    c2x, c2y = ex - a2 * t1x, ey - a2 * t1y
    return (3.0 * c1x, 3.0 * c1y, 3.0 * (c2x - 2.0 * c1x), 3.0 * (c2y - 2.0 * c1y),
            ex + 3.0 * (c1x - c2x), ey + 3.0 * (c1y - c2y))


@_JIT
def _newton(ws: np.ndarray, n: int, k: tuple[float, float, float, float, float, float],
            step: int) -> tuple[float, bool]:  # pragma: no cover - compiled
    """Newton step ``step`` (of ``NEWTON``) of the parameters ``ws[_U]`` in place
    (``fit_cubic._newton``); leaves the squared errors in ``ws``, returns the largest and
    whether every one is exactly the error at its new parameter (as ``_solve`` would
    compute it: a moved parameter rounds to the Newton step's, and no error is NaN).

    The points' offsets from the curve at the parameters are kept for the next step
    (exactly the values it would compute); the last step leaves the curve's derivative
    at the parameters before it (for the normals of the next solve)."""
    k1x, k1y, k2x, k2y, k3x, k3y = k
    qx, qy, u, err2, rx, ry = ws[_QX], ws[_QY], ws[_U], ws[_ERR2], ws[_RX], ws[_RY]
    nx, ny = ws[_NX], ws[_NY]
    last = step == NEWTON - 1
    worst = 0.0
    exact = True
    for i in range(n):
        t = u[i]
        if step == 0:
            x = t * (k1x + t * (k2x + t * k3x)) - qx[i]
            y = t * (k1y + t * (k2y + t * k3y)) - qy[i]
        else:
            x, y = rx[i], ry[i]
        dx = k1x + t * (2.0 * k2x + 3.0 * t * k3x)
        dy = k1y + t * (2.0 * k2y + 3.0 * t * k3y)
        ddx = 2.0 * k2x + 6.0 * t * k3x
        ddy = 2.0 * k2y + 6.0 * t * k3y
        num = x * dx + y * dy
        den = dx * dx + dy * dy + x * ddx + y * ddy
        v = fmin(fmax(t - num / den, 0.0), 1.0)
        if i == 0:
            v = 0.0
        elif i == n - 1:
            v = 1.0
        e2 = x * x + y * y
        vx = v * (k1x + v * (k2x + v * k3x)) - qx[i]
        vy = v * (k1y + v * (k2y + v * k3y)) - qy[i]
        ev2 = vx * vx + vy * vy
        if ev2 < e2:
            w = t + (v - t)
            u[i] = w
            exact = exact and w == v
            if not last:
                if w == v:
                    rx[i], ry[i] = vx, vy
                else:
                    rx[i] = w * (k1x + w * (k2x + w * k3x)) - qx[i]
                    ry[i] = w * (k1y + w * (k2y + w * k3y)) - qy[i]
        else:
            exact = exact and e2 == e2
            if not last:
                rx[i], ry[i] = x, y
        err2[i] = fmin(ev2, e2)
        if last:  # normalised only if another solve follows (_least_squares)
            nx[i], ny[i] = dx, dy
        worst = err2[i] if i == 0 else maximum(worst, err2[i])
    return worst, exact


@_JIT
def _refine(ws: np.ndarray, n: int, t0x: float, t0y: float, t1x: float, t1y: float, ex: float,
            ey: float, chord: float, span: float,
            tol: float) -> tuple[float, float, bool, float]:  # pragma: no cover - compiled
    """The best ``(α1, α2)`` of ``fit_cubic._refine`` for the run in ``ws``; its parameters
    are left in ``ws[_BEST]``. Then whether the squared errors in ``ws[_ERR2]`` are
    exactly those at them (the last solve was the best, its Newton steps exact), and
    their largest."""
    tol2 = tol * tol
    u, best_u = ws[_U], ws[_BEST]
    best_u[:n] = u[:n]
    alpha1 = alpha2 = 0.0
    best2 = math.inf
    t01 = t0x * t1x + t0y * t1y
    kept = False
    for rnd in range(ROUNDS):
        al1, al2 = _least_squares(ws, n, t0x, t0y, t1x, t1y, ex, ey, t01, chord, span, rnd > 0)
        k1x, k1y, k2x, k2y, k3x, k3y = local_power(al1, al2, ex, ey, t0x, t0y, t1x, t1y)
        e2 = 0.0
        exact = False
        for step in range(NEWTON):
            e2, exact = _newton(ws, n, (k1x, k1y, k2x, k2y, k3x, k3y), step)
            if e2 <= tol2:  # within tol: no more steps, and this is the last solve
                break
        prev = best2
        kept = e2 < prev and exact
        if e2 < prev:
            alpha1, alpha2, best2 = al1, al2, e2
            best_u[:n] = u[:n]
        cut = CUT[rnd] * CUT[rnd] * tol2 if rnd < len(CUT) else tol2
        if e2 <= tol2 or e2 > STALL * prev or e2 > cut:
            break
    return alpha1, alpha2, kept, best2


@_typed("(float64[::1], float64[::1], float64[::1], int64, int64, float64, float64, float64, "
        "float64, float64, float64[:, ::1])")
def _solve(x: np.ndarray, y: np.ndarray, arc: np.ndarray, a: int, b: int, t0x: float,
           t0y: float, t1x: float, t1y: float, tol: float,
           ws: np.ndarray) -> tuple[float, float, float]:  # pragma: no cover - compiled
    """``fit_cubic._solve`` for the one run ``a..b``: ``(α1, α2, largest squared error)``,
    the parameters kept in ``ws[_BEST]`` and the squared errors there in ``ws[_ERR2]``."""
    n = b - a + 1
    ox, oy = x[a], y[a]
    qx, qy, u = ws[_QX], ws[_QY], ws[_U]
    span = arc[b] - arc[a]
    for i in range(n):
        qx[i], qy[i] = x[a + i] - ox, y[a + i] - oy
        u[i] = (arc[a + i] - arc[a]) / span
    u[0], u[n - 1] = 0.0, 1.0
    ex, ey = x[b] - ox, y[b] - oy
    chord = math.sqrt(ex * ex + ey * ey)
    a1, a2, kept, worst = _refine(ws, n, t0x, t0y, t1x, t1y, ex, ey, chord, span, tol)
    if kept:  # the errors at the kept parameters are in ws already, bit for bit
        return a1, a2, worst
    k1x, k1y, k2x, k2y, k3x, k3y = local_power(a1, a2, ex, ey, t0x, t0y, t1x, t1y)
    best_u, err2 = ws[_BEST], ws[_ERR2]
    worst = 0.0
    for i in range(n):
        t = best_u[i]
        ux = t * (k1x + t * (k2x + t * k3x)) - qx[i]
        uy = t * (k1y + t * (k2y + t * k3y)) - qy[i]
        err2[i] = ux * ux + uy * uy
        worst = err2[i] if i == 0 else maximum(worst, err2[i])
    return a1, a2, worst


@_INLINE
def _worst_inner(ws: np.ndarray, n: int) -> int:  # pragma: no cover - compiled
    """Run position of the largest inner squared error in ``ws[_ERR2]`` (``_worst_inner``)."""
    inner = ws[_P0]
    inner[:n] = ws[_ERR2, :n]
    inner[0] = inner[n - 1] = -1.0
    return min(max(first_max(inner, n), 1), n - 2)


@_JIT
def sampled_miss(x: np.ndarray, y: np.ndarray, arc: np.ndarray, a: int, b: int, t0x: float,
                 t0y: float, t1x: float, t1y: float, tol: float,
                 ws: np.ndarray) -> tuple[float, int]:  # pragma: no cover - compiled
    """``fit_cubic.sampled_misses`` for the one run ``a..b`` (at least ``SAMPLES`` points):
    ``(error, split point)``; the split point only where the error exceeds ``tol``
    (else ``a + 1``: the run is fitted in full next)."""
    sx, sy, sarc = ws[_SX], ws[_SY], ws[_SARC]
    for j in range(SAMPLES):
        i = a + ((b - a) * j) // (SAMPLES - 1)
        sx[j], sy[j], sarc[j] = x[i], y[i], arc[i]
    a1, a2, worst2 = _solve(sx, sy, sarc, 0, SAMPLES - 1, t0x, t0y, t1x, t1y, tol, ws)
    miss = math.sqrt(worst2)
    if miss <= tol:  # the full fit follows: no split point needed
        return miss, a + 1
    w = _worst_inner(ws, SAMPLES)
    # the samples either side of the worst one, and it
    lo = a + ((b - a) * (w - 1)) // (SAMPLES - 1)
    mid = a + ((b - a) * w) // (SAMPLES - 1)
    hi = a + ((b - a) * (w + 1)) // (SAMPLES - 1)
    ox, oy = x[a], y[a]
    ex, ey = x[b] - ox, y[b] - oy
    k1x, k1y, k2x, k2y, k3x, k3y = local_power(a1, a2, ex, ey, t0x, t0y, t1x, t1y)
    u = ws[_BEST]
    top = 0.0
    at = lo
    for i in range(lo, hi + 1):
        left = w - 1 if i < mid else w
        s0, s1 = (arc[lo], arc[mid]) if i < mid else (arc[mid], arc[hi])
        t = u[left] + (u[left + 1] - u[left]) * ((arc[i] - s0) / (s1 - s0))
        px = t * (k1x + t * (k2x + t * k3x)) - (x[i] - ox)
        py = t * (k1y + t * (k2y + t * k3y)) - (y[i] - oy)
        e2 = px * px + py * py
        if i <= a or i >= b:
            e2 = -1.0
        if i == lo:
            top = e2
        elif top == top and (e2 != e2 or e2 > top):
            top, at = e2, i
    if top != top:
        at = lo
    return miss, min(max(at, a + 1), b - 1)


@_JIT
def fit_cubic(x: np.ndarray, y: np.ndarray, arc: np.ndarray, a: int, b: int, t0x: float,
              t0y: float, t1x: float, t1y: float, tol: float,
              ws: np.ndarray) -> tuple[bool, int, float, float, float]:  # pragma: no cover
    """``fit_cubic.fit_cubics`` for the one run ``a..b`` (three points or more):
    ``(ok, split, err, α1, α2)``."""
    n = b - a + 1
    a1, a2, worst = _solve(x, y, arc, a, b, t0x, t0y, t1x, t1y, tol, ws)
    err = math.sqrt(worst)
    if not err <= tol:
        return False, a + _worst_inner(ws, n), err, a1, a2
    ox, oy = x[a], y[a]
    ex, ey = x[b] - ox, y[b] - oy
    k = local_power(a1, a2, ex, ey, t0x, t0y, t1x, t1y)
    errs, err2 = ws[_P0], ws[_ERR2]
    for i in range(n):
        errs[i] = math.sqrt(err2[i])
    gap = curve_gaps(x, y, a, b, k, ox, oy, ws[_BEST], errs, tol, ws[_P0 + 1], ws[_P0 + 2])
    if gap >= 0:
        return False, a + min(max(gap, 1), n - 2), err, a1, a2
    return True, 0, err, a1, a2


@_JIT
def _weak_intervals(n: int, k2x: float, k2y: float, k3x: float, k3y: float, u: np.ndarray,
                    err: np.ndarray, tol: float, weak: np.ndarray,
                    count: np.ndarray) -> tuple[int, int]:  # pragma: no cover - compiled
    """The weak intervals of ``curve_gaps``: ``(hopeless interval or -1, chord count)``,
    per interval its bound of ``|B''|`` in ``weak`` and its chord count in ``count``."""
    hopeless = -1
    total_chords = 0
    for i in range(n - 1):
        u0, u1 = u[i], u[i + 1]
        a0x, a0y = 2.0 * k2x + 6.0 * u0 * k3x, 2.0 * k2y + 6.0 * u0 * k3y
        a1x, a1y = 2.0 * k2x + 6.0 * u1 * k3x, 2.0 * k2y + 6.0 * u1 * k3y
        bound = math.sqrt(maximum(a0x * a0x + a0y * a0y, a1x * a1x + a1y * a1y))
        h = abs(u1 - u0)
        count[i] = 0.0
        if not maximum(err[i], err[i + 1]) + bound * h * h / 8.0 > tol:
            continue
        width = fmax(u0, u1) - fmin(u0, u1)
        m = min(max(np.ceil(width * math.sqrt(bound / (8.0 * tol / 20.0))), 1.0), 512.0)
        step = width / m
        if bound * (step * step) / 8.0 >= 0.5 * tol:
            hopeless = i
        weak[i] = bound
        count[i] = m
        total_chords += int(m)
    return hopeless, total_chords


@_JIT
def _interval_chords(n: int, u: np.ndarray, weak: np.ndarray, count: np.ndarray,
                     total_chords: int) -> np.ndarray:  # pragma: no cover - compiled
    """The weak intervals cut into their sampled chords: rows ``lo, hi, interval, bound``."""
    chords = np.empty((total_chords, 4))
    c = 0
    for i in range(n - 1):
        m = int(count[i])
        if m == 0:
            continue
        lo = fmin(u[i], u[i + 1])
        step = (fmax(u[i], u[i + 1]) - lo) / m
        for j in range(m):
            chords[c, 0] = lo + j * step
            chords[c, 1] = chords[c, 0] + step
            chords[c, 2] = i
            chords[c, 3] = weak[i]
            c += 1
    return chords


@_JIT
def curve_gaps(x: np.ndarray, y: np.ndarray, a: int, b: int,
               k: tuple[float, float, float, float, float, float], ox: float, oy: float,
               u: np.ndarray, err: np.ndarray, tol: float, weak: np.ndarray,
               count: np.ndarray) -> int:  # pragma: no cover - compiled
    """``fit_check.curve_gaps`` for one run: -1 if its cubic (local coefficients ``k``,
    origin ``ox, oy``) lies within ``tol`` of the polyline ``a..b``, else the run
    position of a point next to the worst place found (``weak``, ``count``: scratch)."""
    n = b - a + 1
    hopeless, total_chords = _weak_intervals(n, k[2], k[3], k[4], k[5], u, err, tol, weak,
                                             count)
    if hopeless >= 0:
        return hopeless
    if total_chords == 0:
        return -1
    chords = _interval_chords(n, u, weak, count, total_chords)
    for rounds in range(4):
        m = chords.shape[0]
        if m == 0:
            return -1
        values = np.empty((3, m))  # per chord: its bound (-1: passed quickly), ends, limit
        gap, far, lim = values[0], values[1], values[2]
        farbad = False
        for c in range(m):
            lo, hi = chords[c, 0], chords[c, 1]
            lim[c] = tol - chords[c, 3] * (hi - lo) ** 2 / 8.0
            if _own_segment(x, y, k, ox, oy, a + int(chords[c, 2]), a, b - 1, lo,
                            hi) * (1.0 + 1e-12) <= lim[c]:
                gap[c] = -1.0
                continue
            gap[c], far[c] = _chord_bound(x, y, k, ox, oy, a + int(chords[c, 2]), a, b - 1,
                                          lo, hi)
            farbad = farbad or far[c] > lim[c]
        if farbad:
            for c in range(m):
                if gap[c] == -1.0:
                    far[c] = _chord_bound(x, y, k, ox, oy, a + int(chords[c, 2]), a, b - 1,
                                          chords[c, 0], chords[c, 1])[1]
            return int(chords[first_max(far, m), 2])
        bad = 0
        for c in range(m):
            if gap[c] > lim[c]:
                chords[bad] = chords[c]
                gap[bad] = gap[c]
                bad += 1
        if bad == 0:
            return -1
        if rounds == 3:
            return int(chords[first_max(gap, bad), 2])
        finer = np.empty((8 * bad, 4))
        for c in range(bad):
            lo, hi = chords[c, 0], chords[c, 1]
            for j in range(8):
                finer[8 * c + j, 0] = lo + (hi - lo) * (j * 0.125)
                finer[8 * c + j, 1] = lo + (hi - lo) * ((j + 1) * 0.125 if j < 7 else 1.0)
                finer[8 * c + j, 2] = chords[c, 2]
                finer[8 * c + j, 3] = chords[c, 3]
        chords = finer
    return -1


@_JIT
def _own_segment(x: np.ndarray, y: np.ndarray,
                 k: tuple[float, float, float, float, float, float], ox: float, oy: float,
                 centre: int, seg_lo: int, seg_hi: int, lo: float,
                 hi: float) -> float:  # pragma: no cover - compiled
    """The larger distance of the chord's ends ``B(lo), B(hi)`` to segment ``centre`` alone:
    by convexity a bound of the chord's distance to the polyline that :func:`_chord_bound`'s
    (over more segments, from the same values) never exceeds but by rounding. A chord
    within its limit by this bound passes ``curve_gaps`` as by the full one."""
    k1x, k1y, k2x, k2y, k3x, k3y = k
    p0x = lo * (k1x + lo * (k2x + lo * k3x))
    p0y = lo * (k1y + lo * (k2y + lo * k3y))
    p1x = hi * (k1x + hi * (k2x + hi * k3x))
    p1y = hi * (k1y + hi * (k2y + hi * k3y))
    j = min(max(centre, seg_lo), seg_hi)
    sx, sy = x[j] - ox, y[j] - oy
    vx, vy = x[j + 1] - x[j], y[j + 1] - y[j]
    den = vx * vx + vy * vy
    inv = 1.0 / den if den > 0 else 0.0
    return maximum(_segment_distance(p0x, p0y, sx, sy, vx, vy, inv),
                   _segment_distance(p1x, p1y, sx, sy, vx, vy, inv))


@_JIT
def _segment_distance(px: float, py: float, sx: float, sy: float, vx: float, vy: float,
                      inv: float) -> float:  # pragma: no cover - compiled
    px, py = px - sx, py - sy
    f = fmin(fmax((px * vx + py * vy) * inv, 0.0), 1.0)
    px, py = px - f * vx, py - f * vy
    return math.sqrt(px * px + py * py)


@_JIT
def _chord_bound(x: np.ndarray, y: np.ndarray, k: tuple[float, float, float, float, float, float],
                 ox: float, oy: float, centre: int, seg_lo: int, seg_hi: int, lo: float,
                 hi: float) -> tuple[float, float]:  # pragma: no cover - compiled
    """``fit_check._chord_bounds`` for one chord ``B(lo)→B(hi)``: the bound of its distance
    to the polyline and the larger distance of its two ends."""
    k1x, k1y, k2x, k2y, k3x, k3y = k
    p0x = lo * (k1x + lo * (k2x + lo * k3x))
    p0y = lo * (k1y + lo * (k2y + lo * k3y))
    p1x = hi * (k1x + hi * (k2x + hi * k3x))
    p1y = hi * (k1y + hi * (k2y + hi * k3y))
    # the picks (nearest to B(lo), to B(hi), best for both) as np.argmin takes them:
    # the first smallest, or the first NaN; per pick its two distances
    s0 = e0_1 = s1 = e1_1 = s2 = e2_1 = 0.0
    for w in range(2 * _WINDOW + 1):
        j = min(max(centre + w - _WINDOW, seg_lo), seg_hi)
        sx, sy = x[j] - ox, y[j] - oy
        vx, vy = x[j + 1] - x[j], y[j + 1] - y[j]
        den = vx * vx + vy * vy
        inv = 1.0 / den if den > 0 else 0.0
        e0 = _segment_distance(p0x, p0y, sx, sy, vx, vy, inv)
        e1 = _segment_distance(p1x, p1y, sx, sy, vx, vy, inv)
        if w == 0 or _takes(e0, s0):
            s0, e0_1 = e0, e1
        if w == 0 or _takes(e1, e1_1):
            s1, e1_1 = e0, e1
        if w == 0 or _takes(maximum(e0, e1), maximum(s2, e2_1)):
            s2, e2_1 = e0, e1
    r0, r1, r2 = e0_1 - s0, e1_1 - s1, e2_1 - s2
    far = maximum(s0, e1_1)
    best = far
    for i, m in ((0, 1), (0, 2), (1, 2)):
        si = s0 if i == 0 else s1
        ri = r0 if i == 0 else r1
        sm = s1 if m == 1 else s2
        rm = r1 if m == 1 else r2
        t = fmin(fmax((sm - si) / (ri - rm), 0.0), 1.0)
        env = fmin(fmin(s0 + t * r0, s1 + t * r1), s2 + t * r2)
        best = fmax(best, env)
    return best, far



@_JIT
def _takes(key: float, old: float) -> bool:  # pragma: no cover - compiled
    """Whether ``np.argmin`` moves from the value ``old`` to ``key`` (it stops at a NaN)."""
    return old == old and (key != key or key < old)


@_JIT
def units(vx: float, vy: float, fx: float,
          fy: float) -> tuple[float, float]:  # pragma: no cover - compiled
    """``fit_corners.units`` of one vector, with its fallback."""
    n = math.hypot(vx, vy)
    if not (math.isfinite(n) and n > 0):
        vx, vy = fx, fy
        n = math.hypot(vx, vy)
    return vx / n, vy / n


@_JIT
def mid_tangent(ax: float, ay: float, bx: float, by: float, cx: float,
                cy: float) -> tuple[float, float]:  # pragma: no cover - compiled
    """``fit_corners.mid_tangents``: the unit tangent at ``b`` of the parabola through
    ``a, b, c`` (chord-length parameters)."""
    abx, aby = bx - ax, by - ay
    acx, acy = cx - ax, cy - ay
    d1 = math.hypot(abx, aby)
    d2 = math.hypot(cx - bx, cy - by)
    f, g = (d2 - d1) / (d1 * d2), d1 / (d2 * (d1 + d2))
    return units(f * abx + g * acx, f * aby + g * acy, acx, acy)
