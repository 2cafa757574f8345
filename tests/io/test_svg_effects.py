"""SVG import of text, filters, clips and dashes: what becomes of them, and the warnings."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import resvg_py
import shapely
import skia
from fontTools.ttLib import TTFont

from skeletal.deform.apply import apply
from skeletal.geometry.flatten import flatten
from skeletal.geometry.path import Subpath
from skeletal.geometry.svgpath import parse_path
from skeletal.io.svg_import import SVGImportWarning, parse_svg_stroke
from skeletal.io.text_outlines import BUNDLED_FAMILY, bundled_font, choose_font
from skeletal.model import Application, PathShape, Stroke, Style
from skeletal.model.paint import Layer
from skeletal.render.raster import render_png


def _svg(body: str, box: str = "0 0 100 100") -> bytes:
    return (f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="{box}">{body}</svg>').encode()


def _caught(data: bytes):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        stroke = parse_svg_stroke(data, "test.svg")
    return stroke, [w.message for w in caught if isinstance(w.message, SVGImportWarning)]


def _pixels(png: bytes) -> np.ndarray:
    image = skia.Image.MakeFromEncoded(skia.Data.MakeWithCopy(png))
    return image.toarray(colorType=skia.kRGBA_8888_ColorType,
                         alphaType=skia.kPremul_AlphaType).astype(np.float64)


def test_missing_font_is_substituted_once_by_the_bundled_one():
    body = ''.join(f'<text id="t{k}" x="5" y="{20 + 20 * k}" font-family="No Such Font" '
                   f'font-size="14">Hello <tspan>again</tspan></text>' for k in range(3))
    stroke, messages = _caught(_svg(body))
    assert len(messages) == 1
    text = str(messages[0])
    assert "'No Such Font'" in text and BUNDLED_FAMILY in text and "3 elements" in text
    assert stroke.shapes  # outlines, not an error
    assert choose_font("No Such Font").path == bundled_font()


def test_bundled_font_is_a_valid_subset_with_its_licence():
    font = TTFont(bundled_font())
    cmap = font.getBestCmap()
    assert all(ord(c) in cmap for c in "Aa Zz 09 éüß€…")
    licence = (bundled_font().rsplit("/", 1)[0]) + "/LICENSE.txt"
    assert "Bitstream" in open(licence, encoding="utf-8").read()


def test_text_outlines_follow_the_font_metrics():
    """The run's advance is the sum of the font's advance widths and kerning (HarfBuzz);
    glyph outlines sit on the baseline at the font's scale (fontTools bounds)."""
    path = choose_font("DejaVu Sans").path
    stroke, _ = _caught(_svg('<text x="10" y="50" font-family="DejaVu Sans" font-size="20">'
                             'H</text>'))
    font = TTFont(path)
    scale = 20 / font["head"].unitsPerEm
    glyph = font["glyf"]["H"]
    xs = np.concatenate([flatten(sp, 1e-3)[0] for sp in stroke.shapes[0].subpaths])
    np.testing.assert_allclose(xs.min(axis=0), [10 + glyph.xMin * scale, 50 - glyph.yMax * scale],
                               atol=1e-6)
    np.testing.assert_allclose(xs.max(axis=0), [10 + glyph.xMax * scale, 50 - glyph.yMin * scale],
                               atol=1e-6)


def test_other_filter_primitives_warn_once_per_kind():
    body = ('<defs><filter id="f"><feGaussianBlur stdDeviation="2"/><feOffset dx="3"/>'
            '</filter><filter id="g"><feColorMatrix type="saturate"/></filter></defs>'
            '<rect id="a" width="10" height="10" filter="url(#f)"/>'
            '<rect id="b" x="20" width="10" height="10" filter="url(#f)"/>'
            '<rect id="c" x="40" width="10" height="10" filter="url(#g)"/>')
    stroke, messages = _caught(_svg(body))
    texts = sorted(str(m) for m in messages)
    assert len(texts) == 2
    assert "feColorMatrix" in texts[0] and "1 element: 'c'" in texts[0]
    assert "feOffset" in texts[1] and "2 elements: 'a', 'b'" in texts[1]
    blurs = [s.style.layers[0].blur for s in stroke.shapes]
    assert blurs == [(2.0, 2.0), (2.0, 2.0), (0.0, 0.0)]


def test_blur_scales_with_the_application():
    """A stroke applied at twice its size draws like resvg drawing the file at zoom 2."""
    data = _svg('<defs><filter id="f" x="-1" y="-1" width="3" height="3">'
                '<feGaussianBlur stdDeviation="3"/></filter></defs>'
                '<rect x="30" y="35" width="40" height="30" fill="#246" filter="url(#f)"/>'
                '<line id="backbone" x1="0" y1="50" x2="100" y2="50"/>')
    stroke = parse_svg_stroke(data, "blur.svg")
    pic = apply(Application(stroke, Subpath.polyline([[0, 100], [200, 100]]),
                            width=2 * stroke.thickness))
    ours = _pixels(render_png(pic, {"width": 200, "height": 200}))
    ref = _pixels(bytes(resvg_py.svg_to_bytes(svg_string=data.decode(), width=200, height=200)))
    assert np.abs(ours - ref).mean() < 1.0
    assert np.abs(ours - ref).max() < 12


def test_bent_clip_is_the_bent_intersection():
    """Clipping then bending equals bending the intersection (shapely) of clip and content."""
    layer = Layer()
    clip = "M10 -8H90V8H10Z"
    content = "M0 -3H100V12H0Z"
    clipped = [PathShape(parse_path(clip), Style(layers=(layer,), role="clip")),
               PathShape(parse_path(content), Style(fill="black", layers=(layer,)))]
    a = shapely.Polygon(flatten(parse_path(clip)[0], 1e-3)[0])
    b = shapely.Polygon(flatten(parse_path(content)[0], 1e-3)[0])
    inter = np.asarray(a.intersection(b).exterior.coords)[:-1]
    direct = [PathShape((Subpath.polyline(inter, closed=True),), Style(fill="black"))]
    arc = parse_path("M20 90A60 60 0 0 1 140 90")[0]
    images = []
    for shapes in (clipped, direct):
        stroke = Stroke.create([[0, 0], [100, 0]], shapes, thickness=24)
        pic = apply(Application(stroke, arc, width=24, tolerance=0.01))
        images.append(_pixels(render_png(pic, {"width": 160, "height": 100}, scale=2))[..., 3])
    m1, m2 = images[0] > 127, images[1] > 127
    assert (m1 & m2).sum() / (m1 | m2).sum() > 0.99
    assert np.abs(images[0] - images[1]).mean() < 1.0


@pytest.mark.parametrize("text", ["5 3", "5,3", "5px 3px", "2 1 0.5"])
def test_dash_arrays_are_read(text):
    stroke, _ = _caught(_svg(f'<path d="M0 10H100" stroke="black" stroke-dasharray="{text}"'
                             ' stroke-dashoffset="1"/>'))
    style = stroke.shapes[0].style
    assert sum(style.dash) == pytest.approx(sum(float(v.rstrip("px"))
                                                for v in text.replace(",", " ").split()))
    assert style.dash_offset == 1.0


def test_svgz_files_are_read(tmp_path, capsys):
    import gzip

    from skeletal.cli import main
    from skeletal.io.svg_import import load_svg_stroke

    data = _svg('<rect id="r" x="10" y="10" width="30" height="20" fill="hsl(120 100% 50%)"/>')
    (tmp_path / "a.svgz").write_bytes(gzip.compress(data))
    assert load_svg_stroke(tmp_path / "a.svgz").shapes[0].style.fill == "#00ff00"
    (tmp_path / "bad.svgz").write_bytes(b"\x1f\x8b not really gzip")
    code = main(["apply", str(tmp_path / "bad.svgz"), "--path", "M0 0 L 10 0", "-o",
                 str(tmp_path / "out.png")])
    err = capsys.readouterr().err
    assert code == 2 and "bad.svgz" in err and "compressed SVG" in err
    assert not (tmp_path / "out.png").exists()
