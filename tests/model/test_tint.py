"""Tints (DESIGN §8): colours become tints of the key colour by luminance."""

from __future__ import annotations

import numpy as np
import pytest

from skeletal import Application, Stroke, apply
from skeletal.errors import InputError
from skeletal.geometry.path import Subpath
from skeletal.model import PathShape
from skeletal.model.style import Style
from skeletal.model.tint import tint_colour, tint_pixels


def expected(hex_in: str, key: str, alpha: float = 1.0) -> str:
    """Tint written out by hand: Rec. 709 luma of the encoded channels, then
    key + (1 - key)·Y per channel, rounded to 8 bits."""
    r, g, b = (int(hex_in[i:i + 2], 16) / 255 for i in (1, 3, 5))
    y = 0.2126 * r + 0.7152 * g + 0.0722 * b
    kr, kg, kb = (int(key[i:i + 2], 16) / 255 for i in (1, 3, 5))
    out = "#" + "".join(f"{round(255 * (k + (1 - k) * y)):02x}" for k in (kr, kg, kb))
    return out if alpha == 1 else out + f"{round(255 * alpha):02x}"


SOURCES = ["#000000", "#ffffff", "#ff0000", "#00ff00", "#0000ff", "#7a5530", "#c0392b",
           "#95a5a6", "#123456"]


@pytest.mark.parametrize("key", ["#336699", "#e67e22", "#000000"])
def test_output_colours_are_the_predicted_tints(key):
    shapes = [PathShape((Subpath.polyline([[i * 10, -5], [i * 10 + 8, -5], [i * 10 + 8, 5]],
                                          True),), Style(fill=c, stroke=c, stroke_mode="hairline"))
              for i, c in enumerate(SOURCES)]
    stroke = Stroke.create([[0, 0], [100, 0]], shapes)
    pic = apply(Application(stroke, "M 0 0 C 30 -20 60 20 100 0", tint=key))
    assert [s.style.fill for s in pic.shapes] == [expected(c, key) for c in SOURCES]
    assert [s.style.stroke for s in pic.shapes] == [expected(c, key) for c in SOURCES]
    # black becomes the key colour and white stays white
    assert pic.shapes[0].style.fill == key and pic.shapes[1].style.fill == "#ffffff"


def test_named_and_translucent_colours():
    assert tint_colour("red", "#336699") == expected("#ff0000", "#336699")
    assert tint_colour("rgba(255, 0, 0, 0.5)", "#336699") == expected("#ff0000", "#336699",
                                                                         128 / 255)
    assert tint_colour(None, "#336699") is None


def test_pixels_are_tinted_alike():
    px = np.array([[[0, 0, 0, 255], [255, 255, 255, 255], [255, 0, 0, 128]]], np.uint8)
    out = tint_pixels(px, "#336699")
    for i, c in enumerate(["#000000", "#ffffff", "#ff0000"]):
        e = expected(c, "#336699")
        assert tuple(out[0, i, :3]) == tuple(int(e[k:k + 2], 16) for k in (1, 3, 5))
    assert list(out[0, :, 3]) == [255, 255, 128]


def test_bad_tint():
    stroke = Stroke.create([[0, 0], [10, 0]],
                           [PathShape((Subpath.polyline([[0, -1], [10, -1], [10, 1]], True),))])
    with pytest.raises(InputError, match="tint"):
        Application(stroke, "M 0 0 L 10 0", tint="bleu")
    with pytest.raises(InputError, match="tint"):
        Application(stroke, "M 0 0 L 10 0", tint=3)


def test_gradient_stops_are_tinted():
    from skeletal.model.paint import Gradient
    from skeletal.model.tint import tint_paint

    g = Gradient("linear", (0, 0, 1, 0), ((0.0, 1.0, 0.0, 0.0, 1.0), (1.0, 1.0, 1.0, 1.0, 0.5)))
    out = tint_paint(g, "#336699")
    r, gg, b = (int("336699"[i:i + 2], 16) / 255 for i in (0, 2, 4))
    y = 0.2126
    assert out.stops[0][1:] == pytest.approx((r + (1 - r) * y, gg + (1 - gg) * y,
                                              b + (1 - b) * y, 1.0))
    assert out.stops[1][1:] == pytest.approx((1.0, 1.0, 1.0, 0.5))
