"""A Picture: many shapes with all their coordinates in one array.

Layout (like shapely's ragged arrays): ``coords`` ``(N, 2)`` holds every
vertex; ring ``r`` is ``coords[ring_offsets[r]:ring_offsets[r+1]]`` and is
closed if ``ring_closed[r]``; shape ``s`` owns rings
``shape_offsets[s]:shape_offsets[s+1]``. Closed rings do not repeat their
first vertex. Per-shape data: ``kinds`` (``"path"``, ``"points"``,
``"image"``), ``styles``, ``radii`` (dot radius for points), ``images``
(image payload or ``None``), ``hide_backface``. Per-vertex ``anchors`` is an
index into the owning stroke's anchor table, or -1.

Optionally ``curves`` (:class:`RingCurves`) holds the exact outline of some
rings as lines and cubic Béziers; where a ring has one, its polyline is that
outline flattened, and writers that draw curves (SVG) use the curves.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import numpy.typing as npt

from skeletal.model.paint import Layer, transformed_paint
from skeletal.model.shapes import ImageShape
from skeletal.model.style import Style
from skeletal.model.warped_image import WarpedImage

KINDS = ("path", "points", "image")


def _ro(a: npt.ArrayLike, dtype: npt.DTypeLike) -> np.ndarray:
    out: np.ndarray = np.ascontiguousarray(a, dtype=dtype)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class RingCurves:
    """Lines and cubics outlining some rings of a Picture (same units as its coords).

    ``has`` ``(R,)`` marks the rings that have curves; ring ``r``'s segments are
    ``ctrl[offsets[r]:offsets[r+1]]`` (``(n, 4, 2)`` control polygons, consecutive
    ones sharing end points, straight where ``line``); rings without curves hold
    none. A closed ring's last segment ends at its first one's start.
    """

    has: np.ndarray
    offsets: np.ndarray
    ctrl: np.ndarray
    line: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "has", _ro(self.has, bool))
        object.__setattr__(self, "offsets", _ro(self.offsets, np.int64))
        object.__setattr__(self, "ctrl", _ro(np.reshape(self.ctrl, (-1, 4, 2)), np.float64))
        object.__setattr__(self, "line", _ro(self.line, bool))

    @staticmethod
    def none(rings: int) -> RingCurves:
        return RingCurves(np.zeros(rings, bool), np.zeros(rings + 1, np.int64),
                          np.zeros((0, 4, 2)), np.zeros(0, bool))

    def segments(self, r: int) -> tuple[np.ndarray, np.ndarray]:
        """Control polygons ``(n, 4, 2)`` and straight flags of ring ``r``."""
        lo, hi = self.offsets[r], self.offsets[r + 1]
        return self.ctrl[lo:hi], self.line[lo:hi]

    @staticmethod
    def concat(parts: Sequence[RingCurves]) -> RingCurves:
        shift = np.cumsum([0] + [len(c.ctrl) for c in parts[:-1]])
        return RingCurves(
            np.concatenate([c.has for c in parts]),
            np.concatenate([[0]] + [c.offsets[1:] + s for c, s in zip(parts, shift, strict=True)]),
            np.concatenate([c.ctrl for c in parts]), np.concatenate([c.line for c in parts]))

    def select(self, rings: np.ndarray) -> RingCurves:
        """The curves of rings ``rings`` (indices, in order)."""
        rings = np.asarray(rings, np.int64)
        sizes = np.diff(self.offsets)[rings]
        seg = np.repeat(self.offsets[rings] - np.cumsum(sizes) + sizes, sizes)
        seg = seg + np.arange(int(sizes.sum()))
        return RingCurves(self.has[rings], np.concatenate([[0], np.cumsum(sizes)]),
                          self.ctrl[seg], self.line[seg])

    def transformed(self, lin: np.ndarray, off: np.ndarray) -> RingCurves:
        return RingCurves(self.has, self.offsets, self.ctrl @ lin.T + off, self.line)


@dataclass(frozen=True)
class ShapeInfo:
    """Everything about one shape except its coordinates."""

    kind: str = "path"
    style: Style = field(default_factory=Style)
    radius: float = 0.0
    image: ImageShape | WarpedImage | None = None
    hide_backface: bool = False


@dataclass(frozen=True, eq=False)
class Picture:
    """Shapes with their coordinates in one ragged array (see the module docstring).

    ``==`` compares exactly; :meth:`equals_exact` within a tolerance. A Picture is a
    ``__geo_interface__`` (shapely, GeoPandas) and ``a + b`` draws ``b`` over ``a``.
    """

    coords: np.ndarray
    ring_offsets: np.ndarray
    ring_closed: np.ndarray
    shape_offsets: np.ndarray
    shapes: tuple[ShapeInfo, ...]
    anchors: np.ndarray | None = None
    curves: RingCurves | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "coords", _ro(np.reshape(self.coords, (-1, 2)), np.float64))
        object.__setattr__(self, "ring_offsets", _ro(self.ring_offsets, np.int64))
        object.__setattr__(self, "ring_closed", _ro(self.ring_closed, bool))
        object.__setattr__(self, "shape_offsets", _ro(self.shape_offsets, np.int64))
        object.__setattr__(self, "shapes", tuple(self.shapes))
        if self.anchors is None:
            object.__setattr__(self, "anchors", _ro(np.full(len(self.coords), -1), np.int32))
        else:
            object.__setattr__(self, "anchors", _ro(self.anchors, np.int32))
        if self.curves is not None and len(self.curves.has) != len(self.ring_closed):
            raise ValueError("curves must describe every ring")

    # -- construction -------------------------------------------------------
    @staticmethod
    def empty() -> Picture:
        return Picture(np.zeros((0, 2)), np.zeros(1, np.int64), np.zeros(0, bool),
                       np.zeros(1, np.int64), ())

    @staticmethod
    def build(parts: Sequence[tuple[ShapeInfo, Sequence[tuple[np.ndarray, bool]]]]) -> Picture:
        """From ``[(info, [(ring_coords, closed), ...]), ...]``."""
        coords: list[np.ndarray] = []
        ring_off, closed, shape_off = [0], [], [0]
        n = 0
        for _, rings in parts:
            for pts, is_closed in rings:
                pts = np.asarray(pts, dtype=np.float64).reshape(-1, 2)
                coords.append(pts)
                n += len(pts)
                ring_off.append(n)
                closed.append(bool(is_closed))
            shape_off.append(len(closed))
        xy = np.concatenate(coords) if coords else np.zeros((0, 2))
        return Picture(xy, np.array(ring_off), np.array(closed, bool), np.array(shape_off),
                       tuple(info for info, _ in parts))

    @staticmethod
    def concat(pictures: Sequence[Picture] | Picture, *more: Picture) -> Picture:
        """One Picture drawing ``pictures`` in order: ``Picture.concat([a, b, c])`` or
        ``Picture.concat(a, b, c)``; ``a + b`` is the same as ``Picture.concat([a, b])``."""
        if isinstance(pictures, Picture):
            pictures = [pictures]
        pictures = [*pictures, *more]
        for p in pictures:
            if not isinstance(p, Picture):
                raise TypeError(f"expected Pictures, got {type(p).__name__}")
        pictures = [p for p in pictures if p.shape_count]
        if not pictures:
            return Picture.empty()
        if len(pictures) == 1:
            return pictures[0]
        coords = np.concatenate([p.coords for p in pictures])
        vshift = np.cumsum([0] + [len(p.coords) for p in pictures[:-1]])
        rshift = np.cumsum([0] + [p.ring_count for p in pictures[:-1]])
        ring_off = np.concatenate(
            [[0]] + [p.ring_offsets[1:] + s for p, s in zip(pictures, vshift, strict=True)]
        )
        shape_off = np.concatenate(
            [[0]] + [p.shape_offsets[1:] + s for p, s in zip(pictures, rshift, strict=True)]
        )
        closed = np.concatenate([p.ring_closed for p in pictures])
        shapes = tuple(s for p in pictures for s in p.shapes)
        anchors = np.concatenate([p.vertex_anchors for p in pictures])
        curves = None
        if any(p.curves is not None for p in pictures):
            curves = RingCurves.concat([RingCurves.none(p.ring_count) if p.curves is None
                                        else p.curves for p in pictures])
        return Picture(coords, ring_off, closed, shape_off, shapes, anchors, curves)

    def __add__(self, other: Picture) -> Picture:
        if not isinstance(other, Picture):
            return NotImplemented
        return Picture.concat([self, other])

    # -- access -------------------------------------------------------------
    @property
    def vertex_anchors(self) -> np.ndarray:
        """``anchors`` as built: ``(N,)`` int32, -1 for a vertex without an anchor."""
        assert self.anchors is not None  # __post_init__ fills it in
        return self.anchors
    @property
    def shape_count(self) -> int:
        return len(self.shapes)

    @property
    def ring_count(self) -> int:
        return len(self.ring_closed)

    def ring(self, r: int) -> np.ndarray:
        return self.coords[self.ring_offsets[r] : self.ring_offsets[r + 1]]

    def rings_of(self, s: int) -> Iterator[tuple[np.ndarray, bool]]:
        for r in range(self.shape_offsets[s], self.shape_offsets[s + 1]):
            yield self.ring(r), bool(self.ring_closed[r])

    def ring_shape(self) -> np.ndarray:
        """Index of the owning shape for every ring, ``(R,)``."""
        return np.repeat(np.arange(self.shape_count), np.diff(self.shape_offsets))

    def vertex_ring(self) -> np.ndarray:
        """Index of the owning ring for every vertex, ``(N,)``."""
        return np.repeat(np.arange(self.ring_count), np.diff(self.ring_offsets))

    def bounds(self) -> np.ndarray:
        """``[xmin, ymin, xmax, ymax]`` of all vertices (dot radii included)."""
        if not len(self.coords):
            return np.zeros(4)
        # column by column: numpy's axis-0 reduction of an (N, 2) array is ~100× slower
        x, y = self.coords[:, 0], self.coords[:, 1]
        lo, hi = np.array([x.min(), y.min()]), np.array([x.max(), y.max()])
        if any(s.kind == "points" for s in self.shapes):
            r = max(s.radius for s in self.shapes)
            lo, hi = lo - r, hi + r
        return np.concatenate([lo, hi])

    def signed_areas(self) -> np.ndarray:
        """Shoelace signed area of every ring, ``(R,)`` (positive = clockwise on a y-down page)."""
        return ring_signed_areas(self.coords, self.ring_offsets)

    # -- comparison and interop ------------------------------------------------
    def __repr__(self) -> str:
        kinds: dict[str, int] = {}
        for s in self.shapes:
            kinds[s.kind] = kinds.get(s.kind, 0) + 1
        what = ", ".join(f"{n} {k}" for k, n in kinds.items()) or "no shapes"
        text = (f"<Picture: {self.shape_count} shape{'s' if self.shape_count != 1 else ''} "
                f"({what}), {self.ring_count} ring{'s' if self.ring_count != 1 else ''}, "
                f"{len(self.coords)} vertices")
        if len(self.coords):
            text += ", bounds [" + ", ".join(f"{v:.6g}" for v in self.bounds()) + "]"
        return text + ">"

    def __eq__(self, other: object) -> bool:
        """Exactly equal: the same shapes (kinds, styles, radii, payloads) in the same order
        with the same rings and the same coordinates and anchors. For a comparison within
        a tolerance, see :meth:`equals_exact`."""
        if not isinstance(other, Picture):
            return NotImplemented
        return (self.equals_exact(other, 0.0)
                and np.array_equal(self.vertex_anchors, other.vertex_anchors))

    def __hash__(self) -> int:
        return hash((self.coords.tobytes(), self.ring_offsets.tobytes(),
                     self.ring_closed.tobytes(), self.shape_offsets.tobytes(), self.shapes))

    def equals_exact(self, other: Picture, tolerance: float = 0.0) -> bool:
        """Whether ``other`` has the same structure (shapes, their styles and payloads, ring
        sizes and closure) and every vertex within ``tolerance`` (page units, per
        coordinate) of this one's, like shapely's ``equals_exact``; dot radii must agree
        within ``tolerance`` too. Vertex anchors are not compared."""
        if not isinstance(other, Picture):
            return False
        if (self.shape_count != other.shape_count
                or not np.array_equal(self.ring_offsets, other.ring_offsets)
                or not np.array_equal(self.ring_closed, other.ring_closed)
                or not np.array_equal(self.shape_offsets, other.shape_offsets)):
            return False
        for a, b in zip(self.shapes, other.shapes, strict=True):
            if (a.kind, a.style, a.hide_backface) != (b.kind, b.style, b.hide_backface):
                return False
            if abs(a.radius - b.radius) > tolerance or not _same_payload(a.image, b.image):
                return False
        if not len(self.coords):
            return True
        return bool(np.abs(self.coords - other.coords).max() <= tolerance)

    @property
    def __geo_interface__(self) -> dict[str, Any]:
        """The picture as a GeoJSON-like ``GeometryCollection`` (page coordinates; the
        ``__geo_interface__`` protocol that shapely's ``shape()`` and GeoPandas read).

        Each shape is one member in drawing order: closed rings become a ``Polygon``
        or ``MultiPolygon`` (holes found by the shape's fill rule), open rings a
        ``LineString`` or ``MultiLineString``, dots a ``MultiPoint`` (their radius is
        not carried), an image its outline polygon.
        Styles are not carried (see :meth:`geo_features`).
        """
        return {"type": "GeometryCollection",
                "geometries": [self._geometry(s) for s in range(self.shape_count)]}

    @property
    def geo_features(self) -> dict[str, Any]:
        """A GeoJSON-like ``FeatureCollection``: one feature per shape, its geometry as
        in :attr:`__geo_interface__` and its style as properties (``kind``, ``fill``,
        ``stroke``, ``stroke_width``, ``opacity``, ``fill_rule``, ``radius``), e.g. for
        ``geopandas.GeoDataFrame.from_features(picture.geo_features)``."""
        features = []
        for s, info in enumerate(self.shapes):
            st = info.style
            props = {"kind": info.kind, "fill": st.fill, "stroke": st.stroke,
                     "stroke_width": st.stroke_width, "opacity": st.opacity,
                     "fill_rule": st.fill_rule, "radius": info.radius}
            features.append({"type": "Feature", "geometry": self._geometry(s),
                             "properties": props})
        return {"type": "FeatureCollection", "features": features}

    def _geometry(self, s: int) -> dict[str, Any]:
        rings = list(self.rings_of(s))
        if self.shapes[s].kind == "points":
            pts = [p.tolist() for r, _ in rings for p in r]
            return {"type": "MultiPoint", "coordinates": pts}
        closed = [r for r, c in rings if c and len(r) >= 3]
        open_ = [r for r, c in rings if not (c and len(r) >= 3)]
        parts = _polygons(closed, self.shapes[s].style.fill_rule == "evenodd")
        lines = [r.tolist() for r in open_ if len(r) >= 2]
        if parts and not lines:
            if len(parts) == 1:
                return {"type": "Polygon", "coordinates": parts[0]}
            return {"type": "MultiPolygon", "coordinates": parts}
        if lines and not parts:
            if len(lines) == 1:
                return {"type": "LineString", "coordinates": lines[0]}
            return {"type": "MultiLineString", "coordinates": lines}
        members = [{"type": "Polygon", "coordinates": p} for p in parts]
        members += [{"type": "LineString", "coordinates": ln} for ln in lines]
        return {"type": "GeometryCollection", "geometries": members}

    # -- derived pictures -----------------------------------------------------
    def with_geometry(self, coords: npt.ArrayLike, ring_offsets: npt.ArrayLike | None = None,
                      anchors: npt.ArrayLike | None = None) -> Picture:
        """Same shapes with new vertices (and ring sizes, if they changed); curves are
        dropped."""
        ro = self.ring_offsets if ring_offsets is None else ring_offsets
        if anchors is None and ring_offsets is None:
            anchors = self.anchors
        return Picture(np.asarray(coords), np.asarray(ro), self.ring_closed, self.shape_offsets,
                       self.shapes, None if anchors is None else np.asarray(anchors))

    def with_shapes(self, shapes: Sequence[ShapeInfo]) -> Picture:
        """The same geometry (curves included) with new shape infos."""
        return Picture(self.coords, self.ring_offsets, self.ring_closed, self.shape_offsets,
                       tuple(shapes), self.vertex_anchors, self.curves)

    def transformed(self, matrix: npt.ArrayLike) -> Picture:
        """Apply a 2x3 affine matrix ``[[a, c, e], [b, d, f]]`` to every vertex."""
        m = np.asarray(matrix, dtype=np.float64)
        scale = float(np.sqrt(abs(np.linalg.det(m[:, :2]))))
        layers = new_layers(self.shapes, lambda layer: scale)
        shapes = tuple(
            replace(s, radius=s.radius * scale if s.kind == "points" else s.radius,
                    style=_moved_style(s.style, m, layers))
            for s in self.shapes
        )
        return Picture(
            self.coords @ m[:, :2].T + m[:, 2],
            self.ring_offsets,
            self.ring_closed,
            self.shape_offsets,
            shapes,
            self.anchors,
            None if self.curves is None else self.curves.transformed(m[:, :2], m[:, 2]),
        )

    def select(self, keep: npt.ArrayLike) -> Picture:
        """Only the shapes where ``keep`` (``(S,)`` bool) is true."""
        keep = np.asarray(keep, dtype=bool)
        if keep.all():
            return self
        parts = []
        for s in np.flatnonzero(keep):
            parts.append((self.shapes[s], list(self.rings_of(int(s)))))
        pic = Picture.build(parts)
        rkeep = keep[self.ring_shape()]
        vkeep = rkeep[self.vertex_ring()] if self.ring_count else keep[:0]
        curves = None if self.curves is None else self.curves.select(np.flatnonzero(rkeep))
        return Picture(pic.coords, pic.ring_offsets, pic.ring_closed, pic.shape_offsets,
                       pic.shapes, self.vertex_anchors[vkeep], curves)


def new_layers(shapes: Iterable[ShapeInfo],
               factor: Callable[[Layer], float]) -> dict[int, Layer]:
    """A fresh copy of every layer of ``shapes``, by ``id`` of the old one, its blur
    scaled by ``factor(layer)``."""
    out: dict[int, Layer] = {}
    for info in shapes:
        for layer in info.style.layers:
            if id(layer) not in out:
                out[id(layer)] = layer.scaled(factor(layer))
    return out


def _moved_style(style: Style, m: np.ndarray, layers: dict[int, Layer]) -> Style:
    """``style`` of a shape moved by the affine map ``m``: paints and blurs follow it."""
    fill, stroke = transformed_paint(style.fill, m), transformed_paint(style.stroke, m)
    moved = tuple(layers.get(id(layer), layer) for layer in style.layers)
    if fill is style.fill and stroke is style.stroke and not moved:
        return style
    return style.with_(fill=fill, stroke=stroke, layers=moved)


def ring_signed_areas(coords: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """Signed shoelace area of each ring ``coords[offsets[r]:offsets[r+1]]``."""
    n = len(offsets) - 1
    if n == 0 or len(coords) == 0:
        return np.zeros(n)
    idx = np.arange(len(coords))
    ring = np.repeat(np.arange(n), np.diff(offsets))
    nxt = idx + 1
    last = offsets[1:] - 1
    sizes = np.diff(offsets)
    nxt[last[sizes > 0]] = offsets[:-1][sizes > 0]
    x, y = coords[:, 0], coords[:, 1]
    cross = x * y[nxt] - x[nxt] * y
    out = np.zeros(n)
    np.add.at(out, ring, cross)
    return 0.5 * out


def _same_payload(a: object, b: object) -> bool:
    if a is b:
        return True
    pa, pb = getattr(a, "pixels", None), getattr(b, "pixels", None)
    if pa is None or pb is None:
        return False
    va, vb = getattr(a, "vertices", None), getattr(b, "vertices", None)
    same_mesh = (va is None) == (vb is None) and (va is None or vb is None
                                                  or np.array_equal(va, vb))
    return same_mesh and np.array_equal(pa, pb)


def _inside(point: np.ndarray, ring: np.ndarray) -> bool:
    """Even-odd point-in-polygon test (a ray to +x)."""
    x, y = point
    xa, ya = ring[:, 0], ring[:, 1]
    xb, yb = np.roll(xa, -1), np.roll(ya, -1)
    crosses = (ya > y) != (yb > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xs = xa + (y - ya) * (xb - xa) / (yb - ya)
    return bool(np.count_nonzero(crosses & (xs > x)) % 2)


def _polygons(rings: list[np.ndarray], evenodd: bool) -> list[list[Any]]:
    """GeoJSON polygon coordinates of one shape's closed rings. A ring is a hole where
    the fill ends just inside it: under ``evenodd`` when an odd number of the other
    rings hold it, under ``nonzero`` when the others' winding there is cancelled by
    its own. A hole belongs to the smallest shell that holds it; every other ring is
    a shell (overlapping shells of a nonzero shape stay separate polygons). Rings are
    closed (first point repeated), shells counter-clockwise and holes clockwise as
    RFC 7946 asks (in x-right, y-up axes)."""
    if not rings:
        return []
    area = ring_signed_areas(np.concatenate(rings),
                             np.concatenate([[0], np.cumsum([len(r) for r in rings])]))
    sign = np.where(area > 0, 1, -1)
    holders = [[j for j, other in enumerate(rings) if j != i and _inside(rings[i][0], other)]
               for i in range(len(rings))]
    if evenodd:
        hole = [len(h) % 2 == 1 for h in holders]
    else:
        outside = [int(sum(sign[j] for j in h)) for h in holders]
        hole = [w != 0 and w + sign[i] == 0 for i, w in enumerate(outside)]
    polys = {i: [_closed(rings[i], area[i], shell=True)] for i in range(len(rings)) if not hole[i]}
    for i in np.flatnonzero(hole):
        owners = [j for j in holders[i] if j in polys]
        if owners:
            owner = min(owners, key=lambda j: abs(area[j]))
            polys[owner].append(_closed(rings[i], area[i], shell=False))
    return list(polys.values())


def _closed(ring: np.ndarray, area: float, shell: bool) -> list[Any]:
    """``ring`` with its first point repeated, turned counter-clockwise (in x-right,
    y-up axes: negative shoelace area here) for a shell, clockwise for a hole."""
    pts = ring if (area < 0) == shell else ring[::-1]
    closed: list[Any] = np.vstack([pts, pts[:1]]).tolist()
    return closed
