"""Validation of document items: shapes, styles and applications (DESIGN §3.1),
built from the collecting validators of :mod:`skeletal.io.checks`."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from skeletal.defaults import BrushMode, Cap, FillRule, Flip, Joint, Method, StrokeMode, StrokeStyle
from skeletal.errors import InputError
from skeletal.geometry.path import LINE, Subpath
from skeletal.geometry.path_input import to_subpath
from skeletal.geometry.svgpath import parse_path
from skeletal.io.animated import ANIMATE_KEY, parse_animate, parse_attach
from skeletal.io.checks import (
    INVALID,
    Problem,
    Problems,
    array,
    boolean,
    child,
    choice,
    colour,
    describe,
    finite,
    invalid,
    nonnegative,
    nonzero,
    number,
    obj,
    pairs,
    points,
    positive,
    quoted,
    string,
    unit_interval,
)
from skeletal.io.images import load_image
from skeletal.limits import MAX_MAGNITUDE, check_magnitude
from skeletal.model.shapes import NEAREST, ImageShape, PathShape, PointsShape
from skeletal.model.style import Style
from skeletal.suggest import did_you_mean

# -- items ------------------------------------------------------------------

SHAPE_TYPES = ("polygon", "polyline", "path", "points", "image")
ITEM_TYPES = SHAPE_TYPES + ("application",)
STYLE_KEYS = ("fill", "stroke", "stroke_width", "opacity", "fill_rule", "stroke_mode",
              "stroke_linejoin", "stroke_linecap", "stroke_miterlimit")
APPLICATION_KEYS = ("width", "shear", "style", "joint", "mitre_limit", "width_profile",
                    "shear_profile", "reference_points", "tolerance", "method")
#: Brush settings of an application (DESIGN §8); the tiles name strokes.
TILE_KEYS = ("start_tile", "end_tile", "corner_tile")
BRUSH_KEYS = ("mode", "spacing", "flip", "tint") + TILE_KEYS
LIBRARY_PREFIX = "library:"
#: Keys of page applications that join them into 2-D models (DESIGN §7).
MODEL_KEYS = ("id", "attach")


@dataclass(frozen=True)
class ItemContext:
    """Where items are parsed.

    ``anchors`` is ``None`` on the page (no ``anchor``/``backface`` keys) and the
    set of anchor IDs inside a definition's flesh; ``stroke_names`` are the
    strokes an application may name (besides ``library:`` ones); ``library``
    the ``library:NAME`` strokes offered when a name is not known.
    """

    problems: Problems
    base_dir: Path | None = None
    anchors: frozenset[str] | None = None
    stroke_names: frozenset[str] = frozenset()
    library: tuple[str, ...] = ()


@dataclass(frozen=True, eq=False)
class ApplicationSpec:
    """A checked application item: ``params`` are keyword arguments of ``Application``."""

    stroke: str
    path: Subpath
    params: dict
    pointer: str
    ident: str | None = None
    attach: dict | None = None

    @property
    def tiles(self) -> dict[str, str]:
        """The stroke names of the tiles it gives, by key (``start_tile``, …)."""
        return {k: self.params[k] for k in TILE_KEYS if k in self.params}


def parse_items(ctx: ItemContext, value, pointer: str, *, non_empty: bool = False) -> list:
    """Every item of a list, :data:`INVALID` in place of those with problems."""
    if not array(ctx.problems, value, pointer, "a list of items"):
        return []
    if non_empty and not value:
        ctx.problems.add(pointer, "expected at least one item, got an empty list")
    return [parse_item(ctx, item, child(pointer, i)) for i, item in enumerate(value)]


def parse_item(ctx: ItemContext, value, pointer: str):
    """A shape, an :class:`ApplicationSpec`, or :data:`INVALID`."""
    if not isinstance(value, dict):
        return ctx.problems.add(pointer, f"expected an item object, got {describe(value)}")
    kind = value.get("type")
    if kind not in ITEM_TYPES:
        if "type" not in value:
            return ctx.problems.add(pointer, f'missing required key "type" (one of '
                                             f"{quoted(ITEM_TYPES)})")
        return ctx.problems.add(child(pointer, "type"),
                                f"expected one of {quoted(ITEM_TYPES)}, got {describe(kind)}")
    before = len(ctx.problems)
    result = _PARSERS[kind](ctx, value, pointer)
    return INVALID if len(ctx.problems) > before else result


def _keys(ctx: ItemContext, value: dict, pointer: str, required, extra=(), backface=False):
    optional = STYLE_KEYS + tuple(extra)
    flesh_only = ("anchor",) + (("backface",) if backface else ())
    if ctx.anchors is not None:
        optional += flesh_only
    else:
        for key in flesh_only:
            if key in value:
                ctx.problems.add(child(pointer, key), f'unknown key; "{key}" belongs to shapes '
                                                      "in a stroke's flesh, not on the page")
        value = {k: v for k, v in value.items() if k not in flesh_only}
    obj(ctx.problems, value, pointer, ("type",) + tuple(required), optional)


def _checked(fn: Callable) -> Callable:
    """``fn(value, pointer, ...)`` as a collecting check ``(problems, value, pointer, ...)``."""

    def check(problems: Problems, value, pointer: str, *args):
        return problems.check(fn, value, pointer, *args)

    return check


def _field(ctx: ItemContext, value: dict, pointer: str, key: str, check: Callable, *args):
    """``check(problems, value[key], pointer/key, *args)``; :data:`INVALID` if the key is
    missing (which :func:`obj` has already reported)."""
    if key not in value:
        return INVALID
    return check(ctx.problems, value[key], child(pointer, key), *args)


def _polygon(ctx: ItemContext, value: dict, pointer: str):
    return _straight(ctx, value, pointer, closed=True)


def _polyline(ctx: ItemContext, value: dict, pointer: str):
    return _straight(ctx, value, pointer, closed=False)


def _straight(ctx: ItemContext, value: dict, pointer: str, closed: bool):
    """A polygon (closed, ≥ 3 points) or polyline (open, ≥ 2 points)."""
    _keys(ctx, value, pointer, ("points",), backface=True)
    pts = _field(ctx, value, pointer, "points", points, 3 if closed else 2)
    style = parse_style(ctx, value, pointer, closed=closed)
    anchor = _anchor(ctx, value, pointer, None if pts is INVALID else len(pts), style)
    face = _backface(ctx, value, pointer, closed=closed)
    if invalid(pts, anchor):
        return INVALID
    if closed and len(pts) > 3 and np.array_equal(pts[0], pts[-1]):  # a repeated first point
        pts = pts[:-1]
        anchor = anchor[:-1] if isinstance(anchor, tuple) else anchor
    return PathShape((Subpath.polyline(pts, closed=closed),), style, anchor, face)


def _path(ctx: ItemContext, value: dict, pointer: str):
    _keys(ctx, value, pointer, ("d",), backface=True)
    subpaths = _field(ctx, value, pointer, "d", _checked(path_data))
    ok = subpaths is not INVALID
    style = parse_style(ctx, value, pointer, closed=ok and any(sp.closed for sp in subpaths))
    anchor = _anchor(ctx, value, pointer, None, style)
    face = _backface(ctx, value, pointer, closed=not ok or all(sp.closed for sp in subpaths))
    if invalid(subpaths, anchor):
        return INVALID
    return PathShape(subpaths, style, anchor, face)


def _points(ctx: ItemContext, value: dict, pointer: str):
    _keys(ctx, value, pointer, ("points",), ("radius",))
    pts = _field(ctx, value, pointer, "points", points, 1)
    radius = ctx.problems.check(positive, value.get("radius", 1.0), child(pointer, "radius"))
    style = parse_style(ctx, value, pointer, closed=True)
    anchor = _anchor(ctx, value, pointer, None, style)
    if invalid(pts, radius):
        return INVALID
    return PointsShape(pts, radius, style, anchor)


def _image(ctx: ItemContext, value: dict, pointer: str):
    _keys(ctx, value, pointer, ("href", "x", "y", "width", "height"))
    x = _field(ctx, value, pointer, "x", _checked(finite))
    y = _field(ctx, value, pointer, "y", _checked(finite))
    w = _field(ctx, value, pointer, "width", _checked(positive))
    h = _field(ctx, value, pointer, "height", _checked(positive))
    href = _field(ctx, value, pointer, "href", _checked(string), "a file name or data: URL")
    pixels = INVALID if href is INVALID else ctx.problems.check(
        load_image, href, ctx.base_dir, child(pointer, "href"))
    style = parse_style(ctx, value, pointer, closed=True)
    anchor = _anchor(ctx, value, pointer, None, style)
    if invalid(x, y, w, h, pixels):
        return INVALID
    return ImageShape(pixels, x, y, w, h, href, style, anchor)


# -- styles -------------------------------------------------------------------


def parse_style(ctx: ItemContext, value: dict, pointer: str, closed: bool) -> Style:
    """The item's style; fill defaults to black on closed shapes and to none on open ones.

    An open shape that gives neither ``fill`` nor ``stroke`` is stroked black,
    so that a bare polyline is visible.
    """
    p = ctx.problems
    fields = {}
    checks = {
        "fill": colour, "stroke": colour, "stroke_width": nonnegative,
        "opacity": unit_interval, "stroke_miterlimit": _at_least_one,
    }
    choices = {
        "fill_rule": FillRule, "stroke_mode": StrokeMode,
        "stroke_linejoin": Joint, "stroke_linecap": Cap,
    }
    for key in STYLE_KEYS:
        if key not in value:
            continue
        where = child(pointer, key)
        if key in checks:
            result = p.check(checks[key], value[key], where)
        else:
            result = p.check(choice, value[key], where, choices[key])
        if result is not INVALID:
            fields[key] = result
    if not closed:
        fields.setdefault("fill", None)
        if "fill" not in value and "stroke" not in value:
            fields["stroke"] = "black"
    return Style(**fields)


def _at_least_one(value, pointer: str) -> float:
    return number(value, pointer, "a number ≥ 1", lambda v: v >= 1)


def _outlined(style: Style) -> bool:
    return style.stroke is not None and style.stroke_mode == "outline" and style.stroke_width > 0


def _anchor(ctx: ItemContext, value: dict, pointer: str, vertices: int | None, style: Style):
    """The shape's anchor ID, a per-vertex tuple (polygons and polylines of
    ``vertices`` points, if known), or ``None``."""
    if ctx.anchors is None or "anchor" not in value:
        return None
    a, where = value["anchor"], child(pointer, "anchor")
    if a == NEAREST:
        if not ctx.anchors:
            return ctx.problems.add(where, f'"{NEAREST}" needs anchors; no anchors are defined')
        return a
    if isinstance(a, str):
        return ctx.problems.check(_anchor_id, ctx, a, where)
    per_vertex = value.get("type") in ("polygon", "polyline")
    if not per_vertex or not isinstance(a, list):
        what = "an anchor ID or a list of them" if per_vertex else "an anchor ID"
        return ctx.problems.add(where, f"expected {what}, got {describe(a)}")
    if vertices is not None and len(a) != vertices:
        return ctx.problems.add(where, f"expected one anchor ID or null per point ({vertices}), "
                                       f"got {len(a)}")
    ids = tuple(None if x is None else ctx.problems.check(_anchor_id, ctx, x, child(where, i))
                for i, x in enumerate(a))
    if _outlined(style):
        return ctx.problems.add(where, "a shape anchored per vertex cannot have its stroke "
                                       'outlined; use "stroke_mode": "hairline"')
    return ids


def _anchor_id(ctx: ItemContext, value, pointer: str) -> str:
    if not isinstance(value, str):
        raise Problem(pointer, f"expected an anchor ID, got {describe(value)}")
    anchors = ctx.anchors or frozenset()  # None on the page, where no anchor is asked for
    if value not in anchors:
        known = "no anchors are defined"
        if anchors:
            known = f"known anchors: {quoted(sorted(anchors))}"
        raise Problem(pointer, f'unknown anchor "{value}"; {known}'
                               f"{did_you_mean(value, anchors)}")
    return value


def _backface(ctx: ItemContext, value: dict, pointer: str, closed: bool) -> str:
    if "backface" not in value or ctx.anchors is None:
        return "show"
    where = child(pointer, "backface")
    face = ctx.problems.check(choice, value["backface"], where, ("show", "hide"))
    if face == "hide" and not closed:
        ctx.problems.add(where, '"hide" needs a closed shape (a polygon or closed path)')
    return "show" if face is INVALID else face


# -- geometry -------------------------------------------------------------------


def path_data(d, pointer: str) -> tuple[Subpath, ...]:
    """SVG path data to subpaths with at least one segment each (empty ``M x y`` runs dropped)."""
    if not isinstance(d, str):
        raise Problem(pointer, f"expected SVG path data, got {describe(d)}")
    try:
        subpaths = parse_path(d, where=pointer)
    except InputError as e:
        raise Problem(pointer, e.message) from None
    subpaths = tuple(sp for sp in subpaths if sp.segment_count)
    if not subpaths:
        raise Problem(pointer, f"expected path data with at least one segment, got {describe(d)}")
    for sp in subpaths:
        if max(float(sp.ctrl.max()), -float(sp.ctrl.min()), *np.abs(sp.start)) <= MAX_MAGNITUDE:
            continue  # (the parsed numbers are finite)
        try:
            check_magnitude(np.concatenate([sp.start[None], sp.ctrl.reshape(-1, 2)]), pointer,
                            "the path data")
        except InputError as e:
            raise Problem(pointer, e.message) from None
    return subpaths


def _nonzero_length(sp: Subpath, pointer: str) -> Subpath:
    if np.all(sp.ctrl == sp.start):
        raise Problem(pointer, "expected a path of non-zero length, got all points equal")
    return sp


def application_path(problems: Problems, value, pointer: str):
    """The one subpath of an application: SVG data or ``{"points": …, "smooth": bool}``."""
    if isinstance(value, str):
        subpaths = problems.check(path_data, value, pointer)
        if subpaths is INVALID:
            return INVALID
        if len(subpaths) != 1:
            return problems.add(pointer, f"expected one subpath, got {len(subpaths)}")
        return problems.check(_nonzero_length, subpaths[0], pointer)
    if not isinstance(value, dict):
        return problems.add(pointer, "expected SVG path data or {\"points\": [[x, y], ...], "
                                     f'"smooth": false}}, got {describe(value)}')
    obj(problems, value, pointer, ("points",), ("smooth",))
    pts = points(problems, value.get("points", []), child(pointer, "points"), 2)
    smooth = problems.check(boolean, value.get("smooth", False), child(pointer, "smooth"))
    if invalid(pts, smooth):
        return INVALID
    try:
        sp = to_subpath({"points": pts, "smooth": smooth}, pointer)
    except InputError as e:
        return problems.add(pointer, e.message)
    return problems.check(_nonzero_length, sp, pointer)


# -- applications -----------------------------------------------------------------


def _application(ctx: ItemContext, value: dict, pointer: str):
    p = ctx.problems
    value = _animated(ctx, value, pointer)
    model = MODEL_KEYS if ctx.anchors is None else ()
    obj(p, value, pointer, ("type", "stroke", "path"),
        APPLICATION_KEYS + BRUSH_KEYS + model + (ANIMATE_KEY,))
    name: Any = INVALID
    if "stroke" in value:
        name = p.check(_stroke_name, ctx, value["stroke"], child(pointer, "stroke"))
    path = _field(ctx, value, pointer, "path", application_path)
    params = application_params(p, value, pointer)
    ident = None
    if "id" in value:
        ident = p.check(string, value["id"], child(pointer, "id"), "an application id")
    attach = None
    if "attach" in value:
        attach = parse_attach(p, value["attach"], child(pointer, "attach"))
    tiles = {k: p.check(_stroke_name, ctx, value[k], child(pointer, k)) for k in TILE_KEYS
             if k in value}
    if invalid(name, path, ident, *tiles.values()):
        return INVALID
    params.update(tiles)
    return ApplicationSpec(name, path, params, pointer, ident or None, attach)


def _animated(ctx: ItemContext, value: dict, pointer: str) -> dict:
    """``value`` with every animated parameter set to its first key's value (DESIGN §7)."""
    if ANIMATE_KEY not in value:
        return value
    where = child(pointer, ANIMATE_KEY)
    first = parse_animate(ctx.problems, value[ANIMATE_KEY], where, ANIMATABLE)
    for key in first:
        if key in value:
            ctx.problems.add(child(pointer, key), f"given both here and in {child(where, key)}; "
                                                  "give one")
    return {**value, **first}


def _stroke_name(ctx: ItemContext, value, pointer: str) -> str:
    if not isinstance(value, str) or not value:
        raise Problem(pointer, f"expected a stroke name, got {describe(value)}")
    if value not in ctx.stroke_names and not value.startswith(LIBRARY_PREFIX):
        names = ctx.stroke_names
        known = f"known strokes: {quoted(sorted(names))}" if names else "no strokes are defined"
        raise Problem(pointer, f'unknown stroke "{value}"; {known}'
                               f"{stroke_hint(ctx, value)}")
    return value


def stroke_hint(ctx: ItemContext, name: str) -> str:
    """"did you mean …" for an unknown stroke name: a stroke of the document, else a
    library stroke (``rope`` → ``library:rope``)."""
    hint = did_you_mean(name, sorted(ctx.stroke_names))
    if hint:
        return hint
    short = name[len(LIBRARY_PREFIX):] if name.startswith(LIBRARY_PREFIX) else name
    return did_you_mean(short, [n[len(LIBRARY_PREFIX):] for n in ctx.library], LIBRARY_PREFIX)


def _tint(value, pointer: str) -> str:
    if colour(value, pointer) is None:
        raise Problem(pointer, 'expected a CSS colour (the key colour of the tint), got "none"')
    return value


def _shear(value, pointer: str) -> float:
    return number(value, pointer, "an angle strictly between -90 and 90 degrees",
                  lambda v: -90 < v < 90)


def application_params(problems: Problems, value: dict, pointer: str) -> dict:
    """The checked optional parameters present in ``value``, as ``Application`` keywords."""
    checks: dict[str, Callable[[Any, str], object]] = {
        "width": nonzero, "shear": _shear, "mitre_limit": _at_least_one, "tolerance": positive,
    }
    out = {}
    for key, fn in checks.items():
        if key in value:
            out[key] = problems.check(fn, value[key], child(pointer, key))
    if "style" in value:
        out["style"] = problems.check(choice, value["style"], child(pointer, "style"), StrokeStyle)
    if "joint" in value:
        out["joint"] = problems.check(choice, value["joint"], child(pointer, "joint"), Joint)
    if "method" in value:
        out["method"] = problems.check(choice, value["method"], child(pointer, "method"), Method)
    brush: dict[str, Callable[[Any, str], object]] = {
        "mode": lambda v, w: choice(v, w, BrushMode), "spacing": nonnegative,
        "flip": lambda v, w: choice(v, w, Flip), "tint": _tint}
    for key, fn in brush.items():
        if key in value:
            out[key] = problems.check(fn, value[key], child(pointer, key))
    if "width_profile" in value:
        out["width_profile"] = pairs(problems, value["width_profile"],
                                     child(pointer, "width_profile"), "[u, factor]")
    if "shear_profile" in value:
        out["shear_profile"] = _shear_profile(problems, value, pointer, out.get("shear", 0.0))
    if "reference_points" in value:
        out["reference_points"] = reference_points(problems, value["reference_points"],
                                                   child(pointer, "reference_points"))
    return {k: v for k, v in out.items() if v is not INVALID}


def _shear_profile(problems: Problems, value: dict, pointer: str, shear):
    where = child(pointer, "shear_profile")
    samples = pairs(problems, value["shear_profile"], where, "[u, degrees]")
    if invalid(samples, shear):
        return samples
    for i, (_, deg) in enumerate(samples):
        if not -90 < shear + deg < 90:
            problems.add(child(child(where, i), 1),
                         f"expected shear + profile strictly between -90 and 90 degrees, got "
                         f"{shear:g} + {deg:g}")
            return INVALID
    return samples


def _open_fraction(value, pointer: str) -> float:
    return number(value, pointer, "a fraction strictly between 0 and 1", lambda v: 0 < v < 1)


def reference_points(problems: Problems, value, pointer: str):
    """``[[r, R], ...]`` in (0, 1), strictly increasing in both ``r`` and ``R``."""
    samples = pairs(problems, value, pointer, "[r, R]", _open_fraction, "r")
    if samples is INVALID:
        return INVALID
    for i, (_, R) in enumerate(samples):
        where = child(child(pointer, i), 1)
        if problems.check(_open_fraction, R, where) is INVALID:
            return INVALID
        if i and R <= samples[i - 1][1]:
            return problems.add(where, f"expected R values in strictly increasing order, got "
                                       f"{R:g} after {samples[i - 1][1]:g}")
    return samples


#: Checks of one value of every animatable application parameter, as
#: ``check(problems, value, pointer)``.
ANIMATABLE = {
    "path": application_path,
    "width": _checked(nonzero),
    "shear": _checked(_shear),
    "width_profile": lambda p, v, w: pairs(p, v, w, "[u, factor]"),
    "shear_profile": lambda p, v, w: pairs(p, v, w, "[u, degrees]"),
    "reference_points": reference_points,
}

_PARSERS = {
    "polygon": _polygon, "polyline": _polyline, "path": _path, "points": _points,
    "image": _image, "application": _application,
}


# -- topology (keyframes) ------------------------------------------------------


def topology(item) -> str:
    """A description of what must stay the same between keyframes of one flesh item."""
    if isinstance(item, ApplicationSpec):
        return "an application"
    if isinstance(item, PointsShape):
        return f"points with {len(item.points)} dots"
    if isinstance(item, ImageShape):
        return "an image"
    parts = []
    for sp in item.subpaths:
        kinds = "".join("L" if k == LINE else "C" for k in sp.kinds)
        parts.append(f"{'closed' if sp.closed else 'open'} {kinds}")
    return f"a path of {len(parts)} subpath{'s' if len(parts) != 1 else ''} ({', '.join(parts)})"
