"""The check of fitted cubics against their polylines (step 3 of
:mod:`skeletal.geometry.fit`), and point–segment distances.

Units are those of the points; ``tol`` is a distance in the same units.
"""

from __future__ import annotations

import numpy as np

from skeletal.arrays import FloatArray, IntArray
from skeletal.geometry.fit_runs import Gather, Points, argmax_by, gather, horner

#: Largest number of pairwise point–segment distances computed in one block.
_CHUNK = 1 << 20


def curve_gaps(pts: Points, a: IntArray, b: IntArray, K: FloatArray, ox: FloatArray,
               oy: FloatArray, runs: IntArray, g: Gather, u: FloatArray, err: FloatArray,
               tol: float) -> IntArray:
    """Per run in ``runs``: -1 if its cubic (local coefficients ``K``, origin ``ox, oy``)
    lies within ``tol`` of its polyline, else the gather position of a point next
    to the worst place found.

    Between consecutive points ``p_i, p_i+1`` with parameters ``u_i, u_i+1``
    (``h`` apart) the curve is within ``h²·M/8`` of its chord ``B(u_i)→B(u_i+1)``,
    ``M`` the larger ``|B''|`` at the two ends (``B''`` is affine), and that chord
    is within ``max(e_i, e_i+1)`` of the segment ``p_i→p_i+1`` (``e`` the point
    errors; the gap between the two chords is an affine vector). The intervals
    chain from ``u = 0`` to ``u = 1``, so they cover the whole curve. Intervals
    where this bound exceeds ``tol`` are sampled so that their chords stay within
    ``ε ≤ tol/20`` of the curve and bounded by :func:`_chord_bounds`; a chord
    whose bound exceeds ``tol − ε`` only because it is long is resampled
    eightfold, up to three times, before the cubic is rejected.
    """
    sub = gather(g.start[runs], g.stop[runs] - 2)
    ip = sub.idx
    k2x, k2y, k3x, k3y = K[2:, runs[sub.rid]]
    u0, u1 = u[ip], u[ip + 1]
    a0x, a0y = 2.0 * k2x + 6.0 * u0 * k3x, 2.0 * k2y + 6.0 * u0 * k3y
    a1x, a1y = 2.0 * k2x + 6.0 * u1 * k3x, 2.0 * k2y + 6.0 * u1 * k3y
    bound = np.sqrt(np.maximum(a0x * a0x + a0y * a0y, a1x * a1x + a1y * a1y))
    h = np.abs(u1 - u0)
    worst = np.full(len(runs), -1, np.intp)
    weak = np.flatnonzero(np.maximum(err[ip], err[ip + 1]) + bound * h * h / 8.0 > tol)
    if not len(weak):
        return worst
    cr, pos, bound = sub.rid[weak], ip[weak], bound[weak]
    lo, hi = np.fmin(u0[weak], u1[weak]), np.fmax(u0[weak], u1[weak])
    n = np.clip(np.ceil((hi - lo) * np.sqrt(bound / (8.0 * tol / 20.0))), 1, 512).astype(np.intp)
    hopeless = bound * ((hi - lo) / n) ** 2 / 8.0 >= 0.5 * tol
    if hopeless.any():
        worst[cr[hopeless]] = pos[hopeless]
        keep = worst[cr] < 0
        cr, pos, bound, lo, hi, n = cr[keep], pos[keep], bound[keep], lo[keep], hi[keep], n[keep]
    j = np.arange(int(n.sum())) - np.repeat(np.cumsum(n) - n, n)
    cr, pos, bound = np.repeat(cr, n), np.repeat(pos, n), np.repeat(bound, n)
    step = np.repeat((hi - lo) / n, n)
    lo = np.repeat(lo, n) + j * step
    hi = lo + step
    gr = runs[cr]
    for rounds in range(4):
        if not len(cr):
            break
        gap, far = _chord_bounds(pts, K[:, gr], ox[gr], oy[gr], g.idx[pos], a[gr], b[gr] - 1,
                                 lo, hi)
        lim = tol - bound * (hi - lo) ** 2 / 8.0
        farbad = far > lim
        if farbad.any():
            # a sampled curve point itself is too far: no refinement helps
            out = np.zeros(len(runs), bool)
            out[cr[farbad]] = True
            sel = np.flatnonzero(out[cr])
            r, at = argmax_by(far[sel], cr[sel])
            worst[r] = pos[sel[at]]
            keep = ~out[cr]
            cr, gr, pos, bound, lo, hi, gap, lim = (
                cr[keep], gr[keep], pos[keep], bound[keep], lo[keep], hi[keep], gap[keep],
                lim[keep])
        bad = gap > lim
        if not bad.any():
            break
        cr, gr, pos, bound, lo, hi, gap = (
            cr[bad], gr[bad], pos[bad], bound[bad], lo[bad], hi[bad], gap[bad])
        if rounds == 3:
            r, at = argmax_by(gap, cr)
            worst[r] = pos[at]
            break
        t = lo[:, None] + (hi - lo)[:, None] * np.linspace(0.0, 1.0, 9)
        lo, hi = t[:, :-1].ravel(), t[:, 1:].ravel()
        cr, gr, pos, bound = (np.repeat(cr, 8), np.repeat(gr, 8), np.repeat(pos, 8),
                              np.repeat(bound, 8))
    return worst


def _chord_bounds(pts: Points, K: FloatArray, ox: FloatArray, oy: FloatArray,
                  centre: IntArray, seg_lo: IntArray, seg_hi: IntArray, lo: FloatArray,
                  hi: FloatArray, window: int = 2) -> tuple[FloatArray, FloatArray]:
    """Per chord ``B(lo)→B(hi)`` of a cubic (local coefficients ``K``, origin ``ox, oy``):
    an upper bound of its distance to the polyline through points ``seg_lo`` to
    ``seg_hi + 1``, and the larger distance of its two ends.

    Candidates are the ``2·window + 1`` segments around segment ``centre``; a
    subset can only raise a distance, so the bound stays an upper bound. The
    distance to one segment is convex along a chord, hence at most the line
    through its two end values; the distance to the union is at most the lower
    envelope of such lines, taken over three candidates (nearest to either end,
    and best for both ends) and maximised exactly.
    """
    j = np.clip(centre + np.arange(-window, window + 1)[:, None], seg_lo, seg_hi)
    sx, sy = pts.x[j] - ox, pts.y[j] - oy
    vx, vy = pts.x[j + 1] - pts.x[j], pts.y[j + 1] - pts.y[j]
    den = vx * vx + vy * vy
    inv = np.where(den > 0, 1.0 / den, 0.0)

    def dist(t: FloatArray) -> FloatArray:
        px, py = horner(K, t)
        px, py = px - sx, py - sy
        f = np.fmin(np.fmax((px * vx + py * vy) * inv, 0.0), 1.0)
        px, py = px - f * vx, py - f * vy
        distance: FloatArray = np.sqrt(px * px + py * py)
        return distance

    d0, d1 = dist(lo), dist(hi)
    cols = np.arange(len(lo))
    pick = (d0.argmin(0), d1.argmin(0), np.maximum(d0, d1).argmin(0))
    start = [d0[i, cols] for i in pick]  # line k runs from start[k] at x=0 to end[k] at x=1
    end = [d1[i, cols] for i in pick]
    rise = [e - s for s, e in zip(start, end, strict=True)]
    far = np.maximum(start[0], end[1])
    best = far
    for i, m in ((0, 1), (0, 2), (1, 2)):
        x = np.fmin(np.fmax((start[m] - start[i]) / (rise[i] - rise[m]), 0.0), 1.0)
        env = np.fmin(np.fmin(start[0] + x * rise[0], start[1] + x * rise[1]),
                      start[2] + x * rise[2])
        best = np.fmax(best, env)
    return best, far


def segment_distances(q: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances from points ``q`` to segments ``a→b`` (``(..., 2)`` arrays, broadcast)."""
    ab = b - a
    aq = q - a
    den = np.einsum("...j,...j->...", ab, ab)
    t = np.einsum("...j,...j->...", aq, ab)
    t = np.clip(np.divide(t, den, out=np.zeros_like(t), where=den > 0), 0.0, 1.0)
    d = aq - t[..., None] * ab
    distance: np.ndarray = np.hypot(d[..., 0], d[..., 1])
    return distance


def polyline_distances(q: np.ndarray, line: np.ndarray) -> np.ndarray:
    """Distance ``(n,)`` from each point ``q`` ``(n, 2)`` to the polyline ``line`` ``(k, 2)``.

    Points are processed in blocks so that at most about a million
    point–segment pairs are held at once.
    """
    q = np.asarray(q, dtype=np.float64).reshape(-1, 2)
    line = np.asarray(line, dtype=np.float64).reshape(-1, 2)
    if len(line) == 1:
        near: np.ndarray = np.hypot(*(q - line[0]).T)
        return near
    a, b = line[:-1], line[1:]
    rows = max(1, _CHUNK // len(a))
    out = np.empty(len(q))
    for k in range(0, len(q), rows):
        out[k : k + rows] = segment_distances(q[k : k + rows, None, :], a, b).min(axis=1)
    return out
