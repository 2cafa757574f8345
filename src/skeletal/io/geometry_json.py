"""Flattened geometry as JSON (DESIGN §3.3): write and read back.

::

    {"skeletal_geometry": 1, "canvas": {"width": w, "height": h, "background": c} | null,
     "shapes": [
       {"type": "path", "subpaths": [{"points": [[x, y], ...], "closed": true}, ...],
        "fill": c, "stroke": c, "stroke_width": w, "opacity": o, "fill_rule": r},
       {"type": "points", "points": [[x, y], ...], "radius": r, "fill": c, ...},
       {"type": "image", "subpaths": [...], "href": h, "x": , "y": , "width": , "height": , ...}]}

Colours are CSS strings or ``"none"``; gradient paints are objects, and shapes
drawn in layers (group opacity, clips, masks, blur) name them in ``"layers"``
(:mod:`skeletal.io.paint_json`). Every shape carries the five style
fields above; ``stroke_mode``, ``stroke_linejoin``, ``stroke_linecap``,
``stroke_miterlimit`` and ``"backface": "hide"`` appear only when they differ
from the defaults, so that a picture survives the round trip exactly.
``canvas`` is ``null`` when no page was given. An image shape's ``subpaths``
hold its placed rectangle; ``href`` and the source rectangle are those of the
flesh image when known. Image pixels are not part of the geometry, so a read
image shape has no payload (``ShapeInfo.image is None``).
"""

from __future__ import annotations

import math

import numpy as np

from skeletal.errors import GeometryError, InputError, ValidationError
from skeletal.io.paint_json import (
    layers_from_json,
    layers_to_json,
    paint_from_json,
    paint_to_json,
)
from skeletal.model.picture import Picture, ShapeInfo
from skeletal.model.style import FILL_RULES, LINE_CAPS, LINE_JOINS, STROKE_MODES, Style

VERSION = 1
_DEFAULT = Style()
_STYLE_KEYS = ("fill", "stroke", "stroke_width", "opacity", "fill_rule")
_EXTRA_KEYS = ("stroke_mode", "stroke_linejoin", "stroke_linecap", "stroke_miterlimit",
               "dash", "dash_offset", "layers", "role")
_SHAPE_KEYS = {
    "path": {"type", "subpaths", *_STYLE_KEYS, *_EXTRA_KEYS, "backface"},
    "points": {"type", "points", "radius", *_STYLE_KEYS, *_EXTRA_KEYS, "backface"},
    "image": {"type", "subpaths", "href", "x", "y", "width", "height", *_STYLE_KEYS,
              *_EXTRA_KEYS, "backface"},
}


def picture_to_geometry(picture: Picture, canvas: dict | None = None) -> dict:
    """The §3.3 dictionary of ``picture`` (page coordinates, drawing order), JSON-ready."""
    return _geometry(picture, canvas, lambda a: a.tolist())


def geometry_json_bytes(picture: Picture, canvas: dict | None = None) -> bytes:
    """:func:`picture_to_geometry` as UTF-8 JSON text (with a final newline).

    Coordinates go to orjson as arrays, written as the shortest decimal that
    reads back the same double (as ``json.dumps`` writes them, though
    exponents are spelt ``1e-5`` rather than ``1e-05``). Non-finite
    coordinates raise ``GeometryError`` (JSON has no NaN).
    """
    if not np.all(np.isfinite(picture.coords)):
        raise GeometryError("the picture has non-finite coordinates")
    data = _geometry(picture, canvas, np.ascontiguousarray)
    import orjson  # only when geometry JSON is written

    return orjson.dumps(data, option=orjson.OPT_SERIALIZE_NUMPY | orjson.OPT_APPEND_NEWLINE)


def _geometry(picture: Picture, canvas: dict | None, points) -> dict:
    """The §3.3 dictionary with every ``(n, 2)`` point array passed through ``points``."""
    shapes = []
    layers, index = layers_to_json(picture.shapes)
    for s, info in enumerate(picture.shapes):
        rings = list(picture.rings_of(s))
        item: dict = {"type": info.kind}
        if info.kind == "points":
            pts = np.concatenate([r for r, _ in rings]) if rings else np.zeros((0, 2))
            item["points"] = points(pts)
            item["radius"] = float(info.radius)
        else:
            item["subpaths"] = [{"points": points(r), "closed": c} for r, c in rings]
        if info.kind == "image" and info.image is not None:
            for key in ("href", "x", "y", "width", "height"):
                value = getattr(info.image, key, None)
                if value is not None:
                    item[key] = value if key == "href" else float(value)
        item.update(_style_dict(info.style, index))
        if info.hide_backface:
            item["backface"] = "hide"
        shapes.append(item)
    out = {"skeletal_geometry": VERSION, "canvas": _canvas_dict(canvas), "shapes": shapes}
    if layers:
        out["layers"] = layers
    return out


def geometry_to_picture(data: dict) -> Picture:
    """Read a §3.3 dictionary back into a Picture.

    Raises ``InputError`` with a JSON pointer in ``where`` for one problem,
    or ``ValidationError`` listing every ``(pointer, message)`` for several.
    """
    problems: list[tuple[str, str]] = []
    parts = _read(data, problems)
    if len(problems) == 1:
        raise InputError(problems[0][1], problems[0][0] or "/")
    if problems:
        raise ValidationError(problems)
    return Picture.build(parts)


# -- writing ----------------------------------------------------------------------


def _style_dict(style: Style, layer_index: dict[int, int]) -> dict:
    out = {
        "fill": paint_to_json(style.fill),
        "stroke": paint_to_json(style.stroke),
        "stroke_width": float(style.stroke_width),
        "opacity": float(style.opacity),
        "fill_rule": style.fill_rule,
    }
    for key in _EXTRA_KEYS:
        value = getattr(style, key)
        if value != getattr(_DEFAULT, key):
            out[key] = value
    if style.dash:
        out["dash"] = [float(v) for v in style.dash]
    if style.layers:
        out["layers"] = [layer_index[id(layer)] for layer in style.layers]
    return out


def _canvas_dict(canvas: dict | None) -> dict | None:
    if canvas is None:
        return None
    try:
        out = {"width": float(canvas["width"]), "height": float(canvas["height"])}
    except (KeyError, TypeError, ValueError):
        raise InputError("canvas needs numeric width and height", "canvas") from None
    if canvas.get("background") is not None:
        out["background"] = canvas["background"]
    return out


# -- reading ----------------------------------------------------------------------


def _read(data, problems):
    if not isinstance(data, dict):
        problems.append(("", f"expected a JSON object, got {_kind(data)}"))
        return []
    _unknown(data, {"skeletal_geometry", "canvas", "shapes", "layers"}, "", problems)
    layers = layers_from_json(data.get("layers"), problems)
    if data.get("skeletal_geometry") != VERSION:
        problems.append(("/skeletal_geometry",
                         f"expected {VERSION}, got {data.get('skeletal_geometry')!r}"))
    _read_canvas(data.get("canvas"), problems)
    shapes = data.get("shapes")
    if not isinstance(shapes, list):
        problems.append(("/shapes", f"expected a list of shapes, got {_kind(shapes)}"))
        return []
    parts = []
    for i, item in enumerate(shapes):
        part = _read_shape(item, f"/shapes/{i}", problems, layers)
        if part is not None:
            parts.append(part)
    return parts


def _read_canvas(canvas, problems):
    if canvas is None:
        return
    if not isinstance(canvas, dict):
        problems.append(("/canvas", f"expected an object or null, got {_kind(canvas)}"))
        return
    _unknown(canvas, {"width", "height", "background"}, "/canvas", problems)
    for key in ("width", "height"):
        _number(canvas.get(key), f"/canvas/{key}", problems, positive=True)
    if "background" in canvas and not isinstance(canvas["background"], str):
        problems.append(("/canvas/background",
                         f"expected a colour string, got {_kind(canvas['background'])}"))


def _read_shape(item, where, problems, layers=()):
    if not isinstance(item, dict):
        problems.append((where, f"expected a shape object, got {_kind(item)}"))
        return None
    kind = item.get("type")
    if not isinstance(kind, str) or kind not in _SHAPE_KEYS:
        problems.append((f"{where}/type",
                         f"expected 'path', 'points' or 'image', got {kind!r}"))
        return None
    before = len(problems)
    _unknown(item, _SHAPE_KEYS[kind], where, problems)
    style = _read_style(item, where, problems, layers)
    hide = item.get("backface", "show")
    if hide not in ("show", "hide"):
        problems.append((f"{where}/backface", f"expected 'show' or 'hide', got {hide!r}"))
    radius = 0.0
    if kind == "points":
        pts = _points(item.get("points"), f"{where}/points", problems)
        rings = [] if pts is None else [(pts, False)]
        radius = _number(item.get("radius"), f"{where}/radius", problems, minimum=0.0)
    else:
        rings = _subpaths(item.get("subpaths"), f"{where}/subpaths", problems)
        for key in ("x", "y", "width", "height"):
            if key in item:
                _number(item[key], f"{where}/{key}", problems)
        if "href" in item and not isinstance(item["href"], str):
            problems.append((f"{where}/href", f"expected a string, got {_kind(item['href'])}"))
    if len(problems) > before:
        return None
    return ShapeInfo(kind, style, float(radius), None, hide == "hide"), rings


def _read_style(item, where, problems, layers=()) -> Style:
    values = {}
    for key in ("fill", "stroke"):
        if key in item:
            v = item[key]
            if isinstance(v, dict):
                values[key] = paint_from_json(v, f"{where}/{key}", problems)
            elif v is not None and not isinstance(v, str):
                problems.append((f"{where}/{key}",
                                 f"expected a colour string or 'none', got {_kind(v)}"))
            else:
                values[key] = None if v in (None, "none") else v
    checks = {
        "stroke_width": dict(minimum=0.0),
        "opacity": dict(minimum=0.0, maximum=1.0),
        "stroke_miterlimit": dict(minimum=1.0),
    }
    for key, limits in checks.items():
        if key in item:
            values[key] = _number(item[key], f"{where}/{key}", problems, **limits)
    choices = {"fill_rule": FILL_RULES, "stroke_mode": STROKE_MODES,
               "stroke_linejoin": LINE_JOINS, "stroke_linecap": LINE_CAPS}
    for key, allowed in choices.items():
        if key in item:
            if item[key] in allowed:
                values[key] = item[key]
            else:
                problems.append((f"{where}/{key}",
                                 f"expected one of {', '.join(allowed)}, got {item[key]!r}"))
    _read_layers(item, where, problems, layers, values)
    try:
        return Style(**values)
    except (TypeError, ValueError) as exc:  # a field the Style itself refuses
        problems.append((where, f"invalid style: {exc}"))
        return Style()


def _read_layers(item, where, problems, layers, values) -> None:
    """``dash``, ``dash_offset``, ``layers`` and ``role`` of a shape into ``values``."""
    if "dash" in item:
        dash = item["dash"]
        if not (isinstance(dash, list) and all(isinstance(v, (int, float)) and math.isfinite(v)
                                               and v >= 0 for v in dash)):
            problems.append((f"{where}/dash", "expected a list of non-negative numbers"))
        else:
            values["dash"] = tuple(float(v) for v in dash)
    if "dash_offset" in item:
        values["dash_offset"] = _number(item["dash_offset"], f"{where}/dash_offset", problems)
    if "layers" in item:
        ids = item["layers"]
        if not (isinstance(ids, list) and all(isinstance(k, int) and 0 <= k < len(layers)
                                              for k in ids)):
            problems.append((f"{where}/layers", f"expected indices into /layers "
                             f"(0..{len(layers) - 1})"))
        else:
            values["layers"] = tuple(layers[k] for k in ids)
    if "role" in item:
        if item["role"] not in ("paint", "clip", "mask") or not values.get("layers"):
            problems.append((f"{where}/role", "expected 'clip' or 'mask' with layers"))
        else:
            values["role"] = item["role"]


def _subpaths(value, where, problems):
    if not isinstance(value, list):
        problems.append((where, f"expected a list of subpaths, got {_kind(value)}"))
        return []
    rings = []
    for i, sub in enumerate(value):
        at = f"{where}/{i}"
        if not isinstance(sub, dict):
            problems.append((at, f"expected an object with points and closed, got {_kind(sub)}"))
            continue
        _unknown(sub, {"points", "closed"}, at, problems)
        closed = sub.get("closed")
        if not isinstance(closed, bool):
            problems.append((f"{at}/closed", f"expected true or false, got {_kind(closed)}"))
        pts = _points(sub.get("points"), f"{at}/points", problems)
        if pts is not None and isinstance(closed, bool):
            rings.append((pts, closed))
    return rings


def _points(value, where, problems):
    """An ``(n, 2)`` array from ``[[x, y], ...]`` of finite numbers, or ``None``."""
    if not isinstance(value, list):
        problems.append((where, f"expected a list of [x, y] points, got {_kind(value)}"))
        return None
    for i, p in enumerate(value):
        if not (isinstance(p, list) and len(p) == 2 and all(_is_number(c) for c in p)):
            problems.append((f"{where}/{i}", f"expected [x, y] with two finite numbers, "
                                             f"got {_short(p)}"))
            return None
    return np.array(value, dtype=np.float64).reshape(-1, 2)


def _number(value, where, problems, *, positive=False, minimum=None, maximum=None) -> float:
    if not _is_number(value):
        problems.append((where, f"expected a finite number, got {_short(value)}"))
        return 0.0
    v = float(value)
    if positive and not v > 0:
        problems.append((where, f"expected a positive number, got {_short(value)}"))
    if minimum is not None and v < minimum:
        problems.append((where, f"expected a number ≥ {minimum:g}, got {_short(value)}"))
    if maximum is not None and v > maximum:
        problems.append((where, f"expected a number ≤ {maximum:g}, got {_short(value)}"))
    return v


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _unknown(obj: dict, allowed: set, where: str, problems) -> None:
    for key in obj:
        if key not in allowed:
            problems.append((f"{where}/{_escape_pointer(str(key))}", "unknown key"))


def _escape_pointer(token: str) -> str:
    return token.replace("~", "~0").replace("/", "~1")


def _kind(v) -> str:
    names = {dict: "an object", list: "a list", str: "a string", bool: "a boolean",
             type(None): "null"}
    return names.get(type(v), "a number" if isinstance(v, (int, float)) else type(v).__name__)


def _short(v) -> str:
    text = repr(v)
    return text if len(text) <= 40 else text[:37] + "..."
