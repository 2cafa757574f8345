"""Items evaluated one at a time, cached, and packed for the page.

Each page item is evaluated on its own with the public API (the document
parser's item checks, :func:`skeletal.api.load` for stroke definitions,
:func:`skeletal.api.picture` with one evaluation memo per cached stroke).
Results are cached under a key made of the item's JSON and the JSON of every
stroke definition it depends on (transitively; a definition read from an SVG
file adds the file's size and modification time), so an edit recomputes only
the items it changes, and editing a definition recomputes exactly the items
that apply it.

A packed result keeps the picture's coordinates as ``float32`` page units
(about 1e-5 relative error, far below the default 0.05 tolerance) and, per
shape, the SVG attributes the SVG writer gives its style.
"""

from __future__ import annotations

import hashlib
import json
import re
import struct
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from skeletal import api, library
from skeletal.defaults import TOLERANCE
from skeletal.deform.evaluation import Evaluation
from skeletal.errors import InputError, SkeletalError, ValidationError, error_line
from skeletal.io.checks import Problems
from skeletal.io.document import located
from skeletal.io.items import LIBRARY_PREFIX, ApplicationSpec, ItemContext, parse_item
from skeletal.model.picture import Picture, ShapeInfo
from skeletal.model.stroke import Stroke
from skeletal.render.svg import picture_to_svg

#: Cached item results and parsed stroke definitions kept (least recently used go).
ITEM_CACHE_SIZE = 4096
STROKE_CACHE_SIZE = 256
_PATH_ELEMENT = re.compile(r'<path d="[^"]*"([^>]*?)/>')
_TRIANGLE = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
_UNIT_CANVAS = {"width": 1.0, "height": 1.0}


@dataclass(frozen=True, eq=False)
class Rendered:
    """One item's picture for the page: ``shapes`` (JSON-ready dicts whose
    ``rings`` are ``[first, count, closed]`` into ``coords``), ``coords``
    ``(n, 2)`` float32, ``bbox`` ``[x0, y0, x1, y1]`` or ``None``, and the
    one-line ``error`` when the item could not be evaluated."""

    key: str
    shapes: tuple = ()
    coords: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), np.float32))
    bbox: list | None = None
    error: str | None = None


class _LRU(OrderedDict):
    def __init__(self, size: int):
        super().__init__()
        self.size = size

    def get_or(self, key, make):
        if key in self:
            self.move_to_end(key)
            return self[key]
        value = make()
        self[key] = value
        if len(self) > self.size:
            self.popitem(last=False)
        return value


def canonical(value) -> str:
    """Stable JSON text of ``value`` (sorted keys, no spaces)."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), allow_nan=False)


def applied_strokes(value) -> set[str]:
    """Names of the document strokes that JSON ``value`` applies anywhere inside."""
    found: set[str] = set()
    stack = [value]
    while stack:
        v = stack.pop()
        if isinstance(v, dict):
            name = v.get("stroke")
            if v.get("type") == "application" and isinstance(name, str):
                if not name.startswith(LIBRARY_PREFIX):
                    found.add(name)
            stack.extend(v.values())
        elif isinstance(v, list):
            stack.extend(v)
    return found


def dependencies(names, strokes: dict, applied=applied_strokes) -> dict:
    """The definitions of ``names`` and of every stroke they apply, by name
    (``applied(definition)`` names the strokes a definition applies)."""
    out: dict = {}
    todo = [n for n in names if n in strokes]
    while todo:
        name = todo.pop()
        if name in out:
            continue
        out[name] = strokes[name]
        todo.extend(n for n in applied(strokes[name]) if n in strokes and n not in out)
    return out


class _Definitions:
    """Digests of the canonical JSON and applied strokes of definitions, remembered
    by identity (a definition's text can be ~100 kB: hashing it again for every
    preview of an item that applies it cost more than the item's own key).

    The session replaces definitions whole and never changes one in place, so
    an object seen before has the same text; the object is kept with its entry
    so that its id cannot be reused while the entry lives.
    """

    SIZE = 1024

    def __init__(self):
        self._seen: dict[int, tuple[object, str, frozenset]] = {}

    def _entry(self, definition):
        hit = self._seen.get(id(definition))
        if hit is None or hit[0] is not definition:
            if len(self._seen) >= self.SIZE:
                self._seen.clear()
            text = canonical(definition)
            digest = hashlib.blake2b(text.encode(), digest_size=16).hexdigest()
            hit = (definition, digest, frozenset(applied_strokes(definition)))
            self._seen[id(definition)] = hit
        return hit

    def digest(self, definition) -> str:
        """A digest of the definition's canonical JSON (128 bits: equal digests mean
        equal definitions)."""
        return self._entry(definition)[1]

    def applied(self, definition) -> frozenset:
        return self._entry(definition)[2]


class Engine:
    """Evaluates the items of documents in ``base_dir`` (where relative file
    names are read), caching results; ``source`` names the document in errors."""

    def __init__(self, base_dir: Path, source: str | None = None):
        self.base_dir = Path(base_dir)
        self.source = source
        self._items = _LRU(ITEM_CACHE_SIZE)
        self._strokes = _LRU(STROKE_CACHE_SIZE)
        self._attrs: dict = {}
        self._defs = _Definitions()

    # -- keys ---------------------------------------------------------------
    def dependencies(self, names, strokes: dict) -> dict:
        """:func:`dependencies`, with each definition's applied strokes remembered."""
        return dependencies(names, strokes, self._defs.applied)

    def definitions_key(self, deps: dict) -> str:
        """Text that changes whenever one of the definitions ``deps`` (or an SVG
        file one of them reads) changes."""
        parts = [f"{name}\n{self._defs.digest(deps[name])}" for name in sorted(deps)]
        for name in sorted(deps):
            d = deps[name]
            if isinstance(d, dict) and isinstance(d.get("svg"), str):
                try:
                    st = (self.base_dir / d["svg"]).stat()
                    parts.append(f"{name}:{st.st_size}:{st.st_mtime_ns}")
                except OSError:
                    parts.append(f"{name}:missing")
        return "\n".join(parts)

    def item_key(self, item, strokes: dict, canvas: dict, tolerance: float | None = None) -> str:
        """The cache key of ``item`` among the document ``strokes``."""
        deps = self.dependencies(applied_strokes(item), strokes)
        text = "\n".join([canonical(item), canonical(canvas), repr(tolerance),
                          self.definitions_key(deps)])
        return hashlib.blake2b(text.encode(), digest_size=10).hexdigest()

    # -- evaluation ---------------------------------------------------------
    def render(self, item, index: int, strokes: dict, canvas: dict,
               tolerance: float | None = None) -> Rendered:
        """``item`` (JSON) evaluated and packed, from the cache when it is there.

        ``tolerance`` (page units) replaces the document's default for a preview
        (an application's own ``tolerance`` still wins)."""
        try:
            key = self.item_key(item, strokes, canvas, tolerance)
        except (TypeError, ValueError) as e:
            return Rendered("invalid", error=f"/items/{index}: {e}")
        return self._items.get_or(key, lambda: self._render(key, item, index, strokes, canvas,
                                                            tolerance))

    def _render(self, key, item, index, strokes, canvas, tolerance) -> Rendered:
        try:
            picture = self.picture(item, index, strokes, canvas, tolerance)
            return self.pack(key, picture)
        except (SkeletalError, OSError, RecursionError) as e:
            return Rendered(key, error=error_line(e))

    def picture(self, item, index: int, strokes: dict, canvas: dict,
                tolerance: float | None = None) -> Picture:
        """The picture of one page item; raises ``SkeletalError`` as the CLI would."""
        pointer = f"/items/{index}"
        p = Problems()
        ctx = ItemContext(p, self.base_dir, None, frozenset(strokes))
        parsed = parse_item(ctx, item, pointer)
        if p.items:
            raise ValidationError(p.items, self.source)
        # the tolerance goes into the application as it is built (one check of its
        # parameters, not a second one when api.picture replaces the tolerance)
        tol = TOLERANCE if tolerance is None else tolerance
        evaluation = None
        if isinstance(parsed, ApplicationSpec):
            try:
                stroke, evaluation = self._stroke(parsed.stroke, strokes, f"{pointer}/stroke")
            except ValidationError:
                raise
            except InputError as e:  # a library stroke: name the document as the CLI does
                where = e.where or f"{pointer}/stroke"
                raise InputError(e.message, f"{self.source}: {where}" if self.source
                                 else where) from None
            try:
                parsed = api.Application(stroke, parsed.path,
                                         **{"tolerance": tol, **parsed.params})
            except InputError as e:
                raise located(e, pointer, self.source) from None
        doc = api.Document(dict(canvas), {}, (parsed,), self.source, frozenset({0}))
        try:
            return api.picture(doc, tol, evaluation=evaluation)
        except InputError as e:
            # Document.picture names /items/0: this item's own place is wanted.
            raise InputError(e.message, f"{self.source}: {pointer}" if self.source
                             else pointer) from None

    def stroke(self, name: str, strokes: dict, pointer: str) -> Stroke:
        """The stroke ``name``: a library stroke or a document definition (cached)."""
        return self._stroke(name, strokes, pointer)[0]

    def _stroke(self, name: str, strokes: dict, pointer: str) -> tuple[Stroke, Evaluation]:
        """The stroke and the evaluation that memoises what is derived from it (its
        flattened flesh, …): both live as long as the stroke stays in the cache."""
        if name.startswith(LIBRARY_PREFIX) or name not in strokes:
            return self._strokes.get_or(name, lambda: (library.resolve(name, pointer),
                                                       api.evaluation()))
        deps = self.dependencies([name], strokes)
        key = name + "\n" + self.definitions_key(deps)
        return self._strokes.get_or(key, lambda: (self._parse_stroke(name, deps),
                                                  api.evaluation()))

    def _parse_stroke(self, name: str, deps: dict) -> Stroke:
        data = {"skeletal": 1, "canvas": _UNIT_CANVAS, "strokes": deps}
        return api.load(data, base_dir=self.base_dir, name=self.source).strokes[name]

    # -- packing ------------------------------------------------------------
    def attributes(self, info: ShapeInfo) -> str | None:
        """The SVG attributes the SVG writer gives a shape of this style (``None``:
        not drawn)."""
        style = info.style
        if style not in self._attrs:
            surrogate = Picture.build([(ShapeInfo(style=style), [(_TRIANGLE, True)])])
            m = _PATH_ELEMENT.search(picture_to_svg(surrogate, _UNIT_CANVAS, fit=False))
            self._attrs[style] = m.group(1).strip() if m else None
        return self._attrs[style]

    def pack(self, key: str, picture: Picture) -> Rendered:
        """``picture`` as shapes for the page (see :class:`Rendered`). A picture with
        paint servers (gradients), layers (clips, masks, blur) or images goes as the
        SVG writer's own elements instead (``kind: "svg"``), ids made unique."""
        bbox = [float(v) for v in picture.bounds()] if len(picture.coords) else None
        if any(_rich(info) for info in picture.shapes):
            return Rendered(key, ({"kind": "svg", "svg": _fragment(picture, key)},), bbox=bbox)
        offsets = picture.ring_offsets
        # every ring as [first, count, closed] at once; empty rings are not sent
        rings = np.column_stack([offsets[:-1], np.diff(offsets), picture.ring_closed]).tolist()
        shapes = []
        for s, info in enumerate(picture.shapes):
            attrs = self.attributes(info)
            if attrs is None:
                continue
            first, last = int(picture.shape_offsets[s]), int(picture.shape_offsets[s + 1])
            entry: dict[str, Any] = {"kind": info.kind, "attrs": attrs,
                                     "rings": [[r[0], r[1], bool(r[2])]
                                               for r in rings[first:last] if r[1]]}
            if info.kind == "points":
                entry["radius"] = float(info.radius)
            shapes.append(entry)
        return Rendered(key, tuple(shapes), _float32(picture.coords), bbox)


def _float32(coords: np.ndarray) -> np.ndarray:
    """``coords`` as C-contiguous little-endian float32 (what :func:`encode` sends)."""
    return np.ascontiguousarray(coords, dtype="<f4")


def _rich(info: ShapeInfo) -> bool:
    """Whether a shape needs more than a path with flat paint attributes."""
    style = info.style
    flat = (str, type(None))
    return (info.kind == "image" or not isinstance(style.fill, flat)
            or not isinstance(style.stroke, flat) or bool(getattr(style, "layers", ())))


_IDS = re.compile(r'(\bid="|url\(#|href="#)([^")]+)')


def _fragment(picture: Picture, key: str) -> str:
    """The SVG writer's elements for ``picture``, every id prefixed with the item's key
    (so that items' definitions never collide on the page)."""
    text = picture_to_svg(picture, None, fit=False)
    body = text[text.index(">", text.index("<svg")) + 1: text.rindex("</svg>")]
    return _IDS.sub(lambda m: f"{m.group(1)}i{key}-{m.group(2)}", body)


def encode(header: dict, parts: list[Rendered]) -> bytes:
    """One binary WebSocket message: ``uint32`` header length, the JSON header
    (space-padded to 4 bytes), then every part's float32 coordinates.

    Each part in ``header["items"]`` gets ``"base"``: its first point's index
    in the coordinate block.
    """
    base = 0
    entries = []
    for part in parts:
        entries.append({"key": part.key, "base": base, "shapes": list(part.shapes),
                        "bbox": part.bbox, "error": part.error})
        base += len(part.coords)
    head = json.dumps({**header, "items": entries}, separators=(",", ":")).encode()
    head += b" " * (-len(head) % 4)
    # each part's coordinates are float32 already (pack): their bytes, joined once
    return b"".join([struct.pack("<I", len(head)), head,
                     *(_float32(p.coords).data for p in parts if len(p.coords))])
