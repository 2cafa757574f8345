"""Gradients and dashes through bending, against closed forms.

A band ``0 ≤ x ≤ 100``, ``|y| ≤ 10`` on the backbone ``(0,0)→(100,0)``, applied
at its own width along the upper half of the circle of radius 100 about
``(150, 150)`` (from ``(50, 150)``, clockwise on the page): a flesh point at
``(x, y)`` lands at angle ``φ = π·x/100`` from the start and radius ``100 − y``
(the normal of DESIGN §2 points to the centre). So the page point ``p``
comes from ``x = 100·φ(p)/π`` with ``φ = atan2(c.y − p.y, c.x − p.x)``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import resvg_py
import skia

from skeletal.deform.apply import apply
from skeletal.geometry.dash import dash_polyline
from skeletal.geometry.svgpath import parse_path
from skeletal.model import Application, PathShape, Stroke, Style
from skeletal.model.paint import Gradient, MeshPaint
from skeletal.render.raster import render_png
from skeletal.render.svg import picture_to_svg

RED, BLUE = (1.0, 0.1, 0.0, 1.0), (0.0, 0.3, 1.0, 1.0)
CENTRE = np.array([150.0, 150.0])
HALF_CIRCLE = "M50 150A100 100 0 0 1 250 150"
CANVAS = {"width": 300, "height": 200, "background": "#ffffff"}


def _pixels(png: bytes) -> np.ndarray:
    image = skia.Image.MakeFromEncoded(skia.Data.MakeWithCopy(png))
    return image.toarray(colorType=skia.kRGBA_8888_ColorType).astype(np.float64)


def _band_stroke(fill) -> Stroke:
    band = PathShape(parse_path("M0 -10H100V10H0Z"), Style(fill=fill))
    return Stroke.create([[0, 0], [100, 0]], [band], thickness=20)


def _gradient() -> Gradient:
    return Gradient("linear", (0.0, 0.0, 100.0, 0.0), ((0.0, *RED), (1.0, *BLUE)))


def _samples(scale: float):
    """Pixel centres well inside the bent band, with the source ``x`` of each."""
    rng = np.random.default_rng(3)
    phi = rng.uniform(0.05, math.pi - 0.05, 400)
    rho = rng.uniform(93.0, 107.0, 400)
    p = CENTRE + rho[:, None] * np.column_stack([-np.cos(phi), -np.sin(phi)])
    ij = np.floor(p * scale).astype(int)
    centre = (ij + 0.5) / scale
    d = CENTRE - centre
    x = 100.0 * np.arctan2(d[:, 1], d[:, 0]) / math.pi
    return ij, x


def test_bent_linear_gradient_matches_the_gradient_at_source_points():
    pic = apply(Application(_band_stroke(_gradient()), parse_path(HALF_CIRCLE)[0], width=20))
    assert isinstance(pic.shapes[0].style.fill, MeshPaint)
    scale = 2.0
    img = _pixels(render_png(pic, CANVAS, scale=scale))
    ij, x = _samples(scale)
    t = np.clip(x / 100.0, 0.0, 1.0)[:, None]
    want = 255.0 * ((1 - t) * np.array(RED[:3]) + t * np.array(BLUE[:3]))
    got = img[ij[:, 1], ij[:, 0], :3]
    assert np.abs(got - want).max() <= 3.0


def test_bent_gradient_in_svg_matches_within_the_stated_error():
    pic = apply(Application(_band_stroke(_gradient()), parse_path(HALF_CIRCLE)[0], width=20))
    svg = picture_to_svg(pic, CANVAS)
    img = _pixels(bytes(resvg_py.svg_to_bytes(svg_string=svg, zoom=2.0)))
    ij, x = _samples(2.0)
    t = np.clip(x / 100.0, 0.0, 1.0)[:, None]
    want = 255.0 * ((1 - t) * np.array(RED[:3]) + t * np.array(BLUE[:3]))
    got = img[ij[:, 1], ij[:, 0], :3]
    assert np.abs(got - want).max() <= 4.0


def test_straight_application_keeps_an_exact_gradient():
    pic = apply(Application(_band_stroke(_gradient()), parse_path("M20 40L260 100")[0],
                            width=30))
    fill = pic.shapes[0].style.fill
    assert isinstance(fill, Gradient)
    # the gradient's ends follow the affine map of the application
    a, b, c, d, e, f = fill.matrix
    m = np.array([[a, c, e], [b, d, f]])
    ends = np.array([[0.0, 0.0, 1.0], [100.0, 0.0, 1.0]]) @ m.T
    np.testing.assert_allclose(ends, [[20, 40], [260, 100]], atol=1e-9)


@pytest.mark.parametrize("pattern, offset", [((6.0, 4.0), 0.0), ((5.0, 3.0, 1.0), 2.5)])
def test_dashes_bend_with_their_arc_length(pattern, offset):
    line = PathShape(parse_path("M0 0H100"), Style(fill=None, stroke="black", stroke_width=1.0,
                                                  dash=pattern, dash_offset=offset))
    stroke = Stroke.create([[0, 0], [100, 0]], [line], thickness=20)
    pic = apply(Application(stroke, parse_path(HALF_CIRCLE)[0], width=20, tolerance=0.01))
    pieces = dash_polyline(np.array([[0.0, 0.0], [100.0, 0.0]]), False, pattern, offset)
    want = sorted(float(p[-1, 0] - p[0, 0]) * math.pi for p in pieces)  # s/b = π
    got = []
    for ring, _ in pic.rings_of(0):
        d = CENTRE - ring
        phi = np.unwrap(np.arctan2(d[:, 1], d[:, 0]))
        got.append(float(phi.max() - phi.min()) * 100.0)  # along the centre line
    assert len(got) == len(want)
    np.testing.assert_allclose(sorted(got), want, atol=0.05)


def test_dash_pieces_against_shapely():
    shapely = pytest.importorskip("shapely")
    from shapely.ops import substring

    pts = np.array([[0, 0], [30, 0], [30, 40], [70, 10]], dtype=np.float64)
    line = shapely.LineString(pts)
    pieces = dash_polyline(pts, False, (7.0, 3.0), 4.0)
    starts = [max(0.0, k * 10.0 - 4.0) for k in range(int(line.length // 10) + 2)]
    expected = []
    for k in range(len(starts)):
        a, b = k * 10.0 - 4.0, k * 10.0 + 3.0
        a, b = max(a, 0.0), min(b, line.length)
        if b > a or (b == a and a < line.length):
            expected.append(substring(line, a, b))
    assert len(pieces) == len(expected)
    for got, want in zip(pieces, expected, strict=True):
        assert abs(shapely.LineString(got).length - want.length) < 1e-9
        assert shapely.LineString(got).hausdorff_distance(want) < 1e-9


def test_dash_patterns_that_draw_solid():
    pts = np.array([[0.0, 0.0], [10.0, 0.0]])
    for pattern in [(), (0.0, 0.0), (-1.0, 2.0), (float("nan"),)]:
        assert [p.tolist() for p in dash_polyline(pts, False, pattern)] == [pts.tolist()]


def test_too_many_dashes_are_refused():
    from skeletal.errors import InputError

    with pytest.raises(InputError, match="dashes"):
        dash_polyline(np.array([[0.0, 0.0], [1e9, 0.0]]), False, (1.0, 1.0))


def test_blur_follows_the_local_scale():
    from skeletal.model.paint import Layer

    layer = Layer(1.0, (2.0, 2.0))
    shape = PathShape(parse_path("M0 -10H100V10H0Z"), Style(fill="black", layers=(layer,)))
    stroke = Stroke.create([[0, 0], [100, 0]], [shape], thickness=20)
    pic = apply(Application(stroke, parse_path("M0 0L300 0")[0], width=60))  # 3× both ways
    (out,) = pic.shapes[0].style.layers
    assert out is not layer
    np.testing.assert_allclose(out.blur, (6.0, 6.0), rtol=1e-9)


def test_tiles_get_layers_of_their_own():
    from skeletal.model.paint import Layer

    layer = Layer(0.5)
    shapes = [PathShape(parse_path("M0 -10H100V10H0Z"), Style(fill="black", layers=(layer,)))]
    stroke = Stroke.create([[0, 0], [100, 0]], shapes, thickness=20)
    pic = apply(Application(stroke, parse_path("M0 0H400")[0], width=20, mode="tile"))
    layers = [s.style.layers[0] for s in pic.shapes]
    assert len(layers) == 4 and len({id(g) for g in layers}) == 4
    assert all(g.opacity == 0.5 for g in layers)


@pytest.mark.skipif(__import__("shutil").which("pdftoppm") is None,
                    reason="pdftoppm (Debian package poppler-utils) is not installed")
def test_bent_gradient_in_pdf_matches_the_gradient_at_source_points(tmp_path):
    import subprocess

    from skeletal.render.raster import render_pdf

    pic = apply(Application(_band_stroke(_gradient()), parse_path(HALF_CIRCLE)[0], width=20))
    (tmp_path / "band.pdf").write_bytes(render_pdf(pic, CANVAS, scale=2.0))
    subprocess.run(["pdftoppm", "-png", "-r", "72", "-singlefile", str(tmp_path / "band.pdf"),
                    str(tmp_path / "band")], check=True, capture_output=True)
    img = _pixels((tmp_path / "band.png").read_bytes())
    ij, x = _samples(2.0)
    t = np.clip(x / 100.0, 0.0, 1.0)[:, None]
    want = 255.0 * ((1 - t) * np.array(RED[:3]) + t * np.array(BLUE[:3]))
    assert np.abs(img[ij[:, 1], ij[:, 0], :3] - want).max() <= 3.0
