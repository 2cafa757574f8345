"""The XML pass of SVG stroke import (:mod:`skeletal.io.svg_import`): parsing with
located errors, the root's metadata, reference and size checks before expansion,
colours rewritten by the one colour parser, and the svgelements tree.
"""

from __future__ import annotations

import io
import math
import re
import xml.etree.ElementTree as ET

import svgelements as se

from skeletal.errors import InputError
from skeletal.model.colour import parse_colour, rgba_text

#: Most elements a file may hold once every ``<use>`` is expanded.
MAX_ELEMENTS = 100_000


SVG_NS = "http://www.w3.org/2000/svg"


XLINK_HREF = "{http://www.w3.org/1999/xlink}href"
INKSCAPE_LABEL = "{http://www.inkscape.org/namespaces/inkscape}label"


LIST_SEPARATOR = re.compile(r"[\s,]+")


URL = re.compile(r"url\(\s*['\"]?#([^'\")\s]+)['\"]?\s*\)")


def parse_xml(data: bytes, where: str) -> ET.Element:
    """The root ``<svg>`` element of ``data``; an ``InputError`` for malformed XML."""
    try:
        root = ET.fromstring(data)
    except ET.ParseError as e:
        line, column = e.position
        message = str(e).split(":")[0]
        raise InputError(f"malformed SVG: XML error at line {line}, column {column + 1}: "
                         f"{message}", where) from None
    except (LookupError, ValueError) as e:  # an unknown encoding in the XML declaration
        raise InputError(f"malformed SVG: {' '.join(str(e).split())}", where) from None
    if local_name(root.tag) != "svg":
        raise InputError(f"expected an <svg> root element, got <{local_name(root.tag)}>", where)
    return root


def svg_metadata(data: bytes, where: str) -> tuple[str, str]:
    """The ``(title, desc)`` texts of the root ``<svg>`` (empty strings if absent)."""
    root = parse_xml(data, where)
    found = {"title": "", "desc": ""}
    for el in root:
        tag = local_name(el.tag)
        if tag in found and not found[tag]:
            found[tag] = " ".join("".join(el.itertext()).split())
    return found["title"], found["desc"]


def local_name(tag) -> str:
    """An element's tag without its namespace."""
    return tag.rsplit("}", 1)[-1] if isinstance(tag, str) else ""


def style_value(el: ET.Element, key: str) -> str | None:
    """A presentation property from the ``style`` attribute, else the attribute."""
    for item in el.get("style", "").split(";"):
        k, sep, v = item.partition(":")
        if sep and k.strip() == key:
            return v.strip()
    return el.get(key)


def check_references(root: ET.Element, where: str) -> None:
    """``<use>`` references must not form cycles nor expand past :data:`MAX_ELEMENTS`."""
    by_id = {el.get("id"): el for el in root.iter() if el.get("id")}
    size: dict[int, int] = {}
    active: set[int] = set()

    def expanded(el: ET.Element) -> int:
        key = id(el)
        if key in size:
            return size[key]
        if key in active:
            name = el.get("id") or f"<{local_name(el.tag)}>"
            raise InputError(f"element {name!r}: <use> references form a cycle", where)
        active.add(key)
        total = 1 + sum(expanded(child) for child in el)
        if local_name(el.tag) == "use":
            href = el.get(XLINK_HREF) or el.get("href") or ""
            target = by_id.get(href[1:]) if href.startswith("#") else None
            if target is not None:
                total += expanded(target)
        active.discard(key)
        if total > MAX_ELEMENTS:
            name = el.get("id") or f"<{local_name(el.tag)}>"
            raise InputError(f"element {name!r}: expands to more than {MAX_ELEMENTS} elements "
                             "through <use>", where)
        size[key] = total
        return total

    expanded(root)


def svgelements_tree(root: ET.Element, data: bytes, where: str, moved: bool = False) -> se.SVG:
    """The svgelements tree. Elements that are only drawn where they are used
    (``<symbol>``, ``<marker>``, ``<mask>``) are moved into ``<defs>`` first, and
    symbols become groups: svgelements would draw them in place. Masks become
    clip paths marked ``data-skeletal-mask`` (svgelements reads the content of
    clip paths, with their styles, but not of masks)."""
    parents = {c: p for p in root.iter() for c in p}
    for el in list(root.iter()):
        tag = local_name(el.tag)
        if tag not in ("symbol", "marker", "mask"):
            continue
        if tag == "mask":
            el.tag = el.tag[: -len("mask")] + "clipPath"
            el.set("data-skeletal-mask", "1")
            moved = True
        if tag == "symbol":
            el.tag = el.tag[: -len("symbol")] + "g"
            for key in ("viewBox", "preserveAspectRatio", "x", "y", "width", "height"):
                el.attrib.pop(key, None)
            moved = True
        parent, up = parents[el], parents.get(el)
        while up is not None and local_name(up.tag) != "defs":
            up = parents.get(up)
        if up is None:
            i = list(parent).index(el)
            parent.remove(el)
            defs = ET.Element(f"{{{SVG_NS}}}defs")
            defs.append(el)
            parent.insert(i, defs)
            moved = True
    for el in list(root.iter()):
        if el is not root and local_name(el.tag) == "svg":
            _nested_svg_to_group(el, root)
            moved = True
    if moved:
        data = ET.tostring(root)
    try:
        doc = se.SVG.parse(io.BytesIO(data), reify=False, parse_display_none=True)
    except (ValueError, KeyError, IndexError, TypeError, ArithmeticError, AttributeError,
            ET.ParseError) as e:
        raise InputError(f"cannot read the SVG (svgelements failed: {type(e).__name__}: {e}); "
                         "check its transforms and attributes", where) from None
    if not isinstance(doc, se.SVG):
        raise InputError("expected an <svg> root element", where)
    return doc


def _nested_svg_to_group(el: ET.Element, root: ET.Element) -> None:
    """A nested ``<svg>`` as a ``<g>`` with its viewport transform (svgelements would let
    its ``x``/``y`` leak into its children's). Percentages are of the root viewBox."""
    box = [float(v) for v in LIST_SEPARATOR.split(root.get("viewBox", "").strip()) if v]
    size = box[2:4] if len(box) == 4 else [100.0, 100.0]

    def length(key: str, default: str, whole: float) -> float:
        text = el.attrib.pop(key, default).strip()
        if text.endswith("%"):
            return number_or(text[:-1], 100.0) / 100.0 * whole
        return number_or(se.Length(text).value(), 0.0)

    x, y = length("x", "0", size[0]), length("y", "0", size[1])
    width, height = length("width", "100%", size[0]), length("height", "100%", size[1])
    viewbox = [float(v) for v in LIST_SEPARATOR.split(el.attrib.pop("viewBox", "").strip()) if v]
    aspect = el.attrib.pop("preserveAspectRatio", None)
    transform = f"translate({x!r} {y!r})"
    if len(viewbox) == 4 and viewbox[2] > 0 and viewbox[3] > 0:
        transform = se.Viewbox.viewbox_transform(x, y, width, height, *viewbox, aspect)
    if el.get("transform"):
        transform = f"{el.get('transform')} {transform}"
    el.set("transform", transform)
    el.tag = el.tag[: -len("svg")] + "g"


def number_or(value, default: float) -> float:
    try:
        out = float(value)
    except (TypeError, ValueError):
        return default
    return out if math.isfinite(out) else default


_COLOUR_KEYS = ("fill", "stroke", "stop-color", "color", "flood-color", "lighting-color")


def normal_colours(root: ET.Element) -> bool:
    """Colour values in attributes and ``style`` rewritten as ``#rrggbb[aa]`` where
    :func:`~skeletal.model.colour.parse_colour` reads them (svgelements drops elements
    whose colours it cannot read, e.g. ``rgb(1.5, 2, 3)``); whether any changed."""
    changed = False

    def normal(value: str) -> str:
        text = value.strip()
        if not text or text.lower() in ("none", "currentcolor", "inherit") or "(" in text \
                and text.lower().startswith("url"):
            return value
        try:
            return rgba_text(parse_colour(text))
        except InputError:
            return value

    for el in root.iter():
        for key in _COLOUR_KEYS:
            if key in el.attrib:
                new = normal(el.attrib[key])
                changed |= new != el.attrib[key]
                el.attrib[key] = new
        style = el.get("style")
        if style and any(key in style for key in _COLOUR_KEYS):
            items = []
            for item in style.split(";"):
                k, sep, v = item.partition(":")
                if sep and k.strip() in _COLOUR_KEYS:
                    item = f"{k}:{normal(v)}"
                items.append(item)
            new = ";".join(items)
            changed |= new != style
            el.set("style", new)
    return changed


def viewport_size(root: ET.Element) -> tuple[float, float]:
    """Width and height of the root viewBox (100 × 100 without one): what
    user-space percentages refer to."""
    box = [number_or(v, 0.0) for v in LIST_SEPARATOR.split(root.get("viewBox", "").strip()) if v]
    if len(box) == 4 and box[2] > 0 and box[3] > 0:
        return box[2], box[3]
    return 100.0, 100.0
