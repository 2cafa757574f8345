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
(``m`` self-applications); past :data:`MAX_VERTICES` (or if refinement makes
the real count pass it) ``RecursionLimitError`` names the depth and the figure.

Tolerance: with ``ρ`` the largest stretch of the self-applications, every
mapping (and the flattening of ``C``) gets ``tolerance / Σ_{k≤depth} ρᵏ``, so
the errors of nested levels, each scaled by the maps above it, add up to at
most ``tolerance`` (definition units).
"""

from __future__ import annotations

from dataclasses import replace

from skeletal.deform.apply import condensation_picture, map_picture
from skeletal.deform.evaluation import Evaluation
from skeletal.deform.higher import self_applications
from skeletal.deform.mapping import application_scale
from skeletal.errors import InputError, RecursionLimitError
from skeletal.model.colour import parse_colour
from skeletal.model.paint import paint_colours
from skeletal.model.picture import Picture, ShapeInfo
from skeletal.model.stroke import Stroke
from skeletal.model.style import Style

DEFAULT_DEPTH = 5
DEFAULT_FADE = 0.0
#: Largest number of vertices an expansion may produce.
MAX_VERTICES = 2_000_000


def settings(stroke: Stroke) -> dict:
    """The ``expand`` settings of ``stroke`` with the defaults filled in."""
    r = dict(stroke.recursion or {})
    depth, fade = r.get("depth", DEFAULT_DEPTH), float(r.get("fade", DEFAULT_FADE))
    if not isinstance(depth, int) or isinstance(depth, bool) or depth < 0:
        raise InputError(f"depth must be a whole number ≥ 0, got {depth!r}", "recursion/depth")
    if not 0.0 <= fade <= 1.0:
        raise InputError(f"fade must be between 0 and 1, got {fade!r}", "recursion/fade")
    return {"depth": depth, "fade": fade}


def estimate_vertices(base_vertices: int, maps: int, depth: int) -> int:
    """``base_vertices × Σ_{k=0}^{depth} mapsᵏ`` (exact integers)."""
    return base_vertices * sum(maps**k for k in range(depth + 1))


def expand_picture(stroke: Stroke, tolerance: float,
                   evaluation: Evaluation | None = None) -> Picture:
    """The stroke's flesh expanded to its ``depth`` (definition coordinates, within
    ``tolerance`` definition units), faded per level, deepest level first."""
    cfg = settings(stroke)
    depth, fade = cfg["depth"], cfg["fade"]
    apps = self_applications(stroke, tolerance)
    rho = max((application_scale(a) for a in apps), default=0.0)
    tau = tolerance / sum(rho**k for k in range(depth + 1))
    base = condensation_picture(stroke, tau, evaluation)
    if base.shape_count == 0:
        raise InputError(f"stroke {stroke.name or '(unnamed)'} has no flesh besides its "
                         "applications of itself; expand draws that flesh (the condensation "
                         'set) at every level — add some, or use {"mode": "ifs"}', "recursion")
    estimate = estimate_vertices(len(base.coords), len(apps), depth)
    if estimate > MAX_VERTICES:
        raise _too_big(depth, f"about {estimate:,}")
    apps = [replace(a, tolerance=tau) for a in apps]
    levels = [base]
    total = len(base.coords)
    for _ in range(depth):
        level = Picture.concat([map_picture(a, levels[-1], evaluation) for a in apps])
        total += len(level.coords)
        if total > MAX_VERTICES:
            raise _too_big(depth, f"more than {total:,} (with refinement)")
        levels.append(level)
    return Picture.concat([faded(levels[k], 1.0 - (1.0 - fade) ** k)
                           for k in range(depth, -1, -1)])


def _too_big(depth: int, figure: str) -> RecursionLimitError:
    return RecursionLimitError(
        f"expanding to depth {depth} would draw {figure} vertices (limit {MAX_VERTICES:,}); "
        "lower the depth or simplify the flesh", "recursion/depth")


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
        return paint_colours(colour, lambda c: (*(v + (1.0 - v) * amount for v in c[:3]), c[3]))
    r, g, b, a = parse_colour(colour)
    rgb = [round(255 * (c + (1.0 - c) * amount)) for c in (r, g, b)]
    if a >= 1.0:
        return "#{:02x}{:02x}{:02x}".format(*rgb)
    return f"rgba({rgb[0]}, {rgb[1]}, {rgb[2]}, {a:.4g})"
