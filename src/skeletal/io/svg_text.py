"""SVG ``<text>`` turned into outline paths in the XML, before the drawing is read.

Every ``<text>`` becomes a ``<g>`` with the text element's own attributes
(``id``, ``style``, ``class``, ``transform``, paints, …) holding one
``<path>`` per run of glyphs; a ``<tspan>`` (or ``<textPath>``, laid out on a
straight line with a warning) becomes a nested ``<g>`` with its attributes,
so fills, strokes, opacity and transforms reach the outlines as they would
reach the glyphs. Layout: ``x``/``y`` (absolute, lists per character),
``dx``/``dy`` (relative, lists per character), ``text-anchor`` per text chunk
(a chunk starts at every absolute ``x``), ``letter-spacing``, ``font-size``
(``px``, absolute units, ``em``, ``%``), ``font-family``, ``font-weight``,
``font-style`` (attributes or ``style``, inherited from ancestors);
``xml:space`` white-space handling. Shaping (kerning, ligatures) is
HarfBuzz's; outlines are fontTools' (:mod:`skeletal.io.text_outlines`).
Vertical text, ``rotate``, ``textLength`` and CSS-sheet font properties are
not applied.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np
import svgelements as se

from skeletal.errors import InputError
from skeletal.geometry.path import LINE
from skeletal.io.svg_warnings import WarningLog
from skeletal.io.svg_xml import local_name, style_value
from skeletal.io.text_outlines import BUNDLED_FAMILY, choose_font, text_run

SVG_NS = "http://www.w3.org/2000/svg"
XML_SPACE = "{http://www.w3.org/XML/1998/namespace}space"
_POSITIONAL = ("x", "y", "dx", "dy", "rotate", "textLength", "lengthAdjust")
_FONT_KEYS = ("font-family", "font-size", "font-weight", "font-style", "text-anchor",
              "letter-spacing", "font")
_SPLIT = re.compile(r"[\s,]+")
DEFAULT_SIZE = 16.0
_WEIGHTS = {"normal": 400, "bold": 700, "bolder": 700, "lighter": 300}
#: Most characters of text one file may hold.
MAX_CHARACTERS = 100_000


@dataclass
class _Run:
    subpaths: list
    advance: float
    chunk: int
    anchor: str
    parent: ET.Element


@dataclass
class _Layout:
    x: float = 0.0
    y: float = 0.0
    chunk: int = 0
    runs: list = field(default_factory=list)
    space_before: bool = True  # the previous character was white space (collapsing)


def outline_texts(root: ET.Element, log: WarningLog) -> bool:
    """Replace every ``<text>`` under ``root`` by outline paths; whether any was found."""
    parents = {c: p for p in root.iter() for c in p}
    texts = [el for el in root.iter() if local_name(el.tag) == "text"]
    count = sum(len("".join(el.itertext())) for el in texts)
    if count > MAX_CHARACTERS:
        raise InputError(f"the file holds {count:,} characters of text; at most "
                         f"{MAX_CHARACTERS:,} are outlined", log.where)
    for count, el in enumerate(texts, 1):
        label = repr(el.get("id")) if el.get("id") else f"<text> number {count} (without an id)"
        group = _outline(el, parents, log, label)
        parent = parents[el]
        i = list(parent).index(el)
        parent.remove(el)
        parent.insert(i, group)
    return bool(texts)


def _inherited(el: ET.Element | None, key: str, parents: dict) -> str | None:
    while el is not None:
        value = style_value(el, key)
        if value is not None and value.strip() != "inherit":
            return value.strip()
        el = parents.get(el)
    return None


def _first_family(family: str) -> str:
    names = [f.strip().strip("'\"").strip() for f in family.split(",")]
    return next((n for n in names if n), family)


def _font_size(el: ET.Element | None, parents: dict) -> float:
    chain = []
    while el is not None:
        chain.append(el)
        el = parents.get(el)
    size = DEFAULT_SIZE
    for node in reversed(chain):
        text = style_value(node, "font-size")
        if text is None:
            continue
        text = text.strip()
        try:
            if text.endswith("em") and not text.endswith("rem"):
                size *= float(text[:-2])
            elif text.endswith("%"):
                size *= float(text[:-1]) / 100.0
            else:
                size = float(se.Length(text).value())
        except (ValueError, TypeError):
            continue
    return size if math.isfinite(size) and size > 0 else DEFAULT_SIZE


def _numbers(text: str | None) -> list[float]:
    out = []
    for part in _SPLIT.split((text or "").strip()):
        if not part:
            continue
        try:
            value = float(se.Length(part).value())
        except (ValueError, TypeError):
            continue
        if math.isfinite(value):
            out.append(value)
    return out


def _outline(text_el: ET.Element, parents: dict, log: WarningLog, label: str) -> ET.Element:
    group = ET.Element(f"{{{SVG_NS}}}g", {k: v for k, v in text_el.attrib.items()
                                        if k not in _POSITIONAL})
    layout = _Layout()
    preserve = _inherited(text_el, XML_SPACE, parents) == "preserve"
    _lay_out(text_el, group, layout, parents, log, label, preserve)
    _anchor_chunks(layout.runs)
    for run in layout.runs:
        d = _path_data(run.subpaths)
        if d:
            run.parent.append(ET.Element(f"{{{SVG_NS}}}path", {"d": d}))
    return group


def _lay_out(el: ET.Element, out: ET.Element, layout: _Layout, parents: dict, log: WarningLog,
             label: str, preserve: bool) -> None:
    xs, ys = _numbers(el.get("x")), _numbers(el.get("y"))
    dxs, dys = _numbers(el.get("dx")), _numbers(el.get("dy"))
    family = _inherited(el, "font-family", parents) or "sans-serif"
    weight_text = (_inherited(el, "font-weight", parents) or "normal").lower()
    weight = _WEIGHTS.get(weight_text)
    if weight is None:
        try:
            weight = int(float(weight_text))
        except ValueError:
            weight = 400
    italic = (_inherited(el, "font-style", parents) or "normal").lower() in ("italic", "oblique")
    choice = choose_font(family, weight, italic)
    if choice.substituted:
        name = _first_family(family)
        log.add(f"font:{name}", f"font {name!r} is not installed; its text is drawn in the "
                f"bundled {BUNDLED_FAMILY}", label)
    size = _font_size(el, parents)
    spacing = _numbers(_inherited(el, "letter-spacing", parents))
    anchor = (_inherited(el, "text-anchor", parents) or "start").strip()
    text = _spaces(el.text or "", preserve, layout)
    k = 0
    if xs or ys or dxs or dys:
        # characters with their own position each start a run of their own
        n = max(len(xs), len(ys), len(dxs), len(dys), 1)
        head, text = text[:n], text[n:]
        for k, ch in enumerate(head):
            _move(layout, xs, ys, dxs, dys, k)
            _add(layout, ch, choice.path, size, spacing, anchor, out)
        if not head:
            _move(layout, xs, ys, dxs, dys, 0)
    if text:
        _add(layout, text, choice.path, size, spacing, anchor, out)
    for child in el:
        tag = local_name(child.tag)
        if tag in ("tspan", "textPath", "a"):
            if tag == "textPath":
                log.add("textPath", "text on a path is laid out on a straight line", label)
            sub = ET.Element(f"{{{SVG_NS}}}g", {k: v for k, v in child.attrib.items()
                                               if k not in _POSITIONAL and k != "href"
                                               and not k.endswith("}href")})
            out.append(sub)
            _lay_out(child, sub, layout, parents, log, label, preserve)
        tail = _spaces(child.tail or "", preserve, layout)
        if tail:
            _add(layout, tail, choice.path, size, spacing, anchor, out)


def _spaces(text: str, preserve: bool, layout: _Layout) -> str:
    """SVG white-space handling (``xml:space``), collapsing across pieces."""
    if preserve:
        return text.replace("\n", " ").replace("\t", " ").replace("\r", " ")
    text = text.replace("\n", "").replace("\r", "").replace("\t", " ")
    text = re.sub(" +", " ", text)
    if layout.space_before and text.startswith(" "):
        text = text[1:]
    if text:
        layout.space_before = text.endswith(" ")
    return text


def _move(layout: _Layout, xs, ys, dxs, dys, k: int) -> None:
    if k < len(xs):
        layout.x = xs[k]
        layout.chunk += 1
    if k < len(ys):
        layout.y = ys[k]
    if k < len(dxs):
        layout.x += dxs[k]
    if k < len(dys):
        layout.y += dys[k]


def _add(layout: _Layout, text: str, font: str, size: float, spacing, anchor: str,
         parent: ET.Element) -> None:
    subpaths, advance = text_run(text, font, size, layout.x, layout.y,
                                 spacing[0] if spacing else 0.0)
    layout.runs.append(_Run(subpaths, advance, layout.chunk, anchor, parent))
    layout.x += advance


def _anchor_chunks(runs: list[_Run]) -> None:
    """Shift each chunk left by its advance (``end``) or half of it (``middle``)."""
    chunks: dict[int, list[_Run]] = {}
    for run in runs:
        chunks.setdefault(run.chunk, []).append(run)
    for members in chunks.values():
        anchor = members[0].anchor
        if anchor not in ("middle", "end"):
            continue
        width = sum(r.advance for r in members)
        shift = width / 2.0 if anchor == "middle" else width
        m = np.array([[1.0, 0.0, -shift], [0.0, 1.0, 0.0]])
        for run in members:
            run.subpaths = [sp.transformed(m) for sp in run.subpaths]


def _path_data(subpaths) -> str:
    parts = []
    for sp in subpaths:
        x, y = sp.start.tolist()
        parts.append(f"M{x!r} {y!r}")
        for kind, (c1, c2, end) in zip(sp.kinds.tolist(), sp.ctrl.tolist(), strict=True):
            if kind == LINE:
                parts.append(f"L{end[0]!r} {end[1]!r}")
            else:
                parts.append(f"C{c1[0]!r} {c1[1]!r} {c2[0]!r} {c2[1]!r} {end[0]!r} {end[1]!r}")
        if sp.closed:
            parts.append("Z")
    return "".join(parts)
