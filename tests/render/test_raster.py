"""PNG/PDF output, checked against an independent renderer (resvg) and poppler."""

from __future__ import annotations

import shutil
import subprocess

import numpy as np
import pytest
import resvg_py
import skia

from skeletal.errors import InputError
from skeletal.model.picture import Picture, ShapeInfo
from skeletal.model.style import Style
from skeletal.render.raster import MANY_POINTS, draw, render_pdf, render_png

# Two renderings "look the same" when both hold:
#
# 1. The mean absolute difference per channel over the whole image (0..255
#    scale) is below MEAN_LIMIT. Correct anti-aliasing rasterisers disagree
#    only on the partial coverage of pixels an edge crosses — a few levels
#    there, on a few percent of the pixels — so the mean stays small:
#    measured at most 0.5 for these scenes (the densest is the dot cloud,
#    whose boundary is thousands of tiny arcs). 1.0 leaves twice that. A wrong
#    colour, opacity rule or fill rule shifts whole regions and moves the
#    mean by 10 or more.
# 2. At most BIG_BUDGET pixels differ by more than BIG_LEVEL in some channel.
#    An edge pixel's coverage differs by well under half a pixel between two
#    rasterisers (measured: never over 96 levels here), while a wrong join,
#    cap, mitre limit or dot radius makes a patch of pixels change by almost
#    the full range (100 or more such pixels even for the smallest mistake
#    tried, a mitre limit of 4 instead of 1.2 on one square). The mean alone
#    would miss those: they cover too little of the image.
MEAN_LIMIT = 1.0
BIG_LEVEL = 96
BIG_BUDGET = 20

W, H = 200, 150
CANVAS = {"width": W, "height": H, "background": "white"}


def decode(png: bytes) -> np.ndarray:
    """``(h, w, 4)`` float RGBA, unpremultiplied, 0..255."""
    # skia decodes lazily: hand it its own copy of the bytes
    image = skia.Image.MakeFromEncoded(skia.Data.MakeWithCopy(png))
    assert image is not None
    rgba = image.toarray(colorType=skia.kRGBA_8888_ColorType, alphaType=skia.kUnpremul_AlphaType)
    return rgba.astype(np.float64)


def mean_diff(a: np.ndarray, b: np.ndarray) -> float:
    assert a.shape == b.shape
    return float(np.abs(a - b).mean())


def big_diffs(a: np.ndarray, b: np.ndarray) -> int:
    assert a.shape == b.shape
    return int((np.abs(a - b).max(axis=2) > BIG_LEVEL).sum())


def assert_looks_same(a: np.ndarray, b: np.ndarray) -> None:
    assert mean_diff(a, b) < MEAN_LIMIT
    assert big_diffs(a, b) <= BIG_BUDGET


def looks_clearly_different(a: np.ndarray, b: np.ndarray) -> bool:
    return mean_diff(a, b) > 3 * MEAN_LIMIT or big_diffs(a, b) > 3 * BIG_BUDGET


# -- scenes: (style, [(ring, closed), ...]) for paths, (style, points, radius) for dots ------


def star(cx, cy, r, n=5, step=2):
    """A self-intersecting star polygon ``{n/step}``."""
    k = np.arange(n) * step
    a = -np.pi / 2 + 2 * np.pi * k / n
    return np.column_stack([cx + r * np.cos(a), cy + r * np.sin(a)])


def rect(x, y, w, h, ccw=False):
    r = np.array([[x, y], [x + w, y], [x + w, y + h], [x, y + h]], float)
    return r[::-1] if ccw else r


def zigzag(x, y, dx, dy, n):
    return np.array([[x + i * dx, y + (dy if i % 2 else 0)] for i in range(n)], float)


RNG = np.random.default_rng(7)


def jittered_grid(nx, ny, spacing, jitter, origin):
    """A grid ``spacing`` apart, each dot moved by up to ``jitter`` along each axis."""
    gx, gy = np.meshgrid(np.arange(nx), np.arange(ny))
    grid = np.column_stack([gx.ravel(), gy.ravel()]) * spacing + origin
    return grid + RNG.uniform(-jitter, jitter, grid.shape)


def cloud(n, cx, cy, rx, ry):
    """``n`` dots spread evenly over an ellipse."""
    rho, phi = np.sqrt(RNG.random(n)), 2 * np.pi * RNG.random(n)
    return np.column_stack([cx + rx * rho * np.cos(phi), cy + ry * rho * np.sin(phi)])


SCENES = {
    "evenodd_holes": [
        (
            "path",
            Style(fill="#3366cc", fill_rule="evenodd"),
            [(rect(15, 15, 90, 90), True), (rect(35, 35, 50, 50), True)],
        ),
        ("path", Style(fill="darkgreen", fill_rule="evenodd"), [(star(150, 70, 45), True)]),
    ],
    "nonzero_holes": [
        (
            "path",
            Style(fill="#3366cc"),
            [(rect(15, 15, 90, 90), True), (rect(35, 35, 50, 50, ccw=True), True)],
        ),
        (
            "path",
            Style(fill="tomato"),
            [(rect(15, 112, 50, 32), True), (rect(25, 120, 30, 16), True)],
        ),
        ("path", Style(fill="darkgreen"), [(star(150, 70, 45), True)]),
    ],
    "strokes_and_joins": [
        # mitre at the wide corners; the spike exceeds the limit 4 and is bevelled
        (
            "path",
            Style(fill=None, stroke="black", stroke_width=12),
            [(np.array([[12, 45], [45, 15], [78, 45], [88, 10], [98, 45]], float), False)],
        ),
        (
            "path",
            Style(
                fill=None,
                stroke="navy",
                stroke_width=16,
                stroke_linejoin="round",
                stroke_linecap="round",
            ),
            [(zigzag(15, 70, 25, 25, 5), False)],
        ),
        (
            "path",
            Style(
                fill=None,
                stroke="crimson",
                stroke_width=16,
                stroke_linejoin="bevel",
                stroke_linecap="square",
            ),
            [(zigzag(15, 112, 25, 25, 5), False)],
        ),
        (
            "path",
            Style(fill="gold", stroke="purple", stroke_width=8, stroke_miterlimit=10),
            [(np.array([[128, 15], [190, 32], [135, 55]], float), True)],
        ),
        (
            "path",
            Style(fill=None, stroke="teal", stroke_width=14, stroke_miterlimit=1.2),
            [(rect(145, 85, 40, 45), True)],
        ),
    ],
    "opacity": [
        (
            "path",
            Style(fill="#ff0000", stroke="blue", stroke_width=12, opacity=0.5),
            [(rect(20, 20, 70, 60), True)],
        ),
        ("path", Style(fill="green", opacity=0.6), [(rect(60, 50, 70, 60), True)]),
        (
            "path",
            Style(fill=None, stroke="#0000ff80", stroke_width=14),
            [(np.array([[10, 140], [190, 10]], float), False)],
        ),
        ("path", Style(fill="rgba(255, 128, 0, 0.6)", opacity=0.5), [(star(155, 100, 38), True)]),
    ],
    "points": [
        ("points", Style(fill="black"), RNG.random((60, 2)) * [80, 110] + [10, 10], 2.5),
        (
            "points",
            Style(fill="darkorange", opacity=0.5),
            RNG.random((60, 2)) * [80, 110] + [105, 10],
            4.0,
        ),
        ("points", Style(fill="#00000080"), RNG.random((30, 2)) * [180, 10] + [10, 132], 1.5),
    ],
    # the fast regime (at least MANY_POINTS dots): a dense cloud, one translucent union
    "dot_cloud": [
        (
            "points",
            Style(fill="rgba(75, 0, 130, 0.8)", opacity=0.7),
            cloud(12_000, 100, 75, 70, 55),
            2.5,
        ),
    ],
}


def picture_of(scene) -> Picture:
    parts = []
    for item in scene:
        if item[0] == "path":
            _, style, rings = item
            parts.append((ShapeInfo("path", style), rings))
        else:
            _, style, pts, radius = item
            parts.append((ShapeInfo("points", style, radius=radius), [(pts, False)]))
    return Picture.build(parts)


def _paint_attrs(style: Style) -> str:
    attrs = [f'fill="{style.fill or "none"}"', f'fill-rule="{style.fill_rule}"']
    if style.stroke:
        attrs += [
            f'stroke="{style.stroke}"',
            f'stroke-width="{style.stroke_width}"',
            f'stroke-linejoin="{style.stroke_linejoin}"',
            f'stroke-linecap="{style.stroke_linecap}"',
            f'stroke-miterlimit="{style.stroke_miterlimit}"',
        ]
    if style.opacity != 1:
        attrs.append(f'opacity="{style.opacity}"')
    return " ".join(attrs)


def svg_of(scene, width=W, height=H, background="white") -> str:
    """The same scene as plain SVG: one <path> per shape; a dot set is one path of circles."""
    body = [f'<rect width="100%" height="100%" fill="{background}"/>'] if background else []
    for item in scene:
        if item[0] == "path":
            _, style, rings = item
            d = " ".join(
                "M " + " L ".join(f"{x:.6f} {y:.6f}" for x, y in ring) + (" Z" if closed else "")
                for ring, closed in rings
            )
            body.append(f'<path d="{d}" {_paint_attrs(style)}/>')
        else:
            _, style, pts, radius = item
            d = " ".join(
                f"M {x - radius:.6f} {y:.6f} a {radius} {radius} 0 1 0 {2 * radius} 0 "
                f"a {radius} {radius} 0 1 0 {-2 * radius} 0 Z"
                for x, y in pts
            )
            body.append(f'<path d="{d}" {_paint_attrs(style)}/>')
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
        f'viewBox="0 0 {width} {height}">{"".join(body)}</svg>'
    )


def resvg(svg: str, zoom: float | None = None) -> np.ndarray:
    return decode(resvg_py.svg_to_bytes(svg_string=svg, zoom=zoom))


# -- PNG against resvg ----------------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(SCENES))
def test_png_matches_resvg(name):
    scene = SCENES[name]
    ours = decode(render_png(picture_of(scene), CANVAS))
    theirs = resvg(svg_of(scene))
    assert ours.shape == (H, W, 4)
    assert (ours[..., 3] == 255).all()
    assert_looks_same(ours, theirs)


def test_scaled_png_matches_zoomed_resvg():
    scene = SCENES["strokes_and_joins"]
    ours = decode(render_png(picture_of(scene), CANVAS, scale=2.0))
    theirs = resvg(svg_of(scene), zoom=2.0)
    assert ours.shape == (2 * H, 2 * W, 4)
    assert_looks_same(ours, theirs)


def _restyled(scene, **changes):
    return [(item[0], item[1].with_(**changes), *item[2:]) for item in scene]


@pytest.mark.parametrize(
    ("name", "changes"),
    [
        ("evenodd_holes", {"fill_rule": "nonzero"}),
        ("nonzero_holes", {"fill_rule": "evenodd"}),
        ("strokes_and_joins", {"stroke_linejoin": "round"}),
        ("strokes_and_joins", {"stroke_linecap": "butt"}),
        ("strokes_and_joins", {"stroke_miterlimit": 4.0}),
        ("opacity", {"opacity": 1.0}),
        ("points", {"opacity": 1.0}),
        ("dot_cloud", {"opacity": 1.0}),
    ],
)
def test_comparison_tells_mistakes_apart(name, changes):
    scene = SCENES[name]
    ours = decode(render_png(picture_of(scene), CANVAS))
    wrong = resvg(svg_of(_restyled(scene, **changes)))
    assert looks_clearly_different(ours, wrong)


def test_comparison_tells_dot_radius_apart():
    scene = SCENES["points"]
    bigger = [(k, s, p, r + 0.5) for k, s, p, r in scene]
    ours = decode(render_png(picture_of(scene), CANVAS))
    assert looks_clearly_different(ours, resvg(svg_of(bigger)))


@pytest.mark.parametrize("extra", [0, MANY_POINTS], ids=["precise", "fast"])
@pytest.mark.parametrize("fill", ["rgba(0, 0, 0, 0.5)", "black"])
def test_overlapping_dots_of_one_shape_paint_once(extra, fill):
    """A dot set is one area: overlaps blend once, whatever the alpha and the regime."""
    opacity = 1.0 if fill.startswith("rgba") else 0.5
    pts = np.vstack([[[40.0, 40.0], [44.0, 40.0]], np.full((extra, 2), -50.0)])
    pic = picture_of([("points", Style(fill=fill, opacity=opacity), pts, 10.0)])
    rgba = decode(render_png(pic, CANVAS))
    assert rgba[40, 42, :3] == pytest.approx([127.5] * 3, abs=1.5)  # in both dots
    assert rgba[40, 33, :3] == pytest.approx([127.5] * 3, abs=1.5)  # in the first only


@pytest.mark.parametrize("count", [2_000, MANY_POINTS], ids=["precise", "fast"])
def test_dots_have_their_area_and_centre(count):
    """Each isolated dot inks pi·r² pixels, centred on its point (both drawing regimes)."""
    spacing, radius = 8, 2.2
    nx = 100
    ny = -(-count // nx)
    centres = jittered_grid(nx, ny, spacing, 0.4, spacing / 2)[:count]
    pic = picture_of([("points", Style(fill="black"), centres, radius)])
    canvas = {"width": nx * spacing, "height": ny * spacing, "background": "white"}
    ink = 1 - decode(render_png(pic, canvas))[..., 0] / 255
    cells = (
        ink.reshape(ny, spacing, nx, spacing).transpose(0, 2, 1, 3).reshape(-1, spacing, spacing)
    )
    cells = cells[:count]
    area = cells.sum(axis=(1, 2))
    # Anti-aliasing makes a small dot's ink a few percent off its exact area:
    # measured up to 8 % for one dot here (resvg: up to 4 % at this radius, 19 %
    # at radius 0.8), 2 % on average. A radius 10 % off changes the area by 21 %.
    exact = np.pi * radius**2
    assert area.mean() == pytest.approx(exact, rel=0.04)
    assert area == pytest.approx(np.full(count, exact), rel=0.12)
    offsets = np.arange(spacing) + 0.5
    cy = (cells.sum(axis=2) * offsets).sum(axis=1) / area
    cx = (cells.sum(axis=1) * offsets).sum(axis=1) / area
    cell_origin = np.column_stack([np.arange(count) % nx, np.arange(count) // nx]) * spacing
    got = np.column_stack([cx, cy]) + cell_origin
    assert np.abs(got - centres).max() < 0.1


def test_transparent_background_without_canvas_colour():
    pic = picture_of(SCENES["evenodd_holes"])
    rgba = decode(render_png(pic, {"width": W, "height": H}))
    assert rgba[0, 0, 3] == 0  # outside every shape
    assert rgba[45, 45, 3] == 0  # in the even-odd hole
    assert rgba[15, 15, 3] == 255


# -- page size, scale, limits ---------------------------------------------------------------


def test_scale_doubles_png_size():
    pic = picture_of(SCENES["opacity"])
    one = decode(render_png(pic, CANVAS))
    two = decode(render_png(pic, CANVAS, scale=2))
    assert one.shape == (H, W, 4)
    assert two.shape == (2 * H, 2 * W, 4)
    no_canvas = decode(render_png(pic))
    no_canvas2 = decode(render_png(pic, scale=2))
    assert abs(no_canvas2.shape[0] - 2 * no_canvas.shape[0]) <= 1
    assert abs(no_canvas2.shape[1] - 2 * no_canvas.shape[1]) <= 1


def test_no_canvas_fits_picture_with_margin():
    pic = picture_of(SCENES["strokes_and_joins"])
    rgba = decode(render_png(pic))
    # strokes reach past the vertices (mitres, square caps): all of it is on the page
    xmin, ymin, xmax, ymax = pic.bounds()
    assert rgba.shape[1] > xmax - xmin and rgba.shape[0] > ymax - ymin
    alpha = rgba[..., 3]
    assert alpha.max() == 255
    border = np.concatenate([alpha[0], alpha[-1], alpha[:, 0], alpha[:, -1]])
    assert border.max() == 0


def test_empty_picture_renders():
    rgba = decode(render_png(Picture.empty()))
    assert rgba.shape[0] >= 1 and (rgba[..., 3] == 0).all()


@pytest.mark.skipif(shutil.which("pdftoppm") is None,
                    reason="pdftoppm (Debian package poppler-utils) is not installed")
def test_empty_picture_is_a_blank_pdf_page(tmp_path):
    page = rasterise_pdf(render_pdf(Picture.empty()), tmp_path)
    assert page.shape == decode(render_png(Picture.empty())).shape
    assert (page[..., :3] == 255).all()


def test_image_shapes_are_skipped_without_error(tmp_path):
    pic = Picture.build(
        [
            (ShapeInfo("path", Style(fill="black")), [(rect(10, 10, 20, 20), True)]),
            (ShapeInfo("image", Style(), image=object()), [(rect(40, 40, 30, 30), True)]),
        ]
    )
    rgba = decode(render_png(pic, CANVAS))
    assert (rgba[50:70, 50:70, :3] == 255).all()
    assert (rgba[15:25, 15:25, :3] == 0).all()
    if shutil.which("pdftoppm"):
        page = rasterise_pdf(render_pdf(pic, CANVAS), tmp_path)
        assert (page[50:70, 50:70, :3] == 255).all() and (page[15:25, 15:25, :3] == 0).all()


def test_draw_paints_into_any_skia_canvas():
    pic = picture_of(SCENES["nonzero_holes"])
    surface = skia.Surface(W, H)
    c = surface.getCanvas()
    c.clear(skia.ColorWHITE)
    draw(pic, c)
    via_draw = surface.makeImageSnapshot().encodeToData()
    assert mean_diff(decode(bytes(via_draw)), decode(render_png(pic, CANVAS))) == 0


@pytest.mark.parametrize("render", [render_png, render_pdf])
@pytest.mark.parametrize(
    ("canvas", "scale"),
    [
        ({"width": 20_000, "height": 20_000}, 1.0),
        ({"width": 1000, "height": 1000}, 11.0),
        (None, 1e6),
    ],
)
def test_absurd_sizes_raise(render, canvas, scale):
    # a PNG's pixels are charged to the work budget; a PDF page has a fixed bound
    with pytest.raises(InputError, match="pixels.*--limit" if render is render_png
                       else "megapixels"):
        render(picture_of(SCENES["opacity"]), canvas, scale=scale)


@pytest.mark.parametrize(
    ("canvas", "scale"),
    [
        ({"width": -5, "height": 10}, 1.0),
        ({"width": 10}, 1.0),
        ({"width": 10, "height": "tall"}, 1.0),
        ({"width": 10, "height": 10, "colour": "red"}, 1.0),
        ({"width": 10, "height": 10, "background": "blurple"}, 1.0),
        ({"width": 10, "height": 10}, 0.0),
        ({"width": 10, "height": 10}, float("nan")),
    ],
)
def test_bad_canvas_raises(canvas, scale):
    with pytest.raises(InputError):
        render_png(Picture.empty(), canvas, scale=scale)


# -- PDF against PNG ------------------------------------------------------------------------


def rasterise_pdf(pdf: bytes, tmp_path) -> np.ndarray:
    src = tmp_path / "page.pdf"
    src.write_bytes(pdf)
    subprocess.run(
        ["pdftoppm", "-png", "-r", "72", "-singlefile", str(src), str(tmp_path / "page")],
        check=True,
        capture_output=True,
        timeout=60,
    )
    return decode((tmp_path / "page.png").read_bytes())


@pytest.mark.skipif(
    shutil.which("pdftoppm") is None,
    reason="pdftoppm (Debian package poppler-utils) is not installed",
)
@pytest.mark.parametrize(
    "name", ["evenodd_holes", "strokes_and_joins", "opacity", "points", "dot_cloud"]
)
def test_pdf_matches_png(name, tmp_path):
    pic = picture_of(SCENES[name])
    pdf = render_pdf(pic, CANVAS)
    assert pdf.startswith(b"%PDF")
    page = rasterise_pdf(pdf, tmp_path)
    png = decode(render_png(pic, CANVAS))
    assert page.shape == png.shape
    assert_looks_same(page, png)


@pytest.mark.skipif(
    shutil.which("pdftoppm") is None,
    reason="pdftoppm (Debian package poppler-utils) is not installed",
)
def test_pdf_scale_is_points_times_scale(tmp_path):
    pic = picture_of(SCENES["opacity"])
    page = rasterise_pdf(render_pdf(pic, CANVAS, scale=2), tmp_path)
    png = decode(render_png(pic, CANVAS, scale=2))
    assert page.shape == (2 * H, 2 * W, 4)
    assert_looks_same(page, png)
