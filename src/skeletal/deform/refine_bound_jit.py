"""Optional compiled (numba) twin of :func:`skeletal.deform.refine_bound.chord_bounds`: the
filter the fused refinement (:mod:`skeletal.deform.refine_fused`) runs before each
halving round, one piece at a time (the same arithmetic in the same order, no
fast-math: the same doubles)."""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np

from skeletal.deform.bend import BEVEL, SMOOTH
from skeletal.deform.refine_bound import (
    D_MIN,
    FAR,
    INV_L,
    K1,
    K2,
    NEAR,
    REL,
    ROUNDING,
    SC0,
    SC1,
    SC2,
    SPILL,
    XHI,
    XLO,
    YNEG,
    YPOS,
)
from skeletal.deform.refine_jit import _searched, ints

_jit = numba.njit(cache=True, fastmath=False, nogil=True, error_model="numpy")


@_jit
def uncertain(ce: np.ndarray, c0: np.ndarray, c1: np.ndarray, a: np.ndarray, b: np.ndarray,
              sin_phi: float, cos_phi: float, S: np.ndarray, table: np.ndarray,
              tolerance: float, sc: Any) -> np.ndarray:  # pragma: no cover
    """Indices of the pieces whose bound exceeds ``tolerance`` (those whose midpoint must be
    mapped and tested), in order; ``S`` is the path's arc lengths, ``table`` its
    :func:`~skeletal.deform.refine_bound.segment_table`."""
    n = ce.shape[0]
    out = ints(sc, n)
    M = table.shape[0]
    rigid_cols = a.shape[1] >= 5
    k, guess = 0, 0
    for i in range(n):
        e = ce[i]
        X0 = a[e, 0] + c0[i] * (b[e, 0] - a[e, 0])
        Y0 = a[e, 1] + c0[i] * (b[e, 1] - a[e, 1])
        X1 = a[e, 0] + c1[i] * (b[e, 0] - a[e, 0])
        Y1 = a[e, 1] + c1[i] * (b[e, 1] - a[e, 1])
        x0, y0 = X0 + Y0 * sin_phi, Y0 * cos_phi
        x1, y1 = X1 + Y1 * sin_phi, Y1 * cos_phi
        guess = _searched(S, 0.5 * (x0 + x1), True, guess)
        j = min(max(guess - 1, 0), M - 1)
        ypos = max(max(y0, y1), 0.0)
        yneg = max(max(-y0, -y1), 0.0)
        row = table[j]
        far, near = row[FAR], row[NEAR]
        ok = ((min(x0, x1) >= row[XLO]) & (max(x0, x1) <= row[XHI])
              & (ypos <= row[YPOS]) & (yneg <= row[YNEG])
              & (y0 * far <= 0.0) & (y1 * far <= 0.0)
              & (y0 * near >= 0.0) & (y1 * near >= 0.0))
        ade = abs(x1 - x0) * row[INV_L]
        dy = abs(y1 - y0)
        ym = max(ypos, yneg)
        curv = row[K1] * dy * ade + row[K2] * ym * ade * ade
        rigid = 0.0
        if rigid_cols:
            rigid = max(max(abs(a[e, 3]), abs(a[e, 4])), max(abs(b[e, 3]), abs(b[e, 4])))
        scale = (row[SC0] + ym * row[SC1]
                 + (abs(x0) + abs(x1)) * (1.0 + ym * row[SC2]) + rigid)
        bound = 0.125 * curv * (1.0 + REL) + ROUNDING * scale
        ok = ok & (bound <= tolerance)
        out[k] = i
        k += 1 - ok
    return out[:k]


@_jit
def table_rows(S: np.ndarray, L: np.ndarray, B: np.ndarray, joint: np.ndarray, a0: np.ndarray,
               b0: np.ndarray, a1: np.ndarray, b1: np.ndarray, lpos: np.ndarray,
               lneg: np.ndarray, P: np.ndarray, out: np.ndarray) -> None:  # pragma: no cover
    """:func:`skeletal.deform.refine_bound._table`'s rows into ``out`` ``(M, COLUMNS)``, one
    segment at a time (the same arithmetic)."""
    M = L.shape[0]
    for j in range(M):
        zl = j >= 1 and joint[j - 1] >= BEVEL
        zh = j + 2 <= M and joint[j + 2] >= BEVEL
        lo_spill = joint[j] == SMOOTH and not zl
        hi_spill = joint[j + 1] == SMOOTH and not zh
        slack = SPILL * (abs(S[j]) + L[j])
        out[j, XLO] = S[j] - (slack if lo_spill else 0.0)
        out[j, XHI] = S[j + 1] + (slack if hi_spill else 0.0)
        mb = min(b0[j], b1[j])
        Dlow = mb - abs(b1[j] - b0[j]) * (slack / L[j])
        c = a1[j] * b0[j] - a0[j] * b1[j]
        fold = L[j] * Dlow * mb / abs(c)
        out[j, YPOS] = min(min(lpos[j], lpos[j + 1]), fold if c < 0.0 else math.inf) * (1.0 - REL)
        out[j, YNEG] = min(min(lneg[j], lneg[j + 1]), fold if c > 0.0 else math.inf) * (1.0 - REL)
        out[j, FAR] = a1[j] if joint[j + 1] >= BEVEL else 0.0
        out[j, NEAR] = a0[j] if joint[j] >= BEVEL else 0.0
        Cn = math.hypot(B[j + 1, 0] * b0[j] - B[j, 0] * b1[j],
                        B[j + 1, 1] * b0[j] - B[j, 1] * b1[j])
        out[j, INV_L] = 1.0 / L[j]
        out[j, K1] = 2.0 * Cn / (Dlow * Dlow)
        out[j, K2] = 2.0 * Cn * abs(b1[j] - b0[j]) / (Dlow * Dlow * Dlow)
        out[j, SC0] = abs(P[j, 0]) + abs(P[j, 1]) + L[j]
        out[j, SC1] = 1.0 / Dlow
        out[j, SC2] = Cn / (Dlow * Dlow * L[j])
        off = not Dlow > D_MIN or math.isnan(out[j, YPOS]) or math.isnan(out[j, YNEG])
        for col in (XLO, XHI, FAR, NEAR, INV_L, K1, K2, SC0, SC1, SC2):
            off = off or not math.isfinite(out[j, col])
        if off:
            out[j, XLO], out[j, XHI] = math.inf, -math.inf
