"""One page-framing rule for SVG, PNG and PDF (:mod:`skeletal.render.page`).

The same picture, without a canvas, is framed identically in all three
formats: the SVG (drawn by resvg), the PNG and the PDF (drawn by pdftoppm)
have the same size and put the ink in the same place; and the page holds the
whole of every stroke's paint, mitre tips and square caps included.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
import shapely
from tests.pixels import decode_png, ink_box, mismatch, needs_pdftoppm, pdf_pixels, resvg_pixels

from skeletal.api import framed
from skeletal.model.picture import Picture, ShapeInfo
from skeletal.model.style import Style
from skeletal.render.page import MARGIN, page_of, paint_reach
from skeletal.render.raster import render_pdf, render_png
from skeletal.render.svg import picture_to_svg

WIDE = 12.0  # stroke width of the spiky polyline


def spiky(joint: str, miterlimit: float, cap: str = "butt") -> Picture:
    """An open zigzag with sharp turns, stroked wide, and a filled square."""
    zig = np.array([[40.0, 160.0], [90.0, 40.0], [140.0, 160.0], [190.0, 60.0], [215.0, 150.0]])
    square = np.array([[240.0, 60.0], [300.0, 60.0], [300.0, 120.0], [240.0, 120.0]])
    stroked = Style(fill=None, stroke="black", stroke_width=WIDE, stroke_linejoin=joint,
                    stroke_miterlimit=miterlimit, stroke_linecap=cap)
    return Picture.build([(ShapeInfo("path", stroked), [(zig, False)]),
                          (ShapeInfo("path", Style(fill="#202020")), [(square, True)])])


CASES = [("mitre", 10.0, "butt"), ("mitre", 1.5, "square"), ("round", 4.0, "round"),
         ("bevel", 4.0, "square")]


@pytest.mark.parametrize(("joint", "limit", "cap"), CASES)
def test_page_holds_the_exact_stroke_area(joint, limit, cap):
    """The page contains shapely's buffer of the line (joins and caps as SVG draws them,
    mitres within the limit), plus the margin."""
    pic = spiky(joint, limit, cap)
    page = page_of(pic)
    zig = pic.ring(0)
    style = {"mitre": "mitre", "round": "round", "bevel": "bevel"}[joint]
    caps = {"butt": "flat", "square": "square", "round": "round"}[cap]
    area = shapely.LineString(zig).buffer(WIDE / 2, cap_style=caps, join_style=style,
                                          mitre_limit=limit, quad_segs=64)
    x0, y0, x1, y1 = area.bounds
    assert page.x <= x0 and page.y <= y0
    assert page.x + page.width >= x1 and page.y + page.height >= y1
    # and no larger than the bounds, the paint reach and the margin
    lo, hi = pic.bounds()[:2], pic.bounds()[2:]
    side = max(hi - lo) + 2 * paint_reach(pic.shapes[0].style)
    assert page.width <= side * (1 + 2 * MARGIN) + 1e-9


@pytest.mark.parametrize(("joint", "limit", "cap"), CASES)
def test_svg_png_and_pdf_frame_a_picture_identically(joint, limit, cap, tmp_path):
    pic = spiky(joint, limit, cap)
    page = page_of(pic)
    png = decode_png(render_png(pic))
    h, w = png.shape[:2]
    assert (w, h) == (math.ceil(page.width - 1e-9), math.ceil(page.height - 1e-9))
    svg = picture_to_svg(pic)
    box = re.search(r'viewBox="([^"]+)"', svg).group(1).split()
    np.testing.assert_allclose([float(v) for v in box], page.box, atol=0.01)
    drawn = resvg_pixels(svg, w, h)
    # resvg fits the viewBox to whole pixels; PNG pixels are page units: compare in page
    # units. Thin tips of caps and joins put the 50 % ink edge up to ~1.5 px apart in two
    # anti-aliasing rasterisers; a framing difference moves everything by the margin
    # (≈ 6 px here) or a paint reach (6 to 60 px).
    stretch = np.array([page.width / w, page.height / h] * 2)
    assert np.abs(np.array(ink_box(drawn)) * stretch - ink_box(png)).max() <= 1.5
    assert mismatch(drawn, png) < 0.08
    assert ink_box(png)[0] > 0 and ink_box(png)[2] < w - 1  # nothing cut at the edges
    assert ink_box(png)[1] > 0 and ink_box(png)[3] < h - 1


@needs_pdftoppm
@pytest.mark.parametrize(("joint", "limit", "cap"), CASES[:2])
def test_pdf_frames_like_png(joint, limit, cap, tmp_path):
    pic = spiky(joint, limit, cap)
    png = decode_png(render_png(pic))
    page = pdf_pixels(render_pdf(pic), tmp_path)
    assert abs(page.shape[0] - png.shape[0]) <= 1 and abs(page.shape[1] - png.shape[1]) <= 1
    h, w = min(page.shape[0], png.shape[0]), min(page.shape[1], png.shape[1])
    assert np.abs(np.array(ink_box(page[:h, :w])) - ink_box(png[:h, :w])).max() <= 1.5
    assert mismatch(page[:h, :w], png[:h, :w]) < 0.08


def test_a_canvas_is_the_page_in_every_format(tmp_path):
    pic = spiky("mitre", 4.0)
    canvas = {"width": 320, "height": 200, "background": "white"}
    assert page_of(pic, canvas).box == (0.0, 0.0, 320.0, 200.0)
    png = decode_png(render_png(pic, canvas))
    assert png.shape[:2] == (200, 320)
    svg = picture_to_svg(pic, canvas)
    assert 'viewBox="0 0 320 200"' in svg
    assert mismatch(resvg_pixels(svg, 320, 200), png) < 0.08


def test_framed_moves_the_page_to_the_origin():
    pic = spiky("mitre", 10.0)
    moved, canvas = framed(pic, margin=0.05)
    page = page_of(pic, margin=0.05)
    assert canvas == {"width": page.width, "height": page.height}
    np.testing.assert_allclose(moved.coords, pic.coords - [page.x, page.y])
    assert page_of(moved, canvas).box == (0.0, 0.0, page.width, page.height)


def test_mitre_reach_counts_only_for_mitre_joins():
    assert paint_reach(Style(stroke="black", stroke_width=2, stroke_miterlimit=10)) == 10
    assert paint_reach(Style(stroke="black", stroke_width=2, stroke_linejoin="round",
                             stroke_miterlimit=10)) == 1
    assert paint_reach(Style(stroke="black", stroke_width=2, stroke_linejoin="bevel",
                             stroke_linecap="square")) == pytest.approx(math.sqrt(2))
    assert paint_reach(Style(stroke=None, stroke_width=2)) == 0
