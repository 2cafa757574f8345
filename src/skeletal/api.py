"""The public entry points: load documents and strokes, draw them, save pictures.

This is the one place where documents are evaluated: :func:`picture` draws a
document's items with an :class:`~skeletal.deform.evaluation.Evaluation` that
has the recursion renderer of :mod:`skeletal.recursive`, and documents and
strokes are parsed with the built-in library as their ``library:NAME`` resolver.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

import numpy as np

from skeletal import library
from skeletal.defaults import SCALE, TOLERANCE
from skeletal.deform import apply as _deform
from skeletal.deform.evaluation import Evaluation
from skeletal.errors import InputError, ValidationError
from skeletal.io import document as _document
from skeletal.io.atomic import write_atomic
from skeletal.io.checks import NonFinite, parse_int
from skeletal.io.document import load_svg_definition, located, parse_definition, parse_document
from skeletal.io.files import read_input
from skeletal.io.geometry_json import geometry_json_bytes
from skeletal.library.sheet import sheet as library_sheet
from skeletal.limits import (
    DEFAULT_LIMIT,
    charge,
    check_magnitude,
    format_bytes,
    parse_limit,
    work_budget,
)
from skeletal.model.application import Application
from skeletal.model.drawing import shapes_picture
from skeletal.model.picture import Picture
from skeletal.model.stroke import Stroke
from skeletal.recursive import evaluation
from skeletal.render.page import framed
from skeletal.render.svg import picture_to_svg
from skeletal.suggest import did_you_mean

FORMATS = (".svg", ".json", ".png", ".pdf")

__all__ = [
    "FORMATS", "Application", "Document", "Picture", "Stroke", "apply", "evaluation", "framed",
    "library_sheet", "library_strokes", "load", "load_stroke", "picture", "read_json",
    "render_bytes", "save", "DEFAULT_LIMIT", "format_bytes", "parse_limit", "work_budget",
]


# -- drawing ----------------------------------------------------------------------------


def apply(app: Application, evaluation: Evaluation | None = None) -> Picture:
    """One application drawn on the page (:func:`skeletal.deform.apply.apply`), recursive
    strokes included; ``evaluation`` (default: a fresh one) holds the memo."""
    if not isinstance(app, Application):
        raise InputError(f"expected an Application, got {type(app).__name__}", "apply")
    try:
        with work_budget(), np.errstate(all="ignore"):
            return _deform.apply(app, _evaluation(evaluation))
    except InputError as e:
        if e.where or isinstance(e, ValidationError):
            raise
        # a refusal without a place: the place is the application of this stroke
        place = f"apply({app.stroke.name or 'stroke'})"
        raise type(e)(e.message, place) from None


def picture(document: _document.Document, tolerance: float = TOLERANCE, *,
            evaluation: Evaluation | None = None) -> Picture:
    """Every item of ``document`` drawn in order, in page units; curves and bends are
    within ``tolerance`` page units (an application's own ``tolerance`` wins). One
    evaluation (default: a fresh one) serves all items, so strokes applied several
    times are flattened once."""
    ev = _evaluation(evaluation)
    parts = []
    for i, item in enumerate(document.items):
        try:
            if isinstance(item, Application):
                if i not in document.fixed_tolerance and item.tolerance != tolerance:
                    item = replace(item, tolerance=tolerance)
                part = _deform.apply(item, ev)
            else:
                part = shapes_picture([item], tolerance)
            check_magnitude(part.coords, None)
            parts.append(part)
        except InputError as e:
            raise located(e, f"/items/{i}", document.source) from e
    return Picture.concat(parts)


def _evaluation(given: Evaluation | None) -> Evaluation:
    return evaluation() if given is None else given


@dataclass(frozen=True, eq=False)
class Document(_document.Document):
    """A checked document (:class:`skeletal.io.document.Document`) that can draw itself.

    It keeps one evaluation for the calls of :meth:`picture` given none, so that
    drawing it again (at any tolerance) reuses the flattened, prepared flesh of
    its definitions (bounded: :data:`~skeletal.deform.evaluation.STORE_LIMITS`).
    """

    _evaluation: Evaluation = field(default_factory=evaluation, init=False, repr=False,
                                    compare=False)

    @classmethod
    def of(cls, document: _document.Document) -> Document:
        """``document`` as a drawable Document (the same fields)."""
        if isinstance(document, cls):
            return document
        return cls(**{f.name: getattr(document, f.name) for f in fields(document) if f.init})

    def picture(self, tolerance: float = TOLERANCE, *,
                evaluation: Evaluation | None = None) -> Picture:
        """Every item drawn in order (see :func:`skeletal.api.picture`); without an
        ``evaluation``, the document's own."""
        return picture(self, tolerance,
                       evaluation=self._evaluation if evaluation is None else evaluation)


# -- loading ----------------------------------------------------------------------------


def read_json(path: str | os.PathLike):
    """The JSON value of a file; ``NaN``/``Infinity`` literals are kept as
    :class:`~skeletal.io.checks.NonFinite` so that validation reports them.

    Raises ``InputError`` naming the file, line and column of malformed JSON,
    and :class:`~skeletal.errors.InputFileError` (also an ``OSError``) naming the
    file if it cannot be read, is not a regular file or is too large.
    """
    path = Path(path)
    raw = read_input(path, "JSON")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise InputError(f"expected UTF-8 text, got byte 0x{raw[e.start]:02x} at offset "
                         f"{e.start}", str(path)) from None
    try:
        return json.loads(text, parse_constant=NonFinite, parse_int=parse_int)
    except json.JSONDecodeError as e:
        raise InputError(f"invalid JSON at line {e.lineno}, column {e.colno}: {e.msg}",
                         str(path)) from None
    except RecursionError:
        raise InputError("invalid JSON: nested too deeply", str(path)) from None


def load(source, *, base_dir: str | os.PathLike | None = None,
         name: str | None = None, limit: float | str | None = None) -> Document:
    """A checked :class:`Document` from a file name or an already parsed dict.

    Relative file names inside a document file are resolved against its
    folder (for a dict: against ``base_dir``, default the working directory;
    ``name`` then names the dict in messages). Images are decoded within the
    work budget ``limit`` (bytes, or text such as ``"4G"``; default 1 GB, see
    :mod:`skeletal.limits`). Raises ``ValidationError`` listing every problem,
    ``InputError`` for malformed JSON and ``InputFileError`` (an ``OSError``
    too) for files that cannot be read.
    """
    with work_budget(limit), np.errstate(all="ignore"):
        if isinstance(source, dict):
            return Document.of(parse_document(source, base_dir=base_dir, source=name,
                                              resolve=library.resolve))
        if not isinstance(source, str | os.PathLike):
            raise InputError(f"expected a file name or a dict, got {type(source).__name__}",
                             "load")
        path = Path(source)
        return Document.of(parse_document(read_json(path), base_dir=path.parent,
                                          source=str(path), resolve=library.resolve))


def load_stroke(source, name: str | None = None, *, backbone=None,
                thickness: float | None = None) -> Stroke:
    """One stroke: ``library:NAME``, an SVG definition, a JSON definition file (or
    dict), or one of a document's strokes.

    A document must hold exactly one stroke unless ``name`` picks one.
    ``backbone`` (``[[x0, y0], [x1, y1]]``) and ``thickness`` override those of
    a library or SVG stroke, in its file's user units; a JSON definition gives
    its own (``InputError`` at ``backbone``/``thickness``).
    """
    if not isinstance(source, str | os.PathLike | dict):
        raise InputError(f"expected a file name, library:NAME or a dict, got "
                         f"{type(source).__name__}", "load_stroke")
    with np.errstate(all="ignore"):
        return _load_stroke(source, name, backbone, thickness)


def _load_stroke(source, name, backbone, thickness) -> Stroke:
    overrides = {k: v for k, v in (("backbone", backbone), ("thickness", thickness))
                 if v is not None}
    if isinstance(source, str) and source.startswith(library.PREFIX):
        try:
            return library.load(source[len(library.PREFIX):], **overrides)
        except InputError as e:
            raise InputError(e.message, e.where or source) from None
    if not isinstance(source, dict) and Path(source).suffix.lower() in (".svg", ".svgz"):
        return load_svg_definition(Path(source), overrides, str(source))
    if overrides:
        raise InputError("is only for SVG and library strokes; a JSON definition gives its own",
                         next(iter(overrides)))
    if not isinstance(source, dict) and not Path(source).exists():
        hint = did_you_mean(Path(source).stem, library.names(), library.PREFIX)
        if hint:
            raise InputError(f"no such file{hint}", str(source))
    if isinstance(source, dict):
        data, base, where = source, None, None
    else:
        path = Path(source)
        data, base, where = read_json(path), path.parent, str(path)
    if isinstance(data, dict) and "skeletal" in data:
        doc = parse_document(data, base_dir=base, source=where, resolve=library.resolve)
        return _pick(doc.strokes, name, where)
    stem = Path(where).stem if where else "stroke"
    return parse_definition(data, name=name or stem, base_dir=base, source=where,
                            resolve=library.resolve)


def library_strokes() -> list[tuple[str, str]]:
    """``(name, one-line description)`` of every built-in stroke, sorted by name."""
    return [(name, library.describe(name)) for name in library.names()]


def _pick(strokes: dict[str, Stroke], name: str | None, where: str | None) -> Stroke:
    known = ", ".join(f'"{n}"' for n in strokes) or "none"
    if name is not None:
        if name not in strokes:
            raise InputError(f'unknown stroke "{name}"; the document has {known}', where)
        return strokes[name]
    if len(strokes) != 1:
        raise InputError(f"expected a document with exactly one stroke (or a stroke name), "
                         f"got {len(strokes)}: {known}", where)
    return next(iter(strokes.values()))


def render_bytes(obj: _document.Document | Picture, fmt: str, *, fit: bool = True,
                 tolerance: float = TOLERANCE, scale: float = SCALE,
                 canvas: dict | None = None, limit: float | str | None = None) -> bytes:
    """The bytes of ``obj`` as ``fmt`` (``.svg``, ``.json``, ``.png`` or ``.pdf``).

    A Document is drawn on its own canvas unless ``canvas`` is given; a
    Picture on ``canvas`` or, without one, on its bounds plus a margin.
    ``tolerance`` (page units) bounds flattening, bending and SVG curve
    fitting; ``fit`` writes fitted cubics instead of polylines in SVG;
    ``scale`` multiplies PNG pixels and PDF points. The work (points,
    triangles, pixels) is estimated before it is done and refused with
    ``LimitError`` past ``limit`` (bytes or text such as ``"4G"``; default 1 GB).
    """
    with work_budget(limit), np.errstate(all="ignore"):
        return _render_bytes(obj, fmt, fit=fit, tolerance=tolerance, scale=scale,
                             canvas=canvas)


def _render_bytes(obj, fmt: str, *, fit: bool, tolerance: float, scale: float,
                  canvas: dict | None) -> bytes:
    if not isinstance(fmt, str):
        raise InputError(f"expected a format such as \".svg\", got {type(fmt).__name__}",
                         "format")
    fmt = fmt.lower()
    _positive(tolerance, "tolerance")
    _positive(scale, "scale")
    if fmt not in FORMATS:
        raise InputError(f"expected an output name ending in {', '.join(FORMATS)}, got "
                         f"{fmt or 'no extension'}", "output")
    if isinstance(obj, _document.Document):
        drawn = picture(obj, tolerance)
        if canvas is None:
            try:
                return _encode(drawn, fmt, obj.canvas, fit, tolerance, scale)
            except InputError as e:
                raise _on_canvas(e, obj.source) from e
    elif isinstance(obj, Picture):
        drawn = obj
    else:
        raise InputError(f"expected a Document or a Picture, got {type(obj).__name__}", "save")
    return _encode(drawn, fmt, canvas, fit, tolerance, scale)


def _on_canvas(error: InputError, source: str | None) -> InputError:
    """A rendering error of a document's canvas, placed by file and JSON pointer."""
    where = error.where or ""
    if not where.startswith("canvas"):
        return located(error, "/canvas", source)
    pointer = "/" + where
    cls = type(error) if type(error).__init__ is InputError.__init__ else InputError
    return cls(error.message, f"{source}: {pointer}" if source else pointer)


def _encode(drawn: Picture, fmt: str, canvas: dict | None, fit: bool, tolerance: float,
            scale: float) -> bytes:
    if fmt in (".svg", ".json"):  # the text and its number arrays: ~32 bytes a vertex, measured
        charge(0.5 * len(drawn.coords), "points", "output",
               f"writing {len(drawn.coords):,} points as {fmt[1:].upper()}")
    if fmt == ".svg":
        return picture_to_svg(drawn, canvas, fit=fit, tolerance=tolerance).encode("utf-8")
    if fmt == ".json":
        return geometry_json_bytes(drawn, canvas)
    return (render_png if fmt == ".png" else render_pdf)(drawn, canvas, scale=scale)


def render_png(picture: Picture, canvas: dict | None = None, *, scale: float = SCALE) -> bytes:
    """:func:`skeletal.render.raster.render_png` (skia is loaded on first use)."""
    from skeletal.render import raster

    return raster.render_png(picture, canvas, scale=scale)


def render_pdf(picture: Picture, canvas: dict | None = None, *, scale: float = SCALE) -> bytes:
    """:func:`skeletal.render.raster.render_pdf` (skia is loaded on first use)."""
    from skeletal.render import raster

    return raster.render_pdf(picture, canvas, scale=scale)


def _positive(value, name: str) -> None:
    ok = isinstance(value, int | float) and not isinstance(value, bool)
    if not (ok and math.isfinite(value) and value > 0):
        raise InputError(f"expected a positive number, got {value!r}", name)


def save(obj: Document | Picture, path: str | os.PathLike, *, fit: bool = True,
         tolerance: float = TOLERANCE, scale: float = SCALE, canvas: dict | None = None,
         limit: float | str | None = None) -> None:
    """Write ``obj`` to ``path`` in the format its extension names (see :func:`render_bytes`).

    The file is written atomically: on any error it is left as it was.
    """
    if not isinstance(path, str | os.PathLike):
        raise InputError(f"expected a file name, got {type(path).__name__}", "path")
    data = render_bytes(obj, Path(path).suffix, fit=fit, tolerance=tolerance, scale=scale,
                        canvas=canvas, limit=limit)
    try:
        write_atomic(path, data)
    except OSError as e:
        raise OSError(e.errno, e.strerror or str(e), str(path)) from e
