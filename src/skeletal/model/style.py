"""Drawing style of one shape (SVG meaning of every field)."""

from __future__ import annotations

from dataclasses import dataclass, replace

FILL_RULES = ("nonzero", "evenodd")
STROKE_MODES = ("outline", "hairline")
LINE_JOINS = ("miter", "round", "bevel")
LINE_CAPS = ("butt", "round", "square")


@dataclass(frozen=True)
class Style:
    """``fill``/``stroke`` are CSS colour strings or ``None`` (no paint).

    ``stroke_width`` is in the shape's own units. With ``stroke_mode ==
    "outline"`` a stroked shape is turned into its filled outline before
    deformation; ``"hairline"`` keeps a line of constant on-page width.
    """

    fill: str | None = "black"
    stroke: str | None = None
    stroke_width: float = 1.0
    opacity: float = 1.0
    fill_rule: str = "nonzero"
    stroke_mode: str = "outline"
    stroke_linejoin: str = "miter"
    stroke_linecap: str = "butt"
    stroke_miterlimit: float = 4.0

    def with_(self, **changes) -> Style:
        """A copy with some fields changed."""
        return replace(self, **changes)

    @property
    def visible(self) -> bool:
        return self.opacity > 0 and (self.fill is not None or self.stroke is not None)
