"""A stroke definition: flesh drawn around a reference backbone and thickness."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from skeletal.errors import GeometryError, InputError
from skeletal.geometry.flatten import flatten
from skeletal.geometry.outline import stroke_outline
from skeletal.model.picture import Picture, ShapeInfo
from skeletal.model.shapes import ImageShape, PathShape, PointsShape, Shape

#: Flesh curves are flattened to this fraction of the backbone length when the
#: default thickness is measured.
_MEASURE_TOLERANCE = 1e-3


@dataclass(frozen=True)
class Anchor:
    """An anchor-origin: ``at`` in definition coordinates; ``parent`` an index or ``None``."""

    name: str
    at: tuple[float, float]
    parent: int | None = None


@dataclass(frozen=True, eq=False)
class Stroke:
    """``backbone`` ``(2, 2)`` from B0 to B1; ``thickness`` t > 0 (definition units).

    Build with :meth:`Stroke.create`, which checks the geometry and fills in
    the default thickness (the flesh's full lateral extent, DESIGN §2.1).
    ``anchors`` is a tuple of :class:`Anchor`; ``keyframes`` a tuple of
    ``(delta, shapes)``; ``recursion`` a mapping of recursion settings or ``None``.
    """

    backbone: np.ndarray
    thickness: float
    shapes: tuple[Shape, ...]
    anchors: tuple[Anchor, ...] = ()
    keyframes: tuple = ()
    recursion: dict | None = None
    name: str = ""
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    @staticmethod
    def create(backbone, shapes, thickness: float | None = None, anchors=(), keyframes=(),
               recursion=None, name: str = "") -> Stroke:
        bb = np.asarray(backbone, dtype=np.float64)
        if bb.shape != (2, 2) or not np.all(np.isfinite(bb)):
            raise GeometryError("backbone must be two finite points [[x0, y0], [x1, y1]]",
                                "backbone")
        if np.hypot(*(bb[1] - bb[0])) <= 1e-12:
            raise GeometryError("backbone has zero length", "backbone")
        shapes = tuple(shapes)
        if not shapes:
            raise GeometryError("stroke has no flesh", "flesh")
        bb.setflags(write=False)
        stroke = Stroke(bb, 1.0, shapes, tuple(anchors), tuple(keyframes), recursion, name)
        if thickness is None:
            b = stroke.backbone_length
            pic = stroke.flesh(_MEASURE_TOLERANCE * b)
            _, py = stroke.local(pic.coords)
            extent = float(py.max() - py.min()) if len(py) else 0.0
            radii = [s.radius for s in pic.shapes if s.kind == "points"]
            extent = max(extent, 2 * max(radii, default=0.0))
            if not extent > 0:
                raise GeometryError("flesh has no lateral extent; give a thickness", "thickness")
            thickness = extent
        if not (np.isfinite(thickness) and thickness > 0):
            raise GeometryError(f"thickness must be a positive number, got {thickness!r}",
                                "thickness")
        object.__setattr__(stroke, "thickness", float(thickness))
        return stroke

    # -- frame --------------------------------------------------------------
    @property
    def backbone_length(self) -> float:
        return float(np.hypot(*(self.backbone[1] - self.backbone[0])))

    @property
    def axes(self) -> tuple[np.ndarray, np.ndarray]:
        """Unit axis ``u`` along the backbone and lateral axis ``v = rot(u)``."""
        u = (self.backbone[1] - self.backbone[0]) / self.backbone_length
        return u, np.array([-u[1], u[0]])

    def local(self, coords: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Definition units along ``u`` and ``v`` from B0: ``(px, py)``, each ``(N,)``."""
        u, v = self.axes
        d = np.asarray(coords, dtype=np.float64) - self.backbone[0]
        return d @ u, d @ v

    def anchor_index(self, name: str) -> int:
        for i, a in enumerate(self.anchors):
            if a.name == name:
                return i
        raise InputError(f"unknown anchor {name!r}", "anchor")

    # -- flesh ----------------------------------------------------------------
    def flesh(self, tolerance: float) -> Picture:
        """The flesh as a Picture in definition coordinates.

        Curves are flattened to ``tolerance`` (definition units); shapes with a
        visible stroke in ``outline`` mode gain their stroke's filled outline
        (nonzero union of same-orientation rings) drawn after their fill.
        Results are memoised per tolerance.
        """
        key = float(tolerance)
        pic = self._cache.get(key)
        if pic is None:
            pic = _flesh_picture(self, key)
            if len(self._cache) > 16:
                self._cache.clear()
            self._cache[key] = pic
        return pic


def _flesh_picture(stroke: Stroke, tolerance: float) -> Picture:
    parts: list[tuple[ShapeInfo, list, np.ndarray]] = []
    for shape in stroke.shapes:
        parts.extend(_shape_parts(stroke, shape, tolerance))
    pic = Picture.build([(info, rings) for info, rings, _ in parts])
    anchors = np.concatenate([a for *_, a in parts]) if parts else np.zeros(0, np.int32)
    return pic.with_geometry(pic.coords, anchors=anchors)


def _anchor_ids(stroke: Stroke, anchor, n: int) -> np.ndarray:
    if anchor is None:
        return np.full(n, -1, np.int32)
    if isinstance(anchor, str):
        return np.full(n, stroke.anchor_index(anchor), np.int32)
    return np.array([-1 if a is None else stroke.anchor_index(a) for a in anchor], np.int32)


def _shape_parts(stroke: Stroke, shape: Shape, tolerance: float):
    if isinstance(shape, PointsShape):
        pts = np.asarray(shape.points, dtype=np.float64).reshape(-1, 2)
        info = ShapeInfo("points", shape.style, float(shape.radius))
        return [(info, [(pts, False)], _anchor_ids(stroke, shape.anchor, len(pts)))]
    if isinstance(shape, ImageShape):
        x, y, w, h = shape.x, shape.y, shape.width, shape.height
        rect = np.array([[x, y], [x + w, y], [x + w, y + h], [x, y + h]], dtype=np.float64)
        info = ShapeInfo("image", shape.style, image=shape)
        return [(info, [(rect, True)], _anchor_ids(stroke, shape.anchor, 4))]
    return _path_parts(stroke, shape, tolerance)


def _path_parts(stroke: Stroke, shape: PathShape, tolerance: float):
    style = shape.style
    per_vertex = isinstance(shape.anchor, tuple)
    rings, ids = [], []
    offset = 0
    for sp in shape.subpaths:
        pts, _ = flatten(sp, tolerance)
        rings.append((pts, sp.closed))
        if per_vertex:
            nodes = sp.segment_count + (0 if sp.closed else 1)
            ids.append(_anchor_ids(stroke, shape.anchor[offset : offset + nodes], nodes))
            offset += nodes
    if not per_vertex:
        ids = [_anchor_ids(stroke, shape.anchor, len(p)) for p, _ in rings]
    hide = shape.backface == "hide"
    outline = style.stroke is not None and style.stroke_mode == "outline" and style.stroke_width > 0
    parts = []
    if style.fill is not None or (style.stroke is not None and not outline):
        kept = style.with_(stroke=None) if outline else style
        parts.append((ShapeInfo("path", kept, hide_backface=hide), rings,
                      np.concatenate(ids) if ids else np.zeros(0, np.int32)))
    if outline:
        if per_vertex:
            raise InputError("a shape anchored per vertex cannot have its stroke outlined; "
                             "use \"stroke_mode\": \"hairline\"", "anchor")
        out_rings, out_ids = [], []
        for (pts, closed), vid in zip(rings, ids, strict=True):
            for ring in stroke_outline(pts, closed, style.stroke_width, style.stroke_linejoin,
                                       style.stroke_linecap, style.stroke_miterlimit, tolerance):
                out_rings.append((ring, True))
                out_ids.append(np.full(len(ring), vid[0] if len(vid) else -1, np.int32))
        info = ShapeInfo("path", style.with_(fill=style.stroke, stroke=None, fill_rule="nonzero"),
                         hide_backface=hide)
        parts.append((info, out_rings, np.concatenate(out_ids) if out_ids else np.zeros(0, np.int32)))
    return parts
