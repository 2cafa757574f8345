"""Shapes to Pictures: flattening curves and outlining strokes."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np

from skeletal.errors import InputError
from skeletal.geometry.dash import dash_polyline
from skeletal.geometry.flatten import check_tolerance, flatten_points, kept_segments
from skeletal.geometry.outline import stroke_outline
from skeletal.geometry.path import LINE, Subpath
from skeletal.geometry.union import union_rings
from skeletal.model.picture import Picture, RingCurves, ShapeInfo
from skeletal.model.shapes import (
    NEAREST,
    ApplicationShape,
    ImageShape,
    PathShape,
    PointsShape,
    Shape,
)


def shapes_picture(shapes: Iterable[Shape], tolerance: float,
                   anchor_index: Callable[[str], int] | None = None,
                   nearest: Callable[[np.ndarray], np.ndarray] | None = None) -> Picture:
    """Shapes flattened to ``tolerance`` into one Picture (same units as the shapes).

    Shapes with a visible stroke in ``outline`` mode gain their stroke's filled
    outline drawn after their fill: the per-segment rings of the stroke (a
    dashed stroke cut into its dashes first, each with its caps) merged into
    non-overlapping rings (:func:`~skeletal.geometry.union.union_rings`;
    exact for bending, since the bent union is the union of the bent rings).
    Application shapes are skipped (the deform layer evaluates them).
    ``anchor_index`` maps anchor IDs to indices (per-vertex ``anchors``);
    ``nearest`` maps points ``(n, 2)`` to the index of the anchor each follows
    in shapes anchored :data:`~skeletal.model.shapes.NEAREST`.
    """
    parts: list[_Part] = []
    for shape in shapes:
        parts.extend(_shape_parts(anchor_index, shape, tolerance))
    pic = Picture.build([(info, [ring[:2] for ring in rings]) for info, rings, _ in parts])
    anchors = np.concatenate([a for *_, a in parts]) if parts else np.zeros(0, np.int32)
    near = anchors == _NEAREST_ID
    if near.any():
        anchors[near] = -1 if nearest is None else nearest(pic.coords[near])
    curves = _ring_curves([ring[2] if len(ring) > 2 else None
                           for _, rings, _ in parts for ring in rings])
    return Picture(pic.coords, pic.ring_offsets, pic.ring_closed, pic.shape_offsets, pic.shapes,
                   anchors, curves)


def _ring_curves(segments: list[Any]) -> RingCurves | None:
    """Curves of rings that have ``(ctrl, line)`` segments (``None`` for the others)."""
    if not any(seg is not None for seg in segments):
        return None
    has = np.array([seg is not None for seg in segments], bool)
    sizes = [0 if seg is None else len(seg[0]) for seg in segments]
    ctrl = [seg[0] for seg in segments if seg is not None]
    line = [seg[1] for seg in segments if seg is not None]
    return RingCurves(has, np.concatenate([[0], np.cumsum(sizes)]), np.concatenate(ctrl),
                      np.concatenate(line))


def subpath_segments(sp: Subpath) -> tuple[np.ndarray, np.ndarray]:
    """Control polygons ``(n, 4, 2)`` and straight flags of ``sp``'s segments, those whose
    control points all coincide (up to rounding, as :func:`flatten` drops them) left out."""
    cub, kinds, _ = kept_segments(sp)
    return cub, kinds == LINE


#: Placeholder index of vertices that follow their nearest anchor, until resolved.
_NEAREST_ID = -2

#: Maps an anchor ID to its index in the stroke's anchor table.
_AnchorIndex = Callable[[str], int] | None
#: A shape's part of a Picture: its info, its rings ``[(points, closed)]`` and the
#: anchor index of every vertex.
_Part = tuple[ShapeInfo, list[tuple[np.ndarray, bool]], np.ndarray]


def _anchor_ids(anchor_index: _AnchorIndex, anchor: str | Sequence[str | None] | None,
                n: int) -> np.ndarray:
    if anchor is None or anchor_index is None:
        return np.full(n, -1, np.int32)
    if anchor == NEAREST:
        return np.full(n, _NEAREST_ID, np.int32)
    if isinstance(anchor, str):
        return np.full(n, anchor_index(anchor), np.int32)
    return np.array([-1 if a is None else anchor_index(a) for a in anchor], np.int32)


def _shape_parts(anchor_index: _AnchorIndex, shape: Shape, tolerance: float) -> list[_Part]:
    if isinstance(shape, ApplicationShape):
        return []  # applications are evaluated by the deform layer, not drawn here
    if isinstance(shape, PointsShape):
        pts = np.asarray(shape.points, dtype=np.float64).reshape(-1, 2)
        info = ShapeInfo("points", shape.style, float(shape.radius))
        return [(info, [(pts, False)], _anchor_ids(anchor_index, shape.anchor, len(pts)))]
    if isinstance(shape, ImageShape):
        x, y, w, h = shape.x, shape.y, shape.width, shape.height
        rect = np.array([[x, y], [x + w, y], [x + w, y + h], [x, y + h]], dtype=np.float64)
        info = ShapeInfo("image", shape.style, image=shape)
        return [(info, [(rect, True)], _anchor_ids(anchor_index, shape.anchor, 4))]
    return _path_parts(anchor_index, shape, tolerance)


def _path_parts(anchor_index: _AnchorIndex, shape: PathShape, tolerance: float) -> list[_Part]:
    style = shape.style
    anchor = shape.anchor
    rings: list[Any] = []
    ids: list[np.ndarray] = []
    offset = 0
    for sp in shape.subpaths:
        check_tolerance(tolerance)  # refused before the coordinates are looked at
        segments = kept_segments(sp)
        pts = flatten_points(sp, tolerance, segments)
        ctrl, line = segments[0], segments[1] == LINE
        rings.append((pts, sp.closed, (ctrl, line)) if len(ctrl) else (pts, sp.closed))
        if isinstance(anchor, tuple):
            nodes = sp.segment_count + (0 if sp.closed else 1)
            ids.append(_anchor_ids(anchor_index, anchor[offset : offset + nodes], nodes))
            offset += nodes
    per_vertex = isinstance(anchor, tuple)
    if not per_vertex:
        ids = [_anchor_ids(anchor_index, anchor, len(ring[0])) for ring in rings]
    hide = shape.backface == "hide"
    outline = style.stroke is not None and style.stroke_mode == "outline" and style.stroke_width > 0
    parts: list[_Part] = []
    if style.fill is not None or (style.stroke is not None and not outline):
        kept = style.with_(stroke=None) if outline else style
        parts.append((ShapeInfo("path", kept, hide_backface=hide), rings,
                      np.concatenate(ids) if ids else np.zeros(0, np.int32)))
    if outline:
        if per_vertex:
            raise InputError("a shape anchored per vertex cannot have its stroke outlined; "
                             "use \"stroke_mode\": \"hairline\"", "anchor")
        pieces: list[np.ndarray] = []
        for pts, closed, *_ in rings:
            dashes = [(pts, closed)]
            if style.dash:
                dashes = [(d, False) for d in dash_polyline(pts, closed, style.dash,
                                                            style.dash_offset)]
            for piece, piece_closed in dashes:
                pieces += stroke_outline(piece, piece_closed, style.stroke_width,
                                         style.stroke_linejoin, style.stroke_linecap,
                                         style.stroke_miterlimit, tolerance)
        # one anchor for the whole shape (per-vertex anchors were refused above)
        vid = next((int(v[0]) for v in ids if len(v)), -1)
        out_rings = [(ring, True) for ring in union_rings(pieces)]
        out_ids = [np.full(len(ring), vid, np.int32) for ring, _ in out_rings]
        info = ShapeInfo("path", style.with_(fill=style.stroke, stroke=None, fill_rule="nonzero"),
                         hide_backface=hide)
        ids_all = np.concatenate(out_ids) if out_ids else np.zeros(0, np.int32)
        parts.append((info, out_rings, ids_all))
    return parts
