"""Least-squares cubics for point runs, all runs at once (step 2 of
:mod:`skeletal.geometry.fit`): chord-length parameters, Newton–Raphson
reparameterisation and tangent-distance solves, with segmented reductions over runs
laid end to end.

Units are those of the points; ``tol`` is a distance in the same units.
"""

from __future__ import annotations

import numpy as np

from skeletal.arrays import BoolArray, FloatArray, IntArray
from skeletal.geometry.fit_check import curve_gaps
from skeletal.geometry.fit_runs import Gather, Points, argmax_by, gather, horner

#: Least-squares solves per fit, each followed by ``NEWTON`` reparameterisations (fewer
#: where the points are all within the tolerance after one).
ROUNDS = 4


NEWTON = 2


#: After solve ``r`` a fit goes on only while its error is above the tolerance but
#: at most ``CUT[r]`` times it, and has fallen by 5 % at least (``STALL``, squared).
CUT = (50.0, 5.0, 1.5)


STALL = 0.95**2


#: Runs of more than ``2·SAMPLES`` points are first fitted through ``SAMPLES`` of them
#: (:func:`sampled_misses`); where that already misses the tolerance the run is split
#: without a full fit.
SAMPLES = 12


def chord_deviation(pts: Points, a: IntArray, b: IntArray) -> FloatArray:
    """Per run, the largest distance of its points ``a..b`` to the segment from ``a`` to ``b``."""
    g = gather(a, b)
    rid = g.rid
    ax, ay = pts.x[a], pts.y[a]
    dx, dy = pts.x[b] - ax, pts.y[b] - ay
    den = dx * dx + dy * dy
    inv = np.where(den > 0, 1.0 / den, 0.0)
    px, py = pts.x[g.idx] - ax[rid], pts.y[g.idx] - ay[rid]
    dx, dy, inv = dx[rid], dy[rid], inv[rid]
    t = np.fmin(np.fmax((px * dx + py * dy) * inv, 0.0), 1.0)
    ex, ey = px - t * dx, py - t * dy
    deviation: FloatArray = np.sqrt(np.maximum.reduceat(ex * ex + ey * ey, g.start))
    return deviation


def fit_cubics(pts: Points, a: IntArray, b: IntArray, t0: FloatArray, t1: FloatArray,
               tol: float) -> tuple[BoolArray, FloatArray, IntArray, FloatArray]:
    """Checked cubics for the runs ``a..b`` (three points or more) with end tangents.

    Returns ``(ok, ctrl, split, err)``: which runs passed the check, their
    control points ``(k, 4, 2)``, for the others an inner point to split at,
    and each run's largest point error. Each run is computed relative to its
    first point.
    """
    g, alpha, K, u, err2 = _solve(pts, a, b, t0, t1, tol)
    first, last = g.start, g.stop - 1
    err = np.sqrt(np.maximum.reduceat(err2, g.start))
    bad = ~(err <= tol)
    split = _worst_inner(err2, g, bad)
    good = np.flatnonzero(~bad)
    if len(good):
        ox, oy = pts.x[a], pts.y[a]
        worst = curve_gaps(pts, a, b, K, ox, oy, good, g, u, np.sqrt(err2), tol)
        fail = worst >= 0
        if fail.any():
            runs = good[fail]
            split[runs] = g.idx[np.clip(worst[fail], first[runs] + 1, last[runs] - 1)]
            bad[runs] = True
    p0, p3 = pts.p[a], pts.p[b]
    ctrl = np.stack([p0, p0 + alpha[0][:, None] * t0, p3 - alpha[1][:, None] * t1, p3], axis=1)
    return ~bad, ctrl, split, err


def sampled_misses(pts: Points, a: IntArray, b: IntArray, t0: FloatArray, t1: FloatArray,
                   tol: float) -> tuple[FloatArray, IntArray]:
    """Per run ``a..b`` (at least ``SAMPLES`` points): the largest point error of the cubic
    fitted as :func:`fit_cubics` fits (without the check) through only ``SAMPLES`` of
    its points, ``a + ⌊j·(b − a)/(SAMPLES − 1)⌋``, and an inner point to split at: the
    one, between the samples either side of the worst sample, farthest from that
    cubic at parameters interpolated by arc length between the samples'.

    An estimate of the full fit's error at a fraction of its cost: on a smooth run
    the sampled fit is nearly the full one.
    """
    idx = (a[:, None] + ((b - a)[:, None] * np.arange(SAMPLES)) // (SAMPLES - 1)).ravel()
    sub = Points(pts.p[idx], pts.x[idx], pts.y[idx], pts.arc[idx])
    sa = np.arange(len(a)) * SAMPLES
    g, _, K, u, err2 = _solve(sub, sa, sa + SAMPLES - 1, t0, t1, tol)
    err = np.sqrt(np.maximum.reduceat(err2, g.start))
    worst = _worst_inner(err2, g, np.ones(len(a), bool))  # positions in the samples
    lo, hi = idx[worst - 1], idx[worst + 1]
    w = gather(lo, hi)
    run = w.rid
    # the interval of samples holding each point: the left one up to the worst sample
    left = np.where(w.idx < idx[worst][run], worst[run] - 1, worst[run])
    s0, s1 = pts.arc[idx[left]], pts.arc[idx[left + 1]]
    t = u[left] + (u[left + 1] - u[left]) * ((pts.arc[w.idx] - s0) / (s1 - s0))
    ox, oy = pts.x[a][run], pts.y[a][run]
    x, y = horner(K[:, run], t)
    x, y = x - (pts.x[w.idx] - ox), y - (pts.y[w.idx] - oy)
    e2 = x * x + y * y
    e2[(w.idx <= a[run]) | (w.idx >= b[run])] = -1.0
    _, at = argmax_by(e2, run)
    return err, np.clip(w.idx[at], a + 1, b - 1)


def _solve(pts: Points, a: IntArray, b: IntArray, t0: FloatArray, t1: FloatArray,
           tol: float) -> tuple[Gather, FloatArray, FloatArray, FloatArray, FloatArray]:
    """The least-squares cubics of :func:`fit_cubics` before the check: the runs' gather,
    ``(α1, α2)`` ``(2, k)``, local power coefficients ``(6, k)``, the points' parameters
    and their squared errors there."""
    g = gather(a, b)
    rid, first, last = g.rid, g.start, g.stop - 1
    ox, oy = pts.x[a], pts.y[a]
    qx, qy = pts.x[g.idx] - ox[rid], pts.y[g.idx] - oy[rid]
    ex, ey = pts.x[b] - ox, pts.y[b] - oy
    span = pts.arc[b] - pts.arc[a]
    u = (pts.arc[g.idx] - pts.arc[a][rid]) / span[rid]
    u[first], u[last] = 0.0, 1.0
    alpha, u = _refine(qx, qy, u, g, ex, ey, t0, t1, np.sqrt(ex * ex + ey * ey), span, tol)
    K = _local_power(alpha, ex, ey, t0, t1)
    return g, alpha, K, u, _err2(K[:, rid], qx, qy, u)  # exactly at the parameters kept


def _worst_inner(err2: FloatArray, g: Gather, bad: BoolArray) -> IntArray:
    """Per run, the point index of its largest inner error where ``bad`` (else 0)."""
    split = np.zeros(len(bad), np.intp)
    if bad.any():
        rid, first, last = g.rid, g.start, g.stop - 1
        inner = err2.copy()
        inner[first], inner[last] = -1.0, -1.0
        sel = np.flatnonzero(bad[rid])
        runs, at = argmax_by(inner[sel], rid[sel])
        split[runs] = g.idx[np.clip(sel[at], first[runs] + 1, last[runs] - 1)]
    return split


def _refine(qx: FloatArray, qy: FloatArray, u: FloatArray, g: Gather, ex: FloatArray,
            ey: FloatArray, t0: FloatArray, t1: FloatArray, chord: FloatArray,
            span: FloatArray, tol: float) -> tuple[FloatArray, FloatArray]:
    """Least-squares cubics for the point runs ``g`` (local coordinates ``qx, qy``,
    initial parameters ``u``), solves alternating with Newton steps of the
    parameters; returns the best ``(α1, α2)`` ``(2, k)`` per run and its parameters.

    The first solve minimises the distances to the points at their parameters,
    later ones the distances along the curve's normals there only. A run stops
    once its error is within ``tol``, when it stalls, or when it stays far
    above ``tol`` (``CUT``).
    """
    k = len(g.start)
    tol2 = tol * tol
    alpha = np.zeros((2, k))
    best2 = np.full(k, np.inf)
    best_u = u.copy()
    active = np.ones(k, bool)
    tp = np.stack([t0[:, 0], t0[:, 1], t1[:, 0], t1[:, 1], ex, ey])[:, g.rid]
    t01 = t0[:, 0] * t1[:, 0] + t0[:, 1] * t1[:, 1]
    nx: FloatArray | None = None
    ny = np.zeros_like(u)
    pos: slice | IntArray
    for rnd in range(ROUNDS):
        runs = np.flatnonzero(active)
        if len(runs) == k:
            sub, pos = g, slice(None)
        else:
            sub = gather(g.start[runs], g.stop[runs] - 1)
            pos = sub.idx
        qxs, qys, us = qx[pos], qy[pos], u[pos]
        normal = None if nx is None else (nx[pos], ny[pos])
        al = _least_squares(qxs, qys, us, sub.start, tp[:, pos], t01[runs], chord[runs],
                            span[runs], normal)
        K = _local_power(al, ex[runs], ey[runs], t0[runs], t1[runs])[:, sub.rid]
        us, err2, dx, dy = _newton(K, qxs, qys, us, sub.start, sub.stop - 1)
        for _ in range(NEWTON - 1):
            # a run within tol after a step takes no more (and stops after this solve)
            more = np.repeat(~(np.maximum.reduceat(err2, sub.start) <= tol2),
                             sub.stop - sub.start)
            if not more.any():
                break
            v, e, ddx, ddy = _newton(K, qxs, qys, us, sub.start, sub.stop - 1)
            us, err2 = np.where(more, v, us), np.where(more, e, err2)
            dx, dy = np.where(more, ddx, dx), np.where(more, ddy, dy)
        inv = 1.0 / np.sqrt(dx * dx + dy * dy)
        inv[~np.isfinite(inv)] = 0.0
        if nx is None:
            nx = np.zeros_like(u)
        nx[pos], ny[pos] = -dy * inv, dx * inv
        u[pos] = us
        e2 = np.maximum.reduceat(err2, sub.start)
        prev = best2[runs]
        better = e2 < prev
        won = runs[better]
        alpha[:, won] = al[:, better]
        best2[won] = e2[better]
        best_u[pos] = np.where(better[sub.rid], us, best_u[pos])
        cut = CUT[rnd] ** 2 * tol2 if rnd < len(CUT) else tol2
        active[runs[(e2 <= tol2) | (e2 > STALL * prev) | (e2 > cut)]] = False
        if not active.any():
            break
    return alpha, best_u


def _least_squares(qx: FloatArray, qy: FloatArray, u: FloatArray, start: IntArray,
                   tp: FloatArray, t01: FloatArray, chord: FloatArray, span: FloatArray,
                   normal: tuple[FloatArray, FloatArray] | None = None) -> FloatArray:
    """``(α1, α2)`` ``(2, k)`` per run, for ``c1 = α1·t0`` and ``c2 = e − α2·t1``, the run
    starting at the origin and ending at ``e``; ``tp`` holds ``t0, t1, e`` by
    coordinate, per point.

    Without ``normal`` this is Schneider's 2×2 system: least squared distances
    to the points at their parameters. Given the current curve's unit normals
    at the parameters, only the distances along them count (tangent distance
    minimisation), which converges much faster once the parameters are near
    the points' feet. Degenerate or non-positive solutions fall back to a
    third of the chord (a quarter of the arc length for short chords).
    """
    t0x, t0y, t1x, t1y, ex, ey = tp
    s = 1.0 - u
    su = s * u
    b1, b2 = 3.0 * s * su, 3.0 * su * u
    w3 = u * u * (3.0 - 2.0 * u)  # b2 + b3
    cx, cy = w3 * ex - qx, w3 * ey - qy  # the curve's offset from the point, but for α1, α2
    if normal is None:
        ac = b1 * (t0x * cx + t0y * cy)
        bc = b2 * (t1x * cx + t1y * cy)
        sums = [np.add.reduceat(v, start) for v in (b1 * b1, b1 * b2, b2 * b2, ac, bc)]
        c12 = -t01 * sums[1]
    else:
        nx, ny = normal
        na = b1 * (nx * t0x + ny * t0y)
        nb = b2 * (nx * t1x + ny * t1y)
        nc = nx * cx + ny * cy
        sums = [np.add.reduceat(v, start) for v in (na * na, na * nb, nb * nb, na * nc, nb * nc)]
        c12 = -sums[1]
    c11, c22, r1, r2 = sums[0], sums[2], sums[3], -sums[4]
    det = c11 * c22 - c12 * c12
    alpha1 = (c12 * r2 - c22 * r1) / det
    alpha2 = (c12 * r1 - c11 * r2) / det
    eps = 1e-6 * span
    fine = ((np.abs(det) > 1e-12 * c11 * c22) & np.isfinite(alpha1) & np.isfinite(alpha2)
            & (alpha1 > eps) & (alpha2 > eps))
    guess = np.where(chord > 0.1 * span, chord, 0.25 * span) / 3.0
    return np.stack([np.where(fine, alpha1, guess), np.where(fine, alpha2, guess)])


def _local_power(alpha: FloatArray, ex: FloatArray, ey: FloatArray, t0: FloatArray,
                 t1: FloatArray) -> FloatArray:
    """Power-basis coefficients ``(6, k)`` (of ``t, t², t³``, by coordinate) of the cubics
    ``0, α1·t0, e − α2·t1, e``."""
    c1x, c1y = alpha[0] * t0[:, 0], alpha[0] * t0[:, 1]
    c2x, c2y = ex - alpha[1] * t1[:, 0], ey - alpha[1] * t1[:, 1]
    return np.stack([3.0 * c1x, 3.0 * c1y, 3.0 * (c2x - 2.0 * c1x), 3.0 * (c2y - 2.0 * c1y),
                     ex + 3.0 * (c1x - c2x), ey + 3.0 * (c1y - c2y)])


def _err2(K: FloatArray, qx: FloatArray, qy: FloatArray, u: FloatArray) -> FloatArray:
    x, y = horner(K, u)
    x, y = x - qx, y - qy
    err2: FloatArray = x * x + y * y
    return err2


def _newton(K: FloatArray, qx: FloatArray, qy: FloatArray, u: FloatArray, first: IntArray,
            last: IntArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """One Newton–Raphson step of every inner parameter towards its point's foot, kept if closer.

    Returns the parameters, their points' squared distances to the curve, and
    the curve's derivative at the parameters before the step.
    """
    k1x, k1y, k2x, k2y, k3x, k3y = K
    x, y = horner(K, u)
    x, y = x - qx, y - qy
    dx = k1x + u * (2.0 * k2x + 3.0 * u * k3x)
    dy = k1y + u * (2.0 * k2y + 3.0 * u * k3y)
    ddx = 2.0 * k2x + 6.0 * u * k3x
    ddy = 2.0 * k2y + 6.0 * u * k3y
    num = x * dx + y * dy
    den = dx * dx + dy * dy + x * ddx + y * ddy
    v = np.fmin(np.fmax(u - num / den, 0.0), 1.0)  # NaN steps give 0 and are then refused
    v[first], v[last] = 0.0, 1.0
    err2 = x * x + y * y
    ev2 = _err2(K, qx, qy, v)
    closer = ev2 < err2
    return u + closer * (v - u), np.fmin(ev2, err2), dx, dy
