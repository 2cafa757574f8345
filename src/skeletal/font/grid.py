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
- a cubic's two off-curve points, its ends placed, take the floor/ceiling
  combination that minimises the squared normal deviation of the curve
  from the original, summed at ``_SAMPLES`` parameters (after a continuous
  least-squares correction for the moved ends).

Every coordinate stays within one unit of the original (an on-curve point
within ``√2``); a small penalty on the whole displacement (``_SLIDE``) keeps
choices near the original where directions do not decide.
"""

from __future__ import annotations

import numpy as np

#: Weight of the whole squared displacement beside the squared normal one.
_SLIDE = 0.05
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


def _snap_controls(cubics: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Integer off-curve points ``(k, 2, 2)`` for cubics whose ends moved to ``a``, ``b``."""
    t = _SAMPLES
    w = np.stack([(1 - t) ** 3, 3 * t * (1 - t) ** 2, 3 * t ** 2 * (1 - t), t ** 3], axis=1)
    dw = np.stack([-3 * (1 - t) ** 2, 3 * (1 - t) * (1 - 3 * t), 3 * t * (2 - 3 * t),
                   3 * t ** 2], axis=1)
    tangent = np.einsum("si,kij->ksj", dw, cubics)
    chord = (cubics[:, 3] - cubics[:, 0])[:, None, :]
    tangent = np.where(np.linalg.norm(tangent, axis=2, keepdims=True) > 1e-9, tangent, chord)
    n = _unit(np.stack([-tangent[..., 1], tangent[..., 0]], axis=2))  # (k, s, 2)
    # normal deviation = rows · δ + fixed, δ = the controls' moves (x1, y1, x2, y2)
    rows = np.concatenate([w[None, :, 1:2] * n, w[None, :, 2:3] * n], axis=2)  # (k, s, 4)
    fixed = np.einsum("ksj,ksj->ks", n, w[None, :, :1] * (a - cubics[:, 0])[:, None, :]
                      + w[None, :, 3:] * (b - cubics[:, 3])[:, None, :])
    gram = np.einsum("ksi,ksj->kij", rows, rows) + _SLIDE * np.eye(4)
    rhs = -np.einsum("ksi,ks->ki", rows, fixed)
    ideal = cubics[:, 1:3].reshape(-1, 4) + np.linalg.solve(gram, rhs[..., None])[..., 0]
    cand = _cell(ideal.reshape(-1, 1, 2, 2), _PAIRS[None])  # (k, 16, 2, 2)
    delta = (cand - cubics[:, None, 1:3]).reshape(len(cubics), 16, 4)
    dev = np.einsum("ksi,kci->kcs", rows, delta) + fixed[:, None, :]
    cost = np.einsum("kcs,kcs->kc", dev, dev) + _SLIDE * np.einsum("kci,kci->kc", delta, delta)
    return cand[np.arange(len(cubics)), np.argmin(cost, axis=1)]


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
