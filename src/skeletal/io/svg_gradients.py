"""SVG paint servers read from the XML: linear and radial gradients as model gradients.

Everything SVG 1.1/2 gives a gradient is read: ``gradientUnits``
(``objectBoundingBox``, the default, maps the unit square onto the shape's
bounding box; ``userSpaceOnUse`` takes lengths in the referencing element's
user space, percentages of the root viewBox), ``gradientTransform``,
``spreadMethod``, ``href`` / ``xlink:href`` inheritance of every attribute
the chain does not set and of the stops (from the first gradient in the
chain that has any), ``stop-color`` and ``stop-opacity`` (attribute or
``style``, ``currentColor`` from the stop's or its ancestors' ``color``),
offsets clamped to ``0..1`` and to at least the previous one, the focal
point ``fx``/``fy`` (default the centre) and focal radius ``fr``.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET

import numpy as np
import svgelements as se

from skeletal.errors import InputError
from skeletal.io.svg_xml import XLINK_HREF, local_name, style_value
from skeletal.model.colour import parse_colour
from skeletal.model.paint import Gradient, svg_matrix

_ATTRS = ("gradientUnits", "gradientTransform", "spreadMethod")
_GEOMETRY = {
    "linear": (("x1", "0%"), ("y1", "0%"), ("x2", "100%"), ("y2", "0%")),
    "radial": (("cx", "50%"), ("cy", "50%"), ("r", "50%"), ("fx", None), ("fy", None),
               ("fr", "0%")),
}
_AXIS = {"x1": 0, "x2": 0, "cx": 0, "fx": 0, "y1": 1, "y2": 1, "cy": 1, "fy": 1, "r": 2, "fr": 2}
_NUMBER = re.compile(r"^\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*(%?)\s*$")


class GradientTable:
    """The paint servers of one document, by ``id``."""

    def __init__(self, root: ET.Element, viewport: tuple[float, float]):
        self.by_id = {el.get("id"): el for el in root.iter() if el.get("id")}
        self.parents = {c: p for p in root.iter() for c in p}
        self.viewport = viewport

    def kind(self, ident: str) -> str | None:
        """``"gradient"``, ``"pattern"`` or ``None`` (no such paint server)."""
        tag = local_name(getattr(self.by_id.get(ident), "tag", ""))
        if tag in ("linearGradient", "radialGradient"):
            return "gradient"
        return "pattern" if tag == "pattern" else None

    def _chain(self, ident: str) -> list[ET.Element]:
        chain, el = [], self.by_id.get(ident)
        while el is not None and el not in chain and local_name(el.tag).endswith("Gradient"):
            chain.append(el)
            href = el.get(XLINK_HREF) or el.get("href") or ""
            el = self.by_id.get(href[1:]) if href.startswith("#") else None
        return chain

    def gradient(self, ident: str, to_definition: np.ndarray, bbox) -> Gradient | None:
        """The gradient ``ident`` for a shape whose user space maps to the definition by
        ``to_definition`` (3×3) and whose bounding box (user space) ``bbox()`` gives
        (called only for bounding-box units).

        ``None`` when it paints nothing: no stops, or bounding-box units on a shape
        without width or height.
        """
        chain = self._chain(ident)
        if not chain:
            return None
        kind = "linear" if local_name(chain[0].tag) == "linearGradient" else "radial"

        def attr(name: str, same_kind: bool = False) -> str | None:
            for el in chain:
                if same_kind and local_name(el.tag) != local_name(chain[0].tag):
                    continue
                if el.get(name) is not None:
                    return el.get(name)
            return None

        stops = next(([s for s in el if local_name(s.tag) == "stop"] for el in chain
                      if any(local_name(s.tag) == "stop" for s in el)), [])
        if not stops:
            return None
        user = (attr("gradientUnits") or "").strip() == "userSpaceOnUse"
        geometry: list[float] = []
        for name, default in _GEOMETRY[kind]:
            text = attr(name, same_kind=True)
            if text is None:
                text = default
            if text is None:  # fx, fy default to cx, cy
                geometry.append(geometry[0 if name == "fx" else 1])
                continue
            geometry.append(self._length(text, name, user))
        m = np.eye(3)
        if not user:
            box = bbox()
            if box is None:
                return None
            x0, y0, x1, y1 = box
            if not (x1 - x0 > 0 and y1 - y0 > 0):
                return None
            m = np.array([[x1 - x0, 0.0, x0], [0.0, y1 - y0, y0], [0.0, 0.0, 1.0]])
        transform = attr("gradientTransform")
        if transform:
            t = se.Matrix(transform)
            m = m @ np.array([[t.a, t.c, t.e], [t.b, t.d, t.f], [0.0, 0.0, 1.0]])
        m = np.asarray(to_definition, dtype=np.float64) @ m
        if not np.all(np.isfinite(m)):
            raise InputError(f"gradient {ident!r}: transform is not finite")
        spread = (attr("spreadMethod") or "pad").strip()
        return Gradient(kind, tuple(geometry), self._stops(stops), svg_matrix(m),
                        spread if spread in ("pad", "reflect", "repeat") else "pad")

    def _length(self, text: str, name: str, user: bool) -> float:
        m = _NUMBER.match(text)
        if m is None:
            try:
                value = float(se.Length(text).value())
            except (ValueError, TypeError):
                value = 0.0
            return value if math.isfinite(value) else 0.0
        value = float(m.group(1))
        if not math.isfinite(value):
            return 0.0
        if m.group(2) != "%":
            return value
        value /= 100.0
        if not user:
            return value
        w, h = self.viewport
        scale = (w, h, math.sqrt((w * w + h * h) / 2.0))[_AXIS[name]]
        return value * scale

    def _stops(self, stops: list[ET.Element]) -> tuple:
        out, last = [], 0.0
        for stop in stops:
            m = _NUMBER.match(stop.get("offset", "0"))
            offset = 0.0
            if m is not None:
                offset = float(m.group(1)) / (100.0 if m.group(2) else 1.0)
            offset = max(last, min(1.0, max(0.0, offset if math.isfinite(offset) else 0.0)))
            last = offset
            colour = style_value(stop, "stop-color") or "black"
            try:
                r, g, b, a = parse_colour(colour, self._current(stop))
            except InputError:
                r, g, b, a = 0.0, 0.0, 0.0, 1.0
            try:
                opacity = float(style_value(stop, "stop-opacity") or 1.0)
            except ValueError:
                opacity = 1.0
            opacity = min(1.0, max(0.0, opacity)) if math.isfinite(opacity) else 1.0
            out.append((offset, r, g, b, a * opacity))
        return tuple(out)

    def _current(self, el: ET.Element | None) -> str | None:
        """The inherited ``color`` of ``el`` (``None``: the initial black)."""
        while el is not None:
            value = style_value(el, "color")
            if value and value.strip().lower() not in ("inherit", "currentcolor"):
                return value
            el = self.parents.get(el)
        return None
