"""Tints (DESIGN §8), as Illustrator's "Tints" colourisation of a brush.

Every colour becomes a tint of the key colour by its luminance: black gives
the key colour, white stays white, and in between a channel is
``key + (1 − key)·Y`` with ``Y = 0.2126·R + 0.7152·G + 0.0722·B`` (the
Rec. 709 luma of the sRGB-encoded channels, each 0..1). Alpha is the source's
times the key's. Colours are written as ``#rrggbb`` (``#rrggbbaa`` when
translucent), each channel rounded to the nearest of 256 levels; gradient
stops and image pixels are tinted the same way.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import numpy.typing as npt

from skeletal.model.colour import RGBA, parse_colour
from skeletal.model.paint import ColourChange, Paint, paint_colours
from skeletal.model.picture import Picture

#: Rec. 709 luma weights of R, G and B.
LUMA = np.array([0.2126, 0.7152, 0.0722])


def tint_rgba(rgba: npt.ArrayLike, key: npt.ArrayLike) -> np.ndarray:
    """Tinted ``(..., 4)`` floats in 0..1 of ``rgba`` ``(..., 4)`` by ``key`` ``(4,)``."""
    c = np.asarray(rgba, dtype=np.float64)
    k = np.asarray(key, dtype=np.float64)
    y = c[..., :3] @ LUMA
    rgb = k[:3] + (1.0 - k[:3]) * y[..., None]
    return np.concatenate([rgb, c[..., 3:4] * k[3]], axis=-1)


def _tint_change(key: RGBA) -> ColourChange:
    """The colour change of :func:`paint_colours` tinting by ``key``."""
    def change(rgba: RGBA) -> RGBA:
        r, g, b, a = (float(v) for v in tint_rgba(rgba, key))
        return r, g, b, a
    return change


def tint_colour(colour: Paint, key: str) -> Paint:
    """The CSS colour ``colour`` (or ``None``: no paint) tinted by ``key``."""
    if colour is None:
        return None
    if not isinstance(colour, str):  # a gradient: every stop tinted
        return paint_colours(colour, _tint_change(parse_colour(key)))
    out = tint_rgba(parse_colour(colour), parse_colour(key))
    levels = np.rint(np.clip(out, 0.0, 1.0) * 255).astype(int)
    text = "#" + "".join(f"{v:02x}" for v in levels[:3])
    return text if levels[3] == 255 else text + f"{levels[3]:02x}"


def tint_paint(paint: Paint, key: str) -> Paint:
    """A fill or stroke paint (a colour, a gradient or ``None``) tinted by ``key``."""
    if paint is None or isinstance(paint, str):
        return tint_colour(paint, key)
    return paint_colours(paint, _tint_change(parse_colour(key)))


def tint_pixels(pixels: np.ndarray, key: str) -> np.ndarray:
    """RGBA ``uint8`` ``(h, w, 4)`` pixels (not premultiplied) tinted by ``key``."""
    out = tint_rgba(pixels / 255.0, parse_colour(key))
    tinted: np.ndarray = np.rint(np.clip(out, 0.0, 1.0) * 255).astype(np.uint8)
    return tinted


def tinted(picture: Picture, key: str) -> Picture:
    """``picture`` with every fill, stroke and image tinted by ``key``."""
    shapes = []
    for info in picture.shapes:
        style = info.style.with_(fill=tint_paint(info.style.fill, key),
                                 stroke=tint_paint(info.style.stroke, key))
        image = info.image
        if image is not None and image.pixels is not None:
            image = dataclasses.replace(image, pixels=tint_pixels(image.pixels, key))
        shapes.append(dataclasses.replace(info, style=style, image=image))
    return Picture(picture.coords, picture.ring_offsets, picture.ring_closed,
                   picture.shape_offsets, tuple(shapes), picture.anchors)
