"""Pieces that refinement need not test: a closed-form bound on how far a straight piece's
bent midpoint can lie from the middle of its bent chord.

Within one segment ``j`` of the flattened path, away from its clamps and joint
zones, the skeletal kernel (:func:`skeletal.deform.bend.bend`) maps a sheared
straight-frame point ``(x, y)`` to ``P + (x − S)·T + y·W(ξ)``, ``ξ = (x − S)/L``,
``W = ((1−ξ)·B₀ + ξ·B₁)/D``, ``D = (1−ξ)·b₀ + ξ·b₁``. Along a straight piece
``x``, ``y`` and ``ξ`` are linear in the piece's parameter, so its image ``c`` has

    c'' = 2·y'·ξ'·W' + y·ξ'²·W'',  W' = C/D²,  W'' = −2·C·(b₁ − b₀)/D³,
    C = b₀·B₁ − b₁·B₀,

and its midpoint lies within ``max|c''|/8`` of the middle of its chord. A piece
whose bound (plus an allowance for the rounding of the test itself) is within the
tolerance passes :func:`skeletal.deform.refine.refine`'s halving test for
certain, so its midpoint need not be mapped: the output is the same, point for
point. Pieces that may leave their segment, meet a clamp, lie on the convex side
of a bevel or round corner, or where ``D`` nearly vanishes get no bound
(infinity) and are tested as before.

The per-segment constants are one row each of :func:`segment_table` (made once per
framed path); :func:`chord_bounds` is the numpy twin of
:mod:`skeletal.deform.refine_bound_jit` (the same arithmetic in the same order).
"""

from __future__ import annotations

import weakref

import numpy as np

from skeletal.deform.bend import BEVEL, SMOOTH, BendPath

#: Columns of :func:`segment_table`: the ``x`` range a piece must lie in, the largest
#: ``|y|`` on each side free of clamps, ``a₁`` / ``a₀`` where the far / near vertex is a
#: bevel or round corner (else 0), ``1/L``, the two curvature factors, the rounding scales.
XLO, XHI, YPOS, YNEG, FAR, NEAR, INV_L, K1, K2, SC0, SC1, SC2 = range(12)
COLUMNS = 12
#: Relative margin kept from every clamp, and added to the bound.
REL = 1e-6
#: The rounding allowance, relative to the magnitudes the test's doubles reach.
ROUNDING = 1e-12
#: How far (relative to ``|S| + L``) a piece's end may lie past a smooth vertex: the
#: rounding of cuts placed on the vertex (the map is continuous there).
SPILL = 1e-13
#: ``D`` below this gets no bound (the kernel flattens offsets where ``D ≤ 1e-12``).
D_MIN = 1e-9

_TABLES: weakref.WeakKeyDictionary[BendPath, np.ndarray] = weakref.WeakKeyDictionary()


def segment_table(bp: BendPath) -> np.ndarray:
    """Per-segment constants of the bound ``(M, COLUMNS)`` (read-only, kept per path)."""
    table = _TABLES.get(bp)
    if table is None:
        table = _TABLES[bp] = _table(bp)
    return table


def _table(bp: BendPath) -> np.ndarray:
    S, L, B, joint = bp.S, bp.L, bp.B, bp.joint
    a0, b0, a1, b1 = bp.a0, bp.b0, bp.a1, bp.b1
    M = len(L)
    out = np.empty((M, COLUMNS))
    zone = joint >= BEVEL
    # a spill past a vertex lands in the neighbour, whose far end must not be a joint
    # zone's either
    zpad = np.concatenate([[False], zone, [False]])  # zpad[k + 1] is vertex k's
    lo_spill = (joint[:-1] == SMOOTH) & ~zpad[:M]
    hi_spill = (joint[1:] == SMOOTH) & ~zpad[3:]
    slack = SPILL * (np.abs(S[:-1]) + L)
    out[:, XLO] = S[:-1] - np.where(lo_spill, slack, 0.0)
    out[:, XHI] = S[1:] + np.where(hi_spill, slack, 0.0)
    mb = np.minimum(b0, b1)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        Dlow = mb - np.abs(b1 - b0) * (slack / L)
        c = a1 * b0 - a0 * b1
        fold = L * Dlow * mb / np.abs(c)
        out[:, YPOS] = np.minimum(np.minimum(bp.limit_pos[:-1], bp.limit_pos[1:]),
                                  np.where(c < 0.0, fold, np.inf)) * (1.0 - REL)
        out[:, YNEG] = np.minimum(np.minimum(bp.limit_neg[:-1], bp.limit_neg[1:]),
                                  np.where(c > 0.0, fold, np.inf)) * (1.0 - REL)
        out[:, FAR] = np.where(zone[1:], a1, 0.0)
        out[:, NEAR] = np.where(zone[:-1], a0, 0.0)
        Cn = np.hypot(B[1:, 0] * b0 - B[:-1, 0] * b1, B[1:, 1] * b0 - B[:-1, 1] * b1)
        out[:, INV_L] = 1.0 / L
        out[:, K1] = 2.0 * Cn / (Dlow * Dlow)
        out[:, K2] = 2.0 * Cn * np.abs(b1 - b0) / (Dlow * Dlow * Dlow)
        out[:, SC0] = np.abs(bp.points[:-1, 0]) + np.abs(bp.points[:-1, 1]) + L
        out[:, SC1] = 1.0 / Dlow
        out[:, SC2] = Cn / (Dlow * Dlow * L)
    finite = [XLO, XHI, FAR, NEAR, INV_L, K1, K2, SC0, SC1, SC2]
    off = (~(Dlow > D_MIN) | ~np.isfinite(out[:, finite]).all(axis=1)
           | np.isnan(out[:, [YPOS, YNEG]]).any(axis=1))
    out[off, XLO], out[off, XHI] = np.inf, -np.inf
    out.setflags(write=False)
    return out


def chord_bounds(bp: BendPath, table: np.ndarray, sin_phi: float, cos_phi: float,
                 a: np.ndarray, b: np.ndarray, ce: np.ndarray, c0: np.ndarray,
                 c1: np.ndarray) -> np.ndarray:
    """For pieces ``c0..c1`` (fractions) of edges ``ce`` (rows ``a[ce] → b[ce]``: straight-frame
    ``X``, ``Y``, …, rigid correction in columns 3:5 where present), a bound (page units)
    on the distance the refinement test measures between the bent midpoint and the
    middle of the bent chord; infinity where none is known. ``table`` is
    :func:`segment_table` of ``bp``."""
    x0, y0 = _sheared(a, b, ce, c0, sin_phi, cos_phi)
    x1, y1 = _sheared(a, b, ce, c1, sin_phi, cos_phi)
    j = np.clip(np.searchsorted(bp.S, 0.5 * (x0 + x1), side="right") - 1, 0, len(bp.L) - 1)
    row = table[j]
    ypos = np.maximum(np.maximum(y0, y1), 0.0)
    yneg = np.maximum(np.maximum(-y0, -y1), 0.0)
    ok = ((np.minimum(x0, x1) >= row[:, XLO]) & (np.maximum(x0, x1) <= row[:, XHI])
          & (ypos <= row[:, YPOS]) & (yneg <= row[:, YNEG])
          & ~((y0 * row[:, FAR] > 0.0) | (y1 * row[:, FAR] > 0.0))
          & ~((y0 * row[:, NEAR] < 0.0) | (y1 * row[:, NEAR] < 0.0)))
    ade = np.abs(x1 - x0) * row[:, INV_L]
    dy = np.abs(y1 - y0)
    ym = np.maximum(ypos, yneg)
    with np.errstate(invalid="ignore", over="ignore"):
        curv = row[:, K1] * dy * ade + row[:, K2] * ym * ade * ade
        scale = (row[:, SC0] + ym * row[:, SC1]
                 + (np.abs(x0) + np.abs(x1)) * (1.0 + ym * row[:, SC2]) + _rigid_size(a, b, ce))
        bound = 0.125 * curv * (1.0 + REL) + ROUNDING * scale
    return np.where(ok & np.isfinite(bound), bound, np.inf)


def _sheared(a: np.ndarray, b: np.ndarray, ce: np.ndarray, t: np.ndarray, sin_phi: float,
             cos_phi: float) -> tuple[np.ndarray, np.ndarray]:
    """Sheared ``x``, ``y`` of the rows at fractions ``t`` of edges ``ce``, as the page map
    computes them (the lerp of :func:`skeletal.deform.refine._at`, then the shear)."""
    X = a[ce, 0] + t * (b[ce, 0] - a[ce, 0])
    Y = a[ce, 1] + t * (b[ce, 1] - a[ce, 1])
    return X + Y * sin_phi, Y * cos_phi


def _rigid_size(a: np.ndarray, b: np.ndarray, ce: np.ndarray) -> np.ndarray | float:
    """The largest rigid correction (columns 3:5) at either end of each edge ``ce``."""
    if a.shape[1] < 5:
        return 0.0
    size: np.ndarray = np.maximum(np.maximum(np.abs(a[ce, 3]), np.abs(a[ce, 4])),
                                  np.maximum(np.abs(b[ce, 3]), np.abs(b[ce, 4])))
    return size
