"""Stroke definitions drawn as SVG, in Inkscape, Illustrator or by hand (DESIGN §3.2).

Roles of elements, by ``id``, ``inkscape:label`` or Illustrator's ``data-name``:

- ``backbone``: a ``<line>`` or a two-point path/polyline, from B0 to B1;
- ``thickness``: a line (from the backbone's start); its length is t;
- ``data-anchor="start" | "end" | "middle" | FRACTION | "X,Y"`` on an element or
  a group anchors it to an anchor-origin there (a fraction of the backbone, or
  a point in the file's user units); an anchored element inside an anchored
  group gets the group's anchor as its parent. Anchors are named after the
  element's ``inkscape:label``, ``data-name`` or ``id``, else ``anchor-N``.
  A trailing ``rigid`` (``data-anchor="end rigid"``) makes the anchor rigid
  (DESIGN §8): its part turns with the path instead of bending;
- ``data-anchor="nearest"`` makes every vertex of an element follow the
  anchor-origin nearest to it along the backbone, so that a part (an arrow's
  shaft) spans between anchored parts (its fletching and head);
- ``data-mode="tile"`` on the root ``<svg>`` makes tile mode the stroke's
  default (DESIGN §8);
- every other visible element is flesh.

Everything is read in the file's own user units: the coordinates of the root
``viewBox``, without the root's ``width``/``height`` scaling. Transforms,
``<use>``, CSS (``style`` attributes and ``<style>`` sheets, as far as
svgelements reads them), units and group opacity (multiplied down to each
shape) are applied. Lines, quadratics and cubics are kept exactly; arcs
become cubics within ``1e-9`` of their radius (our own SVG path reader for
``<path>``, the same construction for the arcs of rounded rectangles, circles
and ellipses), and the element's transform is applied to the control points,
which is exact. A transformed stroke width is scaled by ``sqrt|det|`` of its
transform (svgelements' ``implicit_stroke_width``); ``vector-effect:
non-scaling-stroke`` keeps it as written and draws the stroke as a hairline.

What cannot be carried over is reported: a gradient or pattern paint is drawn
flat in its first stop's colour (mid-grey, :data:`FALLBACK_COLOUR`, when none
can be read) with a :class:`SVGImportWarning`; images, clip paths, masks,
filters and markers are left out and dashed strokes drawn solid, each with a
warning; text is an error (convert it to paths first). Group opacity is
multiplied into each shape's opacity, so shapes that overlap inside a
translucent group show through each other (in SVG the group is composited
once). Hidden elements (``display: none``,
``visibility: hidden``) are not flesh, but a hidden backbone or thickness
guide still counts.
"""

from __future__ import annotations

import io
import math
import re
import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import svgelements as se

from skeletal.defaults import JOINT, MITRE_LIMIT, Joint
from skeletal.errors import InputError
from skeletal.geometry.path import CUBIC, LINE, Subpath, line_ctrl
from skeletal.geometry.svgpath import arc_piece_counts, parse_path
from skeletal.model.drawing import shapes_picture
from skeletal.model.shapes import NEAREST, PathShape
from skeletal.model.stroke import STROKE_MODES, Anchor, Stroke
from skeletal.model.style import Style
from skeletal.suggest import did_you_mean

#: Flat colour of a gradient or pattern paint whose first stop cannot be read.
FALLBACK_COLOUR = "#808080"
#: Most elements a file may hold once every ``<use>`` is expanded.
MAX_ELEMENTS = 100_000

SVG_NS = "http://www.w3.org/2000/svg"
XLINK_HREF = "{http://www.w3.org/1999/xlink}href"
INKSCAPE_LABEL = "{http://www.inkscape.org/namespaces/inkscape}label"
ROLES = ("backbone", "thickness")

_LINEJOINS = {"miter": Joint.MITRE, "miter-clip": Joint.MITRE, "arcs": Joint.MITRE,
              "round": Joint.ROUND, "bevel": Joint.BEVEL}
_LINECAPS = ("butt", "round", "square")
_URL = re.compile(r"url\(\s*['\"]?#([^'\")\s]+)['\"]?\s*\)")
_SPLIT = re.compile(r"[\s,]+")
#: The ``rigid`` keyword at the end of a ``data-anchor`` value.
_RIGID = re.compile(r"(?:^|[\s,]+)rigid\s*$", re.IGNORECASE)


class SVGImportWarning(UserWarning):
    """Something in an SVG stroke definition was approximated or left out."""


def load_svg_stroke(path, *, backbone=None, thickness: float | None = None,
                    name: str = "") -> Stroke:
    """The stroke defined by the SVG file ``path`` (DESIGN §3.2).

    ``backbone`` (``[[x0, y0], [x1, y1]]``) and ``thickness`` override the
    file's own, in the file's user units. Without either a backbone element
    or ``backbone``, the backbone is the horizontal line through the middle
    of the flesh's bounding box, left to right; without a thickness, the
    default of DESIGN §2.1. ``name`` defaults to the file's stem.

    Raises :class:`InputError` naming the file (and the element, where one is
    at fault) for an unreadable or malformed file, text, a backbone or
    thickness that is not a line, a bad ``data-anchor`` or no drawable flesh.
    """
    path = Path(path)
    where = str(path)
    try:
        data = path.read_bytes()
    except OSError as e:
        raise InputError(f"cannot read the SVG file: {e.strerror or e}", where) from None
    return parse_svg_stroke(data, where, backbone=backbone, thickness=thickness,
                            name=name or path.stem)


def parse_svg_stroke(data: bytes, where: str, *, backbone=None, thickness: float | None = None,
                     name: str = "") -> Stroke:
    """The stroke defined by the SVG text ``data``; ``where`` names it in errors and warnings.

    See :func:`load_svg_stroke`.
    """
    root = parse_xml(data, where)
    try:
        _check_references(root, where)
        gradients = _paint_servers(root)
        doc = _svgelements(root, data, where)
        reader = _Reader(where, gradients, _inverse_viewport(doc))
        reader.walk(doc, reader.context(doc, _own(doc), "<svg>", _Context()))
    except RecursionError:
        raise InputError("elements are nested too deeply", where) from None
    mode = str(root.get("data-mode", "stretch")).strip()
    if mode not in STROKE_MODES:
        raise InputError(f"<svg> data-mode: expected one of {', '.join(STROKE_MODES)}, got "
                         f"{mode!r}{did_you_mean(mode, STROKE_MODES)}", where)
    if NEAREST in (s.anchor for s in reader.shapes) and not reader.anchor_specs:
        raise InputError(f'data-anchor "{NEAREST}" needs anchored elements; there are none',
                         where)
    return reader.stroke(backbone, thickness, name, mode)


def parse_xml(data: bytes, where: str) -> ET.Element:
    """The root ``<svg>`` element of ``data``; an ``InputError`` for malformed XML."""
    try:
        root = ET.fromstring(data)
    except ET.ParseError as e:
        line, column = e.position
        message = str(e).split(":")[0]
        raise InputError(f"malformed SVG: XML error at line {line}, column {column + 1}: "
                         f"{message}", where) from None
    if _local(root.tag) != "svg":
        raise InputError(f"expected an <svg> root element, got <{_local(root.tag)}>", where)
    return root


def svg_metadata(data: bytes, where: str) -> tuple[str, str]:
    """The ``(title, desc)`` texts of the root ``<svg>`` (empty strings if absent)."""
    root = parse_xml(data, where)
    found = {"title": "", "desc": ""}
    for el in root:
        tag = _local(el.tag)
        if tag in found and not found[tag]:
            found[tag] = " ".join("".join(el.itertext()).split())
    return found["title"], found["desc"]


# -- XML pass ------------------------------------------------------------------------


def _local(tag) -> str:
    return tag.rsplit("}", 1)[-1] if isinstance(tag, str) else ""


def _style_value(el: ET.Element, key: str) -> str | None:
    for item in el.get("style", "").split(";"):
        k, sep, v = item.partition(":")
        if sep and k.strip() == key:
            return v.strip()
    return el.get(key)


def _check_references(root: ET.Element, where: str) -> None:
    """``<use>`` references must not form cycles nor expand past :data:`MAX_ELEMENTS`."""
    by_id = {el.get("id"): el for el in root.iter() if el.get("id")}
    size: dict[int, int] = {}
    active: set[int] = set()

    def expanded(el: ET.Element) -> int:
        key = id(el)
        if key in size:
            return size[key]
        if key in active:
            name = el.get("id") or f"<{_local(el.tag)}>"
            raise InputError(f"element {name!r}: <use> references form a cycle", where)
        active.add(key)
        total = 1 + sum(expanded(child) for child in el)
        if _local(el.tag) == "use":
            href = el.get(XLINK_HREF) or el.get("href") or ""
            target = by_id.get(href[1:]) if href.startswith("#") else None
            if target is not None:
                total += expanded(target)
        active.discard(key)
        if total > MAX_ELEMENTS:
            name = el.get("id") or f"<{_local(el.tag)}>"
            raise InputError(f"element {name!r}: expands to more than {MAX_ELEMENTS} elements "
                             "through <use>", where)
        size[key] = total
        return total

    expanded(root)


def _paint_servers(root: ET.Element) -> dict[str, tuple[str, str | None]]:
    """``id → (kind, flat colour)`` of gradients (their first stop, following ``href``;
    None if none can be read) and patterns (None)."""
    by_id = {el.get("id"): el for el in root.iter() if el.get("id")}
    out: dict[str, tuple[str, str | None]] = {}
    for pid, el in by_id.items():
        tag = _local(el.tag)
        if tag not in ("linearGradient", "radialGradient", "pattern"):
            continue
        colour, seen = None, set()
        while el is not None and id(el) not in seen and _local(el.tag).endswith("Gradient"):
            seen.add(id(el))
            stops = [s for s in el if _local(s.tag) == "stop"]
            if stops:
                colour = _stop_colour(stops[0])
                break
            href = el.get(XLINK_HREF) or el.get("href") or ""
            el = by_id.get(href[1:]) if href.startswith("#") else None
        out[pid] = ("pattern" if tag == "pattern" else "gradient", colour)
    return out


def _stop_colour(stop: ET.Element) -> str | None:
    value = _style_value(stop, "stop-color") or "black"
    colour = se.Color(value)
    if colour.value is None:
        return None
    opacity = _float(_style_value(stop, "stop-opacity"), 1.0)
    colour.opacity = colour.opacity * max(0.0, min(1.0, opacity))
    return _colour_text(colour)


def _svgelements(root: ET.Element, data: bytes, where: str) -> se.SVG:
    """The svgelements tree. Elements that are only drawn where they are used
    (``<symbol>``, ``<marker>``, ``<mask>``) are moved into ``<defs>`` first, and
    symbols become groups: svgelements would draw them in place."""
    parents = {c: p for p in root.iter() for c in p}
    moved = False
    for el in list(root.iter()):
        tag = _local(el.tag)
        if tag not in ("symbol", "marker", "mask"):
            continue
        if tag == "symbol":
            el.tag = el.tag[: -len("symbol")] + "g"
            for key in ("viewBox", "preserveAspectRatio", "x", "y", "width", "height"):
                el.attrib.pop(key, None)
            moved = True
        parent, up = parents[el], parents.get(el)
        while up is not None and _local(up.tag) != "defs":
            up = parents.get(up)
        if up is None:
            i = list(parent).index(el)
            parent.remove(el)
            defs = ET.Element(f"{{{SVG_NS}}}defs")
            defs.append(el)
            parent.insert(i, defs)
            moved = True
    for el in list(root.iter()):
        if el is not root and _local(el.tag) == "svg":
            _nested_svg_to_group(el, root)
            moved = True
    if moved:
        data = ET.tostring(root)
    try:
        doc = se.SVG.parse(io.BytesIO(data), reify=False, parse_display_none=True)
    except (ValueError, KeyError, IndexError, TypeError, ZeroDivisionError, AttributeError,
            ET.ParseError) as e:
        raise InputError(f"cannot read the SVG (svgelements failed: {type(e).__name__}: {e}); "
                         "check its transforms and attributes", where) from None
    if not isinstance(doc, se.SVG):
        raise InputError("expected an <svg> root element", where)
    return doc


def _nested_svg_to_group(el: ET.Element, root: ET.Element) -> None:
    """A nested ``<svg>`` as a ``<g>`` with its viewport transform (svgelements would let
    its ``x``/``y`` leak into its children's). Percentages are of the root viewBox."""
    box = [float(v) for v in _SPLIT.split(root.get("viewBox", "").strip()) if v]
    size = box[2:4] if len(box) == 4 else [100.0, 100.0]

    def length(key: str, default: str, whole: float) -> float:
        text = el.attrib.pop(key, default).strip()
        if text.endswith("%"):
            return _float(text[:-1], 100.0) / 100.0 * whole
        return _float(se.Length(text).value(), 0.0)

    x, y = length("x", "0", size[0]), length("y", "0", size[1])
    width, height = length("width", "100%", size[0]), length("height", "100%", size[1])
    viewbox = [float(v) for v in _SPLIT.split(el.attrib.pop("viewBox", "").strip()) if v]
    aspect = el.attrib.pop("preserveAspectRatio", None)
    transform = f"translate({x!r} {y!r})"
    if len(viewbox) == 4 and viewbox[2] > 0 and viewbox[3] > 0:
        transform = se.Viewbox.viewbox_transform(x, y, width, height, *viewbox, aspect)
    if el.get("transform"):
        transform = f"{el.get('transform')} {transform}"
    el.set("transform", transform)
    el.tag = el.tag[: -len("svg")] + "g"


def _matrix(m) -> np.ndarray:
    """A svgelements Matrix as a 3x3 numpy matrix (column vectors)."""
    m = se.Matrix(m)
    return np.array([[m.a, m.c, m.e], [m.b, m.d, m.f], [0.0, 0.0, 1.0]])


def _inverse_viewport(doc: se.SVG) -> np.ndarray:
    """The inverse of the root's viewBox-to-viewport map (identity without a viewBox)."""
    try:
        vt = doc.viewbox_transform
    except ZeroDivisionError:
        vt = ""
    m = _matrix(vt) if vt else np.eye(3)
    if abs(np.linalg.det(m)) < 1e-300:
        return np.eye(3)
    return np.linalg.inv(m)


def _colour_text(colour: se.Color) -> str:
    r, g, b, a = colour.red, colour.green, colour.blue, colour.alpha
    return f"#{r:02x}{g:02x}{b:02x}" if a == 255 else f"#{r:02x}{g:02x}{b:02x}{a:02x}"


# -- svgelements tree -----------------------------------------------------------------


@dataclass
class _Context:
    opacity: float = 1.0
    hidden: bool = False
    anchor: int | None = None  # index into _Reader.anchor_specs
    role: str | None = None
    nearest: bool = False  # vertices follow their nearest anchor


@dataclass
class _AnchorSpec:
    name: str
    at: str
    element: str
    parent: int | None
    rigid: bool = False


@dataclass
class _Reader:
    where: str
    gradients: dict
    inverse_viewport: np.ndarray
    shapes: list = field(default_factory=list)
    roles: dict = field(default_factory=lambda: {r: [] for r in ROLES})
    anchor_specs: list = field(default_factory=list)
    tags: dict = field(default_factory=dict)

    # -- walking --
    def walk(self, node, ctx: _Context) -> None:
        for child in node:
            if not isinstance(child, list | se.Shape | se.Text | se.Image):
                continue
            attrs = _own(child)
            label = self.label(child, attrs)
            sub = self.context(child, attrs, label, ctx)
            if isinstance(child, list):
                self.walk(child, sub)
            elif isinstance(child, se.Text):
                if sub.hidden or not (child.text or "").strip():
                    continue
                raise InputError(f"element {label}: text is not supported; convert text to "
                                 "paths (Inkscape: Path ▸ Object to Path)", self.where)
            elif isinstance(child, se.Image):
                if not sub.hidden:
                    self.warn(f"element {label}: images in SVG stroke definitions are left out")
            elif isinstance(child, se.Shape):
                self.shape(child, attrs, label, sub)

    def context(self, node, attrs: dict, label: str, ctx: _Context) -> _Context:
        sub = _Context(ctx.opacity, ctx.hidden, ctx.anchor, ctx.role, ctx.nearest)
        opacity = _float(attrs.get("opacity"), 1.0)
        sub.opacity *= min(max(opacity, 0.0), 1.0)
        if str(attrs.get("display", "")).strip().lower() == "none":
            sub.hidden = True
        role = _role(attrs)
        if role is not None:
            sub.role = role
        anchor = attrs.get("data-anchor")
        if anchor is not None and sub.role is None:
            at, rigid = _RIGID.subn("", str(anchor).strip())
            if at.strip().lower() == NEAREST:
                sub.nearest = True
                if rigid:
                    raise InputError(f'element {label}: data-anchor: "rigid" belongs to an '
                                     f'anchor-origin, not to "{NEAREST}"', self.where)
                return sub
            name = attrs.get(INKSCAPE_LABEL) or attrs.get("data-name") or attrs.get("id")
            name = self.unique(name or f"anchor-{len(self.anchor_specs) + 1}")
            self.anchor_specs.append(_AnchorSpec(name, at, label, ctx.anchor, bool(rigid)))
            sub.anchor = len(self.anchor_specs) - 1
            sub.nearest = False
        for key in ("clip-path", "mask", "filter"):
            value = str(attrs.get(key, "none")).strip()
            if value and value != "none" and not sub.hidden and sub.role is None:
                self.warn(f"element {label}: {key} is not supported and is left out")
        return sub

    def unique(self, name: str) -> str:
        taken = {a.name for a in self.anchor_specs} | {NEAREST}
        if name not in taken:
            return name
        k = 2
        while f"{name}-{k}" in taken:
            k += 1
        return f"{name}-{k}"

    def label(self, node, attrs: dict) -> str:
        for key in ("id", INKSCAPE_LABEL, "data-name"):
            if attrs.get(key):
                return repr(str(attrs[key]))
        tag = attrs.get("tag") or type(node).__name__.lower()
        self.tags[tag] = n = self.tags.get(tag, 0) + 1
        return f"<{tag}> number {n} (without an id)"

    def warn(self, message: str) -> None:
        warnings.warn(f"{self.where}: {message}", SVGImportWarning, stacklevel=4)

    # -- shapes --
    def shape(self, node: se.Shape, attrs: dict, label: str, ctx: _Context) -> None:
        values = node.values
        subpaths = self.geometry(node, attrs, label)
        if ctx.role is not None:
            self.roles[ctx.role].append((label, subpaths))
            return
        visibility = str(values.get("visibility", "visible")).strip().lower()
        if ctx.hidden or visibility in ("hidden", "collapse") or not subpaths:
            return
        style = self.style(node, label, ctx)
        if not style.visible:
            return
        anchor = None if ctx.anchor is None else self.anchor_specs[ctx.anchor].name
        self.shapes.append(PathShape(subpaths, style, NEAREST if ctx.nearest else anchor))

    def geometry(self, node: se.Shape, attrs: dict, label: str) -> tuple[Subpath, ...]:
        if isinstance(node, se.Path):
            d = attrs.get("d", "")
            if not str(d).strip():
                return ()
            try:
                subpaths = parse_path(str(d), where=f"element {label}: d")
            except InputError as e:
                raise InputError(str(e), self.where) from None
        else:
            with np.errstate(all="ignore"):
                subpaths = _segments_to_subpaths(node.segments(transformed=False))
        m = self.inverse_viewport @ _matrix(node.transform)
        if not np.all(np.isfinite(m)):
            raise InputError(f"element {label}: transform is not finite", self.where)
        with np.errstate(all="ignore"):
            out = tuple(sp.transformed(m[:2]) for sp in subpaths if sp.segment_count)
        finite = all(np.all(np.isfinite(sp.ctrl)) and np.all(np.isfinite(sp.start))
                     for sp in out)
        if not finite:
            raise InputError(f"element {label}: coordinates are out of range", self.where)
        return out

    def style(self, node: se.Shape, label: str, ctx: _Context) -> Style:
        values = node.values
        current = values.get("color")
        fill = self.paint(node.fill, values.get("fill"), values.get("fill-opacity"), label,
                          "fill", current)
        stroke = self.paint(node.stroke, values.get("stroke"), values.get("stroke-opacity"),
                            label, "stroke", current)
        width, mode = 0.0, "outline"
        if stroke is not None:
            effect = str(values.get("vector-effect", ""))
            if "non-scaling-stroke" in effect:
                width, mode = _float(node.stroke_width, 1.0), "hairline"
            else:
                det = abs(np.linalg.det(self.inverse_viewport))
                width = _float(node.implicit_stroke_width, 1.0) * math.sqrt(det)
            if not width > 0:
                stroke = None
            dash = str(values.get("stroke-dasharray", "none")).strip()
            if stroke is not None and dash not in ("none", ""):
                self.warn(f"element {label}: stroke-dasharray is not supported; the stroke "
                          "is drawn solid")
        if stroke is not None:
            for key in ("marker-start", "marker-mid", "marker-end", "marker"):
                value = str(values.get(key, "none")).strip()
                if value not in ("none", ""):
                    self.warn(f"element {label}: markers are not supported and are left out")
                    break
        rule = str(values.get("fill-rule", "nonzero")).strip()
        join = _LINEJOINS.get(str(values.get("stroke-linejoin", "miter")).strip(), JOINT)
        cap = str(values.get("stroke-linecap", "butt")).strip()
        return Style(
            fill=fill,
            stroke=stroke,
            stroke_width=width if stroke is not None else 1.0,
            opacity=ctx.opacity,
            fill_rule=rule if rule in ("nonzero", "evenodd") else "nonzero",
            stroke_mode=mode,
            stroke_linejoin=join,
            stroke_linecap=cap if cap in _LINECAPS else "butt",
            stroke_miterlimit=max(_float(values.get("stroke-miterlimit"), MITRE_LIMIT), 1.0),
        )

    def paint(self, colour, raw, opacity, label: str, what: str, current=None) -> str | None:
        raw = "" if raw is None else str(raw).strip()
        m = _URL.match(raw)
        if m is not None:
            server = m.group(1)
            kind, flat = self.gradients.get(server, ("", None))
            if not kind:  # a missing paint server: the fallback colour after the url, if any
                colour = se.Color(raw[m.end():].strip() or "none")
            else:
                colour = se.Color(flat or FALLBACK_COLOUR)
            if colour.value is None:
                return None
            alpha = colour.opacity * min(max(_float(opacity, 1.0), 0.0), 1.0)
            colour.opacity = alpha
            text = _colour_text(colour)
            if kind:
                self.warn(f"element {label}: {what} is a {kind} (#{server}); drawn flat in "
                          f"{text}")
            return text
        if raw.lower() == "currentcolor":
            raw = str(current or "black")
        if raw:  # svgelements replaces a colour's own alpha by the opacity: multiply instead
            colour = se.Color(raw)
        if colour is None or colour.value is None:
            return None
        colour.opacity = colour.opacity * min(max(_float(opacity, 1.0), 0.0), 1.0)
        return _colour_text(colour)

    # -- the stroke --
    def guide(self, role: str) -> np.ndarray | None:
        """The two points of the backbone or thickness element, if there is one."""
        found = self.roles[role]
        if not found:
            return None
        if len(found) > 1:
            names = ", ".join(label for label, _ in found)
            raise InputError(f"expected one {role} element, found {len(found)}: {names}",
                             self.where)
        label, subpaths = found[0]
        nodes = [sp.nodes() for sp in subpaths]
        ok = len(subpaths) == 1 and subpaths[0].segment_count == 1
        if not ok or subpaths[0].kinds[0] != LINE:
            got = f"{sum(len(n) for n in nodes)} points in {len(subpaths)} subpaths"
            if ok:
                got = "a curve"
            raise InputError(f"element {label} ({role}): expected a line or a two-point path, "
                             f"got {got}", self.where)
        return nodes[0]

    def stroke(self, backbone, thickness, name: str, mode: str = "stretch") -> Stroke:
        own_bb, own_t = self.guide("backbone"), self.guide("thickness")
        if not self.shapes:
            raise InputError("expected drawable elements (paths or shapes besides the "
                             "backbone and thickness), found none", self.where)
        if backbone is not None:
            bb = np.asarray(backbone, dtype=np.float64)
        elif own_bb is not None:
            bb = own_bb
        else:
            bb = self.default_backbone()
        if thickness is None and own_t is not None:
            thickness = float(np.hypot(*(own_t[1] - own_t[0])))
            if not thickness > 0:
                raise InputError("element 'thickness': expected a line of non-zero length",
                                 self.where)
        anchors = self.anchors(bb)
        try:
            return Stroke.create(bb, self.shapes, thickness, anchors, name=name, mode=mode)
        except InputError as e:
            message = f"{e.where}: {e.message}" if e.where else e.message
            raise InputError(message, self.where) from None

    def default_backbone(self) -> np.ndarray:
        ctrl = np.concatenate([np.vstack([sp.start[None], sp.ctrl.reshape(-1, 2)])
                               for s in self.shapes for sp in s.subpaths])
        size = float(np.max(ctrl.max(axis=0) - ctrl.min(axis=0)))
        pic = shapes_picture(self.shapes, max(size, 1e-9) * 1e-3)
        xmin, ymin, xmax, ymax = (float(v) for v in pic.bounds())
        if not xmax - xmin > 0:
            raise InputError("the flesh has no width and there is no backbone element; "
                             "draw one or give a backbone", self.where)
        mid = 0.5 * (ymin + ymax)
        return np.array([[xmin, mid], [xmax, mid]])

    def anchors(self, bb: np.ndarray) -> tuple[Anchor, ...]:
        out = []
        for spec in self.anchor_specs:
            at = _anchor_at(spec.at, bb)
            if at is None:
                raise InputError(f"element {spec.element}: data-anchor: expected \"start\", "
                                 f"\"end\", \"middle\", a fraction or \"x,y\", got {spec.at!r}",
                                 self.where)
            out.append(Anchor(spec.name, at, spec.parent, rigid=spec.rigid))
        return tuple(out)


def _own(node) -> dict:
    values = getattr(node, "values", None) or {}
    return values.get("attributes", {}) or {}


def _role(attrs: dict) -> str | None:
    for key in ("id", INKSCAPE_LABEL, "data-name"):
        value = str(attrs.get(key, "")).strip().lower()
        if value in ROLES:
            return value
    return None


def _float(value, default: float) -> float:
    try:
        out = float(value)
    except (TypeError, ValueError):
        return default
    return out if math.isfinite(out) else default


def _anchor_at(text: str, bb: np.ndarray) -> tuple[float, float] | None:
    text = text.strip()
    f = {"start": 0.0, "end": 1.0, "middle": 0.5}.get(text.lower())
    if f is None:
        parts = [p for p in _SPLIT.split(text) if p]
        try:
            nums = [float(p) for p in parts]
        except ValueError:
            return None
        if not all(math.isfinite(v) for v in nums):
            return None
        if len(nums) == 2:
            return (nums[0], nums[1])
        if len(nums) != 1:
            return None
        f = nums[0]
    x, y = bb[0] + f * (bb[1] - bb[0])
    return (float(x), float(y))


# -- svgelements segments ----------------------------------------------------------------


def _segments_to_subpaths(segments) -> tuple[Subpath, ...]:
    """svgelements path segments (untransformed) as our subpaths, arcs as cubics."""
    out: list[Subpath] = []
    start = cur = None
    kinds: list[np.ndarray] = []
    ctrl: list[np.ndarray] = []

    def finish(closed: bool) -> None:
        if start is not None:
            k = np.concatenate(kinds) if kinds else np.zeros(0, np.int8)
            c = np.concatenate(ctrl) if ctrl else np.zeros((0, 3, 2))
            out.append(Subpath(start, k, c, closed))

    for seg in segments:
        if isinstance(seg, se.Move):
            finish(False)
            start = cur = _pt(seg.end)
            kinds, ctrl = [], []
            continue
        if start is None:
            start = cur = _pt(seg.start)
        if isinstance(seg, se.Close):
            if not np.array_equal(cur, start):
                kinds.append(np.array([LINE], np.int8))
                ctrl.append(line_ctrl(cur[None], start[None]))
            finish(True)
            cur, start, kinds, ctrl = start, None, [], []
            continue
        end = _pt(seg.end)
        if isinstance(seg, se.Line):
            k, c = np.array([LINE], np.int8), line_ctrl(cur[None], end[None])
        elif isinstance(seg, se.QuadraticBezier):
            q = _pt(seg.control)
            c = np.array([[cur + 2 / 3 * (q - cur), end + 2 / 3 * (q - end), end]])
            k = np.array([CUBIC], np.int8)
        elif isinstance(seg, se.CubicBezier):
            c = np.array([[_pt(seg.control1), _pt(seg.control2), end]])
            k = np.array([CUBIC], np.int8)
        elif isinstance(seg, se.Arc):
            k, c = _arc(cur, end, seg)
        else:
            continue
        kinds.append(k)
        ctrl.append(c)
        cur = end
    finish(False)
    return tuple(out)


def _pt(p) -> np.ndarray:
    return np.array([float(p[0]), float(p[1])])


def _arc(start: np.ndarray, end: np.ndarray, arc: se.Arc) -> tuple[np.ndarray, np.ndarray]:
    """An svgelements arc ``centre + cos t·A + sin t·B`` (A, B: centre to prx, pry) as cubics.

    The standard circular-arc cubic pieces mapped through ``[A B]`` (an affine
    map, exact on control points); pieces as :func:`arc_piece_counts`.
    """
    centre = _pt(arc.center)
    basis = np.column_stack([_pt(arc.prx) - centre, _pt(arc.pry) - centre])
    sweep = float(arc.sweep)
    if abs(np.linalg.det(basis)) < 1e-300 or sweep == 0:
        return np.array([LINE], np.int8), line_ctrl(start[None], end[None])
    u = np.linalg.solve(basis, start - centre)
    t0 = math.atan2(u[1], u[0])
    n = int(arc_piece_counts(sweep))
    step = sweep / n
    k = 4.0 / 3.0 * math.tan(step / 4.0)
    a = t0 + step * np.arange(n)
    b = a + step
    p1 = np.column_stack([np.cos(b), np.sin(b)])
    c1 = np.column_stack([np.cos(a), np.sin(a)]) + k * np.column_stack([-np.sin(a), np.cos(a)])
    c2 = p1 - k * np.column_stack([-np.sin(b), np.cos(b)])
    pts = np.stack([c1, c2, p1], axis=1) @ basis.T + centre
    pts[-1, 2] = end
    return np.full(n, CUBIC, np.int8), pts
