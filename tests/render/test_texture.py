"""Warped images drawn through their meshes, against skia's own affine drawing,
poppler (PDF) and resvg (SVG)."""

from __future__ import annotations

import re
import shutil
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import resvg_py
import skia

from skeletal.deform.apply import apply
from skeletal.geometry.path_input import to_subpath
from skeletal.model import Application, Stroke
from skeletal.model.picture import Picture, ShapeInfo
from skeletal.model.shapes import ImageShape
from skeletal.model.style import Style
from skeletal.model.warped_image import WarpedImage
from skeletal.render.raster import render_pdf, render_png
from skeletal.render.svg import picture_to_svg
from skeletal.render.texture import MAX_RASTER_SIDE, mesh_of, mesh_raster

BACKBONE = ((0.0, 0.0), (100.0, 0.0))
GREEN = "#00ff00"  # background: no image below has any green
W, H = 300, 200
CANVAS = {"width": W, "height": H, "background": GREEN}
SAMPLING = skia.SamplingOptions(skia.FilterMode.kLinear, skia.MipmapMode.kLinear)


def decode(png: bytes) -> np.ndarray:
    image = skia.Image.MakeFromEncoded(skia.Data.MakeWithCopy(png))
    assert image is not None
    rgba = image.toarray(colorType=skia.kRGBA_8888_ColorType, alphaType=skia.kUnpremul_AlphaType)
    return rgba.astype(np.float64)


def checker(h, w, square, a=(220, 0, 40, 255), b=(40, 0, 160, 255)):
    """Two colours without green, so a background pixel (or a blend with one) shows."""
    y, x = np.mgrid[:h, :w]
    on = ((x // square + y // square) % 2 == 0)[..., None]
    return np.where(on, np.array(a, np.uint8), np.array(b, np.uint8)).astype(np.uint8)


def stripes(h, w):
    """1-px black and white stripes across the image's width (along the path)."""
    rgba = np.zeros((h, w, 4), np.uint8)
    rgba[:, ::2, :3] = 255
    rgba[..., 3] = 255
    return rgba


def applied(px, path, width, rect=(0.0, -12.5, 100.0, 25.0), **kw) -> Picture:
    stroke = Stroke.create(BACKBONE, [ImageShape(px, *rect)])
    return apply(Application(stroke, to_subpath(path), width=width, **kw))


def inside_mask(picture: Picture, erode: float, scale: float = 1.0,
                grow: bool = False) -> np.ndarray:
    """Pixels wholly inside every image's outline and at least ``erode`` px from it
    (``grow``: pixels inside or less than ``erode`` px outside, even partly)."""
    surface = skia.Surface(int(W * scale), int(H * scale))
    c = surface.getCanvas()
    c.clear(skia.ColorBLACK)
    c.scale(scale, scale)
    fill = skia.Paint(AntiAlias=True, Color=skia.ColorWHITE)
    edge = skia.Paint(AntiAlias=True, Color=skia.ColorWHITE if grow else skia.ColorBLACK,
                      Style=skia.Paint.kStroke_Style, StrokeWidth=2 * erode / scale)
    for s in range(picture.shape_count):
        path = skia.Path()
        for ring, _ in picture.rings_of(s):
            path.addPoly([skia.Point(*p) for p in ring.tolist()], True)
        c.drawPath(path, fill)
        c.drawPath(path, edge)
    level = surface.makeImageSnapshot().toarray()[..., 0]
    return level > 0 if grow else level == 255


# -- a straight path is an affine warp --------------------------------------------------
#
# Along a straight path at constant width the application is the affine map
# texture → page, so our PNG must equal skia filling the same anti-aliased
# outline with the image under that exact matrix (a clamped image shader, the
# same filtering). Measured: mean difference 0.009 levels; inside the outline no
# pixel off by more than 1; on the outline up to 7 (we scale a layer by the
# edge coverage, the reference blends through a clip: the coverage is rounded
# to 8 bits at different steps). Limits: mean < 0.05, inside within 2 levels,
# on the edge within 12. Moving the path by a fifth of a pixel is measured at
# a mean of 0.2 or more: well past the limit.

AFFINE_MEAN = 0.05
AFFINE_MAX = 2
EDGE_MAX = 12


def affine_reference(px, matrix, outline) -> np.ndarray:
    surface = skia.Surface(W, H)
    c = surface.getCanvas()
    c.clear(skia.Color(0, 255, 0))
    path = skia.Path()
    path.addPoly([skia.Point(*q) for q in outline.tolist()], True)
    c.clipPath(path, skia.ClipOp.kIntersect, True)
    image = skia.Image.fromarray(np.ascontiguousarray(px), colorType=skia.kRGBA_8888_ColorType)
    paint = skia.Paint()
    paint.setShader(image.makeShader(skia.TileMode.kClamp, skia.TileMode.kClamp, SAMPLING,
                                     matrix))
    c.drawPaint(paint)
    return decode(bytes(surface.makeImageSnapshot().encodeToData()))


@pytest.mark.parametrize(("h", "w", "width"), [(16, 64, 40.0), (200, 800, 30.0)],
                         ids=["magnified", "minified"])
def test_straight_path_equals_the_exact_affine_warp(h, w, width):
    px = checker(h, w, max(2, w // 16))
    p0, p1 = np.array([40.0, 150.0]), np.array([260.0, 60.0])
    pic = applied(px, f"M {p0[0]} {p0[1]} L {p1[0]} {p1[1]}", width)
    # texture (u, v) → page: along the path by u/w of its length, across by (v/h − ½)·width
    length = float(np.hypot(*(p1 - p0)))
    T = (p1 - p0) / length
    N = np.array([-T[1], T[0]])
    a, b, e = T * length / w, N * width / h, p0 - N * width / 2
    matrix = skia.Matrix.MakeAll(a[0], b[0], e[0], a[1], b[1], e[1], 0, 0, 1)
    theirs = affine_reference(px, matrix, pic.ring(0))
    diff = np.abs(decode(render_png(pic, CANVAS)) - theirs)
    assert diff.mean() < AFFINE_MEAN and diff.max() <= EDGE_MAX
    assert diff[inside_mask(pic, 1.0)].max() <= AFFINE_MAX
    moved = applied(px, f"M {p0[0] + 0.2 * T[0]} {p0[1] + 0.2 * T[1]} "
                        f"L {p1[0] + 0.2 * T[0]} {p1[1] + 0.2 * T[1]}", width)
    assert np.abs(decode(render_png(moved, CANVAS)) - theirs).mean() > 2 * AFFINE_MEAN


# -- no seams -------------------------------------------------------------------------

CURVES = {
    "arc": ("M 40 170 A 110 110 0 0 1 260 170", 50.0, {}),
    "zigzag round": ("M 20 150 L 90 40 L 160 150 L 230 40 L 280 120", 36.0,
                     {"joint": "round"}),
    "zigzag mitre": ("M 20 150 L 90 40 L 160 150 L 230 40 L 280 120", 30.0, {}),
    "s-curve tapered": ("M 20 100 C 100 -40 200 240 280 100", 60.0,
                        {"width_profile": [[0, 0.2], [0.5, 1], [1, 0.3]]}),
}


@pytest.mark.parametrize("scale", [1.0, 2.5])
@pytest.mark.parametrize("texels", [(16, 64), (400, 1600)], ids=["magnified", "minified"])
@pytest.mark.parametrize("name", sorted(CURVES))
def test_no_background_inside_the_outline(name, texels, scale):
    """Every pixel 1.5 px inside the deformed outline is image only: the image has no
    green at all, so any background showing through a seam (even 1/255 of it) is seen."""
    path, width, kw = CURVES[name]
    h, w = texels
    pic = applied(checker(h, w, max(1, w // 32)), path, width, **kw)
    rgba = decode(render_png(pic, CANVAS, scale=scale))
    mask = inside_mask(pic, 1.5, scale)
    assert mask.sum() > 1000
    assert rgba[..., 1][mask].max() == 0


def test_outline_edge_is_antialiased_without_a_halo():
    """Pixels on the outline blend image and background by coverage: no pixel there is
    darker or brighter than the mix of the two (a missing bleed would show background)."""
    px = checker(16, 64, 64, a=(200, 0, 0, 255), b=(200, 0, 0, 255))  # one flat red
    pic = applied(px, "M 40 170 A 110 110 0 0 1 260 170", 50.0)
    rgba = decode(render_png(pic, CANVAS))
    # green + red = 255 · (1 − c) + 200 · c · (255/200) … i.e. G/255 + R/200 = 1
    total = rgba[..., 1] / 255 + rgba[..., 0] / 200
    assert np.abs(total - 1).max() < 0.02


def test_translucent_image_is_painted_once_everywhere():
    """Triangles tile the page without overlap: a uniform half-transparent image comes out
    uniform inside (a doubled seam would be more opaque)."""
    px = np.zeros((16, 64, 4), np.uint8)
    px[...] = (255, 0, 0, 128)
    pic = applied(px, CURVES["zigzag round"][0], 36.0, joint="round")
    rgba = decode(render_png(pic, CANVAS))
    inside = rgba[inside_mask(pic, 1.5)]
    assert np.ptp(inside[:, 0]) <= 1 and np.ptp(inside[:, 1]) <= 1


def test_opacity_is_applied_once_to_the_whole_image():
    px = np.zeros((16, 64, 4), np.uint8)
    px[...] = (255, 0, 0, 255)
    stroke = Stroke.create(BACKBONE, [ImageShape(px, 0.0, -12.5, 100.0, 25.0,
                                                 style=Style(opacity=0.5))])
    pic = apply(Application(stroke, to_subpath(CURVES["arc"][0]), width=50.0))
    rgba = decode(render_png(pic, CANVAS))
    inside = rgba[inside_mask(pic, 1.5)]
    # alpha ½ is 127 or 128 of 255 in 8 bits: within 2 levels of an exact half
    np.testing.assert_allclose(inside[:, :3].mean(axis=0), [127.5, 127.5, 0], atol=2.0)
    assert np.ptp(inside[:, 0]) <= 1


# -- filtering --------------------------------------------------------------------------
#
# 1-px black/white stripes shown 5× smaller must average to mid grey. Linear
# mipmapping gives a flat field: measured standard deviation 0.0–0.7 levels
# and mean 127–128. Without mipmaps (bilinear only) the same drawing aliases
# into bands: standard deviation 60 or more, checked below so that the oracle is
# known to see the difference. Limits: |mean − 127.5| < 6 and deviation < 8.


def _grey_stats(pic, rgba):
    mask = inside_mask(pic, 1.5)
    grey = rgba[..., 0][mask]
    return grey.mean(), grey.std()


@pytest.mark.parametrize("path", ["M 30 100 L 270 100", "M 40 170 A 110 110 0 0 1 260 170"],
                         ids=["straight", "arc"])
def test_fine_stripes_minified_five_times_average_to_grey(path):
    # path lengths 240 and ~345 units; 5 texels per unit along the path
    length = 240.0 if path.endswith("100") else np.pi * 110
    w = int(round(5 * length))
    pic = applied(stripes(50, w), path, 10.0)
    mean, std = _grey_stats(pic, decode(render_png(pic, CANVAS)))
    assert abs(mean - 127.5) < 6 and std < 8


def test_the_stripe_oracle_sees_aliasing():
    """The same minified stripes drawn bilinear without mipmaps are banded."""
    pic = applied(stripes(50, 1200), "M 30 100 L 270 100", 10.0)
    mesh = mesh_of(pic, 0)
    surface = skia.Surface(W, H)
    c = surface.getCanvas()
    c.clear(skia.Color(0, 255, 0))
    image = skia.Image.fromarray(np.ascontiguousarray(mesh.pixels),
                                 colorType=skia.kRGBA_8888_ColorType)
    c.concat(skia.Matrix.MakeAll(240 / 1200, 0, 30, 0, 10 / 50, 95, 0, 0, 1))
    c.drawImage(image, 0, 0, skia.SamplingOptions(skia.FilterMode.kLinear), None)
    _, std = _grey_stats(pic, decode(bytes(surface.makeImageSnapshot().encodeToData())))
    assert std > 30


# -- other outputs -----------------------------------------------------------------------
#
# PDF and SVG embed one raster of the warped image that poppler and resvg then
# resample with their own filters; the pixels differ only along the texture's
# edges and the outline. Measured for this scene: PDF mean 0.58 levels, no pixel
# off by more than 96; SVG mean 0.11, none off by 96. Limits as for vector
# shapes (tests/render/test_raster.py): mean < 1.0, at most 20 pixels off by
# more than 96. The same scene with the texture one texel out of place is
# measured at mean 6.0 with 3,348 pixels off by more than 96: clearly caught.

MEAN_LIMIT = 1.0
BIG_LEVEL = 96
BIG_BUDGET = 20
SCENE = ("M 20 180 C 20 20 280 20 280 180", 40.0)
SOFT = dict(a=(240, 220, 200, 255), b=(200, 30, 30, 255))


def _scene(px):
    path, width = SCENE
    return applied(px, path, width, joint="round")


def _looks_same(a, b):
    d = np.abs(a - b)
    return d.mean() < MEAN_LIMIT and int((d.max(axis=2) > BIG_LEVEL).sum()) <= BIG_BUDGET


def test_comparison_catches_a_texture_one_texel_off():
    px = checker(16, 64, 4, **SOFT)
    ours = decode(render_png(_scene(px), CANVAS))
    off = decode(render_png(_scene(np.roll(px, 1, axis=1)), CANVAS))
    assert not _looks_same(ours, off)


@pytest.mark.skipif(shutil.which("pdftoppm") is None,
                    reason="pdftoppm (Debian package poppler-utils) is not installed")
def test_pdf_matches_png(tmp_path):
    pic = _scene(checker(16, 64, 4, **SOFT))
    (tmp_path / "a.pdf").write_bytes(render_pdf(pic, CANVAS))
    subprocess.run(["pdftoppm", "-png", "-r", "72", "-singlefile", str(tmp_path / "a.pdf"),
                    str(tmp_path / "page")], check=True, capture_output=True, timeout=60)
    page = decode((tmp_path / "page.png").read_bytes())
    png = decode(render_png(pic, CANVAS))
    assert page.shape == png.shape
    assert _looks_same(page, png)


def test_svg_matches_png():
    pic = _scene(checker(16, 64, 4, **SOFT))
    svg = picture_to_svg(pic, CANVAS)
    theirs = decode(resvg_py.svg_to_bytes(svg_string=svg))
    assert _looks_same(decode(render_png(pic, CANVAS)), theirs)


def test_svg_embeds_each_image_once_clipped_to_its_outline():
    pic = Picture.concat([_scene(checker(16, 64, 4, **SOFT)),
                          applied(checker(8, 8, 2), "M 20 20 L 120 20", 20.0)])
    root = ET.fromstring(picture_to_svg(pic, CANVAS))
    ns = "{http://www.w3.org/2000/svg}"
    images = root.findall(f".//{ns}image")
    assert len(images) == 2
    for image in images:
        href = image.get("{http://www.w3.org/1999/xlink}href")
        assert href.startswith("data:image/png;base64,")
        ident = re.fullmatch(r"url\(#(.+)\)", image.get("clip-path")).group(1)
        clip = root.find(f".//{ns}clipPath[@id='{ident}']")
        assert clip is not None and clip.find(f"{ns}path") is not None


def test_raster_for_vector_output_is_capped():
    """A huge image squeezed onto a big page area does not make a raster past the cap."""
    px = np.zeros((64, 64, 4), np.uint8)
    px[..., 3] = 255
    big = WarpedImage(px, [[0, 0], [1e5, 0], [1e5, 1e4], [0, 1e4]],
                      [[0, 0], [64, 0], [64, 64], [0, 64]], [[0, 1, 2], [0, 2, 3]], [0, 1, 2, 3])
    image, (x, y, w, h) = mesh_raster(big)
    assert max(image.width(), image.height()) <= MAX_RASTER_SIDE + 8
    assert w >= 1e5 and h >= 1e4


# -- plain and moved images ------------------------------------------------------------------


def test_plain_image_on_the_page_fills_its_rectangle():
    px = checker(8, 16, 4)
    pic = Picture.build([(ShapeInfo("image", Style(), image=ImageShape(px, 50, 40, 160, 80)),
                          [(np.array([[50, 40], [210, 40], [210, 120], [50, 120.0]]), True)])])
    ours = decode(render_png(pic, CANVAS))
    surface = skia.Surface(W, H)
    c = surface.getCanvas()
    c.clear(skia.Color(0, 255, 0))
    image = skia.Image.fromarray(np.ascontiguousarray(px), colorType=skia.kRGBA_8888_ColorType)
    c.drawImageRect(image, skia.Rect.MakeXYWH(50, 40, 160, 80), SAMPLING)
    theirs = decode(bytes(surface.makeImageSnapshot().encodeToData()))
    diff = np.abs(ours - theirs)
    assert diff.mean() < AFFINE_MEAN and diff.max() <= EDGE_MAX


def test_a_transformed_picture_moves_its_images():
    pic = applied(checker(16, 64, 4), CURVES["arc"][0], 50.0)
    m = np.array([[0.5, 0.0, 20.0], [0.0, 0.5, 30.0]])
    moved = decode(render_png(pic.transformed(m), CANVAS))
    mask = inside_mask(pic.transformed(m), 1.5)
    assert mask.sum() > 500 and moved[..., 1][mask].max() == 0
    assert (moved[..., 1][~inside_mask(pic.transformed(m), 1.0, grow=True)] == 255).all()


def test_shapes_without_pixels_draw_nothing():
    ring = np.array([[10, 10], [50, 10], [50, 50], [10, 50.0]])
    pic = Picture.build([(ShapeInfo("image", Style(), image=None), [(ring, True)])])
    assert mesh_of(pic, 0) is None
    assert (decode(render_png(pic, CANVAS))[..., 1] == 255).all()
    assert "<image" not in picture_to_svg(pic, CANVAS)
