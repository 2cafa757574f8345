"""Gradient paints and layers in geometry JSON (DESIGN §3.3), both ways.

A gradient is ``{"gradient": "linear" | "radial", "geometry": [...],
"stops": [[offset, r, g, b, a], ...], "matrix": [a, b, c, d, e, f],
"spread": "pad" | "reflect" | "repeat"}`` (colour components 0..1, not
premultiplied); a bent gradient adds ``"mesh": {"vertices": [[x, y], ...],
"source": [[x, y], ...], "triangles": [[i, j, k], ...], "outline": [i, ...]}``.
Layers are listed once in the document's ``"layers"`` (``{"opacity": o,
"blur": [sx, sy]}``); a shape names its layers by index, outermost first, in
``"layers"``, and ``"role": "clip" | "mask"`` when it is clip or mask content.
"""

from __future__ import annotations

import math

import numpy as np

from skeletal.model.paint import KINDS, SPREADS, Gradient, Layer, MeshPaint


def paint_to_json(paint):
    """A paint as JSON: ``"none"``, a colour string or a gradient object."""
    if paint is None:
        return "none"
    if isinstance(paint, str):
        return paint
    gradient = paint.gradient if isinstance(paint, MeshPaint) else paint
    out = {"gradient": gradient.kind, "geometry": list(gradient.geometry),
           "stops": [list(s) for s in gradient.stops], "matrix": list(gradient.matrix),
           "spread": gradient.spread}
    if isinstance(paint, MeshPaint):
        out["mesh"] = {"vertices": paint.vertices.tolist(), "source": paint.source.tolist(),
                       "triangles": paint.triangles.tolist(), "outline": paint.outline.tolist()}
    return out


def _numbers(value, shape, where, problems) -> np.ndarray | None:
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        a = None
    if a is None or a.ndim != len(shape) or any(n and a.shape[i] != n
                                                 for i, n in enumerate(shape)):
        problems.append((where, f"expected numbers shaped {shape}, got {value!r:.60}"))
        return None
    if not np.all(np.isfinite(a)):
        problems.append((where, "expected finite numbers"))
        return None
    return a


def paint_from_json(value: dict, where: str, problems: list):
    """The gradient (or bent gradient) of a JSON object; ``None`` after a problem."""
    before = len(problems)
    unknown = set(value) - {"gradient", "geometry", "stops", "matrix", "spread", "mesh"}
    if unknown:
        problems.append((where, f"unknown keys {sorted(unknown)}"))
    kind, spread = value.get("gradient"), value.get("spread", "pad")
    if kind not in KINDS:
        problems.append((f"{where}/gradient", f"expected 'linear' or 'radial', got {kind!r}"))
    if spread not in SPREADS:
        problems.append((f"{where}/spread", f"expected one of {', '.join(SPREADS)}"))
    n = 4 if kind == "linear" else 6
    geometry = _numbers(value.get("geometry"), (n,), f"{where}/geometry", problems)
    stops = _numbers(value.get("stops"), (0, 5), f"{where}/stops", problems)
    matrix = _numbers(value.get("matrix", [1, 0, 0, 1, 0, 0]), (6,), f"{where}/matrix",
                      problems)
    if stops is not None and not len(stops):
        problems.append((f"{where}/stops", "expected at least one stop"))
    if len(problems) > before or geometry is None or stops is None or matrix is None:
        return None  # (a missing array has been reported)
    assert isinstance(kind, str)  # checked against KINDS above
    gradient = Gradient(kind, tuple(geometry.tolist()), tuple(map(tuple, stops.tolist())),
                        tuple(matrix.tolist()), spread)
    mesh = value.get("mesh")
    if mesh is None:
        return gradient
    if not isinstance(mesh, dict):
        problems.append((f"{where}/mesh", "expected an object"))
        return None
    at = f"{where}/mesh"
    verts = _numbers(mesh.get("vertices"), (0, 2), f"{at}/vertices", problems)
    source = _numbers(mesh.get("source"), (0, 2), f"{at}/source", problems)
    tris = _numbers(mesh.get("triangles"), (0, 3), f"{at}/triangles", problems)
    outline = _numbers(mesh.get("outline"), (0,), f"{at}/outline", problems)
    if (len(problems) > before or verts is None or source is None or tris is None
            or outline is None):
        return None  # (a missing array has been reported)
    count = len(verts)
    bad = (len(source) != count or (tris.size and (tris.min() < 0 or tris.max() >= count))
           or (outline.size and (outline.min() < 0 or outline.max() >= count)))
    if bad:
        problems.append((at, "expected source points and indices matching the vertices"))
        return None
    return MeshPaint(gradient, verts, source, tris.astype(np.int64), outline.astype(np.int64))


def layers_to_json(shapes) -> tuple[list[dict], dict[int, int]]:
    """The document's layer list and the index of every layer, by ``id``."""
    table: list[dict] = []
    index: dict[int, int] = {}
    for info in shapes:
        for layer in info.style.layers:
            if id(layer) not in index:
                index[id(layer)] = len(table)
                table.append({"opacity": float(layer.opacity), "blur": list(layer.blur)})
    return table, index


def layers_from_json(value, problems: list) -> list[Layer]:
    if value is None:
        return []
    if not isinstance(value, list):
        problems.append(("/layers", "expected a list of layers"))
        return []
    out = []
    for i, item in enumerate(value):
        where = f"/layers/{i}"
        opacity = item.get("opacity", 1.0) if isinstance(item, dict) else None
        blur = item.get("blur", [0, 0]) if isinstance(item, dict) else None
        ok = (isinstance(opacity, (int, float)) and 0 <= opacity <= 1
              and isinstance(blur, list) and len(blur) == 2
              and all(isinstance(b, (int, float)) and math.isfinite(b) and b >= 0
                      for b in blur))
        if not ok or opacity is None or blur is None:
            problems.append((where, "expected {\"opacity\": 0..1, \"blur\": [sx, sy]}"))
            out.append(Layer())
            continue
        out.append(Layer(float(opacity), (float(blur[0]), float(blur[1]))))
    return out
