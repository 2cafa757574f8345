"""Stroke definitions with a fixed point structure, for interpolatable masters.

Curved flesh is flattened adaptively, so a thin and a bold version of one
stroke could get different numbers of points. Before masters are rendered
for a variable font, every ``path`` flesh item is rewritten as straight
lines through a fixed number of points per curve segment (``CURVE_PIECES``),
the same in every master.
"""

from __future__ import annotations

import numpy as np

from skeletal.errors import InputError
from skeletal.geometry.bezier import cubic_points
from skeletal.geometry.path import LINE
from skeletal.geometry.svgpath import parse_path

#: Straight pieces per curved flesh segment in interpolatable masters.
CURVE_PIECES = 16


def linear_definitions(strokes_json: dict) -> dict:
    """``strokes_json`` with every definition's curved ``path`` flesh made straight."""
    return {name: _definition(d) for name, d in strokes_json.items()}


def _definition(d):
    if not isinstance(d, dict) or "svg" in d:
        return d
    out = dict(d)
    if isinstance(d.get("flesh"), list):
        out["flesh"] = [_item(i) for i in d["flesh"]]
    if isinstance(d.get("keyframes"), list):
        out["keyframes"] = [dict(k, flesh=[_item(i) for i in k["flesh"]])
                            if isinstance(k, dict) and isinstance(k.get("flesh"), list) else k
                            for k in d["keyframes"]]
    return out


def _item(item):
    if not isinstance(item, dict) or item.get("type") != "path" or not isinstance(
            item.get("d"), str):
        return item
    try:
        subpaths = parse_path(item["d"])
    except InputError:
        return item  # reported by the document parser
    return dict(item, d=" ".join(_linear(sp) for sp in subpaths if sp.segment_count))


def _linear(sp) -> str:
    t = np.arange(1, CURVE_PIECES + 1) / CURVE_PIECES
    pts = [sp.start[None, :]]
    for kind, cubic in zip(sp.kinds, sp.cubics(), strict=True):
        curve = np.repeat(cubic[None], len(t), axis=0)
        pts.append(cubic[3][None, :] if kind == LINE else cubic_points(curve, t))
    p = np.vstack(pts)
    if sp.closed:
        p = p[:-1]
    body = " ".join(f"{float(x)!r} {float(y)!r}" for x, y in p[1:])
    return f"M {float(p[0, 0])!r} {float(p[0, 1])!r} L {body}" + (" Z" if sp.closed else "")
