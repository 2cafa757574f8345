"""The font design (DESIGN §6): checking it whole and building each glyph's document.

A design is ``{"skeletal_font": 1, "info", "strokes", "components", "glyphs",
"axes", "masters"}`` (see ``docs/fonts.md``). :func:`parse_design` collects
every problem before raising one :class:`~skeletal.errors.ValidationError`
whose problems name their place by JSON pointer. Glyph items are checked by
the document's own item parser, against the strokes each glyph sees: the
master's strokes (the shared ones with the master's replacements) with the
glyph's exceptions on top.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from skeletal import library
from skeletal.errors import ValidationError
from skeletal.font.fixed import linear_definitions
from skeletal.io.checks import (
    INVALID,
    Problem,
    Problems,
    child,
    describe,
    finite,
    nonnegative,
    obj,
    point,
)
from skeletal.io.document import Document, build_strokes, page_items
from skeletal.model.application import Application
from skeletal.model.shapes import ImageShape, PathShape, PointsShape

FORMAT_VERSION = 1
TOP_KEYS = ("info", "strokes", "components", "glyphs", "axes", "masters")
GLYPH_KEYS = ("unicode", "advance", "items", "strokes", "components")
#: ``info`` defaults (UFO fontinfo names); everything else is left to ufo2ft.
INFO_DEFAULTS = {"familyName": "Skeletal", "styleName": "Regular", "unitsPerEm": 1000,
                 "ascender": 800, "descender": -200, "xHeight": 500, "capHeight": 700,
                 "versionMajor": 1, "versionMinor": 0}
#: Glyph names: PostScript-safe production-style names (at most 63 characters).
_GLYPH_NAME = re.compile(r"^(\.notdef|[A-Za-z_][A-Za-z0-9_.\-]{0,62})$")
_AXIS_TAG = re.compile(r"^[A-Za-z][A-Za-z0-9 ]{3}$")
_LARGEST_CODE = 0x10FFFF


@dataclass(frozen=True)
class Axis:
    """A design-space axis: OpenType ``tag``, display ``name`` and its range."""

    tag: str
    name: str
    minimum: float
    default: float
    maximum: float


@dataclass(frozen=True, eq=False)
class Master:
    """One stroke set at a design-space ``location`` (``{tag: value}``)."""

    name: str
    location: dict
    strokes_json: dict
    style_name: str
    pointers: dict  # stroke name → JSON pointer of its definition


@dataclass(frozen=True, eq=False)
class Placement:
    """A component placed in a glyph: its name and the 2×3 affine ``matrix`` that maps
    its design units into the glyph's (applied to application paths, so stroke
    weights stay the same)."""

    component: str
    matrix: np.ndarray
    pointer: str


@dataclass(frozen=True, eq=False)
class GlyphSpec:
    """A glyph as written: its ``unicodes``, ``advance`` (design units), own items,
    stroke exceptions and placed components."""

    name: str
    unicodes: tuple[int, ...]
    advance: float
    items_json: list
    strokes_json: dict
    placements: tuple[Placement, ...]


@dataclass(frozen=True, eq=False)
class FontDesign:
    """A checked design. ``masters`` always has at least one entry; the first is the
    default (at every axis' default). ``glyphs`` keeps the design's order."""

    info: dict
    axes: tuple[Axis, ...]
    masters: tuple[Master, ...]
    glyphs: tuple[GlyphSpec, ...]
    components: dict = field(repr=False)
    base_dir: Path | None = None
    source: str | None = None
    raw: dict = field(default_factory=dict, repr=False)
    _documents: dict = field(default_factory=dict, repr=False, compare=False)
    _scopes: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def default(self) -> Master:
        return self.masters[0]

    def glyph(self, name: str) -> GlyphSpec:
        return next(g for g in self.glyphs if g.name == name)

    def document(self, glyph: GlyphSpec, master: Master | None = None, *,
                 fixed: bool = False) -> Document:
        """The glyph in ``master`` (default: the default master) as a document in
        design units (y down, baseline at y = 0), its components placed.

        ``fixed`` gives every curved flesh item a fixed number of points
        (:mod:`skeletal.font.fixed`), for interpolation-compatible masters.
        """
        master = master or self.default
        key = (glyph.name, master.name, fixed)
        if key not in self._documents:
            p = Problems()
            if fixed:
                master = replace(master, strokes_json=linear_definitions(master.strokes_json),
                                 name=master.name)
                glyph = replace(glyph, strokes_json=linear_definitions(glyph.strokes_json))
            doc = glyph_document(p, self, glyph, master, fixed)
            if p.items:
                raise ValidationError(_unique(p.items), self.source)
            self._documents[key] = doc
        return self._documents[key]


def parse_design(data, *, base_dir=None, source: str | None = None,
                 check_glyphs: bool = True) -> FontDesign:
    """Check a font design (parsed JSON) whole; raises ``ValidationError`` listing every
    problem, each named by JSON pointer.

    ``check_glyphs=False`` leaves the glyphs' items to be checked when each glyph is
    first drawn (:meth:`FontDesign.document`), e.g. in parallel workers.
    """
    p = Problems()
    if not obj(p, data, "", ("skeletal_font", "glyphs"), TOP_KEYS, "a font design object"):
        raise ValidationError(p.items, source)
    if "skeletal_font" in data:
        p.check(_version, data["skeletal_font"], "/skeletal_font")
    info = _info(p, data.get("info", {}), "/info")
    strokes = _object(p, data.get("strokes", {}), "/strokes", "stroke definitions")
    components = _components(p, data.get("components", {}), "/components")
    axes = _axes(p, data.get("axes", {}), "/axes")
    masters = _masters(p, data.get("masters"), "/masters", axes, strokes, info)
    glyphs = _glyphs(p, data.get("glyphs", {}), "/glyphs", components)
    base = None if base_dir is None else Path(base_dir)
    design = FontDesign(info, axes, masters, glyphs, components, base, source, data)
    if not check_glyphs:
        if p.items:
            raise ValidationError(_unique(p.items), source)
        return design
    for master in masters:
        for glyph in glyphs:
            design._documents[(glyph.name, master.name, False)] = glyph_document(
                p, design, glyph, master)
    if p.items:
        raise ValidationError(_unique(p.items), source)
    return design


def _unique(items: list) -> list:
    return list(dict.fromkeys(items))


def _version(value, pointer: str) -> int:
    if value != FORMAT_VERSION or not isinstance(value, int) or isinstance(value, bool):
        raise Problem(pointer, f"expected {FORMAT_VERSION} (the font design format version), "
                               f"got {describe(value)}")
    return value


def _object(p: Problems, value, pointer: str, what: str) -> dict:
    if not isinstance(value, dict):
        p.add(pointer, f"expected an object of {what}, got {describe(value)}")
        return {}
    return value


# -- info --------------------------------------------------------------------------


def _info(p: Problems, value, pointer: str) -> dict:
    """UFO fontinfo attributes, checked by fontTools' own UFO 3 validators."""
    from fontTools.ufoLib import (
        fontInfoAttributesVersion3,
        validateFontInfoVersion3ValueForAttribute,
    )

    value = _object(p, value, pointer, "UFO fontinfo attributes")
    out = dict(INFO_DEFAULTS)
    for key, v in value.items():
        where = child(pointer, key)
        if key not in fontInfoAttributesVersion3:
            p.add(where, "unknown key; expected a UFO fontinfo attribute (familyName, "
                         "styleName, unitsPerEm, ascender, descender, xHeight, capHeight, …)")
        elif not validateFontInfoVersion3ValueForAttribute(key, v):
            p.add(where, f"expected a valid value for the UFO attribute {key}, got {describe(v)}")
        else:
            out[key] = v
    upm = out["unitsPerEm"]
    if not (isinstance(upm, int | float) and 16 <= upm <= 16384):
        p.add(child(pointer, "unitsPerEm"), f"expected a number from 16 to 16384, got {upm!r}")
    return out


# -- axes and masters ---------------------------------------------------------------


def _axes(p: Problems, value, pointer: str) -> tuple[Axis, ...]:
    value = _object(p, value, pointer, "axes by tag")
    out = []
    for tag, spec in value.items():
        where = child(pointer, tag)
        if not _AXIS_TAG.match(tag):
            p.add(where, f"expected a four-letter axis tag such as \"wght\", got {describe(tag)}")
        if not obj(p, spec, where, ("minimum", "default", "maximum"), ("name",), "an axis object"):
            continue
        lo, mid, hi = (p.check(finite, spec.get(k), child(where, k))
                       for k in ("minimum", "default", "maximum"))
        name = spec.get("name", tag)
        if not isinstance(name, str) or not name:
            p.add(child(where, "name"), f"expected a non-empty string, got {describe(name)}")
        if INVALID in (lo, mid, hi):
            continue
        if not lo <= mid <= hi or lo == hi:
            p.add(where, f"expected minimum ≤ default ≤ maximum with minimum < maximum, got "
                         f"{lo:g}, {mid:g}, {hi:g}")
            continue
        out.append(Axis(tag, name, float(lo), float(mid), float(hi)))
    return tuple(out)


def _masters(p: Problems, value, pointer: str, axes: tuple[Axis, ...], strokes: dict,
             info: dict) -> tuple[Master, ...]:
    shared = {n: child("/strokes", n) for n in strokes}
    style = info.get("styleName", "Regular")
    if value is None:
        if axes:
            p.add(pointer, "expected masters for the axes (at least one at every axis' default)")
        return (Master("default", {a.tag: a.default for a in axes}, strokes, style, shared),)
    value = _object(p, value, pointer, "masters by name")
    if not value:
        p.add(pointer, "expected at least one master")
    masters = []
    for name, spec in value.items():
        where = child(pointer, name)
        if not obj(p, spec, where, ("location",), ("strokes", "styleName"), "a master object"):
            continue
        location = _location(p, spec["location"], child(where, "location"), axes)
        own = _object(p, spec.get("strokes", {}), child(where, "strokes"), "stroke definitions")
        for n in own:
            if n not in strokes:
                p.add(child(child(where, "strokes"), n),
                      f'unknown stroke; a master replaces shared strokes ("{n}" is not in '
                      "/strokes)")
        style_name = spec.get("styleName", name)
        if not isinstance(style_name, str) or not style_name:
            p.add(child(where, "styleName"), f"expected a string, got {describe(style_name)}")
        pointers = {**shared, **{n: child(child(where, "strokes"), n) for n in own}}
        masters.append(Master(name, location, {**strokes, **own}, style_name, pointers))
    default_at = {a.tag: a.default for a in axes}
    first = [m for m in masters if m.location == default_at]
    if masters and len(first) != 1:
        p.add(pointer, f"expected exactly one master at the default location {default_at}, "
                       f"got {len(first)}")
        return tuple(masters)
    seen: dict = {}
    for m in masters:
        key = tuple(sorted(m.location.items()))
        if key in seen:
            p.add(child(pointer, m.name), f'expected a location of its own, got that of "'
                                          f'{seen[key]}"')
        seen[key] = m.name
    return tuple(first + [m for m in masters if m is not first[0]]) if masters else ()


def _location(p: Problems, value, pointer: str, axes: tuple[Axis, ...]) -> dict:
    value = _object(p, value, pointer, "axis values by tag")
    known = {a.tag: a for a in axes}
    out = {}
    for tag, v in value.items():
        if tag not in known:
            p.add(child(pointer, tag), f"unknown axis; expected one of {sorted(known) or 'none'}")
            continue
        x = p.check(finite, v, child(pointer, tag))
        a = known[tag]
        if x is not INVALID and not a.minimum <= x <= a.maximum:
            p.add(child(pointer, tag), f"expected a value from {a.minimum:g} to {a.maximum:g}, "
                                       f"got {x:g}")
        out[tag] = float(x) if x is not INVALID else a.default
    for tag, a in known.items():
        out.setdefault(tag, a.default)
    return out


# -- components and glyphs ---------------------------------------------------------------


def _components(p: Problems, value, pointer: str) -> dict:
    value = _object(p, value, pointer, "components by name")
    out = {}
    for name, spec in value.items():
        where = child(pointer, name)
        if obj(p, spec, where, ("items",), (), "a component object {\"items\": [...]}"):
            out[name] = spec["items"]
    return out


def _glyphs(p: Problems, value, pointer: str, components: dict) -> tuple[GlyphSpec, ...]:
    value = _object(p, value, pointer, "glyphs by name")
    if not value:
        p.add(pointer, "expected at least one glyph")
    out: list[GlyphSpec] = []
    codes: dict[int, str] = {}
    for name, spec in value.items():
        where = child(pointer, name)
        if not _GLYPH_NAME.match(name):
            p.add(where, "expected a glyph name of letters, digits, '_', '.' and '-' that "
                         f"does not start with a digit or '.' (at most 63), got {describe(name)}")
        if not obj(p, spec, where, ("advance",), ("unicode", "items", "strokes", "components"),
                   "a glyph object"):
            continue
        advance = p.check(nonnegative, spec.get("advance"), child(where, "advance"))
        unicodes = _unicodes(p, spec.get("unicode", []), child(where, "unicode"))
        for u in unicodes:
            if u in codes:
                p.add(child(where, "unicode"), f'expected code points of its own, got U+{u:04X} '
                                               f'of glyph "{codes[u]}" too')
            codes[u] = name
        items = spec.get("items", [])
        strokes = _object(p, spec.get("strokes", {}), child(where, "strokes"),
                          "stroke definitions")
        placed = _placements(p, spec.get("components", []), child(where, "components"),
                             components)
        if advance is not INVALID:
            out.append(GlyphSpec(name, unicodes, float(advance), items, strokes, placed))
    return tuple(out)


def _unicodes(p: Problems, value, pointer: str) -> tuple[int, ...]:
    values = value if isinstance(value, list) else [value]
    out = []
    for i, v in enumerate(values):
        where = child(pointer, i) if isinstance(value, list) else pointer
        if isinstance(v, str) and len(v) == 1:
            v = ord(v)
        if not isinstance(v, int) or isinstance(v, bool) or not 0 <= v <= _LARGEST_CODE \
                or 0xD800 <= v <= 0xDFFF:
            p.add(where, f"expected a Unicode code point (an integer or one character), "
                         f"got {describe(v)}")
            continue
        out.append(v)
    return tuple(out)


def _placements(p: Problems, value, pointer: str, components: dict) -> tuple[Placement, ...]:
    if not isinstance(value, list):
        p.add(pointer, f"expected a list of placed components, got {describe(value)}")
        return ()
    out = []
    for i, spec in enumerate(value):
        where = child(pointer, i)
        if not obj(p, spec, where, ("name",), ("offset", "scale"),
                   'a placement {"name", "offset", "scale"}'):
            continue
        name = spec["name"]
        if name not in components:
            p.add(child(where, "name"), f"expected the name of a component in /components, "
                                        f"got {describe(name)}")
            continue
        offset = p.check(point, spec.get("offset", [0, 0]), child(where, "offset"))
        scale = p.check(_scale, spec.get("scale", 1), child(where, "scale"))
        if INVALID in (offset, scale):
            continue
        m = np.array([[scale[0], 0.0, offset[0]], [0.0, scale[1], offset[1]]])
        out.append(Placement(name, m, where))
    return tuple(out)


def _scale(value, pointer: str) -> tuple[float, float]:
    sx, sy = (value, value) if not isinstance(value, list) else point(value, pointer)
    sx = finite(sx, pointer)
    sy = finite(sy, pointer)
    if sx == 0 or sy == 0:
        raise Problem(pointer, f"expected non-zero scales, got {describe(value)}")
    return float(sx), float(sy)


# -- one glyph in one master ------------------------------------------------------------


def glyph_document(p: Problems, design: FontDesign, glyph: GlyphSpec,
                   master: Master, fixed: bool = False) -> Document | None:
    """The glyph's items (its own, then its placed components) bound to the strokes
    it sees in ``master``; problems go to ``p``."""
    gp = child("/glyphs", glyph.name)
    defs = {**master.strokes_json, **glyph.strokes_json}
    pointers = {**master.pointers,
                **{n: child(child(gp, "strokes"), n) for n in glyph.strokes_json}}
    if glyph.strokes_json:
        strokes = build_strokes(p, defs, pointers.__getitem__, design.base_dir,
                                  library.resolve)
    else:  # the master's own strokes, built once for every glyph without exceptions
        key = (master.name, fixed)
        if key not in design._scopes:
            before = len(p)
            built = build_strokes(p, defs, pointers.__getitem__, design.base_dir,
                                  library.resolve)
            design._scopes[key] = (built, p.items[before:])
        strokes, problems = design._scopes[key]
        for problem in problems:
            p.add(*problem)
    names = frozenset(defs)
    before = len(p)
    items, own_tolerance = page_items(p, glyph.items_json, strokes, names, design.base_dir,
                              child(gp, "items"), resolve=library.resolve)
    for placed in glyph.placements:
        own = child(child("/components", placed.component), "items")
        parts, part_fixed = page_items(p, design.components[placed.component], strokes,
                                       names, design.base_dir, own, resolve=library.resolve)
        own_tolerance.update(len(items) + k for k in part_fixed)
        items.extend(_placed(item, placed.matrix) for item in parts)
    for i, item in enumerate(items):
        if isinstance(item, ImageShape):
            p.add(child(gp, "items"), f"expected shapes and applications, got an image (item "
                                      f"{i}); fonts have outlines only")
    if len(p) > before:
        return None
    upm = design.info["unitsPerEm"]
    canvas = {"width": max(glyph.advance, 1.0), "height": float(upm)}
    return Document(canvas, strokes, tuple(items), design.source, frozenset(own_tolerance),
                    title=glyph.name)


def _placed(item, m: np.ndarray):
    """``item`` with its geometry mapped by the 2×3 affine ``m`` (application paths only,
    so a placed application keeps its width)."""
    if isinstance(item, Application):
        return replace(item, path=item.path.transformed(m))
    if isinstance(item, PathShape):
        return replace(item, subpaths=tuple(sp.transformed(m) for sp in item.subpaths))
    if isinstance(item, PointsShape):
        return replace(item, points=np.asarray(item.points) @ m[:, :2].T + m[:, 2])
    return item

