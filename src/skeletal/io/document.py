"""The JSON document (DESIGN §3.1): checking it whole and building its strokes and items.

:func:`parse_document` collects every problem of a document before raising
one :class:`~skeletal.errors.ValidationError`; each problem names its place
by JSON pointer and says what was expected and what arrived. Shapes, styles
and applications are checked in :mod:`skeletal.io.items`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from skeletal.defaults import RecursionMode
from skeletal.deform.attach import attachment_order, resolve_attachments
from skeletal.deform.landing import anchor_names
from skeletal.errors import GeometryError, InputError, LimitError, PathDataError, ValidationError
from skeletal.io.animated import ANIMATE_KEY, TIMELINE_KEY, parse_animate, parse_timeline
from skeletal.io.checks import (
    INVALID,
    Problem,
    Problems,
    boolean,
    child,
    choice,
    colour,
    describe,
    integer,
    invalid,
    nonzero,
    number,
    obj,
    point,
    positive,
    unit_interval,
)
from skeletal.io.items import LIBRARY_PREFIX, ApplicationSpec, ItemContext, parse_items, topology
from skeletal.model.application import Application
from skeletal.model.attachment import Attachment
from skeletal.model.shapes import NEAREST, ApplicationShape
from skeletal.model.stroke import STROKE_MODES, Anchor, Stroke
from skeletal.model.timeline import Timeline

FORMAT_VERSION = 1
DEFINITION_KEYS = ("backbone", "thickness", "flesh", "anchors", "keyframes", "recursion", "mode")
#: Optional top-level texts of a document, kept on :class:`Document`.
TEXT_KEYS = ("title", "caption")


#: Finds a library stroke: ``resolve(name, pointer)`` for ``name`` = ``"library:NAME"``;
#: raises ``InputError`` at ``pointer`` if there is no such stroke.
Resolver = Callable[[str, str], Stroke]


@dataclass(frozen=True, eq=False)
class Document:
    """A checked document: ``canvas`` (``width``, ``height``, optional ``background``),
    its ``strokes`` by name, and page ``items`` (shapes and ``Application`` objects)
    in drawing order. ``source`` names the file it came from, if any; ``title`` and
    ``caption`` are the document's optional texts (e.g. for a gallery).

    This is data only; drawing it is :func:`skeletal.api.picture` (and the
    ``picture()`` method of the documents :func:`skeletal.load` returns).
    ``fixed_tolerance`` holds the item numbers whose application gave its own
    ``tolerance``."""

    canvas: dict
    strokes: dict[str, Stroke]
    items: tuple
    source: str | None = None
    fixed_tolerance: frozenset[int] = field(default=frozenset(), repr=False)
    title: str | None = None
    caption: str | None = None
    timeline: Timeline | None = None


def located(error: InputError, pointer: str, source: str | None = None) -> InputError:
    """``error`` again, with its place prefixed by ``source`` and ``pointer``."""
    if isinstance(error, ValidationError):
        return error
    message = f"{error.where}: {error.message}" if error.where else error.message
    where = f"{source}: {pointer}" if source else pointer
    kept = (InputError, GeometryError, PathDataError, LimitError)
    cls = type(error) if type(error) in kept else InputError
    return cls(message, where)


# -- hooks filled by other parts --------------------------------------------


def no_library(name: str, pointer: str) -> Stroke:
    """The resolver used when none is given: every library name is unknown."""
    raise InputError(f'unknown library stroke "{name}" (no stroke library given)', pointer)


def library_names(resolve: Resolver) -> tuple[str, ...]:
    """The ``library:NAME`` strokes that ``resolve`` knows (offered when a stroke name is
    unknown): a resolver may list its names as a ``names()`` attribute."""
    names = getattr(resolve, "names", None)
    return tuple(LIBRARY_PREFIX + n for n in names()) if callable(names) else ()


def load_svg_definition(path: Path, overrides: dict, pointer: str) -> Stroke:
    """A stroke drawn as SVG (DESIGN §3.2); ``overrides`` may hold ``backbone``
    (``(2, 2)`` array) and ``thickness``, in the file's user units.

    Errors are raised at ``pointer``; their message names the file (unless
    ``pointer`` is the file's name) and the element at fault.
    """
    try:
        from skeletal.io.svg_import import load_svg_stroke  # svgelements: SVG files only

        stroke = load_svg_stroke(path, backbone=overrides.get("backbone"),
                                 thickness=overrides.get("thickness"))
    except InputError as e:
        message = e.message if e.where in (None, pointer) else f"{e.where}: {e.message}"
        raise InputError(message, pointer) from None
    if "mode" in overrides:
        stroke = replace(stroke, mode=overrides["mode"])
    return stroke


# -- the document -------------------------------------------------------------


def parse_document(data, *, base_dir=None, source: str | None = None,
                   resolve: Resolver = no_library) -> Document:
    """Check a document (parsed JSON) whole and build it.

    Relative file names (images, SVG definitions) are read from ``base_dir``
    (default: the working directory); ``library:NAME`` strokes come from
    ``resolve``. Raises ``ValidationError`` listing every problem found.
    """
    p = Problems()
    base = None if base_dir is None else Path(base_dir)
    if not obj(p, data, "", ("skeletal", "canvas"),
               ("strokes", "items") + TEXT_KEYS + (TIMELINE_KEY,), "a document object"):
        raise ValidationError(p.items, source)
    if "skeletal" in data:
        p.check(_version, data["skeletal"], "/skeletal")
    texts = {key: p.check(_text, data[key], f"/{key}") for key in TEXT_KEYS if key in data}
    canvas = parse_canvas(p, data["canvas"], "/canvas") if "canvas" in data else {}
    if TIMELINE_KEY in data:
        texts["timeline"] = parse_timeline(p, data[TIMELINE_KEY], "/" + TIMELINE_KEY)
    strokes_json = data.get("strokes", {})
    if not isinstance(strokes_json, dict):
        p.add("/strokes", f"expected an object of stroke definitions, got {describe(strokes_json)}")
        strokes_json = {}
    strokes = build_strokes(p, strokes_json, lambda n: child("/strokes", n), base, resolve)
    names = frozenset(strokes_json)
    items, fixed = page_items(p, data.get("items", []), strokes, names, base, resolve=resolve)
    if p.items:
        raise ValidationError(p.items, source)
    return Document(canvas, strokes, tuple(items), source, frozenset(fixed), **texts)


def parse_definition(data, *, name: str = "stroke", base_dir=None,
                     source: str | None = None, resolve: Resolver = no_library) -> Stroke:
    """One stroke definition on its own (pointers start at its root); its flesh may
    apply it by ``name``."""
    p = Problems()
    base = None if base_dir is None else Path(base_dir)
    strokes = build_strokes(p, {name: data}, lambda n: "", base, resolve)
    if p.items:
        raise ValidationError(p.items, source)
    return strokes[name]


def _text(value, pointer: str) -> str:
    if not isinstance(value, str):
        raise Problem(pointer, f"expected a string, got {describe(value)}")
    return value


def _version(value, pointer: str) -> int:
    if value != FORMAT_VERSION or not isinstance(value, int) or isinstance(value, bool):
        raise Problem(pointer, f"expected {FORMAT_VERSION} (the format version), "
                               f"got {describe(value)}")
    return value


def parse_canvas(p: Problems, value, pointer: str) -> dict:
    """``{"width", "height"}`` (positive) and ``"background"`` if it is a colour."""
    if not obj(p, value, pointer, ("width", "height"), ("background",)):
        return {}
    out = {}
    for key in ("width", "height"):
        if key in value:
            out[key] = p.check(positive, value[key], child(pointer, key))
    if "background" in value:
        background = p.check(colour, value["background"], child(pointer, "background"))
        if background:
            out["background"] = background
    return out


def page_items(p: Problems, value, strokes: dict, names: frozenset, base: Path | None,
               pointer: str = "/items", *,
               resolve: Resolver = no_library) -> tuple[list, set[int]]:
    """Page items (shapes and ``Application`` objects) of the list ``value`` at ``pointer``,
    with applications bound to ``strokes`` (``library:NAME`` ones from ``resolve``);
    problems are collected in ``p`` (``names`` are the stroke names that may be
    applied, built or not). Also returns the indices of applications that give
    their own ``tolerance``."""
    ctx = ItemContext(p, base, None, names, library_names(resolve))
    items: list[Any] = []
    fixed: set[int] = set()
    specs: dict[int, ApplicationSpec] = {}
    for item in parse_items(ctx, value, pointer):
        if isinstance(item, ApplicationSpec):
            specs[len(items)] = item
        if not isinstance(item, ApplicationSpec):
            items.append(item)
            continue
        stroke = strokes.get(item.stroke)
        if stroke is None and item.stroke.startswith(LIBRARY_PREFIX):
            stroke = _library(p, resolve, item.stroke, child(item.pointer, "stroke"))
        tiles = {k: _named_stroke(p, resolve, strokes, n, child(item.pointer, k))
                 for k, n in item.tiles.items()}
        if stroke is None or None in tiles.values():
            items.append(INVALID)  # its definition's problems are already reported
            continue
        try:
            items.append(Application(stroke, item.path, **{**item.params, **tiles}))
        except InputError as e:
            p.add(item.pointer, e.message if e.where is None else f"{e.where}: {e.message}")
            continue
        if "tolerance" in item.params:
            fixed.add(len(items) - 1)
    return _attached(p, items, specs), fixed


def _attached(p: Problems, items: list, specs: dict[int, ApplicationSpec]) -> list:
    """``items`` with attached applications moved onto their parents (DESIGN §7)."""
    ids: dict[str, int] = {}
    for i, spec in specs.items():
        if spec.ident is not None:
            if spec.ident in ids:
                first = specs[ids[spec.ident]].pointer
                p.add(child(spec.pointer, "id"),
                      f'expected a unique id, got "{spec.ident}" again (first at {first})')
            ids.setdefault(spec.ident, i)
    links = {}
    for i, spec in specs.items():
        if spec.attach is not None:
            link = _link(p, spec, ids, items)
            if link is not None:
                links[i] = link
    if p.items or not links:
        return items
    try:
        attachment_order(links)
    except InputError as e:
        p.add(child(specs[int(str(e.where))].pointer, "attach"), e.message)
        return items
    return resolve_attachments(items, links)


def _link(p: Problems, spec: ApplicationSpec, ids: dict, items: list) -> Attachment | None:
    where = child(spec.pointer, "attach")
    attach = spec.attach
    assert attach is not None  # only applications with an attach are linked
    parent = ids.get(attach["to"])
    if parent is None:
        if p.items:
            return None  # the parent may be an item with problems of its own
        known = ", ".join(f'"{n}"' for n in ids) or "no application has an id"
        p.add(child(where, "to"), f'unknown application id "{attach["to"]}"; known: {known}')
        return None
    if not isinstance(items[parent], Application):
        return None
    anchor = attach.get("anchor")
    if anchor is not None and anchor not in anchor_names(items[parent]):
        have = ", ".join(f'"{n}"' for n in anchor_names(items[parent])) or "none"
        p.add(child(where, "anchor"), f'unknown anchor "{anchor}" of stroke '
                                      f'"{items[parent].stroke.name}"; it has {have}')
        return None
    return Attachment(parent, anchor, attach.get("at"), attach["move"])




def _named_stroke(p: Problems, resolve: Resolver, strokes: dict, name: str,
                  pointer: str) -> Stroke | None:
    stroke = strokes.get(name)
    if stroke is None and name.startswith(LIBRARY_PREFIX):
        stroke = _library(p, resolve, name, pointer)
    return stroke


def _library(p: Problems, resolve: Resolver, name: str, pointer: str) -> Stroke | None:
    try:
        return resolve(name, pointer)
    except InputError as e:
        p.add(e.where or pointer, e.message)
        return None


# -- definitions -----------------------------------------------------------------


@dataclass
class _Definition:
    """A definition's checked parts, before its stroke is created."""

    pointer: str
    backbone: np.ndarray | None = None
    thickness: float | None = None
    flesh: tuple = ()
    anchors: tuple[Anchor, ...] = ()
    keyframes: tuple = ()
    recursion: dict | None = None
    mode: str | None = None
    refs: list[tuple[str, str]] = field(default_factory=list)  # (stroke name, pointer)
    svg: Path | None = None


def build_strokes(p: Problems, defs: dict, pointer_of, base: Path | None,
                  resolve: Resolver = no_library) -> dict[str, Stroke]:
    """Strokes of every valid definition, sharing one scope so that they can
    apply each other (and recursive ones themselves); ``library:NAME`` strokes
    come from ``resolve``."""
    names = frozenset(defs)
    parsed = {}
    for name, value in defs.items():
        pointer = pointer_of(name)
        if not name or name.startswith(LIBRARY_PREFIX):
            p.add(pointer, f'expected a stroke name that is not empty and does not start with '
                           f'"{LIBRARY_PREFIX}", got {describe(name)}')
        before = len(p)
        definition = parse_definition_parts(p, value, pointer, names, base,
                                            library_names(resolve))
        if len(p) == before:
            parsed[name] = definition
    before = len(p)
    check_references(p, parsed)
    if len(p) > before:
        return {}  # strokes that apply each other in a cycle cannot be built
    scope: dict[str, Stroke] = {}
    strokes = {}
    for name in _dependency_order(parsed):
        stroke = _create(p, name, parsed[name], scope)
        if stroke is not None:
            strokes[name] = scope[name] = stroke
    for d in parsed.values():
        for target, pointer in d.refs:
            if target.startswith(LIBRARY_PREFIX) and target not in scope:
                stroke = _library(p, resolve, target, pointer)
                if stroke is not None:
                    scope[target] = stroke
    return strokes


def _dependency_order(defs: dict[str, _Definition]) -> list[str]:
    """Stroke names with every stroke after the strokes its flesh applies (no cycles here),
    so that a default thickness can use the applied strokes' thicknesses."""
    order: list[str] = []
    seen: set[str] = set()

    def visit(name: str) -> None:
        if name in seen:
            return
        seen.add(name)
        for target, _ in defs[name].refs:
            if target != name and target in defs:
                visit(target)
        order.append(name)

    for name in defs:
        visit(name)
    return order


def _create(p: Problems, name: str, d: _Definition, scope: dict) -> Stroke | None:
    try:
        if d.svg is not None:
            overrides = {k: v for k, v in (("backbone", d.backbone), ("thickness", d.thickness),
                                           ("mode", d.mode)) if v is not None}
            return load_svg_definition(d.svg, overrides, d.pointer)
        return Stroke.create(d.backbone, d.flesh, d.thickness, d.anchors, d.keyframes,
                             d.recursion, name=name, scope=scope, mode=d.mode or "stretch")
    except InputError as e:
        if e.where in DEFINITION_KEYS:
            p.add(child(d.pointer, e.where), e.message)
        elif e.where in (None, d.pointer):
            p.add(d.pointer, e.message)
        else:
            p.add(d.pointer, f"{e.where}: {e.message}")
        return None


def parse_definition_parts(p: Problems, value, pointer: str, names: frozenset,
                           base: Path | None, library: tuple[str, ...] = ()) -> _Definition:
    d = _Definition(pointer)
    if isinstance(value, dict) and "svg" in value:
        return _svg_definition(p, value, d, base)
    if not obj(p, value, pointer, ("backbone", "flesh"),
               ("thickness", "anchors", "keyframes", "recursion", "mode"),
               "a stroke definition object"):
        return d
    _backbone_thickness(p, value, d)
    d.anchors = parse_anchors(p, value.get("anchors", {}), child(pointer, "anchors"), d.backbone)
    ctx = ItemContext(p, base, frozenset(a.name for a in d.anchors), names, library)
    if "flesh" in value:
        d.flesh = _flesh(ctx, value["flesh"], child(pointer, "flesh"), d.refs)
    if "keyframes" in value:
        d.keyframes = parse_keyframes(ctx, value["keyframes"], child(pointer, "keyframes"),
                                      d.flesh, d.refs)
    if "recursion" in value:
        d.recursion = p.check(parse_recursion, p, value["recursion"], child(pointer, "recursion"))
    return d


def _backbone_thickness(p: Problems, value: dict, d: _Definition) -> None:
    if "backbone" in value:
        bb = p.check(backbone, value["backbone"], child(d.pointer, "backbone"))
        d.backbone = None if bb is INVALID else bb
    if "thickness" in value:
        t = p.check(positive, value["thickness"], child(d.pointer, "thickness"))
        d.thickness = None if t is INVALID else t
    if "mode" in value:
        mode = p.check(choice, value["mode"], child(d.pointer, "mode"), STROKE_MODES)
        d.mode = None if mode is INVALID else mode


def _svg_definition(p: Problems, value: dict, d: _Definition, base: Path | None) -> _Definition:
    obj(p, value, d.pointer, ("svg",), ("backbone", "thickness", "mode"))
    name = value["svg"]
    if not isinstance(name, str) or not name:
        p.add(child(d.pointer, "svg"), f"expected an SVG file name, got {describe(name)}")
    else:
        d.svg = Path(name) if base is None else base / name
    _backbone_thickness(p, value, d)
    return d


def backbone(value, pointer: str) -> np.ndarray:
    """Two finite points ``[[x0, y0], [x1, y1]]`` a non-zero distance apart."""
    if not isinstance(value, list) or len(value) != 2:
        raise Problem(pointer, f"expected two points [[x0, y0], [x1, y1]], got {describe(value)}")
    bb = np.array([point(value[0], child(pointer, 0)), point(value[1], child(pointer, 1))])
    if np.hypot(*(bb[1] - bb[0])) <= 1e-12:
        raise Problem(pointer, "expected two different points (a backbone of non-zero length), "
                               f"got {describe(value)}")
    return bb


def _flesh(ctx: ItemContext, value, pointer: str, refs: list) -> tuple:
    out = []
    for item in parse_items(ctx, value, pointer, non_empty=True):
        if isinstance(item, ApplicationSpec):
            refs.append((item.stroke, child(item.pointer, "stroke")))
            refs.extend((n, child(item.pointer, k)) for k, n in item.tiles.items())
            item = ApplicationShape(item.stroke, item.path, item.params)
        out.append(item)
    return tuple(out)


# -- anchors -----------------------------------------------------------------------


def parse_anchors(p: Problems, value, pointer: str, bb: np.ndarray | None) -> tuple:
    """``Anchor`` objects in the order given, parents as indices; cycles are problems."""
    if not isinstance(value, dict):
        p.add(pointer, f"expected an object of anchors by ID, got {describe(value)}")
        return ()
    names = list(value)
    anchors = []
    for name, spec in value.items():
        where = child(pointer, name)
        at, parent, rigid = (0.0, 0.0), None, False
        if name == NEAREST:
            p.add(where, f'expected an anchor ID other than "{NEAREST}" (an item\'s "anchor": '
                         f'"{NEAREST}" follows the nearest anchor)')
        if obj(p, spec, where, ("at",), ("parent", "rigid"), "an anchor object {\"at\": …}"):
            if "rigid" in spec:
                rigid = p.check(boolean, spec["rigid"], child(where, "rigid")) is True
            if "at" in spec:
                resolved = p.check(anchor_at, spec["at"], child(where, "at"), bb)
                at = (0.0, 0.0) if resolved is INVALID else resolved
            if "parent" in spec:
                parent = p.check(_parent, spec["parent"], child(where, "parent"), names)
                parent = None if parent is INVALID else parent
        anchors.append(Anchor(name, at, parent, rigid=rigid))
    _anchor_cycles(p, anchors, pointer)
    return tuple(anchors)


def anchor_at(value, pointer: str, bb: np.ndarray | None) -> tuple[float, float]:
    """``start``, ``end``, ``middle``, a backbone fraction or ``[x, y]``, in definition units."""
    b0, b1 = (np.zeros(2), np.ones(2)) if bb is None else (bb[0], bb[1])
    if isinstance(value, str):
        f = {"start": 0.0, "end": 1.0, "middle": 0.5}.get(value)
        if f is None:
            raise Problem(pointer, 'expected "start", "end", "middle", a fraction or [x, y], '
                                   f"got {describe(value)}")
    elif isinstance(value, list):
        return point(value, pointer)
    else:
        f = number(value, pointer, '"start", "end", "middle", a fraction or [x, y]')
    x, y = b0 + f * (b1 - b0)
    return (float(x), float(y))


def _parent(value, pointer: str, names: list[str]) -> int:
    if not isinstance(value, str) or value not in names:
        raise Problem(pointer, f"expected the ID of a defined anchor, got {describe(value)}")
    return names.index(value)


def _anchor_cycles(p: Problems, anchors: list[Anchor], pointer: str) -> None:
    reported: set[int] = set()
    for start in range(len(anchors)):
        chain: list[int] = []
        i: int | None = start
        while i is not None and i not in chain and i not in reported:
            chain.append(i)
            i = anchors[i].parent
        if i is None or i in reported or i != start:
            continue
        reported.update(chain)
        names = " → ".join(anchors[k].name for k in chain + [start])
        p.add(child(child(pointer, anchors[start].name), "parent"),
              f"expected anchor parents without cycles, got {names}")


# -- keyframes and recursion ----------------------------------------------------------


def parse_keyframes(ctx: ItemContext, value, pointer: str, flesh: tuple, refs: list) -> tuple:
    """``((delta, shapes), ...)``; each key's flesh must match the definition's topology."""
    p = ctx.problems
    if not isinstance(value, list):
        p.add(pointer, f"expected a list of keyframes, got {describe(value)}")
        return ()
    out, deltas = [], set()
    flesh_pointer = pointer.rsplit("/", 1)[0] + "/flesh"
    for k, key in enumerate(value):
        where = child(pointer, k)
        key = _animated_delta(p, key, where)
        if not obj(p, key, where, ("delta", "flesh"), (ANIMATE_KEY,), "a keyframe object"):
            continue
        delta = INVALID
        if "delta" in key:
            delta = p.check(nonzero, key["delta"], child(where, "delta"))
            if delta is not INVALID and delta in deltas:
                p.add(child(where, "delta"), f"expected a delta different from the other "
                                             f"keyframes', got {delta:g} again")
            deltas.add(delta)
        shapes = _flesh(ctx, key.get("flesh", []), child(where, "flesh"), refs)
        if "flesh" in key and not invalid(*flesh, *shapes):
            _same_topology(p, flesh, shapes, flesh_pointer, child(where, "flesh"))
        out.append((delta, shapes))
    return tuple(out)


def _animated_delta(p: Problems, key, pointer: str):
    """A keyframe with ``animate: {"delta": track}`` takes the track's first delta."""
    if not isinstance(key, dict) or ANIMATE_KEY not in key:
        return key
    first = parse_animate(p, key[ANIMATE_KEY], child(pointer, ANIMATE_KEY),
                          {"delta": lambda pr, v, w: pr.check(nonzero, v, w)})
    if "delta" in first and "delta" in key:
        p.add(child(pointer, "delta"), f"given both here and in "
                                       f"{child(child(pointer, ANIMATE_KEY), 'delta')}; give one")
    return {**key, **first}


def _same_topology(p: Problems, flesh: tuple, shapes: tuple, flesh_pointer: str,
                   pointer: str) -> None:
    if len(shapes) != len(flesh):
        n = len(flesh)
        p.add(pointer, f"expected {n} item{'s' if n != 1 else ''}, as in {flesh_pointer}, "
                       f"got {len(shapes)}")
        return
    for i, (a, b) in enumerate(zip(flesh, shapes, strict=True)):
        ta, tb = _topology(a), _topology(b)
        if ta != tb:
            p.add(child(pointer, i), f"expected {ta}, as {child(flesh_pointer, i)}, got {tb}")


def _topology(item) -> str:
    if isinstance(item, ApplicationShape):
        return "an application"
    return topology(item)


def parse_recursion(p: Problems, value, pointer: str):
    """``{"mode": "ifs", points?, seed?, burn_in?, radius?, fill?}`` or
    ``{"mode": "expand", depth?, fade?}``;
    only the given settings are kept (the recursive renderers own the defaults)."""
    if not isinstance(value, dict) or "mode" not in value:
        raise Problem(pointer, 'expected {"mode": "ifs", …} or {"mode": "expand", …}, '
                               f"got {describe(value)}")
    mode = choice(value["mode"], child(pointer, "mode"), RecursionMode)
    by_mode: dict[str, dict[str, Callable[[Any, str], object]]] = {
        "ifs": {"points": lambda v, w: integer(v, w, 1), "seed": lambda v, w: integer(v, w, 0),
                "burn_in": lambda v, w: integer(v, w, 0), "radius": positive, "fill": colour},
        "expand": {"depth": lambda v, w: integer(v, w, 0), "fade": unit_interval},
    }
    checks = by_mode[mode]
    before = len(p)
    obj(p, value, pointer, ("mode",), tuple(checks))
    out = {"mode": mode}
    for key, fn in checks.items():
        if key in value:
            out[key] = p.check(fn, value[key], child(pointer, key))
    return INVALID if len(p) > before else out


# -- references between strokes ---------------------------------------------------------


def check_references(p: Problems, defs: dict[str, _Definition]) -> None:
    """Self-application needs a ``recursion`` setting; other cycles are errors."""
    graph: dict[str, list[tuple[str, str]]] = {}
    for name, d in defs.items():
        own = [ptr for target, ptr in d.refs if target == name]
        if own and d.recursion is None:
            p.add(own[0], f'stroke "{name}" applies itself; a recursive stroke needs a '
                          '"recursion" setting ({"mode": "ifs"} or {"mode": "expand"})')
        if d.recursion is not None and not own:
            p.add(child(d.pointer, "recursion"), f'expected the flesh to apply "{name}" itself '
                                                 "(a recursive stroke), found no such application")
        graph[name] = [(t, ptr) for t, ptr in d.refs if t != name and t in defs]
    for cycle in _cycles(graph):
        first = next(ptr for t, ptr in graph[cycle[0]] if t == cycle[1])
        p.add(first, "expected strokes that do not apply each other in a cycle, got "
                     + " → ".join(cycle))


def _cycles(graph: dict[str, list[tuple[str, str]]]) -> list[list[str]]:
    """One cycle (as ``[a, b, …, a]``) per strongly connected group of several strokes."""
    out, done = [], set()
    for start in graph:
        if start in done:
            continue
        path = _path_back(graph, start)
        if path is not None:
            out.append(path)
            done.update(path)
    return out


def _path_back(graph: dict, start: str) -> list[str] | None:
    """The shortest path ``start → … → start`` through other strokes, if any."""
    previous: dict[str, str] = {}
    frontier = [start]
    while frontier:
        nxt = []
        for node in frontier:
            for target, _ in graph.get(node, ()):
                if target == start:
                    chain = [node]
                    while chain[-1] != start:
                        chain.append(previous[chain[-1]])
                    return chain[::-1] + [start]
                if target not in previous and target != start:
                    previous[target] = node
                    nxt.append(target)
        frontier = nxt
    return None
