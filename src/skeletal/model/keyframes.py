"""Keyframes solved into anchor chains (paper, end of "Anchoring Mechanism"; DESIGN §2.5).

A definition gives its flesh at Δ = 0 and the same flesh (same shapes, same
vertex counts) as it should look at other values of Δ, each drawn in the
definition's coordinates as the straightened stroke would look at the
reference width. Every vertex then follows the polynomial
``P/K = p + c₁Δ + c₂Δ² + … + c_mΔ^m`` through its key positions (a
Vandermonde system), which is exactly an anchor chain of order ``m − 1``:
``aⁿ = c₁, …, a⁰ = c_m`` with the vertex anchored to ``aⁿ``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from skeletal.errors import InputError
from skeletal.geometry.bezier import cubic_points, uniform_piece_counts
from skeletal.geometry.path import LINE, Subpath
from skeletal.model.shapes import PathShape, PointsShape, Shape

#: Curved keyframed flesh is flattened to this fraction of the backbone length.
CURVE_TOLERANCE = 2e-4


def solve_coefficients(deltas: Sequence[float], base: np.ndarray,
                       keys: list[np.ndarray]) -> np.ndarray:
    """Coefficients ``c`` ``(m, n, 2)`` with ``keys[k] = base + Σᵢ cᵢ·deltas[k]^i``."""
    d = np.asarray(deltas, dtype=np.float64)
    V = d[:, None] ** np.arange(1, len(d) + 1)[None, :]
    rhs = np.stack([k - base for k in keys]).reshape(len(d), -1)
    coeff: np.ndarray = np.linalg.solve(V, rhs).reshape(len(d), *base.shape)
    return coeff


def keyframed_shapes(
    shapes: Sequence[Shape], keyframes: Sequence[tuple[float, Sequence[Shape]]],
    backbone: np.ndarray, frame: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]],
) -> tuple[list[PathShape | PointsShape], list[tuple[str, np.ndarray, str | None]]]:
    """Flesh with per-vertex anchor chains from ``keyframes`` ``[(delta, shapes), ...]``.

    ``frame(coords) -> (px, py)`` gives definition-unit coordinates along the
    backbone axes. Returns ``(shapes, anchor_specs)``: path shapes become
    straight polygons/polylines (curves flattened alike in every key, to
    ``CURVE_TOLERANCE`` of the backbone length) anchored per vertex;
    ``anchor_specs`` are ``(name, local_xy, parent_name)`` with *relative*
    (coefficient) positions.
    """
    deltas = [float(d) for d, _ in keyframes]
    where = "keyframes"
    if any(d == 0 or not np.isfinite(d) for d in deltas):
        raise InputError("keyframe deltas must be finite and non-zero (Δ = 0 is the definition)",
                         where)
    if len(set(deltas)) != len(deltas):
        raise InputError(f"keyframe deltas must be distinct, got {deltas}", where)
    for k, (_, key_shapes) in enumerate(keyframes):
        if len(key_shapes) != len(shapes):
            raise InputError(f"has {len(key_shapes)} shapes, the definition has {len(shapes)}",
                             f"keyframes/{k}/flesh")
    b = float(np.hypot(*(backbone[1] - backbone[0])))
    out_shapes: list[PathShape | PointsShape] = []
    specs: list[tuple[str, np.ndarray, str | None]] = []
    for i, shape in enumerate(shapes):
        variants = [shape] + [ks[i] for _, ks in keyframes]
        points = _common_vertices(variants, i, CURVE_TOLERANCE * b)
        local = [np.stack(frame(p), axis=1) for p in points[0]]
        base = np.concatenate(local) if local else np.zeros((0, 2))
        keys = [np.concatenate([np.stack(frame(p), axis=1) for p in pv]) for pv in points[1:]]
        coeff = solve_coefficients(deltas, base, keys)
        names: list[str | None] = []
        for v in range(len(base)):
            parent: str | None = None
            for order in range(len(deltas) - 1, -1, -1):  # a⁰ = c_m is the root
                name = f"~key{i}.{v}.{order}"
                specs.append((name, coeff[order, v], parent))
                parent = name
            names.append(parent)
        out_shapes.append(_anchored_copy(shape, points[0], tuple(names)))
    return out_shapes, specs


def _common_vertices(variants: Sequence[Shape], index: int,
                     tolerance: float) -> list[list[np.ndarray]]:
    """Vertices of each variant of one shape, flattened with one common topology."""
    first = variants[0]
    where = f"flesh/{index}"
    if isinstance(first, PointsShape):
        pts = [np.asarray(v.points, float).reshape(-1, 2) if isinstance(v, PointsShape)
               else np.zeros((0, 2)) for v in variants]  # a mismatch is reported below
        for k, p in enumerate(pts[1:], 1):
            if not isinstance(variants[k], PointsShape) or len(p) != len(pts[0]):
                raise InputError(f"keyframe {k} does not match the definition's points "
                                 f"({len(pts[0])} points)", where)
        return [[p] for p in pts]
    if not isinstance(first, PathShape):
        raise InputError("only polygons, polylines, paths and points can be keyframed", where)
    for k, v in enumerate(variants[1:], 1):
        if not isinstance(v, PathShape) or len(v.subpaths) != len(first.subpaths):
            raise InputError(f"keyframe {k} has a different number of subpaths or shape type",
                             where)
        for a, c in zip(first.subpaths, v.subpaths, strict=True):
            if a.segment_count != c.segment_count or a.closed != c.closed:
                raise InputError(f"keyframe {k} has {c.segment_count} segments where the "
                                 f"definition has {a.segment_count}", where)
    result: list[list[np.ndarray]] = [[] for _ in variants]
    for s in range(len(first.subpaths)):
        subs = [v.subpaths[s] for v in variants if isinstance(v, PathShape)]
        counts = np.max([uniform_piece_counts(sp.cubics(), tolerance) for sp in subs], axis=0)
        counts = np.where(np.any([sp.kinds != LINE for sp in subs], axis=0), counts, 1)
        for k, sp in enumerate(subs):
            result[k].append(_sample(sp, counts))
    return result


def _sample(sp: Subpath, counts: np.ndarray) -> np.ndarray:
    cubics = sp.cubics()
    seg = np.repeat(np.arange(len(counts)), counts)
    t = (np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)) / counts[seg]
    pts = cubic_points(cubics[seg], t) if len(seg) else np.zeros((0, 2))
    if not sp.closed:
        pts = np.vstack([pts, sp.nodes()[-1:]])
    return pts


def _anchored_copy(shape: Shape, rings: list[np.ndarray],
                   names: tuple[str | None, ...]) -> PathShape | PointsShape:
    if isinstance(shape, PointsShape):
        return PointsShape(rings[0], shape.radius, shape.style, names)
    assert isinstance(shape, PathShape)  # _common_vertices accepts only these two
    subs = tuple(Subpath.polyline(r, closed=sp.closed) for r, sp in zip(rings, shape.subpaths,
                                                                        strict=True))
    return PathShape(subs, shape.style, names, shape.backface)
