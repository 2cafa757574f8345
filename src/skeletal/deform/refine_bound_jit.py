"""Optional compiled (numba) twin of :func:`skeletal.deform.refine_bound.chord_bounds`: the
filter the fused refinement (:mod:`skeletal.deform.refine_fused`) runs before each
halving round, one piece at a time (the same arithmetic in the same order, no
fast-math: the same doubles)."""

from __future__ import annotations

from typing import Any

import numba
import numpy as np

from skeletal.deform.refine_bound import (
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
