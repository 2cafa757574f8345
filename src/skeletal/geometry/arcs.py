"""SVG elliptical arcs (implementation notes F.6) as cubic Bézier pieces.

Endpoint to centre parametrisation, out-of-range radii scaled up, a zero
radius gives a straight line, identical endpoints omit the arc; each arc is
split into equal-angle cubic pieces whose radial error is below
``ARC_RELATIVE_ERROR`` times its larger radius (see :func:`arc_piece_counts`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from skeletal.arrays import BoolArray, FloatArray, IntArray
from skeletal.geometry.path import CUBIC, LINE, line_ctrl

#: Radial error of an arc's cubic pieces, relative to the arc's larger radius.
ARC_RELATIVE_ERROR = 1e-9


def arc_error(angle: npt.ArrayLike) -> FloatArray:
    """Radial error, relative to the radius, of the standard cubic for a circular arc.

    The cubic with handles ``4/3 tan(angle/4)`` along the end tangents lies
    outside the circle by at most ``(2/27) sin⁶(angle/4) / cos²(angle/4)``
    (radii; e.g. 2.7e-4 for a quarter circle).
    """
    q = np.abs(np.asarray(angle, dtype=np.float64)) / 4.0
    error: FloatArray = (2.0 / 27.0) * np.sin(q) ** 6 / np.cos(q) ** 2
    return error


def arc_piece_counts(sweep: npt.ArrayLike,
                     relative_error: float = ARC_RELATIVE_ERROR) -> IntArray:
    """Fewest equal pieces of an arc of ``sweep`` radians with :func:`arc_error` ≤ the bound.

    Starts from the small-angle inverse ``angle ≈ 4 (27 e / 2)^(1/6)`` and
    corrects it against the exact formula. At least one piece.
    """
    angle = np.abs(np.asarray(sweep, dtype=np.float64))
    step = 4.0 * (13.5 * relative_error) ** (1.0 / 6.0)
    n = np.maximum(np.ceil(angle / step), 1.0)
    for _ in range(8):
        low = (n > 1) & (arc_error(angle / np.maximum(n - 1, 1)) <= relative_error)
        high = arc_error(angle / n) > relative_error
        if not (low.any() or high.any()):
            break
        n = n - low + high
    counts: IntArray = n.astype(np.int64)
    return counts


def arc_segments(p0: npt.ArrayLike, p1: npt.ArrayLike, rx: npt.ArrayLike, ry: npt.ArrayLike,
                 rotation: npt.ArrayLike, large_arc: npt.ArrayLike,
                 sweep: npt.ArrayLike) -> tuple[IntArray, FloatArray]:
    """Segments ``(kinds, ctrl)`` of SVG elliptical arcs (see :func:`arc_pieces`)."""
    kinds, ctrl, _ = arc_pieces(p0, p1, rx, ry, rotation, large_arc, sweep)
    return kinds, ctrl


def arc_pieces(p0: npt.ArrayLike, p1: npt.ArrayLike, rx: npt.ArrayLike, ry: npt.ArrayLike,
               rotation: npt.ArrayLike, large_arc: npt.ArrayLike,
               sweep: npt.ArrayLike) -> tuple[IntArray, FloatArray, IntArray]:
    """Segments ``(kinds, ctrl)`` of SVG elliptical arcs from ``p0`` to ``p1`` (``(k, 2)``),
    and the number of segments of each arc ``(k,)``.

    ``rx, ry`` radii (signs ignored), ``rotation`` in degrees, flags as booleans,
    all ``(k,)``. Arcs with identical endpoints yield nothing, a zero radius a
    LINE, others :func:`arc_piece_counts` CUBIC pieces in order; the last
    piece ends exactly at ``p1``.
    """
    a0 = np.asarray(p0, dtype=np.float64).reshape(-1, 2)
    a1 = np.asarray(p1, dtype=np.float64).reshape(-1, 2)
    rxa, rya = np.abs(np.asarray(rx, dtype=np.float64)), np.abs(np.asarray(ry, dtype=np.float64))
    phi = np.radians(np.asarray(rotation, dtype=np.float64))
    large, sw = np.asarray(large_arc, bool), np.asarray(sweep, bool)
    same = np.all(a0 == a1, axis=1)
    line = ~same & ((rxa == 0) | (rya == 0))
    arc = ~same & ~line
    e = _centre_form(a0[arc], a1[arc], rxa[arc], rya[arc], phi[arc], large[arc], sw[arc])
    pieces = arc_piece_counts(e.dtheta)
    counts = np.zeros(len(a0), np.int64)
    counts[line] = 1
    counts[arc] = pieces
    offsets = np.cumsum(counts) - counts
    kinds = np.full(int(counts.sum()), CUBIC, np.int8)
    ctrl = np.empty((len(kinds), 3, 2))
    kinds[offsets[line]] = LINE
    ctrl[offsets[line]] = line_ctrl(a0[line], a1[line])
    which = np.repeat(np.arange(len(pieces)), pieces)
    j = np.arange(len(which)) - (np.cumsum(pieces) - pieces)[which]
    ctrl[offsets[arc][which] + j] = _arc_cubics(e, a0[arc], a1[arc], pieces)
    kinds[offsets[arc][e.flat]] = LINE
    return kinds, ctrl, counts


class _CentreForm(NamedTuple):
    """Arcs in centre form (SVG F.6.5): rotation ``cos``/``sin``, radii ``rx``, ``ry``
    (scaled up where too small, F.6.6), centre ``cx``, ``cy``, start angle ``theta1``
    and signed sweep ``dtheta`` (radians; 0 for ``flat`` and ``bad`` arcs)."""

    cos: np.ndarray
    sin: np.ndarray
    rx: np.ndarray
    ry: np.ndarray
    cx: np.ndarray
    cy: np.ndarray
    theta1: np.ndarray
    dtheta: np.ndarray
    flat: np.ndarray  # a chord below the radii's precision: drawn as its chord
    bad: np.ndarray  # not finite: reported by the caller as out of range


def _centre_form(a0: FloatArray, a1: FloatArray, rxa: FloatArray, rya: FloatArray,
                 phi: FloatArray, large_arc: BoolArray, sw: BoolArray) -> _CentreForm:
    cos, sin = np.cos(phi), np.sin(phi)
    # F.6.5 step 1: the half chord in the ellipse's axes
    hx, hy = (a0[:, 0] - a1[:, 0]) / 2.0, (a0[:, 1] - a1[:, 1]) / 2.0
    x1, y1 = cos * hx + sin * hy, -sin * hx + cos * hy
    # F.6.6: radii too small to reach are scaled up to a half ellipse (Λ = root²)
    root = np.hypot(x1 / rxa, y1 / rya)
    grow = np.maximum(root, 1.0)
    rxa, rya = rxa * grow, rya * grow
    a, b = x1 / rxa, y1 / rya  # the half chord in unit-circle coordinates
    # F.6.5 step 2: the centre. The radicand (rx²ry² - rx²y1² - ry²x1²)/(rx²y1² + ry²x1²)
    # is 1/Λ - 1; in this form every intermediate stays bounded by the radii.
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        coef = np.sqrt(np.maximum((1.0 - root) * (1.0 + root), 0.0)) / root
    coef *= np.where(large_arc != sw, 1.0, -1.0)
    cxp, cyp = coef * b * rxa, -coef * a * rya
    cx = cos * cxp - sin * cyp + (a0[:, 0] + a1[:, 0]) / 2.0
    cy = sin * cxp + cos * cyp + (a0[:, 1] + a1[:, 1]) / 2.0
    # F.6.5 steps 3-4: start angle and sweep
    ux, uy = a - coef * b, b + coef * a
    vx, vy = -a - coef * b, -b + coef * a
    theta1 = np.arctan2(uy, ux)
    dtheta = np.arctan2(ux * vy - uy * vx, ux * vx + uy * vy)
    dtheta = np.where(~sw & (dtheta > 0), dtheta - 2.0 * np.pi, dtheta)
    dtheta = np.where(sw & (dtheta < 0), dtheta + 2.0 * np.pi, dtheta)
    flat = (root == 0) & ~large_arc
    bad = ~(np.isfinite(dtheta) & np.isfinite(cx) & np.isfinite(cy)
            & np.isfinite(rxa) & np.isfinite(rya)) & ~flat
    dtheta[bad | flat] = 0.0
    return _CentreForm(cos, sin, rxa, rya, cx, cy, theta1, dtheta, flat, bad)


def _arc_cubics(e: _CentreForm, a0: FloatArray, a1: FloatArray, pieces: IntArray) -> FloatArray:
    """Control points ``(n, 3, 2)`` of the cubic pieces of every arc, in order; each arc
    ends exactly at its ``a1``."""
    which = np.repeat(np.arange(len(pieces)), pieces)
    first = np.cumsum(pieces) - pieces
    j = np.arange(len(which)) - first[which]
    step = (e.dtheta / pieces)[which]
    b0 = e.theta1[which] + step * j
    b1 = b0 + step
    k = (4.0 / 3.0) * np.tan(step / 4.0)
    c, s = e.cos[which], e.sin[which]
    rx_w, ry_w = e.rx[which], e.ry[which]

    def page(vx: FloatArray, vy: FloatArray) -> FloatArray:
        """A unit-circle vector through the ellipse's axes and rotation."""
        ex, ey = vx * rx_w, vy * ry_w
        out: FloatArray = np.stack([c * ex - s * ey, s * ex + c * ey], axis=-1)
        return out

    ends = page(np.cos(b1), np.sin(b1)) + np.stack([e.cx, e.cy], axis=-1)[which]
    ends[first + pieces - 1] = a1
    starts = np.roll(ends, 1, axis=0)
    starts[first] = a0
    # handles are offsets from the piece's own end points: no cancellation for huge radii
    c1 = starts + k[:, None] * page(-np.sin(b0), np.cos(b0))
    c2 = ends - k[:, None] * page(-np.sin(b1), np.cos(b1))
    pts = np.stack([c1, c2, ends], axis=1)
    pts[e.flat[which]] = line_ctrl(a0[e.flat], a1[e.flat])
    pts[e.bad[which]] = np.nan  # reported by the caller as out of range
    return pts
