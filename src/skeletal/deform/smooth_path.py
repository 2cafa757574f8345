"""The smooth map beside the flattened one: the application path's own curves under its
flattened bend path, for the Jacobian of the deformation between the path's corners.

The bend kernel maps straight-frame ``(X, Y)`` along the *flattened* path, so its
Jacobian jumps at every flattened vertex. Between the path's corners the path is a
chain of Béziers ``C``; the smooth map is ``F(X, Y) = C(t(X)) + Y·N(t(X))`` with ``t``
linear in ``X`` on each flattened segment (so ``F = D`` at the vertices for ``Y = 0``)
and ``N`` the curve's unit normal (the kernel's convention: ``N`` is the tangent
turned by +90°). Its Jacobian is continuous: ``∂F/∂X = (1 − Y·κ)·T`` (unit speed in
arc length; chord and arc differ by a relative ``δ²/24`` for a turn ``δ`` per
segment), ``∂F/∂Y = N``, ``κ`` the signed curvature.

Only segments whose both ends are smooth vertices use it: next to a corner the
kernel's mitre mapping (and any joint zone, bevel or round) is the map, and past the
path's ends straight continuation is. Callers also reject points where ``F`` and the
kernel's ``D`` differ by more than a given gap (the no-fold clamp, joint zones) and
fall back to differences of ``D`` there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skeletal.deform.bend import BEVEL, BendPath, clamp_terms
from skeletal.geometry.bezier import uniform_piece_counts
from skeletal.geometry.flatten import DEGENERATE
from skeletal.geometry.path import LINE, Subpath

#: Relative segment length the bend path drops (as :func:`skeletal.deform.bend.prepare`).
_ZERO = 1e-12
#: ``1 − Y·κ`` below this counts as folding: the clamp acts there, not ``F``.
_FOLD = 0.05
#: Arc lengths this close to a kink (relative to the path's length) count as past it.
KINK_SNAP = 1e-9


@dataclass(frozen=True, eq=False)
class SmoothPath:
    """Per flattened segment ``j`` of ``bp``: its Bézier ``ctrl[j]`` ``(4, 2)`` and the
    parameters ``t0[j] → t1[j]`` it spans; ``usable[j]`` where both its ends are smooth
    vertices of a curve (page units)."""

    bp: BendPath
    ctrl: np.ndarray
    t0: np.ndarray
    t1: np.ndarray
    usable: np.ndarray

    def frames(self, X: np.ndarray, Y: np.ndarray, side: np.ndarray) -> tuple[np.ndarray, ...]:
        """``F``, ``∂F/∂X`` and ``∂F/∂Y`` (each ``(n, 2)``) at ``(X, Y)``, on the segment
        holding arc length ``side`` (a point just inside the piece the derivative is
        for), and whether the smooth map applies there."""
        bp = self.bp
        j = np.clip(np.searchsorted(bp.S, side, side="right") - 1, 0, len(bp.L) - 1)
        xi = (X - bp.S[j]) / bp.L[j]
        ok = self.usable[j] & (X >= 0.0) & (X <= bp.length) & (side >= 0.0) & \
            (side <= bp.length)
        xi = np.clip(xi, 0.0, 1.0)
        t = (self.t0[j] + xi * (self.t1[j] - self.t0[j]))[:, None]
        c = self.ctrl[j]
        s = 1.0 - t
        P = (s * s * s) * c[:, 0] + (3.0 * s * s * t) * c[:, 1]
        P += (3.0 * s * t * t) * c[:, 2] + (t * t * t) * c[:, 3]
        d1 = 3.0 * (s * s * (c[:, 1] - c[:, 0]) + 2.0 * s * t * (c[:, 2] - c[:, 1])
                    + t * t * (c[:, 3] - c[:, 2]))
        d2 = 6.0 * (s * (c[:, 2] - 2.0 * c[:, 1] + c[:, 0]) + t * (c[:, 3] - 2.0 * c[:, 2]
                                                                  + c[:, 1]))
        speed = np.hypot(d1[:, 0], d1[:, 1])
        ok &= speed > 0.0
        sp = np.where(speed > 0.0, speed, 1.0)
        T = d1 / sp[:, None]
        N = np.stack([-T[:, 1], T[:, 0]], axis=1)
        kappa = (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / sp**3
        stretch = 1.0 - Y * kappa
        ok &= stretch > _FOLD
        return P + Y[:, None] * N, stretch[:, None] * T, N, ok

    def tangents(self, X: np.ndarray, Y: np.ndarray, dX: np.ndarray, dY: np.ndarray,
                 side: np.ndarray, D: np.ndarray, gap: float) -> np.ndarray:
        """Page tangents ``∂F/∂X·dX + ∂F/∂Y·dY`` ``(n, 2)`` of straight-frame derivatives
        ``dX``, ``dY`` at ``(X, Y)`` (see :meth:`frames` for ``side``); NaN where the smooth
        map does not apply or ``F`` is further than ``gap`` from the kernel's ``D``."""
        F, FX, FY, ok = self.frames(X, Y, side)
        ok &= np.hypot(*(F - D).T) <= gap
        out: np.ndarray = FX * dX[:, None] + FY * dY[:, None]
        out[~ok] = np.nan
        return out


def smooth_path(path: Subpath, tolerance: float, bp: BendPath) -> SmoothPath | None:
    """The curves of ``path`` under ``bp``, the bend path :func:`skeletal.geometry.flatten.
    flatten` made of it at ``tolerance`` (its vertices are the curves' points at equal
    parameter steps). ``None`` where the two cannot be matched vertex for vertex (a
    closed path, or points dropped in a way this does not reproduce)."""
    cubics = path.cubics()
    if path.closed or not len(cubics):
        return None
    eps = DEGENERATE * float(np.abs(cubics).max())
    keep = np.abs(cubics - cubics[:, :1]).max(axis=(1, 2), initial=0.0) > eps
    cub, kinds = cubics[keep], path.kinds[keep]
    if not len(cub):
        return None
    n = np.where(kinds == LINE, 1, uniform_piece_counts(cub, tolerance))
    first = np.cumsum(n) - n
    seg = np.repeat(np.arange(len(cub)), n)
    t = (np.arange(int(n.sum())) - first[seg]) / n[seg]
    seg, t = np.append(seg, len(cub) - 1), np.append(t, 1.0)
    tt = t[:, None]
    s = 1.0 - tt
    c = cub[seg]
    pts = (s * s * s) * c[:, 0]
    pts += (3.0 * s * s * tt) * c[:, 1]
    pts += (3.0 * s * tt * tt) * c[:, 2]
    pts += (tt * tt * tt) * c[:, 3]
    fresh = np.concatenate([[True], np.any(pts[1:] != pts[:-1], axis=1)])
    idx = np.flatnonzero(fresh)  # as drop_repeats (an open path)
    pts = pts[idx]
    scale = max(float(np.abs(pts).max()), 1.0)
    far = np.concatenate([[True], np.hypot(*np.diff(pts, axis=0).T) > _ZERO * scale])
    pts, idx = pts[far], idx[far]
    if pts.shape != bp.points.shape or not np.array_equal(pts, bp.points):
        return None
    vseg, vt = seg[idx], t[idx]
    j0, j1 = vseg[:-1], vseg[1:]
    t1 = np.where(j1 == j0, vt[1:], 1.0)
    whole = (j1 == j0) | ((j1 == j0 + 1) & (vt[1:] == 0.0))
    usable = whole & ~bp.corner[:-1] & ~bp.corner[1:]
    return SmoothPath(bp, cub[j0], vt[:-1], t1, usable)


def kink_lengths(bp: BendPath) -> np.ndarray:
    """Sorted arc lengths where the kernel's map has a kink across all ``Y``: the path's
    ends, its corners and the far ends of the segments next to them (where the mitre
    mapping's offset direction starts turning towards the bisector)."""
    c = np.flatnonzero(bp.corner)
    v = np.concatenate([[0, len(bp.S) - 1], c - 1, c, c + 1])
    return np.unique(bp.S[np.clip(v, 0, len(bp.S) - 1)])


def kernel_regimes(bp: BendPath, kinks: np.ndarray, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """A code for the smooth piece of the kernel's map (:func:`skeletal.deform.bend.bend`)
    that each straight-frame point ``(X, Y)`` falls in: which interval of ``kinks``, which
    no-fold limit clamps it (none, the segment's, either vertex's) and whether it is in
    a joint zone. The map is smooth (up to the path's flattening) where the code is
    constant; the tests check these conditions against the kernel."""
    j, xi, xc, D, limits = clamp_terms(bp, X, Y)
    L = bp.L[j]
    a0, a1 = bp.a0[j], bp.a1[j]
    terms = np.stack(limits)
    lim = terms.min(axis=0)
    clamp = np.where(np.abs(Y) > lim, 1 + terms.argmin(axis=0), 0)
    Yc = np.sign(Y) * np.minimum(np.abs(Y), lim)
    A = (1.0 - xc) * a0 + xc * a1
    far = (bp.joint[j + 1] >= BEVEL) & (Yc * a1 > 0.0) & (Yc * A > (1.0 - xi) * L * D)
    near = (bp.joint[j] >= BEVEL) & (Yc * a0 < 0.0) & (Yc * A < -xi * L * D)
    # a point within KINK_SNAP of a kink counts as past it: flesh lying along a kink
    # (an end, a mitre line) keeps one code despite rounding
    snap = KINK_SNAP * max(bp.length, 1.0)
    code: np.ndarray = np.searchsorted(kinks - snap, X, side="right") * 8 + clamp * 2 + (far | near)
    return code
