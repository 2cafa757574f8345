"""Every CSS colour form reads the same in a JSON document and in an SVG stroke.

Expected values are worked out from CSS Color 4 by hand (hsl through its
closed form ``C = (1 − |2L − 1|)·S``, ``m = L − C/2``). ``tests/data/drawings/
colours.svg`` draws one square per form in this order; the same forms as
fills of a JSON document's polygons must give the same pixels.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import skia

from skeletal import api
from skeletal.deform.apply import apply
from skeletal.geometry.path import Subpath
from skeletal.io.document import parse_document
from skeletal.io.svg_import import load_svg_stroke, parse_svg_stroke
from skeletal.model import Application
from skeletal.model.colour import parse_colour
from skeletal.render.raster import render_png

DATA = Path(__file__).parent.parent / "data" / "drawings"
CANVAS = {"width": 240, "height": 124, "background": "#ffffff"}
FORMS = [
    ("rebeccapurple", (102, 51, 153, 255)),
    ("Teal", (0, 128, 128, 255)),
    ("#f80", (255, 136, 0, 255)),
    ("#f808", (255, 136, 0, 136)),
    ("#12ab9c", (18, 171, 156, 255)),
    ("#12ab9c80", (18, 171, 156, 128)),
    ("rgb(255, 128, 0)", (255, 128, 0, 255)),
    ("rgb(255 128 0)", (255, 128, 0, 255)),
    ("rgb(100%, 50%, 0%)", (255, 127.5, 0, 255)),
    ("rgb(1.5, 2, 3)", (1.5, 2, 3, 255)),
    ("rgba(10, 200, 30, 0.5)", (10, 200, 30, 127.5)),
    ("rgb(10 200 30 / 50%)", (10, 200, 30, 127.5)),
    ("hsl(120, 100%, 50%)", (0, 255, 0, 255)),
    ("hsl(120 100% 50%)", (0, 255, 0, 255)),
    ("hsla(240, 100%, 50%, 0.25)", (0, 0, 255, 63.75)),
    ("hsl(0.5turn 60% 40% / 0.7)", (0.16 * 255, 0.64 * 255, 0.64 * 255, 0.7 * 255)),
    ("transparent", (0, 0, 0, 0)),
    ("currentColor", None),  # SVG: the group's color; JSON: black, color's initial value
]
GROUP_COLOR = (0.81 * 255, 0.09 * 255, 0.81 * 255, 255)  # hsl(300 80% 45%)


def _centres():
    return [(27 + (k % 6) * 38, 27 + (k // 6) * 38) for k in range(len(FORMS))]


def _pixels(png: bytes) -> np.ndarray:
    image = skia.Image.MakeFromEncoded(skia.Data.MakeWithCopy(png))
    return image.toarray(colorType=skia.kRGBA_8888_ColorType).astype(np.float64)


def _expected(k: int, svg: bool) -> np.ndarray:
    want = FORMS[k][1]
    if want is None:
        want = GROUP_COLOR if svg else (0, 0, 0, 255)
    rgba = np.array(want, dtype=np.float64)
    a = rgba[3] / 255.0
    return rgba[:3] * a + 255.0 * (1 - a)  # over the white background


@pytest.mark.parametrize("k", range(len(FORMS)))
def test_parser_reads_every_form(k):
    text, want = FORMS[k]
    got = np.array(parse_colour(text)) * 255
    want = (0, 0, 0, 255) if want is None else want
    np.testing.assert_allclose(got, want, atol=1e-6)


def test_json_and_svg_draw_every_form_alike():
    items = [{"type": "polygon", "points": [[x - 17, y - 17], [x + 17, y - 17], [x + 17, y + 17],
                                             [x - 17, y + 17]], "fill": text}
             for (x, y), (text, _) in zip(_centres(), FORMS, strict=True)]
    doc = parse_document({"skeletal": 1, "canvas": CANVAS, "strokes": {}, "items": items})
    from_json = _pixels(api.render_bytes(doc, ".png"))
    stroke = load_svg_stroke(DATA / "colours.svg")
    pic = apply(Application(stroke, Subpath.polyline(stroke.backbone), width=stroke.thickness))
    from_svg = _pixels(render_png(pic, CANVAS))
    for k, (x, y) in enumerate(_centres()):
        np.testing.assert_allclose(from_json[y, x, :3], _expected(k, False), atol=1.0,
                                   err_msg=f"JSON {FORMS[k][0]}")
        np.testing.assert_allclose(from_svg[y, x, :3], _expected(k, True), atol=1.0,
                                   err_msg=f"SVG {FORMS[k][0]}")


def test_current_color_follows_color_inheritance_in_svg():
    body = ('<g color="red"><rect width="4" height="4" fill="currentColor" stroke="none"/>'
            '<g style="color: #00f"><rect x="5" width="4" height="4" fill="currentColor"/>'
            '</g></g>')
    svg = f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 4">{body}</svg>'
    stroke = parse_svg_stroke(svg.encode(), "test.svg")
    assert [s.style.fill for s in stroke.shapes] == ["#ff0000", "#0000ff"]
