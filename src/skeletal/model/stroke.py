"""A stroke definition: flesh drawn around a reference backbone and thickness."""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np
import numpy.typing as npt

from skeletal.defaults import MODE, BrushMode
from skeletal.errors import GeometryError, InputError
from skeletal.geometry.path_input import to_subpath
from skeletal.limits import MAX_MAGNITUDE, MIN_SIZE, check_magnitude
from skeletal.model.drawing import shapes_picture
from skeletal.model.picture import Picture
from skeletal.model.shapes import (
    NEAREST,
    ApplicationShape,
    ImageShape,
    PathShape,
    PointsShape,
    Shape,
    shape_numbers,
)

#: Brush modes a definition may prefer (DESIGN §8); the same as an application's.
STROKE_MODES = BrushMode.names()

#: A keyframe ``(delta, shapes)``: the flesh's look at the application parameter ``delta``.
Keyframe = tuple[float, Sequence[Shape]]

#: Flesh curves are flattened to this fraction of the backbone length when the
#: default thickness is measured.
_MEASURE_TOLERANCE = 1e-3


@dataclass(frozen=True)
class Anchor:
    """An anchor-origin: ``at`` in definition coordinates; ``parent`` an index or ``None``.

    A ``relative`` anchor holds a polynomial coefficient (from keyframes)
    rather than a place: reference-point sections do not shift it. A ``rigid``
    anchor's part follows the path's frame at its anchor-origin (rotation by the
    tangent there and the uniform scale ``K``) instead of bending (DESIGN §8).
    """

    name: str
    at: tuple[float, float]
    parent: int | None = None
    relative: bool = False
    rigid: bool = False


@dataclass(frozen=True, eq=False)
class Stroke:
    """``backbone`` ``(2, 2)`` from B0 to B1; ``thickness`` t > 0 (definition units).

    Build with :meth:`Stroke.create`, which checks the geometry and fills in
    the default thickness (the flesh's full lateral extent, DESIGN §2.1).
    ``anchors`` is a tuple of :class:`Anchor`; ``keyframes`` a tuple of
    ``(delta, shapes)``; ``recursion`` a mapping of recursion settings or ``None``;
    ``mode`` the brush mode applications use unless they name one (DESIGN §8).
    """

    backbone: np.ndarray
    thickness: float
    shapes: tuple[Shape, ...]
    anchors: tuple[Anchor, ...] = ()
    keyframes: tuple[Keyframe, ...] = ()
    recursion: Mapping[str, Any] | None = None
    name: str = ""
    mode: str = MODE
    scope: dict[str, Stroke] = field(default_factory=dict, repr=False, compare=False)
    _anchor_index: Mapping[str, int] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        index = {a.name: i for i, a in enumerate(self.anchors)}
        object.__setattr__(self, "_anchor_index", MappingProxyType(index))

    @staticmethod
    def create(backbone: object, shapes: Sequence[Shape],
               thickness: float | None = None, anchors: Sequence[Anchor] = (),
               keyframes: Iterable[Keyframe] = (), recursion: Mapping[str, Any] | None = None,
               name: str = "", scope: dict[str, Stroke] | None = None,
               mode: str = MODE) -> Stroke:
        """Check and build a definition.

        ``scope`` maps stroke names to strokes for applications inside the
        flesh (it may be filled in after creation, so strokes can refer to each
        other and to themselves).
        """
        try:
            bb = np.asarray(backbone, dtype=np.float64)
        except (TypeError, ValueError):
            bb = np.full(1, np.nan)
        if bb.shape != (2, 2) or not np.all(np.isfinite(bb)):
            raise GeometryError("backbone must be two finite points [[x0, y0], [x1, y1]]",
                                "backbone")
        if np.hypot(*(bb[1] - bb[0])) <= 1e-12:
            raise GeometryError("backbone has zero length", "backbone")
        _check_parts(shapes, thickness, anchors, recursion, name)
        flesh = tuple(shapes)
        if not flesh:
            raise GeometryError("stroke has no flesh", "flesh")
        check_magnitude(bb, "backbone", "the backbone")
        for i, shape in enumerate(flesh):
            check_magnitude(shape_numbers(shape), f"flesh/{i}", "the flesh item")
        table = tuple(anchors)
        keys = tuple(keyframes)
        if keys:
            flesh, table = _solve_keyframes(bb, flesh, table, keys)
        bb.setflags(write=False)
        for a in table:
            if a.parent is not None and not 0 <= a.parent < len(table):
                raise InputError(f"anchor {a.name!r} has no parent number {a.parent}", "anchors")
        mode = BrushMode.of(mode, "mode")
        stroke = Stroke(bb, 1.0, flesh, table, keys, recursion, name, mode,
                        {} if scope is None else scope)
        if thickness is None:
            b = stroke.backbone_length
            pic = stroke.flesh(_MEASURE_TOLERANCE * b)
            pic = pic.select([s.style.role == "paint" for s in pic.shapes])  # no clips, masks
            _, py = stroke.local(pic.coords)
            py = np.concatenate([py, *(_application_reach(stroke, sh) for sh in flesh
                                       if isinstance(sh, ApplicationShape))])
            extent = float(py.max() - py.min()) if len(py) else 0.0
            radii = [s.radius for s in pic.shapes if s.kind == "points"]
            extent = max(extent, 2 * max(radii, default=0.0))
            if not extent > 0:
                raise GeometryError("flesh has no lateral extent; give a thickness", "thickness")
            thickness = extent
        if not (np.isfinite(thickness) and MIN_SIZE <= thickness <= MAX_MAGNITUDE):
            raise GeometryError(f"thickness must be a positive number, got {thickness!r}",
                                "thickness")
        object.__setattr__(stroke, "thickness", float(thickness))
        stroke.anchor_tree()  # parents must form a forest
        known = {a.name for a in table}
        for i, shape in enumerate(stroke.shapes):
            names = getattr(shape, "anchor", None)
            for n in (names,) if isinstance(names, str) else (names or ()):
                if n is not None and n not in known and n != NEAREST:
                    raise InputError(f"unknown anchor {n!r}", f"flesh/{i}/anchor")
        return stroke

    @staticmethod
    def from_keyframes(backbone: npt.ArrayLike, shapes: Sequence[Shape],
                       keyframes: Iterable[Keyframe], **kw: Any) -> Stroke:
        """A definition whose flesh at Δ = 0 is ``shapes`` and at each ``delta`` looks like
        the matching ``shapes`` of ``keyframes = [(delta, shapes), ...]`` (same topology).
        """
        return Stroke.create(backbone, shapes, keyframes=tuple(keyframes), **kw)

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
        """The index of the anchor called ``name``; raises ``InputError`` if there is none."""
        index = self._anchor_index.get(name)
        if index is None:
            raise InputError(f"unknown anchor {name!r}", "anchor")
        return index

    def nearest_anchors(self, coords: np.ndarray) -> np.ndarray:
        """Index of the anchor whose origin is nearest along the backbone to each of
        ``coords`` ``(n, 2)`` (placed anchors only; -1 where the stroke has none)."""
        placed = [i for i, a in enumerate(self.anchors) if not a.relative]
        if not placed:
            return np.full(len(coords), -1, np.int32)
        ax, _ = self.local(np.array([self.anchors[i].at for i in placed], np.float64))
        px, _ = self.local(coords)
        nearest: np.ndarray = np.asarray(placed, np.int32)[
            np.argmin(np.abs(px[:, None] - ax[None, :]), axis=1)]
        return nearest

    def anchor_tree(self) -> tuple[np.ndarray, np.ndarray]:
        """Parent index (-1 for roots) and depth of every anchor; a cycle raises."""
        n = len(self.anchors)
        parent = np.array([-1 if a.parent is None else a.parent for a in self.anchors], np.int64)
        depth = np.zeros(n, np.int64)
        cur = parent.copy()
        for _ in range(n + 1):
            live = cur >= 0
            if not live.any():
                return parent, depth
            depth[live] += 1
            cur[live] = parent[cur[live]]
        k = int(np.flatnonzero(cur >= 0)[0])
        chain: list[int] = []
        while k not in chain:
            chain.append(k)
            k = int(parent[k])
        names = [self.anchors[i].name for i in chain[chain.index(k):]]
        raise InputError(f"anchor parents form a cycle: {' → '.join(names + names[:1])}", "anchors")

    # -- flesh ----------------------------------------------------------------
    def flesh(self, tolerance: float) -> Picture:
        """The flesh as a Picture in definition coordinates.

        Curves are flattened to ``tolerance`` (definition units); shapes with a
        visible stroke in ``outline`` mode gain their stroke's filled outline
        (nonzero union of same-orientation rings) drawn after their fill.
        Nothing is memoised here: an evaluation's cache holds results
        (:mod:`skeletal.deform.evaluation`).
        """
        return shapes_picture(self.shapes, float(tolerance), self.anchor_index,
                              self.nearest_anchors)


def _application_reach(stroke: Stroke, shape: ApplicationShape) -> np.ndarray:
    """Lateral offsets (definition units) of an application's path nodes, widened by half
    its width on either side; the width defaults to the applied stroke's thickness
    when that stroke is already in the scope (else the nodes alone count)."""

    nodes = to_subpath(shape.path, "flesh/path").nodes()
    _, py = stroke.local(nodes)
    width: Any = shape.params.get("width")  # a number, checked by the application
    if width is None:
        target = stroke.scope.get(shape.stroke)
        width = getattr(target, "thickness", 0.0)
    half = 0.5 * abs(float(width))
    return np.concatenate([py - half, py + half])


def _solve_keyframes(bb: np.ndarray, shapes: tuple[Shape, ...], anchors: tuple[Anchor, ...],
                     keyframes: tuple[Keyframe, ...]
                     ) -> tuple[tuple[Shape, ...], tuple[Anchor, ...]]:
    from skeletal.model.keyframes import keyframed_shapes

    b = float(np.hypot(*(bb[1] - bb[0])))
    u = (bb[1] - bb[0]) / b
    v = np.array([-u[1], u[0]])

    def frame(coords: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        d = np.asarray(coords, dtype=np.float64) - bb[0]
        return d @ u, d @ v

    new_shapes, specs = keyframed_shapes(shapes, keyframes, bb, frame)
    table = list(anchors)
    index = {a.name: i for i, a in enumerate(table)}
    for name, coeff, parent in specs:
        at = bb[0] + coeff[0] * u + coeff[1] * v
        index[name] = len(table)
        table.append(Anchor(name, (float(at[0]), float(at[1])),
                            None if parent is None else index[parent], relative=True))
    return tuple(new_shapes), tuple(table)


def _check_parts(shapes: object, thickness: object, anchors: object, recursion: object,
                 name: object) -> None:
    """``InputError`` naming the argument for values of the wrong kind (Stroke.create)."""
    if not isinstance(shapes, list | tuple):
        raise InputError(f"expected a list of shapes, got {type(shapes).__name__}", "flesh")
    for i, shape in enumerate(shapes):
        if not isinstance(shape, PathShape | PointsShape | ImageShape | ApplicationShape):
            raise InputError(f"expected a shape (PathShape, PointsShape, ImageShape or "
                             f"ApplicationShape), got {type(shape).__name__}", f"flesh/{i}")
    if thickness is not None and (not isinstance(thickness, int | float | np.floating)
                                  or isinstance(thickness, bool)):
        raise InputError(f"expected a number, got {type(thickness).__name__}", "thickness")
    if not isinstance(anchors, list | tuple) or not all(isinstance(a, Anchor) for a in anchors):
        raise InputError("expected a list of Anchor objects", "anchors")
    if recursion is not None and not isinstance(recursion, Mapping):
        raise InputError(f"expected a recursion setting such as {{\"mode\": \"ifs\"}}, got "
                         f"{type(recursion).__name__}", "recursion")
    if not isinstance(name, str):
        raise InputError(f"expected a stroke name (a string), got {type(name).__name__}", "name")
