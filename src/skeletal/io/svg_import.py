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

import math
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import svgelements as se

from skeletal.defaults import JOINT, MITRE_LIMIT, MODE, BrushMode, Joint
from skeletal.errors import InputError
from skeletal.geometry.path import LINE, Subpath
from skeletal.geometry.svgpath import parse_path
from skeletal.io.svg_paths import inverse_viewport, matrix, segments_to_subpaths
from skeletal.io.svg_xml import (
    LIST_SEPARATOR,
    URL,
    check_references,
    colour_text,
    number_or,
    paint_servers,
    parse_xml,
    svg_metadata,
    svgelements_tree,
)
from skeletal.model.drawing import shapes_picture
from skeletal.model.shapes import NEAREST, PathShape
from skeletal.model.stroke import Anchor, Stroke
from skeletal.model.style import Style
from skeletal.suggest import did_you_mean

#: Flat colour of a gradient or pattern paint whose first stop cannot be read.
FALLBACK_COLOUR = "#808080"

INKSCAPE_LABEL = "{http://www.inkscape.org/namespaces/inkscape}label"
ROLES = ("backbone", "thickness")

_LINEJOINS = {"miter": Joint.MITRE, "miter-clip": Joint.MITRE, "arcs": Joint.MITRE,
              "round": Joint.ROUND, "bevel": Joint.BEVEL}
_LINECAPS = ("butt", "round", "square")
#: The ``rigid`` keyword at the end of a ``data-anchor`` value.
_RIGID = re.compile(r"(?:^|[\s,]+)rigid\s*$", re.IGNORECASE)


__all__ = ["FALLBACK_COLOUR", "ROLES", "SVGImportWarning", "load_svg_stroke", "parse_svg_stroke",
           "parse_xml", "svg_metadata"]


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
        check_references(root, where)
        gradients = paint_servers(root)
        doc = svgelements_tree(root, data, where)
        reader = _Reader(where, gradients, inverse_viewport(doc))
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
    return reader.stroke(backbone, thickness, name, mode)


# -- XML pass ------------------------------------------------------------------------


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
        opacity = number_or(attrs.get("opacity"), 1.0)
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
                subpaths = segments_to_subpaths(node.segments(transformed=False))
        m = self.inverse_viewport @ matrix(node.transform)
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
                width, mode = number_or(node.stroke_width, 1.0), "hairline"
            else:
                det = abs(np.linalg.det(self.inverse_viewport))
                width = number_or(node.implicit_stroke_width, 1.0) * math.sqrt(det)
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
            stroke_miterlimit=max(number_or(values.get("stroke-miterlimit"), MITRE_LIMIT), 1.0),
        )

    def paint(self, colour, raw, opacity, label: str, what: str, current=None) -> str | None:
        raw = "" if raw is None else str(raw).strip()
        m = URL.match(raw)
        if m is not None:
            server = m.group(1)
            kind, flat = self.gradients.get(server, ("", None))
            if not kind:  # a missing paint server: the fallback colour after the url, if any
                colour = se.Color(raw[m.end():].strip() or "none")
            else:
                colour = se.Color(flat or FALLBACK_COLOUR)
            if colour.value is None:
                return None
            alpha = colour.opacity * min(max(number_or(opacity, 1.0), 0.0), 1.0)
            colour.opacity = alpha
            text = colour_text(colour)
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
        colour.opacity = colour.opacity * min(max(number_or(opacity, 1.0), 0.0), 1.0)
        return colour_text(colour)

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


# -- svgelements segments ----------------------------------------------------------------


