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
svgelements reads them) and units are applied. Every shape goes through one
path grammar: ``<path>`` data as written, basic shapes as their SVG 2
equivalent paths (:mod:`skeletal.io.svg_shapes`); lines, quadratics and
cubics are kept exactly, arcs become cubics within ``1e-9`` of their radius
(one conversion, :mod:`skeletal.geometry.svgpath`), and the element's
transform is applied to the control points, which is exact. A transformed
stroke width is scaled by ``sqrt|det|`` of its transform; ``vector-effect:
non-scaling-stroke`` keeps it as written and draws the stroke as a hairline.
Colours are read by :func:`skeletal.model.colour.parse_colour` (CSS Color 4
forms; ``currentColor`` through ``color``).

Paints and effects: linear and radial gradients become
:class:`~skeletal.model.paint.Gradient` paints (:mod:`skeletal.io.svg_gradients`);
``stroke-dasharray``/``stroke-dashoffset`` become dashes cut before
deformation; a group with ``opacity`` below 1, and any element with
``clip-path``, ``mask`` or a ``filter`` with a Gaussian blur, becomes a
:class:`~skeletal.model.paint.Layer` (composited once), the clip path's and
mask's content read as shapes of that layer; ``<text>`` becomes outlines
(:mod:`skeletal.io.svg_text`). What cannot be carried over is reported, one
grouped :class:`SVGImportWarning` per kind (:mod:`skeletal.io.svg_warnings`):
patterns are drawn flat in mid-grey (:data:`FALLBACK_COLOUR`); images,
markers and filter primitives other than the blur are left out; a substituted
font is named.
Hidden elements (``display: none``, ``visibility: hidden``) are not flesh,
but a hidden backbone or thickness guide still counts.
"""

from __future__ import annotations

import functools
import gzip
import io
import math
import re
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import svgelements as se

from skeletal.defaults import JOINT, MITRE_LIMIT, MODE, BrushMode, Joint
from skeletal.errors import InputError
from skeletal.geometry.path import LINE
from skeletal.geometry.svgpath import parse_path
from skeletal.io.files import read_input
from skeletal.io.svg_effects import read_filter
from skeletal.io.svg_gradients import GradientTable
from skeletal.io.svg_paths import bounding_box, inverse_viewport, length, matrix
from skeletal.io.svg_shapes import shape_data
from skeletal.io.svg_text import outline_texts
from skeletal.io.svg_warnings import SVGImportWarning, WarningLog
from skeletal.io.svg_xml import (
    INKSCAPE_LABEL,
    LIST_SEPARATOR,
    MAX_ELEMENTS,
    URL,
    check_references,
    local_name,
    normal_colours,
    number_or,
    parse_xml,
    svg_metadata,
    svgelements_tree,
    viewport_size,
)
from skeletal.model.colour import parse_colour, rgba_text
from skeletal.model.drawing import shapes_picture
from skeletal.model.paint import Layer
from skeletal.model.shapes import NEAREST, PathShape
from skeletal.model.stroke import Anchor, Stroke
from skeletal.model.style import Style
from skeletal.suggest import did_you_mean

#: Flat colour of a gradient or pattern paint whose first stop cannot be read.
FALLBACK_COLOUR = "#808080"

ROLES = ("backbone", "thickness")

_LINEJOINS = {"miter": Joint.MITRE, "miter-clip": Joint.MITRE, "arcs": Joint.MITRE,
              "round": Joint.ROUND, "bevel": Joint.BEVEL}
_LINECAPS = ("butt", "round", "square")
#: The ``rigid`` keyword at the end of a ``data-anchor`` value.
_RIGID = re.compile(r"(?:^|[\s,]+)rigid\s*$", re.IGNORECASE)


__all__ = ["FALLBACK_COLOUR", "MAX_ELEMENTS", "SVGImportWarning", "load_svg_stroke",
           "parse_svg_stroke", "parse_xml", "svg_metadata"]


def load_svg_stroke(path, *, backbone=None, thickness: float | None = None,
                    name: str = "") -> Stroke:
    """The stroke defined by the SVG file ``path`` (DESIGN §3.2; ``.svgz`` too).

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
    data = read_input(path, "SVG")
    if data[:2] == b"\x1f\x8b":  # gzip: an .svgz file
        data = _gunzip(data, where)
    return parse_svg_stroke(data, where, backbone=backbone, thickness=thickness,
                            name=name or path.stem)


#: Largest SVG text an ``.svgz`` file may expand to (bytes).
MAX_SVGZ_BYTES = 256 << 20


def _gunzip(data: bytes, where: str) -> bytes:
    """The SVG text of a gzip-compressed file, at most ``MAX_SVGZ_BYTES``."""
    try:
        with gzip.GzipFile(fileobj=io.BytesIO(data)) as f:
            out = f.read(MAX_SVGZ_BYTES + 1)
    except (OSError, EOFError, zlib.error) as e:
        raise InputError(f"cannot read the compressed SVG (.svgz): {e}", where) from None
    if len(out) > MAX_SVGZ_BYTES:
        raise InputError(f"the compressed SVG expands past {MAX_SVGZ_BYTES >> 20} MB", where)
    return out


def parse_svg_stroke(data: bytes, where: str, *, backbone=None, thickness: float | None = None,
                     name: str = "") -> Stroke:
    """The stroke defined by the SVG text ``data``; ``where`` names it in errors and warnings.

    See :func:`load_svg_stroke`.
    """
    root = parse_xml(data, where)
    log = WarningLog(where)
    try:
        check_references(root, where)
        changed = outline_texts(root, log)
        changed = normal_colours(root) or changed
        gradients = GradientTable(root, viewport_size(root))
        filters = {el.get("id"): el for el in root.iter()
                   if local_name(el.tag) == "filter" and el.get("id")}
        doc = svgelements_tree(root, data, where, changed)
        reader = _Reader(where, gradients, filters, inverse_viewport(doc), log)
        reader.walk(doc, reader.context(doc, _own(doc), "<svg>", _Context()))
    except RecursionError:
        raise InputError("elements are nested too deeply", where) from None
    mode = str(root.get("data-mode", MODE)).strip()
    if mode not in BrushMode.names():
        raise InputError(f"<svg> data-mode: expected one of {', '.join(BrushMode.names())}, "
                         f"got {mode!r}{did_you_mean(mode, BrushMode.names())}", where)
    if NEAREST in (s.anchor for s in reader.shapes) and not reader.anchor_specs:
        raise InputError(f'data-anchor "{NEAREST}" needs anchored elements; there are none',
                         where)
    try:
        return reader.stroke(backbone, thickness, name, mode)
    finally:
        log.emit()


def _element_place(where: str | None, labels: list) -> str | None:
    """``flesh/I/…`` of a stroke's error as ``element LABEL/…``, naming the SVG element."""
    m = re.match(r"flesh/(\d+)(.*)$", where or "")
    if m is None or int(m.group(1)) >= len(labels):
        return where
    return f"element {labels[int(m.group(1))]}{m.group(2)}"


# -- XML pass ------------------------------------------------------------------------


# -- svgelements tree -----------------------------------------------------------------


@dataclass
class _Context:
    opacity: float = 1.0
    hidden: bool = False
    anchor: int | None = None  # index into _Reader.anchor_specs
    role: str | None = None
    layers: tuple = ()  # Layer objects the content is drawn in, outermost first
    content: str = "paint"  # "clip" or "mask" inside a clip path's or mask's content
    base: np.ndarray | None = None  # user space → definition for clip and mask content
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
    gradients: GradientTable
    filters: dict
    inverse_viewport: np.ndarray
    log: WarningLog
    shapes: list = field(default_factory=list)
    labels: list = field(default_factory=list)  # of each shape's element, for messages
    roles: dict = field(default_factory=lambda: {r: [] for r in ROLES})
    anchor_specs: list = field(default_factory=list)
    tags: dict = field(default_factory=dict)
    doc: se.SVG | None = None

    # -- walking --
    def walk(self, node, ctx: _Context) -> None:
        if isinstance(node, se.SVG):
            self.doc = node
        for child in node:
            if not isinstance(child, list | se.Shape | se.Text | se.Image):
                continue
            attrs = _own(child)
            label = self.label(child, attrs)
            sub = self.context(child, attrs, label, ctx)
            if isinstance(child, list):
                self.walk(child, sub)
            elif isinstance(child, se.Text):  # text left after outlining: no glyphs drawn
                continue
            elif isinstance(child, se.Image):
                if not sub.hidden:
                    self.warn("image", "images are left out of SVG stroke definitions", label)
            elif isinstance(child, se.Shape):
                self.shape(child, attrs, label, sub)

    def context(self, node, attrs: dict, label: str, ctx: _Context) -> _Context:
        sub = _Context(ctx.opacity, ctx.hidden, ctx.anchor, ctx.role, ctx.layers, ctx.content,
                       ctx.base, ctx.nearest)
        opacity = min(max(number_or(attrs.get("opacity"), 1.0), 0.0), 1.0)
        if str(attrs.get("display", "")).strip().lower() == "none":
            sub.hidden = True
        role = _role(attrs)
        if role is not None:
            sub.role = role
        anchor = attrs.get("data-anchor")
        if anchor is not None and sub.role is None:
            self.anchoring(sub, str(anchor), attrs, label, ctx)
        if sub.hidden or sub.role is not None or isinstance(node, se.SVG):
            sub.opacity *= opacity
            return sub
        if ctx.content != "paint":  # inside a clip or mask: opacity multiplies, no layers
            sub.opacity *= opacity
            return sub
        effects = {k: _url(attrs.get(k)) for k in ("clip-path", "mask", "filter")}
        blur, bbox_blur = (0.0, 0.0), False
        if effects["filter"]:
            blur, bbox_blur = self.filter(effects["filter"], label)
        group = isinstance(node, list)
        if opacity >= 1 and not any(effects.values()) and blur == (0.0, 0.0):
            return sub
        if not group and not any(effects.values()) and not blur[0] + blur[1] \
                and not _fills_and_strokes(node):
            sub.opacity *= opacity  # one paint: the shape's own opacity composites it once
            return sub
        to_def = self.inverse_viewport @ matrix(node.transform)
        scale = math.sqrt(abs(np.linalg.det(to_def[:2, :2])))
        if bbox_blur:
            self.warn("filter-units", "filter primitive units of the bounding box are read "
                      "as user units", label)
        layer = Layer(opacity, (blur[0] * scale, blur[1] * scale), label)
        sub.layers = (*ctx.layers, layer)
        for key, kind in (("clip-path", "clip"), ("mask", "mask")):
            ident = effects[key]
            if ident:
                self.content(ident, kind, node, label, sub)
        return sub

    def filter(self, ident: str, label: str) -> tuple[tuple[float, float], bool]:
        el = self.filters.get(ident)
        if el is None:
            self.warn("filter-missing", "a filter that does not exist is ignored", label,
                      f"filter #{ident} does not exist")
            return (0.0, 0.0), False
        effect = read_filter(el)
        for name in dict.fromkeys(effect.others):
            self.warn(f"filter-{name}", f"filter primitive {name} is left out", label)
        return effect.blur, effect.bbox_units

    def content(self, ident: str, kind: str, node, label: str, ctx: _Context) -> None:
        """Read the clip path or mask ``ident`` as role shapes of ``ctx``'s innermost layer."""
        target = self.doc.get_element_by_id(ident) if self.doc is not None else None
        if not isinstance(target, se.ClipPath):
            self.warn(f"{kind}-missing", f"a {kind.replace('clip', 'clip path')} that does not "
                      "exist is ignored", label, f"#{ident} does not exist")
            return
        is_mask = _own(target).get("data-skeletal-mask") == "1"
        if is_mask != (kind == "mask"):
            self.warn(f"{kind}-kind", f"a {kind} refers to the wrong kind of element", label)
            return
        units = "maskContentUnits" if is_mask else "clipPathUnits"
        box = np.eye(3)
        if str(_own(target).get(units, "userSpaceOnUse")).strip() == "objectBoundingBox":
            found = _user_box(node)
            if found is None:
                return  # SVG: an element without extent is not drawn through the clip
            x0, y0, x1, y1 = found
            box = np.array([[x1 - x0, 0.0, x0], [0.0, y1 - y0, y0], [0.0, 0.0, 1.0]])
        base = self.inverse_viewport @ matrix(node.transform) @ box @ self.inverse_viewport
        inner = _Context(1.0, False, ctx.anchor, None, ctx.layers, kind, base)
        self.walk(target, inner)

    def anchoring(self, sub: _Context, anchor: str, attrs: dict, label: str,
                  ctx: _Context) -> None:
        """``data-anchor``: a new anchor-origin (``rigid`` if the value ends so) for
        ``sub``, or ``nearest``: every vertex follows its nearest anchor."""
        at, rigid = _RIGID.subn("", anchor.strip())
        if at.strip().lower() == NEAREST:
            if rigid:
                raise InputError(f'element {label}: data-anchor: "rigid" belongs to an '
                                 f'anchor-origin, not to "{NEAREST}"', self.where)
            sub.nearest = True
            return
        name = attrs.get(INKSCAPE_LABEL) or attrs.get("data-name") or attrs.get("id")
        name = self.unique(name or f"anchor-{len(self.anchor_specs) + 1}")
        self.anchor_specs.append(_AnchorSpec(name, at, label, ctx.anchor, bool(rigid)))
        sub.anchor = len(self.anchor_specs) - 1
        sub.nearest = False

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

    def warn(self, kind: str, message: str, label: str, detail: str = "") -> None:
        self.log.add(kind, message, label, detail)

    # -- shapes --
    def shape(self, node: se.Shape, attrs: dict, label: str, ctx: _Context) -> None:
        values = node.values
        subpaths, local_box, to_def = self.geometry(node, attrs, label, ctx)
        if ctx.role is not None:
            self.roles[ctx.role].append((label, subpaths))
            return
        visibility = str(values.get("visibility", "visible")).strip().lower()
        if ctx.hidden or visibility in ("hidden", "collapse") or not subpaths:
            return
        style = self.style(node, label, ctx, local_box, to_def)
        if ctx.content == "clip":
            rule = str(values.get("clip-rule", "nonzero")).strip()
            style = Style(fill="black", fill_rule=rule if rule in ("nonzero", "evenodd")
                          else "nonzero", layers=ctx.layers, role="clip")
        elif not style.visible:
            return
        anchor = None if ctx.anchor is None else self.anchor_specs[ctx.anchor].name
        self.shapes.append(PathShape(subpaths, style, NEAREST if ctx.nearest else anchor))
        self.labels.append(label)

    def geometry(self, node: se.Shape, attrs: dict, label: str, ctx: _Context | None = None):
        """Subpaths in definition coordinates, a function giving the bounding box in the
        element's user space (``None`` if empty) and the user space → definition matrix."""
        d = attrs.get("d", "") if isinstance(node, se.Path) else shape_data(node)
        if not str(d or "").strip():
            return (), lambda: None, np.eye(3)
        try:
            subpaths = parse_path(str(d), where=f"element {label}: d")
        except InputError as e:
            raise InputError(str(e), self.where) from None
        base = self.inverse_viewport if ctx is None or ctx.base is None else ctx.base
        m = base @ matrix(node.transform)
        if not np.all(np.isfinite(m)):
            raise InputError(f"element {label}: transform is not finite", self.where)
        subpaths = tuple(sp for sp in subpaths if sp.segment_count)
        with np.errstate(all="ignore"):
            out = tuple(sp.transformed(m[:2]) for sp in subpaths)
        finite = all(np.all(np.isfinite(sp.ctrl)) and np.all(np.isfinite(sp.start))
                     for sp in out)
        if not finite:
            raise InputError(f"element {label}: coordinates are out of range", self.where)
        return out, functools.cache(lambda: bounding_box(subpaths)), m

    def style(self, node: se.Shape, label: str, ctx: _Context, box=None,
              to_def: np.ndarray | None = None) -> Style:
        values = node.values
        current = values.get("color")
        to_def = self.inverse_viewport if to_def is None else to_def
        box = box if box is not None else (lambda: None)
        fill = self.paint(values.get("fill", "black"), values.get("fill-opacity"), label,
                          "fill", current, box, to_def)
        stroke = self.paint(values.get("stroke"), values.get("stroke-opacity"), label,
                            "stroke", current, box, to_def)
        width, mode = 0.0, "outline"
        scale = math.sqrt(abs(np.linalg.det(to_def[:2, :2])))
        if stroke is not None:
            effect = str(values.get("vector-effect", ""))
            if "non-scaling-stroke" in effect:
                width, mode = number_or(node.stroke_width, 1.0), "hairline"
            else:
                width = number_or(node.stroke_width, 1.0) * scale
            if not width > 0:
                stroke = None
        dash: tuple[float, ...] = ()
        offset = 0.0
        if stroke is not None:
            dash, offset = self.dashes(values, label, 1.0 if mode == "hairline" else scale)
            for key in ("marker-start", "marker-mid", "marker-end", "marker"):
                value = str(values.get(key, "none")).strip()
                if value not in ("none", ""):
                    self.warn("marker", "markers are left out", label)
                    break
        rule = str(values.get("fill-rule", "nonzero")).strip()
        join = _LINEJOINS.get(str(values.get("stroke-linejoin", "miter")).strip(), JOINT)
        cap = str(values.get("stroke-linecap", "butt")).strip()
        role = "mask" if ctx.content == "mask" else "paint"
        return Style(
            fill=fill,
            stroke=stroke,
            stroke_width=width if stroke is not None else 1.0,
            opacity=ctx.opacity,
            fill_rule=rule if rule in ("nonzero", "evenodd") else "nonzero",
            stroke_mode=mode,
            stroke_linejoin=join,
            stroke_linecap=cap if cap in _LINECAPS else "butt",
            stroke_miterlimit=max(number_or(values.get("stroke-miterlimit"), MITRE_LIMIT), 1.0),
            dash=dash,
            dash_offset=offset,
            layers=ctx.layers,
            role=role,
        )

    def dashes(self, values: dict, label: str, scale: float) -> tuple[tuple[float, ...], float]:
        """``stroke-dasharray`` and ``stroke-dashoffset`` in definition units."""
        text = str(values.get("stroke-dasharray", "none")).strip()
        if text in ("none", "", "inherit"):
            return (), 0.0
        parts = [p for p in LIST_SEPARATOR.split(text) if p]
        try:
            pattern = [length(p) for p in parts]
        except ValueError:
            self.warn("dasharray", "an unreadable stroke-dasharray is drawn solid", label,
                      f"stroke-dasharray {text!r} is drawn solid")
            return (), 0.0
        if any(v < 0 for v in pattern) or sum(pattern) <= 0:
            return (), 0.0
        try:
            offset = length(str(values.get("stroke-dashoffset", "0")))
        except ValueError:
            offset = 0.0
        return tuple(v * scale for v in pattern), offset * scale

    def paint(self, raw, opacity, label: str, what: str, current, box, to_def):
        """A fill or stroke: a colour string, a gradient or ``None``."""
        raw = "" if raw is None else str(raw).strip()
        alpha = min(max(number_or(opacity, 1.0), 0.0), 1.0)
        m = URL.match(raw)
        if m is not None:
            server = m.group(1)
            kind = self.gradients.kind(server)
            if kind == "gradient":
                gradient = self.gradients.gradient(server, to_def, box)
                return None if gradient is None else gradient.with_alpha(alpha)
            if kind == "pattern":
                self.warn("pattern", f"pattern paints are drawn flat in {FALLBACK_COLOUR}",
                          label, f"{what} is a pattern (#{server}); drawn flat")
                raw = FALLBACK_COLOUR
            else:  # a missing paint server: the fallback colour after the url, if any
                raw = raw[m.end():].strip() or "none"
        if raw.lower() in ("none", ""):
            return None
        try:
            r, g, b, a = parse_colour(raw, None if current is None else str(current))
        except InputError:
            self.warn("colour", "unreadable colours are not painted", label,
                      f"{what} {raw!r} is not a colour")
            return None
        return rgba_text((r, g, b, a * alpha)) if a * alpha > 0 else None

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

    def stroke(self, backbone, thickness, name: str, mode: str = MODE) -> Stroke:
        own_bb, own_t = self.guide("backbone"), self.guide("thickness")
        if not any(s.style.role == "paint" for s in self.shapes):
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
            where = _element_place(e.where, self.labels)
            message = f"{where}: {e.message}" if where else e.message
            raise InputError(message, self.where) from None

    def default_backbone(self) -> np.ndarray:
        drawn = [s for s in self.shapes if s.style.role == "paint"]
        ctrl = np.concatenate([np.vstack([sp.start[None], sp.ctrl.reshape(-1, 2)])
                               for s in drawn for sp in s.subpaths])
        size = float(np.max(ctrl.max(axis=0) - ctrl.min(axis=0)))
        pic = shapes_picture(drawn, max(size, 1e-9) * 1e-3)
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


def _user_box(node) -> tuple[float, float, float, float] | None:
    """The bounding box of an element (shape or group) in its own user space, from
    svgelements (a group's is its content's box mapped back; ``None`` when empty)."""
    try:
        if isinstance(node, se.Shape):
            found = node.bbox(transformed=False)
        else:
            found = node.bbox()
            if found is not None:
                inv = np.linalg.inv(matrix(node.transform))
                x0, y0, x1, y1 = found
                corners = np.array([[x0, y0, 1], [x1, y0, 1], [x1, y1, 1], [x0, y1, 1]]) @ inv.T
                found = (*corners[:, :2].min(axis=0), *corners[:, :2].max(axis=0))
    except (ValueError, TypeError, ArithmeticError, np.linalg.LinAlgError):
        return None
    if found is None:
        return None
    x0, y0, x1, y1 = (float(v) for v in found)
    ok = all(math.isfinite(v) for v in (x0, y0, x1, y1)) and x1 > x0 and y1 > y0
    return (x0, y0, x1, y1) if ok else None


def _fills_and_strokes(node) -> bool:
    """Whether a shape has both a fill and a stroke (its outlined stroke is a second
    shape, so its opacity needs a layer)."""
    values = getattr(node, "values", None) or {}

    def painted(key: str, default: str) -> bool:
        return str(values.get(key, default)).strip().lower() not in ("none", "", "transparent")

    return painted("fill", "black") and painted("stroke", "none")


def _url(value) -> str | None:
    """The id in a ``url(#id)`` value, or ``None``."""
    m = URL.match(str(value or "").strip())
    return m.group(1) if m else None


def _anchor_at(text: str, bb: np.ndarray) -> tuple[float, float] | None:
    text = text.strip()
    f = {"start": 0.0, "end": 1.0, "middle": 0.5}.get(text.lower())
    if f is None:
        parts = [p for p in LIST_SEPARATOR.split(text) if p]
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
