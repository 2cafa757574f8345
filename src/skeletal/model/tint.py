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

from skeletal.model.colour import parse_colour
from skeletal.model.paint import Paint, paint_colours
from skeletal.model.picture import Picture

#: Rec. 709 luma weights of R, G and B.
LUMA = np.array([0.2126, 0.7152, 0.0722])


def tint_rgba(rgba, key) -> np.ndarray:
    """Tinted ``(..., 4)`` floats in 0..1 of ``rgba`` ``(..., 4)`` by ``key`` ``(4,)``."""
    rgba = np.asarray(rgba, dtype=np.float64)
    key = np.asarray(key, dtype=np.float64)
    y = rgba[..., :3] @ LUMA
    rgb = key[:3] + (1.0 - key[:3]) * y[..., None]
    return np.concatenate([rgb, rgba[..., 3:4] * key[3]], axis=-1)


def tint_colour(colour: str | None, key: str) -> str | None:
    """The CSS colour ``colour`` (or ``None``: no paint) tinted by ``key``."""
    if colour is None:
        return None
    if not isinstance(colour, str):  # a gradient: every stop tinted
        k = parse_colour(key)
        return paint_colours(colour, lambda c: tuple(float(v) for v in tint_rgba(c, k)))
    out = tint_rgba(parse_colour(colour), parse_colour(key))
    levels = np.rint(np.clip(out, 0.0, 1.0) * 255).astype(int)
    text = "#" + "".join(f"{v:02x}" for v in levels[:3])
    return text if levels[3] == 255 else text + f"{levels[3]:02x}"


def tint_paint(paint: Paint, key: str) -> Paint:
    """A fill or stroke paint (a colour, a gradient or ``None``) tinted by ``key``."""
    if paint is None or isinstance(paint, str):
        return tint_colour(paint, key)
    k = parse_colour(key)
    return paint_colours(paint, lambda rgba: tuple(float(v) for v in tint_rgba(rgba, k)))


def tint_pixels(pixels: np.ndarray, key: str) -> np.ndarray:
    """RGBA ``uint8`` ``(h, w, 4)`` pixels (not premultiplied) tinted by ``key``."""
    out = tint_rgba(pixels / 255.0, parse_colour(key))
    return np.rint(np.clip(out, 0.0, 1.0) * 255).astype(np.uint8)


def tinted(picture: Picture, key: str) -> Picture:
    """``picture`` with every fill, stroke and image tinted by ``key``."""
    shapes = []
    for info in picture.shapes:
        style = info.style.with_(fill=tint_paint(info.style.fill, key),
                                 stroke=tint_paint(info.style.stroke, key))
        image = info.image
        if image is not None and getattr(image, "pixels", None) is not None:
            image = dataclasses.replace(image, pixels=tint_pixels(image.pixels, key))
        shapes.append(dataclasses.replace(info, style=style, image=image))
    return picture.with_shapes(shapes)
