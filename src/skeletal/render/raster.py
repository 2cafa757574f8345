"""PNG and PDF output through skia; both draw with the same ``draw``.

Page geometry is :func:`skeletal.render.page.page_of` (shared with SVG).
``scale`` multiplies the output size: PNG pixels are ``ceil(width·scale)`` ×
``ceil(height·scale)``, PDF pages are
``width·scale`` × ``height·scale`` points.

Painting follows SVG: a ``path`` shape is one path of all its rings (fill
rule from the style; open rings are filled as if closed and stroked with
caps), filled, then stroked. ``opacity`` is group opacity, as SVG's
``opacity`` property: a shape that both fills and strokes is drawn in a
layer composited with that alpha, so the overlap does not double; otherwise
it is folded into the paint's alpha. Colours' own alpha multiplies in. A
``points`` shape is the union of its dots (discs of ``radius``) painted once
with its fill, like a path's fill: overlapping dots of one shape do not
darken each other, whatever the colour's alpha and the opacity.
"""

from __future__ import annotations

import math
from numbers import Real
from typing import Any

import numpy as np
import skia

from skeletal.defaults import Joint
from skeletal.errors import InputError
from skeletal.limits import charge
from skeletal.model.colour import parse_colour
from skeletal.model.paint import Gradient, Layer, MeshPaint
from skeletal.model.picture import Picture, ShapeInfo
from skeletal.render.layers import Extras, extras, walk
from skeletal.render.page import page_of, paint_reach
from skeletal.render.shaders import fill_paint
from skeletal.render.texture import (
    MIN_DENSITY,
    SAMPLING,
    ImageCache,
    draw_mesh,
    draw_mesh_vector,
    gradient_image,
    mesh_of,
    mesh_raster,
)

MAX_PIXELS = 100_000_000
"""Largest PDF page accepted, ``width · height · scale²`` (pt²); a PNG's pixels are charged
to the document's work budget instead (:mod:`skeletal.limits`)."""

MANY_POINTS = 10_000
"""From this many dots in one shape on, dots are drawn fast rather than precisely."""

MAX_DOT_VERTICES = 1_000_000
"""Precise dots are drawn fast instead when their polygons would need more vertices."""

DOT_TOLERANCE = 0.02
"""Largest distance, in device pixels, between a drawn dot's outline and its circle."""

_POINT_CHUNK = 1 << 16

_FILL_TYPES = {"nonzero": skia.PathFillType.kWinding, "evenodd": skia.PathFillType.kEvenOdd}
_JOINS: dict[str, Any] = {
    Joint.MITRE: skia.Paint.kMiter_Join,
    Joint.ROUND: skia.Paint.kRound_Join,
    Joint.BEVEL: skia.Paint.kBevel_Join,
}
_CAPS = {
    "butt": skia.Paint.kButt_Cap,
    "round": skia.Paint.kRound_Cap,
    "square": skia.Paint.kSquare_Cap,
}


# -- page -------------------------------------------------------------------


def _number(value, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, Real):
        raise InputError(f"expected a number, got {value!r}", where)
    value = float(value)
    if not math.isfinite(value) or value <= 0:
        raise InputError(f"expected a positive finite number, got {value!r}", where)
    return value


def _page(picture: Picture, canvas: dict | None, scale: float, vector: bool = False):
    """``(x0, y0, width, height, background, scale)``: the page (see
    :mod:`skeletal.render.page`) with its background parsed, checked."""
    scale = _number(scale, "scale")
    page = page_of(picture, canvas)
    x0, y0, width, height = page.box
    background = None if page.background is None else parse_colour(page.background)
    size = width * height * scale * scale
    if not vector:
        charge(size, "pixels", "canvas", f"a PNG of {width:g} × {height:g} at scale {scale:g}; "
                                         "use a smaller scale")
    elif size > MAX_PIXELS:
        raise InputError(
            f"output of {width:g} × {height:g} at scale {scale:g} is {size / 1e6:.0f} "
            f"megapixels; at most {MAX_PIXELS / 1e6:.0f} are allowed",
            "canvas",
        )
    return x0, y0, width, height, background, scale


def _begin(sk: skia.Canvas, x0: float, y0: float, scale: float, background) -> None:
    if background is not None:
        paint = skia.Paint(AntiAlias=False)
        paint.setColor4f(skia.Color4f(*background))
        sk.drawPaint(paint)
    sk.scale(scale, scale)
    sk.translate(-x0, -y0)


# -- drawing ----------------------------------------------------------------


def _device_scale(sk: skia.Canvas) -> float:
    m = sk.getTotalMatrix()
    return math.sqrt(abs(m.getScaleX() * m.getScaleY() - m.getSkewX() * m.getSkewY())) or 1.0


def _paint(rgba, alpha: float) -> skia.Paint:
    paint = skia.Paint(AntiAlias=True)
    r, g, b, a = rgba
    paint.setColor4f(skia.Color4f(r, g, b, a * alpha))
    return paint


def _skia_points(xy: np.ndarray) -> list:
    return list(map(skia.Point, xy[:, 0].tolist(), xy[:, 1].tolist()))


def _path(picture: Picture, s: int, fill_rule: str) -> skia.Path:
    path = skia.Path()
    path.setFillType(_FILL_TYPES.get(fill_rule, skia.PathFillType.kWinding))
    for ring, closed in picture.rings_of(s):
        if len(ring):
            path.addPoly(_skia_points(ring), closed)
    return path


def _layer(sk: skia.Canvas, bounds: skia.Rect, opacity: float) -> None:
    paint = skia.Paint()
    paint.setAlphaf(opacity)
    sk.saveLayer(bounds, paint)


def _draw_path(sk: skia.Canvas, picture: Picture, s: int, info: ShapeInfo, vector: bool) -> None:
    style = info.style
    fill = style.fill
    stroke = style.stroke if style.stroke_width > 0 else None
    if isinstance(fill, str) and parse_colour(fill)[3] <= 0:
        fill = None
    if isinstance(stroke, str) and parse_colour(stroke)[3] <= 0:
        stroke = None
    if fill is None and stroke is None:
        return
    path = _path(picture, s, style.fill_rule)
    grouped = fill is not None and stroke is not None and style.opacity < 1
    alpha = 1.0 if grouped else style.opacity
    if grouped:
        _layer(
            sk,
            path.computeTightBounds().makeOutset(*(2 * [paint_reach(style) + 1])),
            style.opacity,
        )
    if isinstance(fill, MeshPaint):
        _draw_mesh_paint(sk, path, fill, alpha, vector)
    elif fill is not None:
        paint = fill_paint(fill, alpha)
        if paint is not None:
            sk.drawPath(path, paint)
    if isinstance(stroke, MeshPaint):  # a hairline: its gradient under the mesh's mean map
        stroke = stroke.gradient.transformed(_mean_map(stroke))
    paint = fill_paint(stroke, alpha) if stroke is not None else None
    if paint is not None:
        paint.setStyle(skia.Paint.kStroke_Style)
        paint.setStrokeWidth(style.stroke_width)
        paint.setStrokeJoin(_JOINS.get(style.stroke_linejoin, skia.Paint.kMiter_Join))
        paint.setStrokeCap(_CAPS.get(style.stroke_linecap, skia.Paint.kButt_Cap))
        paint.setStrokeMiter(style.stroke_miterlimit)
        if style.dash and style.stroke_mode == "hairline":
            paint.setPathEffect(skia.DashPathEffect.Make(list(style.dash), style.dash_offset))
        sk.drawPath(path, paint)
    if grouped:
        sk.restore()


def _mean_map(paint: MeshPaint) -> np.ndarray:
    """The least-squares affine map (2×3) from a mesh's source to its page vertices."""
    src = np.column_stack([paint.source, np.ones(len(paint.source))])
    m, *_ = np.linalg.lstsq(src, paint.vertices, rcond=None)
    return m.T


def _draw_mesh_paint(sk: skia.Canvas, path: skia.Path, paint: MeshPaint, alpha: float,
                     vector: bool) -> None:
    """A bent gradient: the gradient's raster warped through the mesh, clipped
    (anti-aliased) to the shape's path."""
    if not len(paint.triangles) or not np.isfinite(paint.vertices).all():
        return
    density = _device_scale(sk)
    image = gradient_image(paint, density if not vector else max(density, MIN_DENSITY))
    sk.save()
    sk.clipPath(path, skia.ClipOp.kIntersect, True)
    if vector:
        raster, (x, y, w, h) = mesh_raster(image)
        layer = skia.Paint(AntiAlias=True)
        layer.setAlphaf(alpha)
        sk.drawImageRect(raster, skia.Rect.MakeXYWH(x, y, w, h), SAMPLING, layer)
    else:
        draw_mesh(sk, image, alpha, clip=False)
    sk.restore()


def _dot_sides(radius_px: float) -> int:
    """Sides of a polygon within ``DOT_TOLERANCE`` pixels of a circle of ``radius_px``."""
    if radius_px <= DOT_TOLERANCE:
        return 8
    n = math.pi / math.acos(1.0 - DOT_TOLERANCE / radius_px)
    return int(min(max(math.ceil(n), 8), 512))


def _dots_path(xy: np.ndarray, radius: float, sides: int) -> skia.Path:
    """One path of a ``sides``-gon around every dot (all clockwise: nonzero is their union)."""
    angle = np.linspace(0.0, 2.0 * np.pi, sides, endpoint=False)
    ring = radius * np.column_stack([np.cos(angle), np.sin(angle)])
    verts = (xy[:, None, :] + ring[None]).reshape(-1, 2)
    verbs = np.full((len(xy), sides + 1), int(skia.Path.kLine_Verb), np.int64)
    verbs[:, 0] = int(skia.Path.kMove_Verb)
    verbs[:, -1] = int(skia.Path.kClose_Verb)
    return skia.Path.Make(
        _skia_points(verts), verbs.ravel().tolist(), [], skia.PathFillType.kWinding
    )


def _draw_points(sk: skia.Canvas, picture: Picture, s: int, info: ShapeInfo, vector: bool) -> None:
    """All dots of a shape are one area (their union), painted once.

    Below ``MANY_POINTS`` dots they are one path: on a vector device true
    circles; on a raster device polygons within ``DOT_TOLERANCE`` device
    pixels of their circles, because skia's own circles are rasterised
    coarsely (up to a quarter of a pixel's coverage wrong at radius 6 px).
    From ``MANY_POINTS`` on, speed wins: ``drawPoints`` with round caps of
    width ``2·radius`` (about 1 s for a million dots of radius 0.6 px,
    conversion included; one path of ``addCircle`` calls takes about 3 s, a
    numpy splat about 1.8 s), in chunks, opaque, inside a layer that applies
    the colour's alpha and the opacity once.
    """
    style = info.style
    if style.fill is None or info.radius <= 0:
        return
    fill = style.fill
    if isinstance(fill, MeshPaint):
        fill = fill.gradient.transformed(_mean_map(fill))
    if isinstance(fill, Gradient):
        r, g, b, a = fill.mean_colour()
    else:
        r, g, b, a = parse_colour(fill)
    alpha = a * style.opacity
    if alpha <= 0:
        return
    start = picture.ring_offsets[picture.shape_offsets[s]]
    stop = picture.ring_offsets[picture.shape_offsets[s + 1]]
    xy = picture.coords[start:stop]
    xy = xy[np.isfinite(xy).all(axis=1)]
    if not len(xy):
        return
    paint = _paint((r, g, b, 1.0), alpha)
    if len(xy) < MANY_POINTS and vector:
        path = skia.Path()
        for x, y in xy.tolist():
            path.addCircle(x, y, info.radius)
        sk.drawPath(path, paint)
        return
    if len(xy) < MANY_POINTS:
        m = sk.getTotalMatrix()
        det = m.getScaleX() * m.getScaleY() - m.getSkewX() * m.getSkewY()
        sides = _dot_sides(info.radius * math.sqrt(abs(det)))
        if len(xy) * sides <= MAX_DOT_VERTICES:
            sk.drawPath(_dots_path(xy, info.radius, sides), paint)
            return
    grouped = alpha < 1
    if grouped:
        lo, hi = xy.min(axis=0) - info.radius - 1, xy.max(axis=0) + info.radius + 1
        _layer(sk, skia.Rect.MakeLTRB(lo[0], lo[1], hi[0], hi[1]), alpha)
    paint = _paint((r, g, b, 1.0), 1.0)
    paint.setStyle(skia.Paint.kStroke_Style)
    paint.setStrokeCap(skia.Paint.kRound_Cap)
    paint.setStrokeWidth(2.0 * info.radius)
    for i in range(0, len(xy), _POINT_CHUNK):
        sk.drawPoints(skia.Canvas.kPoints_PointMode, _skia_points(xy[i : i + _POINT_CHUNK]), paint)
    if grouped:
        sk.restore()


def _draw_image(sk: skia.Canvas, picture: Picture, s: int, info: ShapeInfo, vector: bool,
                images: ImageCache) -> None:
    """A sampled image (plain or warped) through its triangle mesh, clipped to its ring.

    Raster devices draw every triangle (:func:`skeletal.render.texture.draw_mesh`);
    vector devices get one raster of the warped image clipped to its outline
    (:func:`skeletal.render.texture.draw_mesh_vector`). Shapes without pixels
    are skipped; ``images`` holds the pixels converted for skia.
    """
    mesh = mesh_of(picture, s)
    if mesh is None:
        return
    if vector:
        draw_mesh_vector(sk, mesh, info.style.opacity, images)
    else:
        draw_mesh(sk, mesh, info.style.opacity, images=images)


_DRAWERS = {"path": _draw_path, "points": _draw_points}


def draw(picture: Picture, skia_canvas: skia.Canvas, *, vector: bool = False,
         images: ImageCache | None = None) -> None:
    """Paint every visible shape of ``picture`` in order, in the canvas's current coordinates.

    Layers (group opacity, clip, mask, blur) are drawn as skia layers: the
    content, blurred (``ImageFilters.Blur``, its deviation in page units
    under the canvas's matrix), then kept where the clip's shapes cover
    (``dst-in`` with their union) and by the mask's luminance (``dst-in``
    through a luma colour filter), then composited with the opacity.
    ``vector`` is for devices whose output is rasterised later, at any zoom
    (PDF): curves are then kept as curves instead of being fitted to the
    device's pixel grid. ``images`` holds the images' pixels converted for skia
    (:class:`~skeletal.render.texture.ImageCache`; none: a fresh cache for this call).
    """
    table = extras(picture)
    cache = ImageCache() if images is None else images
    for event, value in walk(picture):
        if isinstance(value, int):  # a shape
            _draw_shape(skia_canvas, picture, value, vector, cache)
        elif event == "open":
            _open_layer(skia_canvas, value, _layer_bounds(picture, value, table))
        else:
            _close_layer(skia_canvas, picture, value, table, vector, cache)


def _draw_shape(sk: skia.Canvas, picture: Picture, s: int, vector: bool,
                images: ImageCache) -> None:
    info = picture.shapes[s]
    if info.style.opacity <= 0:
        return
    drawer = _DRAWERS.get(info.kind)
    if drawer is None and info.kind != "image":
        raise InputError(f"unknown shape kind {info.kind!r}", f"shape {s}")
    sk.save()
    if drawer is None:
        _draw_image(sk, picture, s, info, vector, images)
    else:
        drawer(sk, picture, s, info, vector)
    sk.restore()


def _layer_bounds(picture: Picture, layer: Layer, table: Extras) -> skia.Rect | None:
    """The layer's reach: its shapes' bounds, outset by the widest stroke, dot radius
    and three blur deviations (the Gaussian's visible tail), plus one unit."""
    box = table.bounds.get(id(layer))
    if box is None:
        return None
    reach = max((max(paint_reach(s.style), s.radius) for s in picture.shapes
                 if s.style.layers and layer in s.style.layers), default=0.0)
    pad = reach + 3.0 * max(layer.blur) + 1.0
    return skia.Rect.MakeLTRB(box[0] - pad, box[1] - pad, box[2] + pad, box[3] + pad)


def _open_layer(sk: skia.Canvas, layer: Layer, bounds: skia.Rect | None) -> None:
    paint = skia.Paint()
    paint.setAlphaf(min(max(layer.opacity, 0.0), 1.0))
    sk.saveLayer(bounds, paint)
    if layer.blurred:
        blur = skia.Paint()
        blur.setImageFilter(skia.ImageFilters.Blur(*(max(v, 0.0) for v in layer.blur)))
        sk.saveLayer(bounds, blur)


def _close_layer(sk: skia.Canvas, picture: Picture, layer: Layer, table: Extras,
                 vector: bool, images: ImageCache) -> None:
    if layer.blurred:
        sk.restore()
    clip = table.clip_of(layer)
    if clip:
        keep = skia.Paint()
        keep.setBlendMode(skia.BlendMode.kDstIn)
        sk.saveLayer(None, keep)
        white = skia.Paint(AntiAlias=True)
        white.setColor(skia.ColorWHITE)
        for s in clip:
            sk.drawPath(_path(picture, s, picture.shapes[s].style.fill_rule), white)
        sk.restore()
    mask = table.mask_of(layer)
    if mask:
        keep = skia.Paint()
        keep.setBlendMode(skia.BlendMode.kDstIn)
        keep.setColorFilter(skia.LumaColorFilter.Make())
        sk.saveLayer(None, keep)
        for s in mask:
            _draw_shape(sk, picture, s, vector, images)
        sk.restore()
    sk.restore()


# -- output -----------------------------------------------------------------


def render_png(picture: Picture, canvas: dict | None = None, *, scale: float = 1.0,
               images: ImageCache | None = None) -> bytes:
    """PNG bytes of ``picture`` (transparent unless the canvas has a background);
    ``images`` as for :func:`draw`."""
    x0, y0, width, height, background, scale = _page(picture, canvas, scale)
    pw = max(1, math.ceil(width * scale - 1e-9))
    ph = max(1, math.ceil(height * scale - 1e-9))
    surface = skia.Surface(pw, ph)
    sk = surface.getCanvas()
    sk.clear(skia.ColorTRANSPARENT)
    _begin(sk, x0, y0, scale, background)
    draw(picture, sk, images=images)
    data = surface.makeImageSnapshot().encodeToData()
    if data is None:
        raise InputError("PNG encoding failed", "picture")
    return bytes(data)


def render_pdf(picture: Picture, canvas: dict | None = None, *, scale: float = 1.0,
               images: ImageCache | None = None) -> bytes:
    """One-page PDF bytes of ``picture``; one page unit is ``scale`` points; ``images``
    as for :func:`draw`."""
    x0, y0, width, height, background, scale = _page(picture, canvas, scale, vector=True)
    stream = skia.DynamicMemoryWStream()
    document = skia.PDF.MakeDocument(stream, Creator="skeletal", Producer="skeletal")
    sk = document.beginPage(width * scale, height * scale)
    _begin(sk, x0, y0, scale, background)
    draw(picture, sk, vector=True, images=images)
    document.endPage()
    document.close()
    return bytes(stream.detachAsData())
