"""Smooth curves through given points: centripetal Catmull–Rom as cubic Béziers."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from skeletal.arrays import FloatArray
from skeletal.geometry.path import CUBIC, Subpath


def smooth_through(points: npt.ArrayLike, closed: bool = False) -> Subpath:
    """A C1 piecewise cubic through every point of ``points`` (``(n, 2)``, n ≥ 1).

    Centripetal Catmull–Rom (knot steps ``sqrt(chord)``; no cusps or
    self-intersections within a segment) converted to Bézier form; the curve is
    C1 in the knot parameter, so G1 on the page. Consecutive duplicate points
    (and, if closed, a last point equal to the first) are removed first. At an
    open end the tangent is the neighbouring node's tangent mirrored in the
    end chord (the end segment is symmetric, like a circular arc). One point
    gives a subpath without segments, two points straight LINE segments.
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(p) == 0:
        raise ValueError("smooth_through needs at least one point")
    keep = np.ones(len(p), bool)
    keep[1:] = np.any(p[1:] != p[:-1], axis=1)
    p = p[keep]
    if closed and len(p) > 1 and np.array_equal(p[0], p[-1]):
        p = p[:-1]
    if len(p) < 3:
        return Subpath.polyline(p, closed=closed and len(p) > 1)

    if closed:
        nodes = np.vstack([p, p[:1]])
        chord = nodes[1:] - nodes[:-1]  # chord i: p_i -> p_{i+1}, wrapping
        d = np.sqrt(np.linalg.norm(chord, axis=1))
        v = _node_tangents(np.roll(chord, 1, axis=0), chord, np.roll(d, 1), d)
        v_out, v_in = v, np.roll(v, -1, axis=0)
    else:
        nodes = p
        chord = p[1:] - p[:-1]
        d = np.sqrt(np.linalg.norm(chord, axis=1))
        inner = _node_tangents(chord[:-1], chord[1:], d[:-1], d[1:])
        v = np.vstack([_mirror(inner[0], chord[0]), inner, _mirror(inner[-1], chord[-1])])
        v_out, v_in = v[:-1], v[1:]
    c1 = nodes[:-1] + v_out * (d[:, None] / 3.0)
    c2 = nodes[1:] - v_in * (d[:, None] / 3.0)
    ctrl = np.stack([c1, c2, nodes[1:]], axis=1)
    return Subpath(nodes[0], np.full(len(ctrl), CUBIC, np.int8), ctrl, closed)


def _node_tangents(before: FloatArray, after: FloatArray, d0: FloatArray,
                   d1: FloatArray) -> FloatArray:
    """Catmull–Rom tangents (per unit knot) at nodes between chords ``before`` and ``after``.

    With knot steps ``d0``, ``d1``: ``(P1-P0)/d0 - (P2-P0)/(d0+d1) + (P2-P1)/d1``,
    the derivative of the Barry–Goldman pyramid at the node.
    """
    k0, k1 = d0[:, None], d1[:, None]
    tangents: FloatArray = before / k0 - (before + after) / (k0 + k1) + after / k1
    return tangents


def _mirror(v: np.ndarray, chord: np.ndarray) -> np.ndarray:
    """``v`` reflected in the line of ``chord`` (keeps the along-chord part)."""
    u = chord / np.linalg.norm(chord)
    mirrored: FloatArray = 2.0 * np.dot(v, u) * u - v
    return mirrored
