"""SVG basic shapes as path data: one converter, so every shape goes through the one
path grammar (:func:`skeletal.geometry.svgpath.parse_path`) and its one arc-to-cubic
conversion.

The outlines are SVG 2's equivalent paths (§10 of the SVG 2 specification):
a rectangle starts at ``(x + rx, y)`` and runs clockwise on the page, rounded
corners being elliptical arcs (``rx``/``ry``: a missing one equals the other,
``auto`` ones too; each clamped to half the side); a circle or ellipse starts
at ``(cx + rx, cy)`` and runs clockwise in two arcs; a line is one segment; a
polyline's or polygon's ``points`` are read in pairs (an odd last number is
dropped, as SVG says). Lengths come resolved (units, percentages) from
svgelements. Shapes that SVG does not draw (a non-positive width, height or
radius) give ``""``.
"""

from __future__ import annotations

import math

import svgelements as se


def _num(v) -> float:
    try:
        out = float(v)
    except (TypeError, ValueError):
        return 0.0
    return out if math.isfinite(out) else 0.0


def _fmt(*values: float) -> str:
    return " ".join(repr(float(v)) for v in values)


def rect_data(x: float, y: float, w: float, h: float, rx: float | None = None,
              ry: float | None = None) -> str:
    if not (w > 0 and h > 0):
        return ""
    if rx is None or rx < 0:
        rx = ry if ry is not None and ry >= 0 else 0.0
    if ry is None or ry < 0:
        ry = rx
    rx, ry = min(rx, w / 2.0), min(ry, h / 2.0)
    if rx <= 0 or ry <= 0:
        return f"M{_fmt(x, y)}H{_fmt(x + w)}V{_fmt(y + h)}H{_fmt(x)}Z"
    arc = f"A{_fmt(rx, ry)} 0 0 1 "
    return (f"M{_fmt(x + rx, y)}H{_fmt(x + w - rx)}{arc}{_fmt(x + w, y + ry)}"
            f"V{_fmt(y + h - ry)}{arc}{_fmt(x + w - rx, y + h)}H{_fmt(x + rx)}"
            f"{arc}{_fmt(x, y + h - ry)}V{_fmt(y + ry)}{arc}{_fmt(x + rx, y)}Z")


def ellipse_data(cx: float, cy: float, rx: float, ry: float) -> str:
    if not (rx > 0 and ry > 0):
        return ""
    arc = f"A{_fmt(rx, ry)} 0 0 1 "
    return (f"M{_fmt(cx + rx, cy)}{arc}{_fmt(cx, cy + ry)}{arc}{_fmt(cx - rx, cy)}"
            f"{arc}{_fmt(cx, cy - ry)}{arc}{_fmt(cx + rx, cy)}Z")


def points_data(points, closed: bool) -> str:
    pts = [(_num(p[0]), _num(p[1])) for p in points]
    if not pts:
        return ""
    d = "M" + "L".join(_fmt(x, y) for x, y in pts)
    return d + ("Z" if closed else "")


def shape_data(node: se.Shape) -> str | None:
    """Path data of an svgelements basic shape in its own user space, ``None`` if it is
    not one (paths are read from their own ``d``)."""
    if isinstance(node, se.Rect):
        values = node.values
        rx = None if values.get("rx") in (None, "auto") else _num(node.rx)
        ry = None if values.get("ry") in (None, "auto") else _num(node.ry)
        return rect_data(_num(node.x), _num(node.y), _num(node.width), _num(node.height),
                         rx, ry)
    if isinstance(node, se.Ellipse | se.Circle):
        return ellipse_data(_num(node.cx), _num(node.cy), _num(node.rx), _num(node.ry))
    if isinstance(node, se.SimpleLine):
        return f"M{_fmt(_num(node.x1), _num(node.y1))}L{_fmt(_num(node.x2), _num(node.y2))}"
    if isinstance(node, se.Polygon):
        return points_data(node.points, True)
    if isinstance(node, se.Polyline):
        return points_data(node.points, False)
    return None
