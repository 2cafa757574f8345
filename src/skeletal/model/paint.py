"""Paints other than flat colours, and layers composited as a whole.

A :class:`Gradient` is SVG's linear or radial gradient, already resolved:
stops followed through ``href``, ``objectBoundingBox`` units and
``gradientTransform`` folded into one ``matrix`` from gradient space to the
shape's own coordinates. A :class:`MeshPaint` is a gradient seen through a
bending: the colour at a page point is the gradient's colour at its source
point, the source being affine on every triangle of a mesh (DESIGN §2.8's
machinery, used for gradients).

A :class:`Layer` is a group drawn into its own layer and composited once:
``opacity`` (SVG group opacity), a Gaussian ``blur`` (``feGaussianBlur``'s
``stdDeviation``, in the units of the shapes), a clip (the union of the
shapes whose ``Style.role`` is ``"clip"`` for it) and a luminance mask (the
shapes whose role is ``"mask"``). Layers compare by identity: every
application of a stroke draws its own copies.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

from skeletal.model.colour import RGBA, parse_colour, rgba_text

SPREADS = ("pad", "reflect", "repeat")
KINDS = ("linear", "radial")
IDENTITY = (1.0, 0.0, 0.0, 1.0, 0.0, 0.0)

#: One gradient stop: ``(offset, r, g, b, a)``, offset in ``0..1``, colour not premultiplied.
Stop = tuple[float, float, float, float, float]
#: A colour change: straight ``(r, g, b, a)`` in ``0..1`` to new components.
ColourChange = Callable[[RGBA], RGBA]


def matrix_3x3(m: Iterable[float]) -> np.ndarray:
    """An SVG matrix ``(a, b, c, d, e, f)`` as a 3×3 array (column vectors)."""
    a, b, c, d, e, f = (float(v) for v in m)
    return np.array([[a, c, e], [b, d, f], [0.0, 0.0, 1.0]])


def svg_matrix(m: npt.ArrayLike) -> tuple[float, ...]:
    """A 2×3 or 3×3 array as an SVG matrix ``(a, b, c, d, e, f)``."""
    a = np.asarray(m, dtype=np.float64)
    return (float(a[0, 0]), float(a[1, 0]), float(a[0, 1]), float(a[1, 1]),
            float(a[0, 2]), float(a[1, 2]))


@dataclass(frozen=True)
class Gradient:
    """A linear or radial gradient.

    ``geometry``: ``(x1, y1, x2, y2)`` for a linear gradient, ``(cx, cy, r,
    fx, fy, fr)`` for a radial one, in gradient space. ``matrix`` (SVG order)
    maps gradient space to the shape's coordinates. ``stops`` are sorted by
    offset (SVG clamps each offset to at least the one before). ``spread`` is
    ``pad``, ``reflect`` or ``repeat``.
    """

    kind: str
    geometry: tuple[float, ...]
    stops: tuple[Stop, ...]
    matrix: tuple[float, ...] = IDENTITY
    spread: str = "pad"

    def transformed(self, m: npt.ArrayLike) -> Gradient:
        """The gradient after the affine map ``m`` (2×3 or 3×3) of the shape's coordinates."""
        a = np.asarray(m, dtype=np.float64)
        full = np.vstack([a[:2], [0.0, 0.0, 1.0]])
        return replace(self, matrix=svg_matrix(full @ matrix_3x3(self.matrix)))

    def with_alpha(self, alpha: float) -> Gradient:
        """Every stop's alpha multiplied by ``alpha`` (``fill-opacity``)."""
        if alpha == 1.0:
            return self
        return replace(self, stops=tuple((o, r, g, b, a * alpha) for o, r, g, b, a in self.stops))

    def with_colours(self, change: ColourChange) -> Gradient:
        """Every stop's ``(r, g, b, a)`` replaced by ``change((r, g, b, a))``."""
        return replace(self, stops=tuple((o, *change((r, g, b, a)))
                                         for o, r, g, b, a in self.stops))

    def mean_colour(self) -> tuple[float, float, float, float]:
        """The average stop colour, weighted by the offset spans (a flat stand-in)."""
        s = np.array(self.stops, dtype=np.float64).reshape(-1, 5)
        if len(s) == 1:
            r, g, b, a = (float(v) for v in s[0, 1:])
            return r, g, b, a
        offs = np.clip(s[:, 0], 0.0, 1.0)
        w = np.diff(np.concatenate([[0.0], 0.5 * (offs[:-1] + offs[1:]), [1.0]]))
        w = w / w.sum() if w.sum() > 0 else np.full(len(s), 1.0 / len(s))
        r, g, b, a = (float(v) for v in w @ s[:, 1:])
        return r, g, b, a

    @property
    def opaque(self) -> bool:
        return all(a >= 1.0 for *_, a in self.stops)


def _ro(a: npt.ArrayLike, dtype: npt.DTypeLike) -> np.ndarray:
    out: np.ndarray = np.ascontiguousarray(a, dtype=dtype)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class MeshPaint:
    """``gradient`` (in source coordinates) drawn through a triangle mesh.

    ``vertices`` ``(n, 2)`` page coordinates; ``source`` ``(n, 2)`` the same
    vertices in the gradient's shape coordinates (before bending);
    ``triangles`` ``(m, 3)``; ``outline`` the boundary's vertex indices in ring
    order. The mesh covers the painted shape; the shape's own rings clip it.
    """

    gradient: Gradient
    vertices: np.ndarray
    source: np.ndarray
    triangles: np.ndarray
    outline: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "vertices", _ro(np.reshape(self.vertices, (-1, 2)), np.float64))
        object.__setattr__(self, "source", _ro(np.reshape(self.source, (-1, 2)), np.float64))
        object.__setattr__(self, "triangles", _ro(np.reshape(self.triangles, (-1, 3)), np.int64))
        object.__setattr__(self, "outline", _ro(self.outline, np.int64))

    def transformed(self, m: npt.ArrayLike) -> MeshPaint:
        """The mesh after the affine map ``m`` (2×3) of the page."""
        a = np.asarray(m, dtype=np.float64)
        return replace(self, vertices=self.vertices @ a[:2, :2].T + a[:2, 2])

    def with_colours(self, change: ColourChange) -> MeshPaint:
        return replace(self, gradient=self.gradient.with_colours(change))


Paint = str | Gradient | MeshPaint | None
"""A fill or stroke: a CSS colour string, a gradient, a bent gradient, or no paint."""


@dataclass(frozen=True, eq=False)
class Layer:
    """A group composited as a whole (see the module text).

    ``blur`` is the Gaussian's standard deviation ``(sx, sy)`` in the shapes'
    units (``0`` for none); ``name`` is the source element, for messages.
    """

    opacity: float = 1.0
    blur: tuple[float, float] = (0.0, 0.0)
    name: str = ""

    def scaled(self, k: float) -> Layer:
        """A new layer (its own identity) with the blur scaled by ``k``."""
        return Layer(self.opacity, (self.blur[0] * k, self.blur[1] * k), self.name)

    @property
    def blurred(self) -> bool:
        return self.blur[0] > 0 or self.blur[1] > 0


def paint_colours(paint: Paint, change: ColourChange) -> Paint:
    """``paint`` with every colour ``(r, g, b, a)`` replaced by ``change(rgba)``.

    Flat colours come back as ``rgba()`` strings; ``None`` stays ``None``.
    """
    if paint is None:
        return None
    if isinstance(paint, (Gradient, MeshPaint)):
        return paint.with_colours(change)
    return rgba_text(change(parse_colour(paint)))


def transformed_paint(paint: Paint, m: npt.ArrayLike) -> Paint:
    """``paint`` after the affine map ``m`` (2×3) of its shape's coordinates."""
    if isinstance(paint, (Gradient, MeshPaint)):
        return paint.transformed(m)
    return paint
