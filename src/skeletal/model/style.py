"""Drawing style of one shape (SVG meaning of every field)."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from skeletal.defaults import (
    CAP,
    FILL_RULE,
    JOINT,
    MITRE_LIMIT,
    STROKE_MODE,
    Cap,
    FillRule,
    Joint,
    StrokeMode,
)
from skeletal.model.paint import Layer, Paint

#: Accepted spellings of each choice (``"miter"`` is read as ``"mitre"``).
FILL_RULES = FillRule.accepted()
STROKE_MODES = StrokeMode.accepted()
LINE_JOINS = Joint.accepted()
LINE_CAPS = Cap.accepted()
ROLES = ("paint", "clip", "mask")


@dataclass(frozen=True)
class Style:
    """``fill``/``stroke`` are paints: CSS colour strings, gradients, or ``None`` (no paint).

    ``stroke_width`` is in the shape's own units; ``stroke_linejoin`` is a
    :class:`~skeletal.defaults.Joint` (``"miter"`` is read as ``"mitre"``). With ``stroke_mode ==
    "outline"`` a stroked shape is turned into its filled outline before
    deformation; ``"hairline"`` keeps a line of constant on-page width.
    ``dash`` (SVG ``stroke-dasharray``, lengths in the shape's units, an even
    count) and ``dash_offset`` cut the stroke into dashes; outlined strokes
    are cut before deformation, so the dashes bend.

    ``layers`` are the groups the shape is drawn in, outermost first
    (:class:`~skeletal.model.paint.Layer`). ``role`` ``"clip"`` or ``"mask"``
    makes the shape part of the clip or mask of its innermost layer instead
    of being drawn.
    """

    fill: Paint = "black"
    stroke: Paint = None
    stroke_width: float = 1.0
    opacity: float = 1.0
    fill_rule: str = FILL_RULE
    stroke_mode: str = STROKE_MODE
    stroke_linejoin: str = JOINT
    stroke_linecap: str = CAP
    stroke_miterlimit: float = MITRE_LIMIT
    dash: tuple[float, ...] = ()
    dash_offset: float = 0.0
    layers: tuple[Layer, ...] = ()
    role: str = "paint"

    def __post_init__(self) -> None:
        for name, kind in (("fill_rule", FillRule), ("stroke_mode", StrokeMode),
                           ("stroke_linejoin", Joint), ("stroke_linecap", Cap)):
            object.__setattr__(self, name, kind.of(getattr(self, name), name))

    def with_(self, **changes: Any) -> Style:
        """A copy with some fields changed."""
        return replace(self, **changes)

    @property
    def visible(self) -> bool:
        return self.opacity > 0 and (self.fill is not None or self.stroke is not None)
