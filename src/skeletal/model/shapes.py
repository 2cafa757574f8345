"""Flesh shapes as drawn in a definition (or on a page), before flattening."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from skeletal.geometry.path import Path
from skeletal.model.style import Style

#: An ``anchor`` that makes every vertex follow the anchor-origin nearest to it along the
#: backbone (so that a part can span between anchored parts).
NEAREST = "nearest"


@dataclass(frozen=True, eq=False)
class PathShape:
    """Lines and curves: covers ``polygon``, ``polyline`` and ``path`` items.

    ``anchor`` is one anchor ID for the whole shape, :data:`NEAREST`, or (for a
    shape whose subpaths are all straight) a tuple with one ID or ``None`` per node.
    ``backface == "hide"`` hides a closed shape whose orientation reverses.
    """

    subpaths: Path
    style: Style = field(default_factory=Style)
    anchor: str | tuple[str | None, ...] | None = None
    backface: str = "show"


@dataclass(frozen=True, eq=False)
class PointsShape:
    """Dots of ``radius`` (definition units) centred at ``points`` ``(n, 2)``; ``anchor``
    as for :class:`PathShape` (a tuple has one ID or ``None`` per point)."""

    points: np.ndarray
    radius: float = 1.0
    style: Style = field(default_factory=Style)
    anchor: str | tuple[str | None, ...] | None = None


@dataclass(frozen=True, eq=False)
class ImageShape:
    """A sampled image (RGBA ``uint8`` ``(h, w, 4)``) placed in a rectangle."""

    pixels: np.ndarray
    x: float
    y: float
    width: float
    height: float
    href: str = ""
    style: Style = field(default_factory=Style)
    anchor: str | None = None




@dataclass(frozen=True, eq=False)
class ApplicationShape:
    """A stroke application inside a definition's flesh (higher-order strokes).

    ``stroke`` names a stroke of the owning scope (it may be the definition
    itself: a recursive stroke); ``path`` is in definition coordinates;
    ``params`` holds the remaining :class:`~skeletal.model.Application`
    keyword arguments (``width``, ``shear``, ``style``, …).
    """

    stroke: str
    path: object
    params: dict[str, Any] = field(default_factory=dict)


Shape = PathShape | PointsShape | ImageShape | ApplicationShape


def shape_numbers(shape: Shape) -> np.ndarray:
    """Every coordinate and size of ``shape`` in one flat array (for magnitude checks)."""
    parts: list[npt.ArrayLike]
    if isinstance(shape, PathShape):
        parts = [np.concatenate([sp.start.ravel(), sp.ctrl.ravel()]) for sp in shape.subpaths]
        parts.append([shape.style.stroke_width])
    elif isinstance(shape, PointsShape):
        parts = [np.asarray(shape.points, float).ravel(), [shape.radius]]
    elif isinstance(shape, ImageShape):
        parts = [[shape.x, shape.y, shape.width, shape.height]]
    else:
        path: Any = getattr(shape, "path", None)  # an application's path, if a Subpath yet
        parts = [np.concatenate([path.start.ravel(), path.ctrl.ravel()])] \
            if hasattr(path, "ctrl") else []
    return np.concatenate([np.asarray(p, float).ravel() for p in parts]) if parts \
        else np.zeros(0)
