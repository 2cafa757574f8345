"""Paints as skia shaders and paint objects (PNG and PDF output).

A :class:`~skeletal.model.paint.Gradient` becomes skia's linear or
two-point-conical gradient under its matrix, colours interpolated
unpremultiplied in sRGB (as SVG does). A gradient without extent (a
linear one whose ends coincide, a radial one of radius 0) paints its last
stop's colour, as SVG specifies.
"""

from __future__ import annotations

import skia

from skeletal.model.colour import parse_colour
from skeletal.model.paint import Gradient

_TILES = {"pad": skia.TileMode.kClamp, "reflect": skia.TileMode.kMirror,
          "repeat": skia.TileMode.kRepeat}


def _argb(r: float, g: float, b: float, a: float) -> int:
    def byte(v: float) -> int:
        return int(round(255 * min(1.0, max(0.0, v))))

    return skia.ColorSetARGB(byte(a), byte(r), byte(g), byte(b))


def _stops(gradient: Gradient) -> tuple[list[int], list[float]]:
    stops = list(gradient.stops)
    if stops[0][0] > 0:
        stops.insert(0, (0.0, *stops[0][1:]))
    if stops[-1][0] < 1:
        stops.append((1.0, *stops[-1][1:]))
    return [_argb(*s[1:]) for s in stops], [min(1.0, max(0.0, s[0])) for s in stops]


def gradient_shader(gradient: Gradient) -> skia.Shader:
    """The skia shader of ``gradient`` in its shape's coordinates."""
    colours, positions = _stops(gradient)
    last = gradient.stops[-1]
    if len(gradient.stops) == 1:
        return skia.Shaders.Color(_argb(*last[1:]))
    a, b, c, d, e, f = gradient.matrix
    local = skia.Matrix.MakeAll(a, c, e, b, d, f, 0.0, 0.0, 1.0)
    tile = _TILES.get(gradient.spread, skia.TileMode.kClamp)
    shader = None
    if gradient.kind == "linear":
        x1, y1, x2, y2 = gradient.geometry
        if (x1, y1) != (x2, y2):
            shader = skia.GradientShader.MakeLinear(
                [skia.Point(x1, y1), skia.Point(x2, y2)], colours, positions, tile, 0, local)
    else:
        cx, cy, r, fx, fy, fr = gradient.geometry
        if r > 0:
            shader = skia.GradientShader.MakeTwoPointConical(
                skia.Point(fx, fy), max(fr, 0.0), skia.Point(cx, cy), r, colours, positions,
                tile, 0, local)
    return shader if shader is not None else skia.Shaders.Color(_argb(*last[1:]))


def fill_paint(paint, alpha: float) -> skia.Paint | None:
    """An anti-aliased skia paint for a colour string or a :class:`Gradient`, its alpha
    multiplied by ``alpha``; ``None`` when it paints nothing."""
    out = skia.Paint(AntiAlias=True)
    if isinstance(paint, Gradient):
        out.setShader(gradient_shader(paint))
        out.setAlphaf(alpha)
        return out if alpha > 0 else None
    r, g, b, a = parse_colour(paint)
    if a * alpha <= 0:
        return None
    out.setColor4f(skia.Color4f(r, g, b, a * alpha))
    return out
