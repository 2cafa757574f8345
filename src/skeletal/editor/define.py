"""A stroke definition made from drawn page items (DESIGN §2.1, §2.5).

The chosen items become the flesh as they are (page coordinates are the
definition's coordinates; applications among them make a higher-order
stroke), the drawn backbone and optional thickness complete it, and each
anchored shape gets an anchor-origin of its own. The items are then replaced
on the page by one application of the new stroke along its own backbone,
which draws them exactly as before (the identity invariant), ready to be
bent.
"""

from __future__ import annotations

import copy
import math
import re
from typing import Any

from skeletal.errors import InputError

NAME = re.compile(r"^[A-Za-z][A-Za-z0-9 _.-]{0,63}$")
#: Where an anchor-origin may sit, besides a backbone fraction in [0, 1].
ANCHOR_PLACES = ("start", "end", "middle")


def check_name(name, existing) -> str:
    """A new stroke name: a letter, then up to 63 letters, digits, spaces, ``_.-``."""
    if not isinstance(name, str) or not NAME.match(name):
        raise InputError("expected a name starting with a letter (letters, digits, space, _ . -)",
                         "name")
    if name in existing:
        raise InputError(f'a stroke named "{name}" exists already', "name")
    return name


def _point(value, where: str) -> list[float]:
    ok = isinstance(value, list) and len(value) == 2 and all(
        isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
        for v in value)
    if not ok:
        raise InputError("expected a point [x, y]", where)
    return [float(value[0]), float(value[1])]


def _at(value, where: str):
    if value in ANCHOR_PLACES:
        return value
    if isinstance(value, int | float) and not isinstance(value, bool) and 0 <= value <= 1:
        return float(value)
    raise InputError(f"expected {', '.join(ANCHOR_PLACES)} or a fraction in [0, 1]", where)


def _anchor(value, where: str) -> dict:
    """An anchor object from a place, or from ``{"at": place, "rigid": bool}``."""
    if not isinstance(value, dict):
        return {"at": _at(value, where)}
    extra = set(value) - {"at", "rigid"}
    if extra or "at" not in value:
        raise InputError('expected {"at": place, "rigid": true|false}', where)
    anchor = {"at": _at(value["at"], f"{where}/at")}
    rigid = value.get("rigid", False)
    if not isinstance(rigid, bool):
        raise InputError("expected true or false", f"{where}/rigid")
    if rigid:
        anchor["rigid"] = True
    return anchor


def make_stroke(data: dict, request: dict) -> dict:
    """The batch change that defines ``request["name"]`` from the page items
    ``request["indices"]`` with ``backbone`` ``[[x0, y0], [x1, y1]]``, optional
    ``thickness`` and ``anchors`` ``{"INDEX": place | {"at": place, "rigid": bool}}``
    (a place is ``"start"``, ``"end"``, ``"middle"`` or a fraction in [0, 1])."""
    items = data["items"]
    name = check_name(request.get("name"), data.get("strokes", {}))
    indices = request.get("indices")
    if not isinstance(indices, list) or not indices or not all(
            isinstance(i, int) and 0 <= i < len(items) for i in indices):
        raise InputError("expected the indices of one or more items", "indices")
    indices = sorted(set(indices))
    bb = request.get("backbone")
    if not isinstance(bb, list) or len(bb) != 2:
        raise InputError("expected a backbone [[x0, y0], [x1, y1]]", "backbone")
    b0, b1 = _point(bb[0], "backbone/0"), _point(bb[1], "backbone/1")
    if math.dist(b0, b1) < 1e-6:
        raise InputError("the backbone needs two different points", "backbone")
    definition: dict = {"backbone": [b0, b1]}
    thickness = request.get("thickness")
    if thickness is not None:
        if not (isinstance(thickness, int | float) and math.isfinite(thickness)
                and thickness > 0):
            raise InputError("expected a positive thickness", "thickness")
        definition["thickness"] = float(thickness)
    flesh: list[Any] = []
    anchors: dict[str, Any] = {}
    wanted = request.get("anchors") or {}
    if not isinstance(wanted, dict):
        raise InputError("expected anchors as {index: place}", "anchors")
    for i in indices:
        item = copy.deepcopy(items[i])
        place = wanted.get(str(i), wanted.get(i))
        if place is not None:
            if item.get("type") == "application":
                raise InputError("an application in a flesh cannot be anchored; anchor shapes",
                                 f"anchors/{i}")
            ident = f"a{len(anchors) + 1}"
            anchors[ident] = _anchor(place, f"anchors/{i}")
            item["anchor"] = ident
        flesh.append(item)
    definition["flesh"] = flesh
    if anchors:
        definition["anchors"] = anchors
    path = f"M {b0[0]:g} {b0[1]:g} L {b1[0]:g} {b1[1]:g}"
    return {"kind": "batch", "changes": [
        {"kind": "stroke", "name": name, "definition": definition},
        {"kind": "delete", "indices": indices},
        {"kind": "add", "at": indices[0],
         "items": [{"type": "application", "stroke": name, "path": path}]},
    ]}
