"""``expand``: deterministic recursion of a stroke with a condensation set.

The non-recursive flesh (the condensation set ``C``, applications of other
strokes evaluated) is drawn at every level: level 0 is ``C``, level ``k`` is
``C`` mapped through every sequence of ``k`` self-applications, each mapping
a Picture-level application with refinement. Levels are drawn deepest first,
so level 0 lies on top.

Settings read from ``stroke.recursion`` (``"mode": "expand"``):

- ``depth`` — deepest level (default 5);
- ``fade`` — shade reduction per level (default 0): level ``k``'s fill and
  stroke colours are mixed toward white by ``1 − (1 − fade)^k`` (so the
  paper's tree, ``fade = 0.1``, loses 10% of its remaining shade per level);
  opacity is kept.

Before expanding, the output is estimated as ``vertices(C) × Σ_{k≤depth} mᵏ``
(``m`` self-applications) and charged to the document's work budget
(:mod:`skeletal.limits`); past it, ``LimitError`` names the depth and the figure.
Refinement of each level is charged as it is done.

Tolerance: with ``ρ`` the largest stretch of the self-applications, every
mapping (and the flattening of ``C``) gets ``tolerance / Σ_{k≤depth} ρᵏ``, so
the errors of nested levels, each scaled by the maps above it, add up to at
most ``tolerance`` (definition units).
"""

from __future__ import annotations

import math
from dataclasses import replace

from skeletal.deform.apply import condensation_picture, map_picture
from skeletal.deform.evaluation import Evaluation
from skeletal.deform.higher import self_applications
from skeletal.deform.mapping import application_scale
from skeletal.errors import InputError
from skeletal.limits import charge
from skeletal.model.colour import RGBA, parse_colour
from skeletal.model.paint import paint_colours
from skeletal.model.picture import Picture, ShapeInfo
from skeletal.model.stroke import Stroke
from skeletal.model.style import Style

DEFAULT_DEPTH = 5
DEFAULT_FADE = 0.0


def settings(stroke: Stroke) -> dict:
    """The ``expand`` settings of ``stroke`` with the defaults filled in."""
    r = dict(stroke.recursion or {})
    depth, fade = r.get("depth", DEFAULT_DEPTH), float(r.get("fade", DEFAULT_FADE))
    if not isinstance(depth, int) or isinstance(depth, bool) or depth < 0:
        raise InputError(f"depth must be a whole number ≥ 0, got {depth!r}", "recursion/depth")
    if not 0.0 <= fade <= 1.0:
        raise InputError(f"fade must be between 0 and 1, got {fade!r}", "recursion/fade")
    return {"depth": depth, "fade": fade}


#: Estimates are exact up to this many vertices, and only said to be larger past it.
_ESTIMATE_CAP = 10**18


def estimate_vertices(base_vertices: int, maps: int, depth: int) -> int:
    """``base_vertices × Σ_{k=0}^{depth} mapsᵏ`` (exact integers), or the first partial
    sum past ``10¹⁸`` (so that an absurd depth costs no time)."""
    if maps <= 1:
        return base_vertices * (depth + 1 if maps == 1 else 1)
    total, term = 0, base_vertices
    for _ in range(depth + 1):
        total += term
        if total > _ESTIMATE_CAP:
            break
        term *= maps
    return total


def geometric_sum(rho: float, depth: int) -> float:
    """``Σ_{k=0}^{depth} ρᵏ`` in closed form (``inf`` on overflow)."""
    if abs(rho - 1.0) < 1e-12:
        return float(depth + 1)
    try:
        return (rho ** (depth + 1) - 1.0) / (rho - 1.0)
    except OverflowError:
        return math.inf


def expand_picture(stroke: Stroke, tolerance: float,
                   evaluation: Evaluation | None = None) -> Picture:
    """The stroke's flesh expanded to its ``depth`` (definition coordinates, within
    ``tolerance`` definition units), faded per level, deepest level first."""
    cfg = settings(stroke)
    depth, fade = cfg["depth"], cfg["fade"]
    apps = self_applications(stroke, tolerance)
    rho = max((application_scale(a) for a in apps), default=0.0)
    tau = tolerance / geometric_sum(rho, depth)
    base = condensation_picture(stroke, tau, evaluation)
    if base.shape_count == 0:
        raise InputError(f"stroke {stroke.name or '(unnamed)'} has no flesh besides its "
                         "applications of itself; expand draws that flesh (the condensation "
                         'set) at every level — add some, or use {"mode": "ifs"}', "recursion")
    estimate = estimate_vertices(len(base.coords), len(apps), depth)
    charge(estimate, "points", "recursion/depth",
           f"expanding to depth {depth} would draw about {estimate:,} vertices; lower the "
           "depth or simplify the flesh")
    apps = [replace(a, tolerance=tau) for a in apps]
    levels = [base]
    for _ in range(depth):
        levels.append(Picture.concat([map_picture(a, levels[-1], evaluation) for a in apps]))
    return Picture.concat([faded(levels[k], 1.0 - (1.0 - fade) ** k)
                           for k in range(depth, -1, -1)])


def faded(picture: Picture, amount: float) -> Picture:
    """``picture`` with fill and stroke colours mixed toward white by ``amount`` (0..1)."""
    if amount <= 0:
        return picture
    shapes = tuple(ShapeInfo(s.kind, _faded_style(s.style, amount), s.radius, s.image,
                             s.hide_backface) for s in picture.shapes)
    return Picture(picture.coords, picture.ring_offsets, picture.ring_closed,
                   picture.shape_offsets, shapes, picture.anchors)


def _faded_style(style: Style, amount: float) -> Style:
    return style.with_(fill=mix_white(style.fill, amount), stroke=mix_white(style.stroke, amount))


def mix_white(colour, amount: float):
    """A paint mixed toward white by ``amount``, alpha kept (``None`` stays ``None``;
    a gradient has every stop mixed)."""
    if colour is None:
        return None
    if not isinstance(colour, str):
        def whiter(c: RGBA) -> RGBA:
            r, g, b, a = c
            return r + (1.0 - r) * amount, g + (1.0 - g) * amount, b + (1.0 - b) * amount, a

        return paint_colours(colour, whiter)
    r, g, b, a = parse_colour(colour)
    rgb = [round(255 * (c + (1.0 - c) * amount)) for c in (r, g, b)]
    if a >= 1.0:
        return "#{:02x}{:02x}{:02x}".format(*rgb)
    return f"rgba({rgb[0]}, {rgb[1]}, {rgb[2]}, {a:.4g})"
