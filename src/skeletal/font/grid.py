"""Outlines put on the integer grid with the least change of shape (font units).

Rounding every coordinate to the nearest integer moves an edge by about a
quarter of a unit on average, which is a percent of the area of a 50-unit
stem. Here the choice between the integers either side of each coordinate
is made for the shape instead:

- an on-curve point takes the corner of its grid cell (floor or ceiling of
  each coordinate) that moves it least *across* its incoming and outgoing
  directions (a point sliding along a smooth curve or a straight edge
  leaves the shape as it is); at a corner both directions count, so it
  rounds to its nearest grid point;
- a curve's off-curve points (a cubic's two, or a TrueType quadratic
  spline's), its ends placed, take the floor/ceiling combination that
  minimises the squared normal deviation of the curve from the original,
  summed at ``_SAMPLES`` parameters of each piece (after a continuous
  least-squares correction for the moved ends); near-flat splines keep their
  nearest integers (``_FLAT``).

Every coordinate stays within one unit of the original (an on-curve point
within ``√2``); a small penalty on the whole displacement (``_SLIDE``) keeps
choices near the original where directions do not decide.
"""

from __future__ import annotations

import numpy as np

#: Weight of the whole squared displacement beside the squared normal one.
_SLIDE = 0.05
#: A quadratic spline of three or more off-curve points whose normals all lie within
#: ``arccos(_FLAT)`` (3.6°) of an axis keeps its nearest integers: a least-squares
#: mix of floors and ceilings would make a near-flat edge wobble across the grid.
_FLAT = 0.998
_FLAT_FROM = 3  # off-curve points
#: Curve parameters at which the normal deviation of a cubic is measured.
_SAMPLES = np.linspace(0.0, 1.0, 17)
#: The four floor/ceiling choices of a point (and the 16 of two points).
_CORNERS = np.array([[0, 0], [1, 0], [0, 1], [1, 1]], dtype=np.float64)
_PAIRS = np.array([[a, b] for a in _CORNERS for b in _CORNERS])  # (16, 2, 2)


def snap_ring(cubics: np.ndarray, is_line: np.ndarray) -> np.ndarray:
    """The closed ring of segments ``cubics`` ``(n, 4, 2)`` (segment ``k`` ends where
    ``k + 1`` starts; ``is_line`` ``(n,)`` marks straight ones) on the integer grid,
    as ``(n, 4, 2)`` integer-valued floats; lines keep their thirds as controls."""
    cubics = np.asarray(cubics, dtype=np.float64)
    is_line = np.asarray(is_line, dtype=bool)
    nodes = snap_nodes(cubics[:, 0], _out_tangents(cubics), _in_tangents(cubics))
    ends = np.roll(nodes, -1, axis=0)
    out = np.empty_like(cubics)
    out[:, 0], out[:, 3] = nodes, ends
    out[:, 1] = np.rint(nodes + (ends - nodes) / 3.0)
    out[:, 2] = np.rint(nodes + 2.0 * (ends - nodes) / 3.0)
    curved = np.flatnonzero(~is_line)
    if len(curved):
        out[curved, 1:3] = _snap_controls(cubics[curved], nodes[curved], ends[curved])
    return out


def snap_polygon(points: np.ndarray) -> np.ndarray:
    """A closed polygon's vertices ``(m, 2)`` on the integer grid (see :func:`snap_nodes`)."""
    p = np.asarray(points, dtype=np.float64)
    return snap_nodes(p, np.roll(p, -1, axis=0) - p, p - np.roll(p, 1, axis=0))


def snap_nodes(p: np.ndarray, t_out: np.ndarray, t_in: np.ndarray) -> np.ndarray:
    """Integer points for ``p`` ``(m, 2)``, each the grid-cell corner that moves it least
    across its directions ``t_out`` and ``t_in`` (any length; zero ones are ignored)."""
    cand = _cell(p[:, None, :], _CORNERS[None])  # (m, 4, 2)
    d = cand - p[:, None, :]
    cost = _SLIDE * np.einsum("mcj,mcj->mc", d, d)
    for t in (t_out, t_in):
        n = _unit(np.stack([-t[:, 1], t[:, 0]], axis=1))
        cost = cost + np.einsum("mcj,mj->mc", d, n) ** 2
    best = np.argmin(cost, axis=1)
    return cand[np.arange(len(p)), best]


def snap_quadratic(curves: list[np.ndarray], a: np.ndarray, b: np.ndarray) -> list[np.ndarray]:
    """Integer off-curve points of quadratic splines (TrueType: the on-curve points
    between off-curve ones are implied midpoints) whose ends moved to ``a``, ``b``
    ``(k, 2)``; ``curves[i]`` is spline ``i`` as ``[start, off_1, …, off_m, end]``."""
    out: list[np.ndarray] = [np.empty((0, 2))] * len(curves)
    sizes = np.array([len(c) - 2 for c in curves])
    for m in np.unique(sizes):
        group = np.flatnonzero(sizes == m)
        pts = np.array([curves[i] for i in group], dtype=np.float64)
        snapped = _snap_offcurves(_spline_weights(int(m)), pts, a[group], b[group])
        for i, q in zip(group, snapped, strict=True):
            out[i] = q
    return out


def _snap_controls(cubics: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Integer off-curve points ``(k, 2, 2)`` for cubics whose ends moved to ``a``, ``b``."""
    t = _SAMPLES
    w = np.stack([(1 - t) ** 3, 3 * t * (1 - t) ** 2, 3 * t ** 2 * (1 - t), t ** 3], axis=1)
    dw = np.stack([-3 * (1 - t) ** 2, 3 * (1 - t) * (1 - 3 * t), 3 * t * (2 - 3 * t),
                   3 * t ** 2], axis=1)
    return _snap_offcurves((w, dw), cubics, a, b)


def _spline_weights(m: int) -> tuple[np.ndarray, np.ndarray]:
    """Weights ``(S, m + 2)`` of a quadratic spline's points ``[start, off_1…off_m, end]``
    in its samples and in their derivatives (per piece parameter)."""
    t = _SAMPLES[:-1] if m > 1 else _SAMPLES
    s = 1 - t
    rows, drows = [], []
    for j in range(1, m + 1):  # piece j: from its start over off_j to its end
        w, dw = np.zeros((len(t), m + 2)), np.zeros((len(t), m + 2))
        w[:, j], dw[:, j] = 2 * t * s, 2 - 4 * t
        # the start is the spline's start or the midpoint of off_(j-1) and off_j
        for col in ((0,) if j == 1 else (j - 1, j)):
            share = 1.0 if j == 1 else 0.5
            w[:, col] += share * s * s
            dw[:, col] += share * -2 * s
        # the end is the spline's end or the midpoint of off_j and off_(j+1)
        for col in ((m + 1,) if j == m else (j, j + 1)):
            share = 1.0 if j == m else 0.5
            w[:, col] += share * t * t
            dw[:, col] += share * 2 * t
        rows.append(w)
        drows.append(dw)
    return np.vstack(rows), np.vstack(drows)


def _snap_offcurves(weights: tuple[np.ndarray, np.ndarray], pts: np.ndarray, a: np.ndarray,
                    b: np.ndarray) -> np.ndarray:
    """Integer off-curve points ``(g, m, 2)`` of ``g`` curves ``pts`` ``(g, m + 2, 2)`` —
    each a fixed linear combination (``weights``: samples and derivatives) of its ends
    and ``m`` off-curve points — whose ends moved to ``a``, ``b``: a least-squares
    correction of the normal deviation, then the best floor/ceiling choice (every
    combination for ``m ≤ 2``, else each point in turn, twice over)."""
    w, dw = weights
    g, m = len(pts), pts.shape[1] - 2
    tangent = np.einsum("si,gij->gsj", dw, pts)
    chord = (pts[:, -1] - pts[:, 0])[:, None, :]
    tangent = np.where(np.linalg.norm(tangent, axis=2, keepdims=True) > 1e-9, tangent, chord)
    n = _unit(np.stack([-tangent[..., 1], tangent[..., 0]], axis=2))  # (g, S, 2)
    # normal deviation = rows · δ + fixed, δ = the off-curve points' moves (x1, y1, …)
    rows = (w[None, :, 1:-1, None] * n[:, :, None, :]).reshape(g, len(w), 2 * m)
    fixed = np.einsum("gsj,gsj->gs", n, w[None, :, :1] * (a - pts[:, 0])[:, None, :]
                      + w[None, :, -1:] * (b - pts[:, -1])[:, None, :])
    gram = np.einsum("gsi,gsj->gij", rows, rows) + _SLIDE * np.eye(2 * m)
    rhs = -np.einsum("gsi,gs->gi", rows, fixed)
    ideal = pts[:, 1:-1] + np.linalg.solve(gram, rhs[..., None])[..., 0].reshape(g, m, 2)

    def cost(cand):  # (g, c, m, 2) → (g, c)
        delta = (cand - pts[:, None, 1:-1]).reshape(g, cand.shape[1], 2 * m)
        dev = np.einsum("gsi,gci->gcs", rows, delta) + fixed[:, None, :]
        return np.einsum("gcs,gcs->gc", dev, dev) + _SLIDE * np.einsum("gci,gci->gc", delta,
                                                                        delta)

    flat = np.all(np.abs(n).max(axis=2) > _FLAT, axis=1) & (m >= _FLAT_FROM)
    if m <= 2:
        corners = _PAIRS if m == 2 else _CORNERS[:, None, :]
        cand = _cell(ideal[:, None], corners[None])
        best = cand[np.arange(g), np.argmin(cost(cand), axis=1)]
    else:
        best = np.rint(ideal)
        for _ in range(2):
            for i in range(m):
                cand = np.repeat(best[:, None], 4, axis=1)
                cand[:, :, i] = _cell(ideal[:, None, i], _CORNERS[None])
                best = cand[np.arange(g), np.argmin(cost(cand), axis=1)]
    return np.where(flat[:, None, None], np.rint(pts[:, 1:-1]), best)


def _cell(x: np.ndarray, corner: np.ndarray) -> np.ndarray:
    """The corners of the grid cells of ``x``: floor where ``corner`` is 0, ceiling where 1."""
    lo = np.floor(x)
    return lo + corner * (np.ceil(x) - lo)


def _out_tangents(c: np.ndarray) -> np.ndarray:
    """Directions leaving each segment's start: to the first control that differs."""
    return _first_differing(c[:, 0], (c[:, 1], c[:, 2], c[:, 3]))


def _in_tangents(c: np.ndarray) -> np.ndarray:
    """Directions arriving at each segment's start (the end of the previous segment)."""
    prev = np.roll(c, 1, axis=0)
    return -_first_differing(prev[:, 3], (prev[:, 2], prev[:, 1], prev[:, 0]))


def _first_differing(origin: np.ndarray, towards: tuple) -> np.ndarray:
    out = np.zeros_like(origin)
    for q in reversed(towards):
        d = q - origin
        out = np.where(np.linalg.norm(d, axis=1, keepdims=True) > 1e-9, d, out)
    return out


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 1e-12)
