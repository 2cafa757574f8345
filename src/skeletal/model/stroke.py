"""A stroke definition: flesh drawn around a reference backbone and thickness."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from skeletal.errors import GeometryError, InputError
from skeletal.model.drawing import shapes_picture
from skeletal.model.picture import Picture
from skeletal.model.shapes import Shape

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
    scope: dict = field(default_factory=dict, repr=False, compare=False)
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    @staticmethod
    def create(backbone, shapes, thickness: float | None = None, anchors=(), keyframes=(),
               recursion=None, name: str = "", scope: dict | None = None) -> Stroke:
        """Check and build a definition.

        ``scope`` maps stroke names to strokes for applications inside the
        flesh (it may be filled in after creation, so strokes can refer to each
        other and to themselves).
        """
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
        stroke = Stroke(bb, 1.0, shapes, tuple(anchors), tuple(keyframes), recursion, name,
                        {} if scope is None else scope)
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
        index = self._cache.get("anchor_index")
        if index is None:
            index = self._cache["anchor_index"] = {a.name: i for i, a in enumerate(self.anchors)}
        if name not in index:
            raise InputError(f"unknown anchor {name!r}", "anchor")
        return index[name]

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
            pic = shapes_picture(self.shapes, key, self.anchor_index)
            if len(self._cache) > 16:
                self._cache.clear()  # memo only: recomputed on demand
            self._cache[key] = pic
        return pic
