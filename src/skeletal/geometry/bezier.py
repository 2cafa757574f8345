"""Cubic Bézier kernels, vectorised over many curves.

A batch of cubics is an ``(n, 4, 2)`` float64 array of control points
``p0, p1, p2, p3``. A parameter array ``t`` is ``(n,)`` (one value per curve),
``(n, k)`` or ``(1, k)`` (k values per curve) or a scalar; results have shape
``broadcast(t).shape + (2,)`` in the units of the control points.
"""

from __future__ import annotations

import functools
import os
import types

import numpy as np
import numpy.typing as npt

from skeletal.arrays import FloatArray, IntArray
from skeletal.compiled import NO_JIT, use_compiled

#: The most pieces :func:`uniform_piece_counts` gives a cubic.
MAX_PIECES = float(2**40)
#: Cubic count from which :func:`end_directions` runs compiled before numba is loaded
#: (:func:`skeletal.compiled.use_compiled`; the same doubles either way).
JIT_MIN_CUBICS = 20_000


def _prepare(cubics: npt.ArrayLike, t: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Control points reshaped to broadcast against ``t[..., None]``."""
    c = np.asarray(cubics, dtype=np.float64)
    if c.ndim != 3 or c.shape[1:] != (4, 2):
        raise ValueError(f"cubics must have shape (n, 4, 2), got {c.shape}")
    t = np.asarray(t, dtype=np.float64)
    if t.ndim == 0:
        t = np.broadcast_to(t, (len(c),))
    p = c.reshape((len(c),) + (1,) * (t.ndim - 1) + (4, 2))
    return p, t[..., None]


def cubic_points(cubics: npt.ArrayLike, t: npt.ArrayLike) -> FloatArray:
    """Points ``B(t)`` (Bernstein form; exact ``p0`` at ``t = 0`` and ``p3`` at ``t = 1``)."""
    p, t = _prepare(cubics, t)
    s = 1.0 - t
    return ((s * s * s) * p[..., 0, :] + (3.0 * s * s * t) * p[..., 1, :]
            + (3.0 * s * t * t) * p[..., 2, :] + (t * t * t) * p[..., 3, :])


def cubic_derivative(cubics: npt.ArrayLike, t: npt.ArrayLike) -> FloatArray:
    """First derivatives ``B'(t)`` (coordinate units per unit of ``t``)."""
    p, t = _prepare(cubics, t)
    s = 1.0 - t
    d0 = p[..., 1, :] - p[..., 0, :]
    d1 = p[..., 2, :] - p[..., 1, :]
    d2 = p[..., 3, :] - p[..., 2, :]
    return 3.0 * ((s * s) * d0 + (2.0 * s * t) * d1 + (t * t) * d2)


def cubic_second_derivative(cubics: npt.ArrayLike, t: npt.ArrayLike) -> FloatArray:
    """Second derivatives ``B''(t)``, linear in ``t``."""
    p, t = _prepare(cubics, t)
    a = p[..., 0, :] - 2.0 * p[..., 1, :] + p[..., 2, :]
    b = p[..., 1, :] - 2.0 * p[..., 2, :] + p[..., 3, :]
    return 6.0 * ((1.0 - t) * a + t * b)


def cubic_split(cubics: npt.ArrayLike, t: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    """De Casteljau split at ``t`` (``(n,)`` or scalar): ``(left, right)``, each ``(n, 4, 2)``.

    ``left`` covers ``[0, t]`` and ``right`` ``[t, 1]``, both reparametrised to
    ``[0, 1]``; they share the split point exactly.
    """
    c = np.asarray(cubics, dtype=np.float64)
    t = np.broadcast_to(np.asarray(t, dtype=np.float64), (len(c),))[:, None]
    p0, p1, p2, p3 = c[:, 0], c[:, 1], c[:, 2], c[:, 3]
    a = p0 + t * (p1 - p0)
    b = p1 + t * (p2 - p1)
    e = p2 + t * (p3 - p2)
    ab = a + t * (b - a)
    be = b + t * (e - b)
    m = ab + t * (be - ab)
    return np.stack([p0, a, ab, m], axis=1), np.stack([m, be, e, p3], axis=1)


def second_derivative_bound(cubics: npt.ArrayLike) -> FloatArray:
    """``(n,)`` upper bounds of ``max |B''(t)|`` over ``[0, 1]``.

    ``B''`` is the linear interpolation of ``6(p0 - 2p1 + p2)`` and
    ``6(p1 - 2p2 + p3)``, so its norm is at most the larger of the two.
    """
    c = np.asarray(cubics, dtype=np.float64)
    a = np.linalg.norm(c[:, 0] - 2.0 * c[:, 1] + c[:, 2], axis=-1)
    b = np.linalg.norm(c[:, 1] - 2.0 * c[:, 2] + c[:, 3], axis=-1)
    bound: FloatArray = 6.0 * np.maximum(a, b)
    return bound


def uniform_piece_counts(cubics: npt.ArrayLike, tolerance: float) -> IntArray:
    """Pieces per cubic so that uniform subdivision is within ``tolerance`` of the curve.

    On a parameter interval of width ``h`` the chord deviates from the curve by
    at most ``h² max|B''| / 8`` (both ways: every curve point is that close to
    the chord and every chord point to the curve), so
    ``n = ceil(sqrt(max|B''| / (8 tolerance)))`` pieces suffice. At least 1;
    counts beyond ``2**40`` (or overflowing) are clipped there.
    """
    with np.errstate(over="ignore", invalid="ignore"):
        bound = second_derivative_bound(cubics)
        n = np.ceil(np.sqrt(bound / (8.0 * tolerance)) * (1.0 + 1e-12))
    n = np.where(np.isfinite(n), n, MAX_PIECES)
    return np.clip(n, 1.0, MAX_PIECES).astype(np.int64)


def end_directions(cubics: npt.ArrayLike, eps: float) -> tuple[FloatArray, FloatArray]:
    """Unit tangent directions ``(start, end)``, each ``(n, 2)``.

    The direction is the first control-point difference longer than ``eps``
    (``p1-p0``, else ``p2-p0``, else ``p3-p0`` at the start; ``p3-p2``, else
    ``p3-p1``, else ``p3-p0`` at the end): the first non-vanishing derivative.
    A curve with all points within ``eps`` gets a zero vector.
    """
    c = np.asarray(cubics, dtype=np.float64)
    if c.ndim == 3 and c.shape[1:] == (4, 2) and use_compiled(len(c), JIT_MIN_CUBICS):
        jit = _compiled()
        if jit is not None:
            ends: tuple[FloatArray, FloatArray] = jit.end_directions(
                np.ascontiguousarray(c), float(eps))
            return ends
    start = _first_long(np.stack([c[:, 1] - c[:, 0], c[:, 2] - c[:, 0], c[:, 3] - c[:, 0]], 1), eps)
    end = _first_long(np.stack([c[:, 3] - c[:, 2], c[:, 3] - c[:, 1], c[:, 3] - c[:, 0]], 1), eps)
    return start, end


def _first_long(cands: FloatArray, eps: float) -> FloatArray:
    """Of ``(n, 3, 2)`` candidate vectors, the first longer than ``eps``, normalised."""
    length = np.linalg.norm(cands, axis=-1)
    long = length > eps
    idx = np.argmax(long, axis=1)
    rows = np.arange(len(cands))
    v: FloatArray = cands[rows, idx]
    L = length[rows, idx]
    ok = long[rows, idx]
    out = np.zeros_like(v)
    out[ok] = v[ok] / L[ok, None]
    return out


@functools.cache
def _compiled() -> types.ModuleType | None:
    """The compiled loops (:mod:`skeletal.geometry.flatten_jit`), if numba is installed."""
    if os.environ.get(NO_JIT):
        return None
    try:
        from skeletal.geometry import flatten_jit
    except ImportError:
        return None
    return flatten_jit
