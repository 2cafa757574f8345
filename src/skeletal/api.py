"""The public entry points: load documents and strokes, save pictures."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

from skeletal.errors import InputError
from skeletal.io.atomic import write_atomic
from skeletal.io.checks import NonFinite
from skeletal.io.document import Document, load_svg_definition, parse_definition, parse_document
from skeletal.io.geometry_json import picture_to_geometry
from skeletal.model.picture import Picture
from skeletal.model.stroke import Stroke
from skeletal.render.raster import render_pdf, render_png
from skeletal.render.svg import picture_to_svg

FORMATS = (".svg", ".json", ".png", ".pdf")


def read_json(path: str | os.PathLike):
    """The JSON value of a file; ``NaN``/``Infinity`` literals are kept as
    :class:`~skeletal.io.checks.NonFinite` so that validation reports them.

    Raises ``InputError`` naming the file, line and column of malformed JSON,
    and ``OSError`` if the file cannot be read.
    """
    path = Path(path)
    raw = path.read_bytes()
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise InputError(f"expected UTF-8 text, got byte 0x{raw[e.start]:02x} at offset "
                         f"{e.start}", str(path)) from None
    try:
        return json.loads(text, parse_constant=NonFinite)
    except json.JSONDecodeError as e:
        raise InputError(f"invalid JSON at line {e.lineno}, column {e.colno}: {e.msg}",
                         str(path)) from None
    except RecursionError:
        raise InputError("invalid JSON: nested too deeply", str(path)) from None


def load(source, *, base_dir: str | os.PathLike | None = None,
         name: str | None = None) -> Document:
    """A checked :class:`Document` from a file name or an already parsed dict.

    Relative file names inside a document file are resolved against its
    folder (for a dict: against ``base_dir``, default the working directory;
    ``name`` then names the dict in messages). Raises
    ``ValidationError`` listing every problem, ``InputError`` for malformed
    JSON and ``OSError`` for unreadable files.
    """
    if isinstance(source, dict):
        return parse_document(source, base_dir=base_dir, source=name)
    if not isinstance(source, str | os.PathLike):
        raise InputError(f"expected a file name or a dict, got {type(source).__name__}", "load")
    path = Path(source)
    return parse_document(read_json(path), base_dir=path.parent, source=str(path))


def load_stroke(source, name: str | None = None) -> Stroke:
    """One stroke from a definition file (or dict), or from a document's strokes.

    A document must hold exactly one stroke unless ``name`` picks one.
    """
    if isinstance(source, dict):
        data, base, where = source, None, None
    else:
        path = Path(source)
        if path.suffix.lower() == ".svg":
            return load_svg_definition(path, {}, str(path))
        data, base, where = read_json(path), path.parent, str(path)
    if isinstance(data, dict) and "skeletal" in data:
        doc = parse_document(data, base_dir=base, source=where)
        return _pick(doc.strokes, name, where)
    stem = Path(where).stem if where else "stroke"
    return parse_definition(data, name=name or stem, base_dir=base, source=where)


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


def render_bytes(obj: Document | Picture, fmt: str, *, fit: bool = True, tolerance: float = 0.05,
           scale: float = 1.0, canvas: dict | None = None) -> bytes:
    """The bytes of ``obj`` as ``fmt`` (``.svg``, ``.json``, ``.png`` or ``.pdf``).

    A Document is drawn on its own canvas unless ``canvas`` is given; a
    Picture on ``canvas`` or, without one, on its bounds plus a margin.
    ``tolerance`` (page units) bounds flattening, bending and SVG curve
    fitting; ``fit`` writes fitted cubics instead of polylines in SVG;
    ``scale`` multiplies PNG pixels and PDF points.
    """
    fmt = fmt.lower()
    _positive(tolerance, "tolerance")
    _positive(scale, "scale")
    if fmt not in FORMATS:
        raise InputError(f"expected an output name ending in {', '.join(FORMATS)}, got "
                         f"{fmt or 'no extension'}", "output")
    if isinstance(obj, Document):
        picture = obj.picture(tolerance)
        canvas = obj.canvas if canvas is None else canvas
    elif isinstance(obj, Picture):
        picture = obj
    else:
        raise InputError(f"expected a Document or a Picture, got {type(obj).__name__}", "save")
    if fmt == ".svg":
        return picture_to_svg(picture, canvas, fit=fit, tolerance=tolerance).encode("utf-8")
    if fmt == ".json":
        text = json.dumps(picture_to_geometry(picture, canvas), allow_nan=False)
        return (text + "\n").encode("utf-8")
    return (render_png if fmt == ".png" else render_pdf)(picture, canvas, scale=scale)


def _positive(value, name: str) -> None:
    ok = isinstance(value, int | float) and not isinstance(value, bool)
    if not (ok and math.isfinite(value) and value > 0):
        raise InputError(f"expected a positive number, got {value!r}", name)


def save(obj: Document | Picture, path: str | os.PathLike, *, fit: bool = True,
         tolerance: float = 0.05, scale: float = 1.0, canvas: dict | None = None) -> None:
    """Write ``obj`` to ``path`` in the format its extension names (see :func:`render_bytes`).

    The file is written atomically: on any error it is left as it was.
    """
    data = render_bytes(obj, Path(path).suffix, fit=fit, tolerance=tolerance, scale=scale,
                        canvas=canvas)
    try:
        write_atomic(path, data)
    except OSError as e:
        raise OSError(e.errno, e.strerror or str(e), str(path)) from e
