"""SVG filters read from the XML: what of them becomes a layer's blur.

A filter's ``feGaussianBlur`` primitives on the source graphic (``in``
absent, ``SourceGraphic`` or the previous result) become one Gaussian blur;
two blurs in a chain add as variances. ``stdDeviation`` is one number or
``sx sy`` in the user space of the filtered element
(``primitiveUnits="objectBoundingBox"`` scales it by the element's bounding
box when one is known). Every other primitive is named so the importer can
report it; the filter region is not applied (the blur is not cut off).
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass

from skeletal.io.svg_xml import local_name

_SPLIT = re.compile(r"[\s,]+")


@dataclass(frozen=True)
class FilterEffect:
    """``blur`` ``(sx, sy)`` in user units (or bounding-box fractions when
    ``bbox_units``); ``others`` the names of primitives left out."""

    blur: tuple[float, float]
    others: tuple[str, ...]
    bbox_units: bool = False


def read_filter(el: ET.Element) -> FilterEffect:
    """The blur of the ``<filter>`` element ``el`` and the primitives it leaves out."""
    var_x = var_y = 0.0
    others: list[str] = []
    previous = None
    for child in el:
        tag = local_name(child.tag)
        if not tag.startswith("fe"):
            continue
        source = child.get("in")
        on_source = source in (None, "SourceGraphic") or (source == previous and previous)
        if tag == "feGaussianBlur" and on_source:
            sx, sy = _deviation(child.get("stdDeviation", "0"))
            var_x += sx * sx
            var_y += sy * sy
        elif tag == "feGaussianBlur":
            others.append("feGaussianBlur (of another primitive's result)")
        else:
            others.append(tag)
        previous = child.get("result")
    bbox = (el.get("primitiveUnits") or "").strip() == "objectBoundingBox"
    return FilterEffect((math.sqrt(var_x), math.sqrt(var_y)), tuple(others), bbox)


def _deviation(text: str) -> tuple[float, float]:
    parts = [p for p in _SPLIT.split(text.strip()) if p]
    try:
        values = [float(p) for p in parts[:2]]
    except ValueError:
        return 0.0, 0.0
    if not values or not all(math.isfinite(v) and v >= 0 for v in values):
        return 0.0, 0.0
    return (values[0], values[-1])
