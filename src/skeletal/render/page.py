"""The page a picture is drawn on: one framing rule for SVG, PNG and PDF.

With a ``canvas`` (``{"width", "height", "background"?}``, page units) the
page shows ``0..width`` × ``0..height``. Without one it shows the picture's
bounds (dot radii included) grown by the farthest reach of any stroke's paint
(half its width, times the mitre limit for mitre joins, times √2 for square
caps), plus a margin of ``margin`` (a fraction of the larger side; 1 page unit
for a picture without extent). SVG's viewBox, PNG's pixels
(``ceil(width·scale)`` × ``ceil(height·scale)``) and PDF's page
(``width·scale`` × ``height·scale`` points) all come from :func:`page_of`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from numbers import Real

from skeletal.defaults import Cap, Joint
from skeletal.errors import InputError
from skeletal.limits import MAX_MAGNITUDE, MIN_SIZE
from skeletal.model.picture import Picture
from skeletal.model.style import Style

#: Margin around the picture bounds when no canvas is given, as a fraction of the larger side.
MARGIN = 0.02
CANVAS_KEYS = ("width", "height", "background")


@dataclass(frozen=True)
class Page:
    """The page rectangle in page units: origin ``(x, y)``, ``width`` × ``height``;
    ``background`` the canvas's CSS colour or ``None``."""

    x: float
    y: float
    width: float
    height: float
    background: str | None = None

    @property
    def box(self) -> tuple[float, float, float, float]:
        return self.x, self.y, self.width, self.height


def paint_reach(style: Style) -> float:
    """How far a stroke's paint can reach from its path, in the shape's units."""
    if style.stroke is None or style.stroke_width <= 0:
        return 0.0
    factor = 1.0
    if style.stroke_linejoin == Joint.MITRE:
        factor = max(factor, style.stroke_miterlimit)
    if style.stroke_linecap == Cap.SQUARE:
        factor = max(factor, math.sqrt(2.0))
    return 0.5 * style.stroke_width * factor


def page_of(picture: Picture, canvas: dict[str, object] | None = None, *,
            margin: float = MARGIN) -> Page:
    """The page of ``picture``: the ``canvas`` checked, or the picture's framed bounds."""
    if canvas is not None:
        return _canvas_page(canvas)
    if picture.shape_count and len(picture.coords):
        xmin, ymin, xmax, ymax = (float(v) for v in picture.bounds())
        reach = max((paint_reach(s.style) for s in picture.shapes if s.kind == "path"),
                    default=0.0)
    else:
        xmin = ymin = xmax = ymax = reach = 0.0
    if not all(math.isfinite(v) for v in (xmin, ymin, xmax, ymax, reach)):
        raise InputError("picture has non-finite coordinates", "picture")
    xmin, ymin, xmax, ymax = xmin - reach, ymin - reach, xmax + reach, ymax + reach
    pad = margin * max(xmax - xmin, ymax - ymin) or 1.0
    return Page(xmin - pad, ymin - pad, xmax - xmin + 2 * pad, ymax - ymin + 2 * pad)


def framed(picture: Picture, *, margin: float = MARGIN) -> tuple[Picture, dict[str, float]]:
    """``picture`` moved onto a canvas of its own page (see :func:`page_of`), origin at 0."""
    page = page_of(picture, margin=margin)
    moved = picture.transformed([[1.0, 0.0, -page.x], [0.0, 1.0, -page.y]])
    return moved, {"width": page.width, "height": page.height}


def _canvas_page(canvas: object) -> Page:
    if not isinstance(canvas, dict):
        raise InputError(f"expected a dict with width and height, got {canvas!r}", "canvas")
    unknown = set(canvas) - set(CANVAS_KEYS)
    if unknown:
        raise InputError(f"unknown keys {sorted(unknown)}", "canvas")
    size = []
    for key in ("width", "height"):
        if key not in canvas:
            raise InputError(f"missing {key!r}", "canvas")
        value = canvas[key]
        number = float(value) if isinstance(value, Real) and not isinstance(value, bool) else 0.0
        if not (math.isfinite(number) and MIN_SIZE <= number <= MAX_MAGNITUDE):
            raise InputError(f"expected a positive number from {MIN_SIZE:g} to "
                             f"{MAX_MAGNITUDE:g}, got {value!r}", f"canvas/{key}")
        size.append(number)
    background = canvas.get("background")
    if isinstance(background, str) and background.strip().lower() == "none":
        background = None
    return Page(0.0, 0.0, size[0], size[1], None if background is None else str(background))
