"""Gradients and layers through an application.

A gradient paint is bent with the mesh machinery of sampled images (DESIGN
§2.8): the shape's bounding box in the definition is cut into a refined grid
(:func:`~skeletal.deform.image.grid_mesh`), every grid vertex mapped like
the flesh, and the paint becomes a :class:`~skeletal.model.paint.MeshPaint`
whose colour at a page point is the gradient's colour at its source point
(exact on each triangle's affine map; the mesh is within the tolerance of
the exact mapping). Where the whole mesh is affine (a straight application
with constant width and shear, to ``1e-9`` relative) the paint stays an
exact gradient, transformed by that map. An already bent paint (a nested
application's result used as flesh) is bent again by subdividing its mesh.

Layers are copied for every application and every tile (so two applications
or tiles composite separately), their blur deviation scaled by the layer's local scale: the
square root of the ratio of its shapes' ring areas on the page and in the
definition (the nominal ``width/thickness`` when they have no area).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np
import numpy.typing as npt

from skeletal.deform.image import grid_mesh, subdivided_mesh
from skeletal.model.paint import Gradient, Layer, MeshPaint, Paint
from skeletal.model.picture import Picture, ShapeInfo, ring_signed_areas

#: A mesh whose least-squares affine map misses a vertex by at most this (relative
#: to the mesh's size) is affine: its gradient is transformed exactly.
AFFINE_TOLERANCE = 1e-9


def _affine_fit(source: np.ndarray, page: np.ndarray) -> np.ndarray | None:
    """The 2×3 affine map taking ``source`` onto ``page`` if it is exact, else ``None``."""
    a = np.column_stack([source, np.ones(len(source))])
    m, *_ = np.linalg.lstsq(a, page, rcond=None)
    size = 1.0 + float(np.abs(page).max())
    if float(np.abs(a @ m - page).max()) > AFFINE_TOLERANCE * size:
        return None
    fit: np.ndarray = m.T
    return fit


def _bent(paint: Paint, corners: np.ndarray, ids: int, s: int,
          mapping: Callable[[np.ndarray], np.ndarray],
          split_x: Callable[[np.ndarray], np.ndarray], partitions: np.ndarray, tolerance: float,
          frame: Callable[[np.ndarray, np.ndarray, int], np.ndarray]) -> Paint:
    """``paint`` after the application; ``corners`` is the shape's definition bounding box
    (ring order) and ``ids`` the anchor of its vertices."""
    if isinstance(paint, Gradient):
        rows = frame(corners, np.full(4, ids, np.int32), s)
        P, st, tri, outline = grid_mesh(rows, mapping, split_x, partitions, tolerance)
        u, v = st[:, :1], st[:, 1:]
        source = ((1 - u) * (1 - v) * corners[0] + u * (1 - v) * corners[1]
                  + u * v * corners[2] + (1 - u) * v * corners[3])
    elif isinstance(paint, MeshPaint):
        vid = np.full(len(paint.vertices), ids, np.int32)
        P, source, tri, outline = subdivided_mesh(frame(paint.vertices, vid, s), paint.source,
                                                  paint.triangles, paint.outline, mapping,
                                                  tolerance)
        paint = paint.gradient
    else:
        return paint
    fit = _affine_fit(source, P)
    if fit is not None:
        return paint.transformed(fit)
    return MeshPaint(paint, P, source, tri, outline)


def bend_paints(flesh: Picture, shapes: tuple[ShapeInfo, ...],
                mapping: Callable[[np.ndarray], np.ndarray],
                split_x: Callable[[np.ndarray], np.ndarray], partitions: np.ndarray,
                tolerance: float, frame: Callable[[np.ndarray, np.ndarray, int], np.ndarray]
                ) -> tuple[ShapeInfo, ...]:
    """``shapes`` (the output infos of ``flesh``'s shapes) with their gradient paints bent.

    ``mapping`` takes straight-frame rows to the page, ``frame(xy, anchor_ids, s)``
    definition points of shape ``s`` to straight-frame rows; ``tolerance`` in page units.
    """
    out = list(shapes)
    for s, info in enumerate(shapes):
        style = info.style
        if not isinstance(style.fill, (Gradient, MeshPaint)) and not isinstance(
                style.stroke, (Gradient, MeshPaint)):
            continue
        lo = int(flesh.ring_offsets[flesh.shape_offsets[s]])
        hi = int(flesh.ring_offsets[flesh.shape_offsets[s + 1]])
        if hi <= lo:
            continue
        xy = flesh.coords[lo:hi]
        (x0, y0), (x1, y1) = xy.min(axis=0), xy.max(axis=0)
        pad = 1e-9 * (1.0 + max(x1 - x0, y1 - y0))
        x0, y0, x1, y1 = x0 - pad, y0 - pad, x1 + pad, y1 + pad
        corners = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
        ids = int(flesh.vertex_anchors[lo])
        args = (corners, ids, s, mapping, split_x, partitions, tolerance, frame)
        out[s] = replace(info, style=style.with_(fill=_bent(style.fill, *args),
                                                 stroke=_bent(style.stroke, *args)))
    return tuple(out)


def relayered(before: Picture, after: Picture, nominal: float,
              owner: npt.ArrayLike | None = None) -> Picture:
    """``after`` (``before`` applied) with fresh layers whose blur follows the local scale.

    ``owner`` gives every shape's copy of the stroke (tile mode); each copy gets
    layers of its own, so tiles composite, clip and mask separately.
    """
    if not any(info.style.layers for info in after.shapes):
        return after
    owner = np.zeros(after.shape_count, np.int64) if owner is None else np.asarray(owner)
    a0 = np.abs(ring_signed_areas(before.coords, before.ring_offsets))
    a1 = np.abs(ring_signed_areas(after.coords, after.ring_offsets))
    ring_shape = after.ring_shape()
    s0 = np.bincount(ring_shape, a0, after.shape_count)
    s1 = np.bincount(ring_shape, a1, after.shape_count)
    area: dict[tuple[int, int], list[float]] = {}
    for s, info in enumerate(after.shapes):
        for layer in info.style.layers:
            acc = area.setdefault((id(layer), int(owner[s])), [0.0, 0.0])
            acc[0] += s0[s]
            acc[1] += s1[s]
    fresh: dict[tuple[int, int], Layer] = {}

    def copy(layer: Layer, s: int) -> Layer:
        key = (id(layer), int(owner[s]))
        if key not in fresh:
            d, p = area[key]
            fresh[key] = layer.scaled(float(np.sqrt(p / d)) if d > 0 and p > 0 else nominal)
        return fresh[key]

    shapes = tuple(
        replace(info, style=info.style.with_(
            layers=tuple(copy(layer, s) for layer in info.style.layers)))
        if info.style.layers else info
        for s, info in enumerate(after.shapes))
    return Picture(after.coords, after.ring_offsets, after.ring_closed, after.shape_offsets,
                   shapes, after.anchors)
