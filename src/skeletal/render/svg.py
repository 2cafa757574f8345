"""A Picture as an SVG 1.1 document, written directly (no SVG library).

One ``<path>`` per visible shape, in drawing order, holding all its rings.
With ``fit=True`` rings that carry curves (``Picture.curves``: flesh mapped
directly to cubics by :mod:`skeletal.deform.cubic_map`) are written as those
curves, the others as lines and cubics fitted at ``0.9·tolerance``
(:func:`skeletal.geometry.fit.fit_picture_rings`); coordinates are rounded to
at most ``0.1·tolerance`` (Euclidean), so a fitted outline stays within
``tolerance`` of the picture's polylines (curves are within a tenth of the
application's tolerance of theirs, the polylines being flattened from them).
With ``fit=False`` rings are written as straight segments, rounded the same way.

Dots (``points`` shapes) of one shape share one ``<path>``: each dot is a
circle of two arcs while the shape has at most 20,000 dots; past that each
is a square of side ``2·r·√π/2 ≈ 1.772·r`` (same area, so the same ink) to
keep files small and rendering fast. Colours are written as ``#rrggbb``
(with ``fill-opacity``/``stroke-opacity`` for translucent ones) where
:func:`skeletal.model.colour.parse_colour` reads them, verbatim otherwise.
"""

from __future__ import annotations

import base64
import math
import re
from typing import TYPE_CHECKING

import numpy as np

from skeletal.defaults import MITRE_LIMIT, TOLERANCE, Joint
from skeletal.errors import GeometryError, InputError
from skeletal.geometry.fit import fit_picture_rings
from skeletal.geometry.path import CUBIC, LINE, Subpath
from skeletal.model.colour import parse_colour
from skeletal.model.paint import Gradient, Layer, MeshPaint, Paint
from skeletal.model.picture import Picture
from skeletal.model.style import Style
from skeletal.render.layers import extras, walk
from skeletal.render.numbers import decimals_for, format_numbers, strip_number
from skeletal.render.page import page_of

if TYPE_CHECKING:
    from skeletal.render.texture import ImageCache  # (skia is loaded only for images)

#: Dots per shape up to which they are drawn as circles (squares past it).
MAX_ROUND_DOTS = 20_000
_SQUARE_SIDE = math.sqrt(math.pi) / 2.0  # side / (2·radius) for a square of the disc's area
_NEWLINE = ord("\n")
_XML_INVALID = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ufffe\uffff]")


def picture_to_svg(
    picture: Picture, canvas: dict | None = None, *, fit: bool = True, tolerance: float = TOLERANCE,
    images: ImageCache | None = None,
) -> str:
    """The SVG document text of ``picture``.

    ``canvas`` is ``{"width": w, "height": h, "background": css?}`` (page
    units; the background becomes a full-size rectangle); the viewBox is the
    page of :func:`skeletal.render.page.page_of`, shared with PNG and PDF.
    ``tolerance`` (page units) bounds the distance between the written outlines
    and the picture's rings; it also sets how many decimals are written.
    ``images`` holds image pixels converted for skia
    (:class:`~skeletal.render.texture.ImageCache`; none: a fresh one if needed).
    """
    if not (isinstance(tolerance, (int, float)) and math.isfinite(tolerance) and tolerance > 0):
        raise InputError(f"tolerance must be a positive number, got {tolerance!r}", "tolerance")
    if not np.all(np.isfinite(picture.coords)):
        raise GeometryError("the picture has non-finite coordinates")
    fmt = _Formatter(tolerance)
    page = page_of(picture, canvas)
    x, y, w, h = page.box
    box = " ".join(fmt.strings([x, y, w, h]))
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>\n',
        f'<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="{fmt.join([w])}" '
        f'height="{fmt.join([h])}" viewBox="{box}">\n',
    ]
    if page.background is not None:
        out.append(
            f'<rect x="{fmt.join([x])}" y="{fmt.join([y])}" width="{fmt.join([w])}" '
            f'height="{fmt.join([h])}"{_paint("fill", page.background)}/>\n'
        )
    fitted = _ring_outlines(picture, 0.9 * tolerance) if fit else None
    writer = _Writer(picture, fitted, fmt, (x, y, w, h), images)
    for event, value in walk(picture):
        if isinstance(value, int):  # a shape
            out.append(writer.shape(value))
        elif event == "open":
            out.append(writer.open(value))
        else:
            out.append("</g>\n")
    out.append("</svg>\n")
    return "".join(out)


def _ring_outlines(picture: Picture, tolerance: float) -> tuple[Subpath | None, ...]:
    """Lines and cubics of every ``path`` ring: a ring's own curves where the picture has
    them (directly mapped, :mod:`skeletal.deform.cubic_map`), else fitted to its polyline
    within ``tolerance``."""
    curves = picture.curves
    fitted = fit_picture_rings(picture, tolerance,
                               None if curves is None else curves.has)
    if curves is None or not curves.has.any():
        return fitted
    out = list(fitted)
    kinds = [s.kind for s in picture.shapes]
    owner = picture.ring_shape()
    for r in np.flatnonzero(curves.has):
        ctrl, line = curves.segments(int(r))
        if kinds[owner[r]] == "path" and len(ctrl):
            out[r] = Subpath(ctrl[0, 0], np.where(line, LINE, CUBIC), ctrl[:, 1:],
                             bool(picture.ring_closed[r]))
    return tuple(out)


class _Writer:
    """Elements of one picture's shapes and layers; ids numbered in writing order."""

    def __init__(self, picture: Picture, fitted, fmt: _Formatter, box,
                 images: ImageCache | None = None):
        self.picture, self.fitted, self.fmt, self.box = picture, fitted, fmt, box
        self.extras = extras(picture)
        self.count = 0
        self._images = images

    def images(self) -> ImageCache:
        """The image cache of this picture's raster images (made on first use)."""
        if self._images is None:
            from skeletal.render.texture import ImageCache  # loads skia: only for images

            self._images = ImageCache()
        return self._images

    def ident(self, kind: str) -> str:
        self.count += 1
        return f"skeletal-{kind}-{self.count}"

    def path_data(self, s: int) -> str:
        picture, fmt = self.picture, self.fmt
        info = picture.shapes[s]
        if self.fitted is None and info.kind != "points":
            return _shape_polyline_data(picture, s, fmt)
        first = int(picture.shape_offsets[s])
        rings = [(k, r, c) for k, (r, c) in enumerate(picture.rings_of(s), first) if len(r)]
        if not rings:
            return ""
        if info.kind == "points":
            return _dots_data(np.concatenate([r for _, r, _ in rings]), info.radius, fmt)
        if self.fitted is not None:
            return _fitted_data([self.fitted[k] for k, _, _ in rings], fmt)
        return _polyline_data([(r, c) for _, r, c in rings], fmt)

    def shape(self, s: int) -> str:
        picture = self.picture
        info = picture.shapes[s]
        if info.kind == "image":  # an image is its own paint: fill/stroke do not apply
            return (_image_element(picture, s, self.fmt, self.images())
                    if info.style.opacity > 0 else "")
        if not info.style.visible:
            return ""
        d = self.path_data(s)
        if not d:
            return ""
        style = info.style
        if isinstance(style.fill, MeshPaint):
            return self.mesh_paint(s, d)
        defs, fill = self.paint_server(style.fill)
        defs2, stroke = self.paint_server(style.stroke)
        return f'{defs}{defs2}<path d="{d}"{_style_attributes(style, fill, stroke)}/>\n'

    def paint_server(self, paint) -> tuple[str, str | None]:
        """Definitions and the paint attribute value for a gradient (``None`` otherwise)."""
        if isinstance(paint, MeshPaint):  # a hairline stroke: its mean affine map
            paint = paint.gradient.transformed(_mean_map(paint))
        if not isinstance(paint, Gradient):
            return "", None
        ident = self.ident("gradient")
        return f"<defs>{_gradient_element(paint, ident)}</defs>\n", f"url(#{ident})"

    def mesh_paint(self, s: int, d: str) -> str:
        """A bent gradient: its warped raster embedded, clipped by the shape's path
        (:func:`skeletal.render.texture.gradient_image`, at ``MIN_DENSITY`` pixels per
        page unit at least)."""
        from skeletal.render.texture import MIN_DENSITY, gradient_image, mesh_raster  # skia

        style = self.picture.shapes[s].style
        assert isinstance(style.fill, MeshPaint)  # :meth:`shape` sends only these here
        image, (x, y, w, h) = mesh_raster(gradient_image(style.fill, MIN_DENSITY))
        data = image.encodeToData()
        out = []
        if data is not None:
            href = "data:image/png;base64," + base64.b64encode(bytes(data)).decode("ascii")
            ident, fmt = self.ident("clip"), self.fmt
            rule = ""
            if style.fill_rule != "nonzero":
                rule = f' clip-rule="{_escape(style.fill_rule)}"'

            extra = f' opacity="{_number(style.opacity)}"' if style.opacity != 1.0 else ""
            out.append(
                f'<defs><clipPath id="{ident}"><path d="{d}"{rule}/></clipPath></defs>\n'
                f'<image xmlns:xlink="http://www.w3.org/1999/xlink" x="{fmt.join([x])}" '
                f'y="{fmt.join([y])}" width="{fmt.join([w])}" height="{fmt.join([h])}" '
                f'preserveAspectRatio="none" clip-path="url(#{ident})"{extra} '
                f'xlink:href="{href}"/>\n')
        if style.stroke is not None:
            defs, stroke = self.paint_server(style.stroke)
            kept = style.with_(fill=None)
            out.append(f'{defs}<path d="{d}"{_style_attributes(kept, None, stroke)}/>\n')
        return "".join(out)

    def open(self, layer: Layer) -> str:
        """``<defs>`` of the layer's clip, mask and blur, then its opening ``<g>``."""
        fmt = self.fmt
        x, y, w, h = self.box
        defs, attrs = [], []
        if layer.blurred:
            pad = 3.0 * max(layer.blur)
            region = [x - pad, y - pad, w + 2 * pad, h + 2 * pad]
            ident = self.ident("blur")
            defs.append(f'<filter id="{ident}" filterUnits="userSpaceOnUse" '
                        f'{_region(region, fmt)}><feGaussianBlur stdDeviation="'
                        f'{_number(layer.blur[0])} {_number(layer.blur[1])}"/></filter>')
            attrs.append(f' filter="url(#{ident})"')
        clip = self.extras.clip_of(layer)
        if clip:
            ident = self.ident("clip")
            paths = []
            for s in clip:
                rule = self.picture.shapes[s].style.fill_rule
                extra = f' clip-rule="{_escape(rule)}"' if rule != "nonzero" else ""
                paths.append(f'<path d="{self.path_data(s)}"{extra}/>')
            defs.append(f'<clipPath id="{ident}" clipPathUnits="userSpaceOnUse">'
                        f'{"".join(paths)}</clipPath>')
            attrs.append(f' clip-path="url(#{ident})"')
        mask = self.extras.mask_of(layer)
        if mask:
            ident = self.ident("mask")
            body = "".join(self.shape(s) for s in mask)
            defs.append(f'<mask id="{ident}" maskUnits="userSpaceOnUse" '
                        f'{_region([x, y, w, h], fmt)}>\n{body}</mask>')
            attrs.append(f' mask="url(#{ident})"')
        if layer.opacity != 1.0:
            attrs.append(f' opacity="{_number(layer.opacity)}"')
        head = f"<defs>{''.join(defs)}</defs>\n" if defs else ""
        return f"{head}<g{''.join(attrs)}>\n"


def _region(box, fmt: _Formatter) -> str:
    x, y, w, h = box
    return (f'x="{fmt.join([x])}" y="{fmt.join([y])}" width="{fmt.join([w])}" '
            f'height="{fmt.join([h])}"')


def _mean_map(paint: MeshPaint) -> np.ndarray:
    """The least-squares affine map (2×3) from a mesh's source to its page vertices."""
    src = np.column_stack([paint.source, np.ones(len(paint.source))])
    m, *_ = np.linalg.lstsq(src, paint.vertices, rcond=None)
    return m.T


def _gradient_element(gradient: Gradient, ident: str) -> str:
    """A ``<linearGradient>`` or ``<radialGradient>`` in user space."""
    matrix = " ".join(strip_number(f"{v:.12g}") for v in gradient.matrix)
    names = ("x1", "y1", "x2", "y2") if gradient.kind == "linear" else (
        "cx", "cy", "r", "fx", "fy", "fr")
    geometry = " ".join(f'{k}="{_number(v)}"' for k, v in zip(names, gradient.geometry,
                                                              strict=True))
    stops = []
    for offset, r, g, b, a in gradient.stops:
        hexa = "#{:02x}{:02x}{:02x}".format(*(round(255 * min(1.0, max(0.0, c)))
                                              for c in (r, g, b)))
        extra = f' stop-opacity="{_number(a)}"' if a < 1.0 else ""
        stops.append(f'<stop offset="{_number(offset)}" stop-color="{hexa}"{extra}/>')
    tag = "linearGradient" if gradient.kind == "linear" else "radialGradient"
    spread = f' spreadMethod="{gradient.spread}"' if gradient.spread != "pad" else ""
    return (f'<{tag} id="{ident}" gradientUnits="userSpaceOnUse" {geometry} '
            f'gradientTransform="matrix({matrix})"{spread}>{"".join(stops)}</{tag}>')


def _image_element(picture: Picture, shape: int, fmt: _Formatter, images: ImageCache) -> str:
    """SVG for an ``image`` shape: its (warped) image once, as a PNG ``data:`` URL.

    The mesh is drawn into one raster covering the outline's bounding box
    (:func:`skeletal.render.texture.mesh_raster`: its resolution follows the
    image's own on the page, capped at ``MAX_RASTER_SIDE`` pixels a side),
    placed as an ``<image>`` clipped to the outline. Shapes without pixels
    write nothing.
    """
    from skeletal.render.texture import mesh_of, mesh_raster  # loads skia: only for images

    mesh = mesh_of(picture, shape)
    if mesh is None:
        return ""
    image, (x, y, w, h) = mesh_raster(mesh, images)
    data = image.encodeToData()
    if data is None:
        return ""
    href = "data:image/png;base64," + base64.b64encode(bytes(data)).decode("ascii")
    ident = f"skeletal-image-{shape}"
    outline = _polyline_data([(mesh.vertices[mesh.outline], True)], fmt)
    opacity = picture.shapes[shape].style.opacity
    extra = f' opacity="{_number(opacity)}"' if opacity != 1.0 else ""
    return (
        f'<defs><clipPath id="{ident}"><path d="{outline}"/></clipPath></defs>\n'
        f'<image xmlns:xlink="http://www.w3.org/1999/xlink" x="{fmt.join([x])}" '
        f'y="{fmt.join([y])}" width="{fmt.join([w])}" height="{fmt.join([h])}" '
        f'preserveAspectRatio="none" clip-path="url(#{ident})"{extra} xlink:href="{href}"/>\n'
    )


# -- geometry -------------------------------------------------------------------


def _fitted_data(subpaths: list[Subpath], fmt: _Formatter) -> str:
    """Path data of fitted subpaths (a closed one drops a final straight segment for ``Z``),
    all numbers formatted in one call; a run of lines or cubics shares its command letter."""
    values, prefix, suffix = [], [], []
    for sp in subpaths:
        kinds, ctrl = sp.kinds, sp.ctrl
        if sp.closed and len(kinds) and kinds[-1] == LINE:
            kinds, ctrl = kinds[:-1], ctrl[:-1]
        line = kinds == LINE
        counts = np.where(line, 2, 6)
        nums = np.empty(2 + int(counts.sum()))
        nums[:2] = sp.start
        at = 2 + np.cumsum(counts) - counts
        cubic = np.flatnonzero(~line)
        nums[at[cubic][:, None] + np.arange(6)] = ctrl[cubic].reshape(-1, 6)
        lines = np.flatnonzero(line)
        nums[at[lines][:, None] + np.arange(2)] = ctrl[lines, 2]
        pre = np.zeros(len(nums), np.uint8)
        pre[0] = ord("M")
        run = np.ones(len(kinds), bool)
        run[1:] = kinds[1:] != kinds[:-1]
        pre[at[run]] = np.where(line[run], ord("L"), ord("C"))
        suf = np.zeros(len(nums), np.uint8)
        if sp.closed:
            suf[-1] = ord("Z")
        values.append(nums)
        prefix.append(pre)
        suffix.append(suf)
    return fmt.join(np.concatenate(values), np.concatenate(prefix), np.concatenate(suffix))


def _polyline_data(rings: list[tuple[np.ndarray, bool]], fmt: _Formatter) -> str:
    """``M`` with implicit line-tos through every vertex (``Z`` if closed), ring after ring."""
    values = np.concatenate([r.ravel() for r, _ in rings])
    sizes = np.array([2 * len(r) for r, _ in rings])
    ends = np.cumsum(sizes)
    prefix = np.zeros(len(values), np.uint8)
    prefix[ends - sizes] = ord("M")
    suffix = np.zeros(len(values), np.uint8)
    closed = np.array([c for _, c in rings], bool)
    suffix[ends[closed] - 1] = ord("Z")
    return fmt.join(values, prefix, suffix)


def _shape_polyline_data(picture: Picture, s: int, fmt: _Formatter) -> str:
    """:func:`_polyline_data` of shape ``s``'s rings, straight from the picture's arrays
    (its rings are consecutive; empty ones write nothing)."""
    r0, r1 = picture.shape_offsets[s], picture.shape_offsets[s + 1]
    offsets = picture.ring_offsets[r0:r1 + 1]
    values = picture.coords[offsets[0]:offsets[-1]].ravel()
    if not len(values):
        return ""
    starts, ends = 2 * (offsets[:-1] - offsets[0]), 2 * (offsets[1:] - offsets[0])
    used = ends > starts
    prefix = np.zeros(len(values), np.uint8)
    prefix[starts[used]] = ord("M")
    suffix = np.zeros(len(values), np.uint8)
    suffix[ends[used & picture.ring_closed[r0:r1]] - 1] = ord("Z")
    return fmt.join(values, prefix, suffix)


def _dots_data(centres: np.ndarray, radius: float, fmt: _Formatter) -> str:
    if not radius > 0 or not len(centres):
        return ""
    if len(centres) <= MAX_ROUND_DOTS:
        r = fmt.join([radius, radius])
        arc = f"a{r} 0 1 0 "
        d2 = fmt.join([2 * radius, 0.0])
        m2 = fmt.join([-2 * radius, 0.0])
        starts = centres - [radius, 0.0]
        return "".join(f"M{p}{arc}{d2}{arc}{m2}Z" for p in fmt.pairs(starts))
    side = 2.0 * radius * _SQUARE_SIDE
    sv, nv = fmt.join([side]), fmt.join([-side])
    tail = f"h{sv}v{sv}h{nv}Z"
    return "".join(f"M{p}{tail}" for p in fmt.pairs(centres - side / 2.0))


# -- style ------------------------------------------------------------------------


def _style_attributes(style: Style, fill: str | None = None, stroke: str | None = None) -> str:
    """Style attributes; ``fill``/``stroke`` are paint-server references replacing the
    style's gradients."""
    out = [f' fill="{fill}"' if fill else _paint("fill", style.fill)]
    if style.fill is not None and style.fill_rule != "nonzero":
        out.append(f' fill-rule="{_escape(style.fill_rule)}"')
    if style.stroke is not None:
        out.append(f' stroke="{stroke}"' if stroke else _paint("stroke", style.stroke))
        if style.dash and style.stroke_mode == "hairline":
            out.append(f' stroke-dasharray="{" ".join(_number(v) for v in style.dash)}"')
            if style.dash_offset:
                out.append(f' stroke-dashoffset="{_number(style.dash_offset)}"')
        out.append(f' stroke-width="{_number(style.stroke_width)}"')
        out.append(f' stroke-linejoin="{Joint(style.stroke_linejoin).svg}"')
        out.append(f' stroke-linecap="{_escape(style.stroke_linecap)}"')
        if style.stroke_linejoin == Joint.MITRE and style.stroke_miterlimit != MITRE_LIMIT:
            out.append(f' stroke-miterlimit="{_number(style.stroke_miterlimit)}"')
    if style.opacity != 1.0:
        out.append(f' opacity="{_number(style.opacity)}"')
    return "".join(out)


def _paint(name: str, colour: Paint) -> str:
    """``name="…"`` (and ``name-opacity`` for a translucent colour); ``none`` for no
    paint (gradients are written as paint servers, not here)."""
    if not isinstance(colour, str):
        return f' {name}="none"'
    try:
        r, g, b, a = parse_colour(colour)
    except InputError:
        return f' {name}="{_escape(colour)}"'
    hexa = "#{:02x}{:02x}{:02x}".format(*(round(c * 255) for c in (r, g, b)))
    if a >= 1.0:
        return f' {name}="{hexa}"'
    return f' {name}="{hexa}" {name}-opacity="{_number(a)}"'


def _escape(value: str) -> str:
    """An attribute value safe inside double quotes (characters XML forbids dropped)."""
    value = _XML_INVALID.sub("", str(value))
    return (
        value.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
        .replace('"', "&quot;")
    )


def _number(v: float) -> str:
    """A style number: shortest repr that reads back the same float."""
    return strip_number(repr(float(v)))


# -- numbers ------------------------------------------------------------------------


class _Formatter:
    """Coordinates with the fewest fixed decimals keeping rounding within ``tolerance/10``
    (:mod:`skeletal.render.numbers`): a point moves by at most ``√2/2·10^-d`` when both
    coordinates are rounded to ``d`` decimals, and a cubic by at most as much as its
    control points."""

    def __init__(self, tolerance: float):
        self.decimals = decimals_for(tolerance)

    def strings(self, values) -> list[str]:
        v = np.asarray(values, dtype=np.float64).ravel()
        return self._split(v, np.full(len(v), _NEWLINE, np.uint8))

    def join(self, values, prefix=None, suffix=None) -> str:
        """Numbers separated by a space only where the next one needs it; ``prefix``/``suffix``
        bytes (e.g. command letters, 0 for none) go before/after single numbers."""
        return format_numbers(values, self.decimals, prefix, suffix)

    def pairs(self, points: np.ndarray) -> list[str]:
        """``"x y"`` (compacted) for every row of ``points`` ``(n, 2)``."""
        v = np.asarray(points, dtype=np.float64).ravel()
        suffix = np.zeros(len(v), np.uint8)
        suffix[1::2] = _NEWLINE
        return self._split(v, suffix)

    def _split(self, v: np.ndarray, suffix: np.ndarray) -> list[str]:
        return format_numbers(v, self.decimals, None, suffix).split("\n")[:-1] if len(v) else []
