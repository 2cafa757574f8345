"""The bend kernel: straight-frame coordinates ``(X, Y)`` to the page (DESIGN §2.3).

``X`` is arc length along the flattened path, ``Y`` the lateral offset along
the normal ``N = rot(T)`` (both page units). One vectorised call maps any
number of points: the mitre mapping of the paper, the no-fold clamp on the
concave side, bevel and round joint zones on the convex side of corners, and
straight continuation past the free ends.
"""

from __future__ import annotations

import functools
import os
import types
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from skeletal.compiled import NO_JIT, read_only, use_compiled
from skeletal.defaults import JOINT, MITRE_LIMIT, Joint
from skeletal.errors import GeometryError

SMOOTH, MITRE, BEVEL, ROUND = 0, 1, 2, 3
JOINT_CODES = {Joint.MITRE: MITRE, Joint.BEVEL: BEVEL, Joint.ROUND: ROUND}

#: Relative length below which a segment counts as zero-length and is dropped.
_ZERO = 1e-12
#: An end tangent further than this from its end segment's direction is ignored (radians).
_END_ANGLE = np.radians(20.0)
_COS_END_ANGLE = float(np.cos(_END_ANGLE))
#: |N_in + N_out| = 2·cos(turn/2) below this counts as an exact reversal (cusp):
#: turns within ~3e-5° of 180°, where the bisector's direction is lost to rounding.
_CUSP = 1e-6
#: Vertex count from which :func:`prepare` runs compiled before numba is loaded
#: (:func:`skeletal.compiled.use_compiled`; the same doubles either way).
JIT_MIN_VERTICES = 20_000


def _ro(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class BendPath:
    """Frames of a polyline path, precomputed once per application.

    Per vertex (``M+1``): ``points``, arc length ``S``, bisector ``B`` and
    ``joint`` code (``SMOOTH`` vertices and free ends use the plain mitre
    mapping). Per segment (``M``): ``T``, ``N``, length ``L`` and the end
    projections ``a0 = B_j·T``, ``b0 = B_j·N``, ``a1 = B_{j+1}·T``,
    ``b1 = B_{j+1}·N``; ``limit_pos``/``limit_neg`` (per vertex) bound the
    lateral offset on the ``Y > 0`` / ``Y < 0`` side at that vertex's bisector,
    the smaller of the two adjacent segments' no-fold limits there, and
    ``slope_pos``/``slope_neg`` (per segment) the rate at which that limit may
    grow per unit of arc length along the segment (1, or ``tan α`` on the
    concave side of the legs of a corner of half-angle ``α``).
    ``buckets`` (``4·M``) is the segment at the start of each equal arc-length
    bucket, for a fast segment lookup.
    """

    points: np.ndarray
    S: np.ndarray
    B: np.ndarray
    joint: np.ndarray
    corner: np.ndarray
    T: np.ndarray
    N: np.ndarray
    L: np.ndarray
    a0: np.ndarray
    b0: np.ndarray
    a1: np.ndarray
    b1: np.ndarray
    limit_pos: np.ndarray
    limit_neg: np.ndarray
    slope_pos: np.ndarray
    slope_neg: np.ndarray
    buckets: np.ndarray

    @property
    def length(self) -> float:
        return float(self.S[-1])

    @property
    def segment_count(self) -> int:
        return len(self.L)

    def locate(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Segment index ``j`` and unclamped fraction ``ξ`` of every arc length ``X``."""
        j = np.clip(np.searchsorted(self.S, X, side="right") - 1, 0, len(self.L) - 1)
        return j, (X - self.S[j]) / self.L[j]


def prepare(points: np.ndarray, corner: np.ndarray | None = None, joint: str = JOINT,
            mitre_limit: float = MITRE_LIMIT,
            end_tangents: np.ndarray | Sequence[npt.ArrayLike] | None = None) -> BendPath:
    """Frames for the polyline ``points`` ``(m, 2)``.

    ``end_tangents`` (the path's own unit tangents at its two ends, e.g. of the
    curve before flattening) set the end normals; by default, and where a
    tangent differs from its end segment by more than ``_END_ANGLE``, the
    segments' own normals are used.
    ``corner`` flags vertices with a tangent discontinuity (default: every
    interior vertex); they get ``joint`` (``mitre`` past ``mitre_limit``, the
    SVG ratio of mitre length to width, and at cusps becomes ``bevel``).
    Zero-length segments are dropped first.
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    c = np.ones(len(p), bool) if corner is None else np.asarray(corner, bool).copy()
    if len(p) < 2 or not np.isfinite(p).all():
        raise GeometryError("a path needs at least two finite points", "path")
    kind = JOINT_CODES[Joint.of(joint, "joint")]
    jit = _compiled() if use_compiled(len(p), JIT_MIN_VERTICES) else None
    if jit is not None:
        arrays = jit.frames(read_only(p, np.float64), np.ascontiguousarray(c),
                            _end_rows(end_tangents), kind, MITRE, BEVEL, float(mitre_limit),
                            _ZERO, _CUSP, _COS_END_ANGLE)
        if len(arrays[0]) < 2:
            raise GeometryError("the path has zero length", "path")
        return BendPath(*(_ro(a) for a in arrays))
    p, c = _drop_short(p, c)
    if len(p) < 2:
        raise GeometryError("the path has zero length", "path")
    M = len(p) - 1
    B = np.empty((M + 1, 2))
    B[0] = _end_normal(p[1] - p[0], end_tangents, 0)
    B[-1] = _end_normal(p[-1] - p[-2], end_tangents, -1)
    S, T, N, L, a0, b0, a1, b1 = _segment_frames(p, B)
    code = _joint_codes(c, b1, kind, mitre_limit)
    slope_pos, slope_neg = _leg_slopes(a1, b1, code)
    lim_pos, lim_neg = _vertex_limits(L, a0, b0, a1, b1, code, slope_pos, slope_neg)
    nb = 4 * M
    buckets = np.clip(np.searchsorted(S, np.arange(nb) * (S[-1] / nb), side="right") - 1,
                      0, M - 1).astype(np.int64)
    arrays = (p, S, B, code, c, T, N, L, a0, b0, a1, b1, lim_pos, lim_neg, slope_pos,
              slope_neg, buckets)
    return BendPath(*(_ro(a) for a in arrays))


def _end_rows(end_tangents: np.ndarray | Sequence[npt.ArrayLike] | None) -> np.ndarray:
    """The two end tangents as a ``(2, 2)`` array, NaN rows where not given as 2-vectors."""
    out = np.full((2, 2), np.nan)
    if end_tangents is not None:
        for k in (0, -1):
            t = np.asarray(end_tangents[k], dtype=np.float64)
            if t.shape == (2,):
                out[k] = t
    return out


def _drop_short(p: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``p`` without points within ``_ZERO`` (relative) of the point before; a dropped
    duplicate passes its corner flag on to the vertex it duplicates."""
    scale = max(float(np.abs(p).max()), 1.0)
    seg = np.hypot(*np.diff(p, axis=0).T)
    keep = np.concatenate([[True], seg > _ZERO * scale])
    if keep.all():
        return p, c
    group = np.cumsum(keep) - 1
    merged = np.zeros(int(group[-1]) + 1, bool)
    np.logical_or.at(merged, group, c)
    return p[keep], merged


def _end_normal(d: np.ndarray, end_tangents: np.ndarray | Sequence[npt.ArrayLike] | None,
                k: int) -> tuple[float, float]:
    """The normal at end ``k`` (0 or −1) of a path whose end segment is ``d``: the
    segment's own, or the end tangent's turned by +90° when it is usable."""
    L = float(np.hypot(d[0], d[1]))
    tx, ty = float(d[0]) / L, float(d[1]) / L
    if end_tangents is not None:
        t = np.asarray(end_tangents[k], dtype=np.float64)
        if t.shape == (2,) and np.all(np.isfinite(t)) and abs(float(np.hypot(*t)) - 1.0) < 1e-6 \
                and float(t[0]) * tx + float(t[1]) * ty > _COS_END_ANGLE:
            return -float(t[1]), float(t[0])
    return -ty, tx


def _segment_frames(p: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, ...]:
    """``S``, ``T``, ``N``, ``L`` of the segments of ``p``, the interior bisectors (into
    ``B``, whose end rows the caller sets), and ``a0, b0, a1, b1``."""
    d = np.diff(p, axis=0)
    L = np.hypot(d[:, 0], d[:, 1])
    T = d / L[:, None]
    N = np.stack([-T[:, 1], T[:, 0]], axis=1)
    if len(L) > 1:
        s = N[:-1] + N[1:]
        n = np.hypot(s[:, 0], s[:, 1])
        cusp = n < _CUSP
        B[1:-1] = np.where(cusp[:, None], T[:-1], s / np.where(cusp, 1.0, n)[:, None])
    S = np.concatenate([[0.0], np.cumsum(L)])
    a0 = B[:-1, 0] * T[:, 0] + B[:-1, 1] * T[:, 1]
    # b = cos(turn/2) ≥ 0 in exact arithmetic; rounding must not make it negative
    b0 = np.maximum(B[:-1, 0] * N[:, 0] + B[:-1, 1] * N[:, 1], 0.0)
    a1 = B[1:, 0] * T[:, 0] + B[1:, 1] * T[:, 1]
    b1 = np.maximum(B[1:, 0] * N[:, 0] + B[1:, 1] * N[:, 1], 0.0)
    return S, T, N, L, a0, b0, a1, b1


def _joint_codes(c: np.ndarray, b1: np.ndarray, kind: int, mitre_limit: float) -> np.ndarray:
    """Per-vertex joint codes: ``kind`` at flagged interior vertices (``mitre`` past the
    limit becomes ``bevel``), ``SMOOTH`` elsewhere; ``c``'s end flags are cleared."""
    M = len(b1)
    code = np.zeros(M + 1, np.int8)
    c[0] = c[-1] = False
    if M > 1:
        bis = b1[:-1]  # cos(turn/2) at each interior vertex; 0 at a cusp
        kinds = np.full(M - 1, kind, np.int8)
        past = bis * mitre_limit < 1.0 - 1e-12
        kinds = np.where((kinds == MITRE) & past, BEVEL, kinds)
        code[1:-1] = np.where(c[1:-1], kinds, SMOOTH)
    return code


@functools.cache
def _compiled() -> types.ModuleType | None:
    """The compiled framing (:mod:`skeletal.deform.bend_frames_jit`), if numba is installed."""
    if os.environ.get(NO_JIT):
        return None
    try:
        from skeletal.deform import bend_frames_jit
    except ImportError:
        return None
    return bend_frames_jit


def _leg_slopes(a1: np.ndarray, b1: np.ndarray, code: np.ndarray) -> list[np.ndarray]:
    """Per-segment growth rate of the clamp on the ``Y > 0`` and ``Y < 0`` sides:
    ``tan α = b/|a|`` of the nearest sharp corner (a turn past 90°: ``tan α < 1``, ``α``
    the angle between a leg and the bisector) behind or ahead where that side is its
    concave one, else 1. Milder corners between do not end a leg.

    Along a straight leg, points at arc distance ``s`` from a corner cross its bisector
    past an offset of ``s·tan α``: a clamp growing faster lets one leg's flesh reach
    into the other's.
    """
    M = len(a1)
    a = np.concatenate([[0.0], a1])  # a = B·T, b = B·N of each vertex's incoming segment
    b = np.concatenate([[0.0], b1])
    corner = np.zeros(M + 1, bool)
    corner[1:-1] = code[1:-1] != SMOOTH
    sharp = corner & (b < np.abs(a))
    with np.errstate(divide="ignore", invalid="ignore"):
        rate = np.where(sharp, b / np.where(sharp, np.abs(a), 1.0), 1.0)
    idx = np.arange(M + 1)
    prev = np.maximum.accumulate(np.where(sharp, idx, 0))[:-1]  # at or before j (0: none)
    nxt = np.minimum.accumulate(np.where(sharp, idx, M)[::-1])[::-1][1:]  # after j (M: none)
    out = []
    for concave in (a < 0.0, a > 0.0):  # Y > 0 is concave where a < 0 (convex: Y·a > 0)
        own = np.where(concave, rate, 1.0)  # 1 at the ends and at corners that are not sharp
        out.append(np.minimum(own[prev], own[nxt]))
    return out


def _vertex_limits(L: np.ndarray, a0: np.ndarray, b0: np.ndarray, a1: np.ndarray,
                   b1: np.ndarray, code: np.ndarray, slope_pos: np.ndarray,
                   slope_neg: np.ndarray) -> list[np.ndarray]:
    """Per-vertex clamp of each side: the minimum of the adjacent segments' limits,
    lowered where needed so that it changes by at most its side's slope (1, or
    :func:`_leg_slopes`' ``tan α``) per unit of arc length.

    Segment ``j``'s points on the side where ``Y·c < 0`` (``c = a1·b0 − a0·b1``) cross
    its end bisectors beyond ``L·D(ξ)·min(b0, b1)/|c|`` (and fold beyond ``L·D(ξ)²/|c|``,
    never lower); at its ends that is ``L·b0·min(b0, b1)/|c|`` and
    ``L·b1·min(b0, b1)/|c|``. Where one end is a bevel/round joint on its convex side
    and the other end is concave on that side, the concave bisector must not reach
    back past the joint's normal (``|Y| ≤ L·b/|a|`` at the concave end), or the joint
    zone would cover the whole segment and tear it from its neighbour.
    """
    c = a1 * b0 - a0 * b1
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        start = np.where(c != 0, L * b0 * np.minimum(b0, b1) / np.abs(c), np.inf)
        end = np.where(c != 0, L * b1 * np.minimum(b0, b1) / np.abs(c), np.inf)
    same = a0 * a1 > 0  # one end convex, the other concave, on the same side
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        reach_end = np.where(same & (code[:-1] >= BEVEL), L * b1 / np.abs(a1), np.inf)
        reach_start = np.where(same & (code[1:] >= BEVEL), L * b0 / np.abs(a0), np.inf)
    out = []
    for sign, concave, slope in ((1.0, c < 0, slope_pos), (-1.0, c > 0, slope_neg)):
        # Y>0 folds where c<0, Y<0 where c>0
        m = np.full(len(L) + 1, np.inf)
        m[:-1] = np.where(concave, start, np.inf)
        m[1:] = np.minimum(m[1:], np.where(concave, end, np.inf))
        # convex near end for side `sign` means sign·a0 < 0; convex far end, sign·a1 > 0
        m[1:] = np.minimum(m[1:], np.where(sign * a0 < 0, reach_end, np.inf))
        m[:-1] = np.minimum(m[:-1], np.where(sign * a1 > 0, reach_start, np.inf))
        # Lipschitz in arc length at the side's slopes (m_k ≤ m_i + |W_k − W_i|, W the
        # slope-weighted arc length), so that the clamp envelope
        # min(m_j + ξ·L·σ, m_{j+1} + (1−ξ)·L·σ) is continuous across vertices
        W = np.concatenate([[0.0], np.cumsum(L * slope)])
        m = np.minimum(m, W + np.minimum.accumulate(m - W))
        m = np.minimum(m, np.minimum.accumulate((m + W)[::-1])[::-1] - W)
        out.append(m)
    return out


def bend(bp: BendPath, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """Page positions ``(n, 2)`` of straight-frame points ``X``, ``Y`` (each ``(n,)``)."""
    X = np.asarray(X, dtype=np.float64)
    Y = np.asarray(Y, dtype=np.float64)
    j, xi, xc, D, (seg, vlim, vlim1) = clamp_terms(bp, X, Y)
    lim = np.minimum(seg, np.minimum(vlim, vlim1))
    Yc = np.sign(Y) * np.minimum(np.abs(Y), lim)
    flat = D <= 1e-12
    Ds = np.where(flat, 1.0, D)
    T = bp.T[j]
    Yp = (1.0 - xc)[:, None] * bp.B[j] + xc[:, None] * bp.B[j + 1]
    base = bp.points[j] + (X - bp.S[j])[:, None] * T
    k = np.where(flat, 0.0, Yc / Ds)
    out: np.ndarray = base + k[:, None] * Yp
    idx, q = joint_zone_points(bp, j, xi, Yc, Yp, base)
    out[idx] = q
    return out


def clamp_terms(bp: BendPath, X: np.ndarray, Y: np.ndarray) -> tuple[
        np.ndarray, np.ndarray, np.ndarray, np.ndarray,
        tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Where straight-frame points ``X``, ``Y`` fall and the no-fold limits on their offset.

    Returns the segment ``j``, the position ``xi`` along it (clipped: ``xc``), the
    interpolated normal scale ``D``, and three limits on ``|Y|`` (page units): the
    segment's own, ``L·D·min(b0, b1)/|c|`` on the side where ``Y·c < 0`` (else
    infinite: beyond it the point crosses an end bisector), and each end vertex's limit
    plus the distance from that vertex times the side's slope (so that the two
    segments meeting on a bisector clamp alike there: no tearing).
    """
    j, xi = bp.locate(X)
    xc = np.clip(xi, 0.0, 1.0)
    L = bp.L[j]
    a0, b0, a1, b1 = bp.a0[j], bp.b0[j], bp.a1[j], bp.b1[j]
    D = (1.0 - xc) * b0 + xc * b1
    c = a1 * b0 - a0 * b1
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        seg = np.where((c != 0.0) & (Y * c < 0.0), L * D * np.minimum(b0, b1) / np.abs(c),
                       np.inf)
    pos = Y >= 0.0
    slope = np.where(pos, bp.slope_pos[j], bp.slope_neg[j])
    vlim = np.where(pos, bp.limit_pos[j], bp.limit_neg[j]) + xc * L * slope
    vlim1 = np.where(pos, bp.limit_pos[j + 1], bp.limit_neg[j + 1]) + (1.0 - xc) * L * slope
    return j, xi, xc, D, (seg, vlim, vlim1)


def joint_zone_points(bp: BendPath, j: np.ndarray, xi: np.ndarray, Yc: np.ndarray,
                      Yp: np.ndarray, base: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The points of :func:`bend` that fall in a joint zone, and where they go.

    A joint zone is the convex side of a bevel or round corner past the segment's
    end normal (``j``, ``xi``: segment and fraction along it; ``Yc`` the clamped
    lateral offsets, ``Yp`` the interpolated offset directions, ``base`` the points
    on the path). There, lines of constant ``Y`` become arcs of radius ``|Y|``
    about the corner (round) or the bevel line ``(Q − C)·B = Y·(B·N)``,
    perpendicular to the bisector ``B`` (bevel). Returns the indices into the
    inputs and their page positions ``(k, 2)``; both empty without joint zones.
    """
    none = (np.zeros(0, np.intp), np.zeros((0, 2)))
    if not np.any(bp.joint[1:-1] >= BEVEL):
        return none
    xc = np.clip(xi, 0.0, 1.0)
    L = bp.L[j]
    a0, b0, a1, b1 = bp.a0[j], bp.b0[j], bp.a1[j], bp.b1[j]
    D = (1.0 - xc) * b0 + xc * b1
    A = (1.0 - xc) * a0 + xc * a1
    jf, jn = bp.joint[j + 1], bp.joint[j]
    far = (jf >= BEVEL) & (Yc * a1 > 0.0) & (Yc * A > (1.0 - xi) * L * D)
    near = (jn >= BEVEL) & (Yc * a0 < 0.0) & (Yc * A < -xi * L * D) & ~far
    zone = far | near
    if not zone.any():
        return none
    idx = np.flatnonzero(zone)
    isfar = far[idx]
    v = np.where(isfar, j[idx] + 1, j[idx])
    C = bp.points[v]
    Bc = bp.B[v]
    bc = np.where(isfar, b1[idx], b0[idx])
    y = Yc[idx]
    yp = Yp[idx]
    d = base[idx] - C
    lam = np.empty(len(idx))
    rnd = np.where(isfar, jf[idx], jn[idx]) == ROUND
    if rnd.any():
        # Lines of constant Y are arcs of radius |Y| about the corner.
        yr, dr, y_r = yp[rnd], d[rnd], y[rnd]
        alpha = yr[:, 0] * yr[:, 0] + yr[:, 1] * yr[:, 1]
        beta = yr[:, 0] * dr[:, 0] + yr[:, 1] * dr[:, 1]
        gamma = dr[:, 0] * dr[:, 0] + dr[:, 1] * dr[:, 1] - y_r * y_r
        disc = np.sqrt(np.maximum(beta * beta - alpha * gamma, 0.0))
        lam[rnd] = np.where(y_r != 0.0, (-beta + np.copysign(disc, y_r)) / alpha, -beta / alpha)
    bev = ~rnd
    if bev.any():
        # Bevel lines: (Q - C)·B = Y·(B·N), perpendicular to the bisector.
        yb, db, Bb = yp[bev], d[bev], Bc[bev]
        den = yb[:, 0] * Bb[:, 0] + yb[:, 1] * Bb[:, 1]
        num = y[bev] * bc[bev] - (db[:, 0] * Bb[:, 0] + db[:, 1] * Bb[:, 1])
        lam[bev] = num / np.where(np.abs(den) < 1e-12, 1e-12, den)
    q = base[idx] + lam[:, None] * yp
    # joint-zone points lie within |Y| of the corner; guard near-degenerate intersections
    # (the same arithmetic, in the same order, as the compiled kernel: identical doubles)
    off = q - C
    dist = np.sqrt(off[:, 0] * off[:, 0] + off[:, 1] * off[:, 1])
    over = dist > np.abs(y)
    if over.any():
        q[over] = C[over] + off[over] * np.abs(y[over])[:, None] / dist[over][:, None]
    return idx, q


def naive(bp: BendPath, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """The naive method (paper, Fig. 9b): offset along interpolated vertex normals.

    Kept as the baseline that folds; not used for drawing.
    """
    j, xi = bp.locate(np.asarray(X, dtype=np.float64))
    xc = np.clip(xi, 0.0, 1.0)[:, None]
    n = (1.0 - xc) * bp.B[j] + xc * bp.B[j + 1]
    n /= np.maximum(np.hypot(n[:, 0], n[:, 1]), 1e-300)[:, None]
    base = bp.points[j] + (np.asarray(X) - bp.S[j])[:, None] * bp.T[j]
    naive_points: np.ndarray = base + np.asarray(Y)[:, None] * n
    return naive_points
