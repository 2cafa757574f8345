"""SVG stroke definitions (DESIGN §3.2): real files from other projects, an Inkscape
file, roles, anchors, styles, units and clear errors."""

import math
import warnings
from pathlib import Path

import numpy as np
import pytest
import resvg_py
import skia
from tests.pixels import decode_png, ink

from skeletal import api
from skeletal.api import apply
from skeletal.cli import main
from skeletal.errors import InputError, ValidationError
from skeletal.io.document import parse_document
from skeletal.io.svg_import import (
    FALLBACK_COLOUR,
    SVGImportWarning,
    load_svg_stroke,
    parse_svg_stroke,
    parse_xml,
)
from skeletal.model.application import Application
from skeletal.model.paint import Gradient
from skeletal.render.raster import render_png

DATA = Path(__file__).parent.parent / "data"
ICONS = sorted((DATA / "icons").glob("*.svg"))
REAL_FILES = ICONS + [DATA / "css-use-groups.svg"]
INKSCAPE = DATA / "inkscape-arrow.svg"
TEST_PATH = "M 10 80 C 60 10 140 150 220 40"

#: Largest mean |difference| (per channel, 0..1, composited on white) between
#: resvg's rendering of a file and ours of its imported flesh. Measured: at most
#: 0.0025 (anti-aliasing of the two rasterisers differs along edges); the same
#: flesh moved by 1/20 of a unit (0.2-0.4 px) already differs by 0.0039-0.0135,
#: by 1/8 unit by 0.0096-0.033, so the bound catches any misplaced geometry.
MEAN_DIFFERENCE = 0.0035


def svg(body: str, root: str = 'viewBox="0 0 100 100"') -> bytes:
    return (f'<svg xmlns="http://www.w3.org/2000/svg" '
            f'xmlns:xlink="http://www.w3.org/1999/xlink" {root}>{body}</svg>').encode()


def stroke_of(body: str, root: str = 'viewBox="0 0 100 100"', **kw):
    return parse_svg_stroke(svg(body, root), "test.svg", **kw)


def decode(png: bytes) -> np.ndarray:
    image = skia.Image.MakeFromEncoded(skia.Data.MakeWithCopy(png))
    a = image.toarray(colorType=skia.kRGBA_8888_ColorType,
                      alphaType=skia.kUnpremul_AlphaType).astype(np.float64) / 255
    return a[..., :3] * a[..., 3:] + (1 - a[..., 3:])


def reference_and_ours(path: Path, shift: float = 0.0):
    text = path.read_text()
    x, y, w, h = (float(v) for v in parse_xml(text.encode(), str(path)).get("viewBox").split())
    assert (x, y) == (0, 0)
    scale = 8 if w < 50 else 4
    ref = decode(resvg_py.svg_to_bytes(svg_string=text, width=round(w * scale),
                                       height=round(h * scale)))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        pic = load_svg_stroke(path).flesh(0.01)
    pic = pic.transformed([[1, 0, shift], [0, 1, 0]])
    ours = decode(render_png(pic, {"width": w, "height": h}, scale=scale))
    return ref, ours


# -- real files ----------------------------------------------------------------------


@pytest.mark.parametrize("path", REAL_FILES, ids=lambda p: p.name)
def test_imported_flesh_equals_the_files_own_drawing(path):
    ref, ours = reference_and_ours(path)
    assert ref.shape == ours.shape
    assert (ref < 0.5).mean() > 0.05  # the file draws something
    assert np.abs(ref - ours).mean() < MEAN_DIFFERENCE


@pytest.mark.parametrize("path", REAL_FILES[:2], ids=lambda p: p.name)
def test_pixel_comparison_notices_misplaced_flesh(path):
    ref, ours = reference_and_ours(path, shift=0.125)
    assert np.abs(ref - ours).mean() > 2 * MEAN_DIFFERENCE


@pytest.mark.parametrize("path", REAL_FILES, ids=lambda p: p.name)
def test_real_files_apply_along_a_path(path):
    stroke = load_svg_stroke(path)
    pic = apply(Application(stroke, TEST_PATH, width=20, tolerance=0.1))
    assert pic.shape_count > 0 and len(pic.coords) > 10
    assert np.all(np.isfinite(pic.coords))
    xmin, ymin, xmax, ymax = pic.bounds()
    assert xmin < 20 and xmax > 210  # it spans the path


def test_user_units_ignore_the_root_size():
    stroke = load_svg_stroke(DATA / "css-use-groups.svg")  # width 240 over a viewBox 120 wide
    xmin, ymin, xmax, ymax = stroke.flesh(0.01).bounds()
    assert xmin == pytest.approx(4) and xmax == pytest.approx(116)
    assert np.allclose(stroke.backbone, [[4, 30], [116, 30]], atol=0.5)


def test_css_use_and_group_opacity():
    stroke = load_svg_stroke(DATA / "css-use-groups.svg")
    fills = [s.style.fill for s in stroke.shapes]
    assert fills[0] == "#3050c0"  # rect.bar
    assert fills[1:4] == ["#2a7d3b"] * 3  # .leaf through <use class>
    # group opacity is a layer per group (composited once), not folded into the shapes
    layers = [s.style.layers for s in stroke.shapes[1:4]]
    assert [len(chain) for chain in layers] == [1, 1, 2]
    assert layers[0][0] is layers[1][0] is layers[2][0]
    assert [np.prod([g.opacity for g in chain]) for chain in layers] == pytest.approx(
        [0.6, 0.6, 0.3])
    assert all(s.style.opacity == 1.0 for s in stroke.shapes[1:4])
    outlined = stroke.shapes[4]
    assert outlined.style.stroke == "#0b3d17"
    assert outlined.style.stroke_width == pytest.approx(1.5 * 1.2)  # scaled by its <use>
    assert outlined.style.stroke_linejoin == "round"
    assert fills[5:8] == ["#c82828", "#ffa500", "#800080"]  # #dot, the symbol's circles


# -- Inkscape ----------------------------------------------------------------------


def test_inkscape_file_roles_and_anchors():
    stroke = load_svg_stroke(INKSCAPE)
    # the guides' layer is hidden and translated (10, 5); the backbone path is M 0,15 H 100
    assert np.allclose(stroke.backbone, [[10, 20], [110, 20]])
    assert stroke.thickness == pytest.approx(16)
    assert stroke.name == "inkscape-arrow"
    anchors = {a.name: a for a in stroke.anchors}
    assert set(anchors) == {"head", "tail"}  # named by inkscape:label
    assert anchors["head"].at == pytest.approx((110, 20))
    assert anchors["tail"].at == pytest.approx((10, 20))
    assert [s.anchor for s in stroke.shapes] == [None, "head", "tail"]
    assert np.allclose(stroke.shapes[0].subpaths[0].nodes()[:3], [[10, 17], [90, 17], [90, 23]])


def test_inkscape_anchored_head_keeps_its_shape():
    stroke = load_svg_stroke(INKSCAPE)
    pic = apply(Application(stroke, "M 0 0 L 400 0", width=16))
    head = [r for r, _ in pic.rings_of(1)][0]
    shaft = [r for r, _ in pic.rings_of(0)][0]
    assert np.ptp(head[:, 0]) == pytest.approx(24, abs=1e-6)  # not stretched ×4
    assert np.ptp(shaft[:, 0]) == pytest.approx(320, abs=1e-6)  # stretched ×4
    assert head[:, 0].max() == pytest.approx(400, abs=1e-6)


def test_document_overrides_in_user_units(tmp_path):
    doc = {"skeletal": 1, "canvas": {"width": 300, "height": 100},
           "strokes": {"arrow": {"svg": "inkscape-arrow.svg", "thickness": 8,
                                 "backbone": [[10, 20], [60, 20]]}},
           "items": [{"type": "application", "stroke": "arrow", "path": "M 10 50 L 290 50"}]}
    document = parse_document(doc, base_dir=DATA)
    stroke = document.strokes["arrow"]
    assert stroke.thickness == 8
    assert np.allclose(stroke.backbone, [[10, 20], [60, 20]])
    assert {a.name: a.at for a in stroke.anchors}["head"] == pytest.approx((60, 20))
    assert api.picture(document).shape_count == 3


def test_document_svg_errors_name_the_pointer_and_file():
    doc = {"skeletal": 1, "canvas": {"width": 9, "height": 9},
           "strokes": {"s": {"svg": "missing.svg"}}, "items": []}
    with pytest.raises(ValidationError) as info:
        parse_document(doc, base_dir=DATA)
    (pointer, message), = info.value.problems
    assert pointer == "/strokes/s"
    assert "missing.svg" in message and "cannot read the SVG file" in message


# -- roles, anchors, default backbone ---------------------------------------------------------


def test_backbone_and_thickness_elements():
    stroke = stroke_of('<path id="backbone" d="M 10 50 L 90 50" stroke="blue"/>'
                       '<line id="thickness" x1="10" y1="50" x2="10" y2="30"/>'
                       '<rect x="10" y="40" width="80" height="20"/>')
    assert np.allclose(stroke.backbone, [[10, 50], [90, 50]])
    assert stroke.thickness == 20
    assert len(stroke.shapes) == 1  # guides are not flesh


def test_default_backbone_is_the_middle_of_the_bounding_box():
    stroke = stroke_of('<rect x="10" y="20" width="40" height="20"/>'
                       '<circle cx="70" cy="60" r="5"/>')
    assert np.allclose(stroke.backbone, [[10, 42.5], [75, 42.5]])
    assert stroke.thickness == pytest.approx(45)


def test_backbone_argument_wins():
    stroke = stroke_of('<line id="backbone" x1="0" y1="0" x2="10" y2="0"/>'
                       '<rect x="0" y="-5" width="10" height="10"/>',
                       backbone=[[10, 0], [0, 0]], thickness=4)
    assert np.allclose(stroke.backbone, [[10, 0], [0, 0]])
    assert stroke.thickness == 4


def test_nested_and_point_anchors():
    stroke = stroke_of(
        '<line id="backbone" x1="0" y1="50" x2="100" y2="50"/>'
        '<g id="outer" data-anchor="end"><rect x="80" y="40" width="20" height="20"/>'
        '<circle id="inner" data-anchor="0.9" cx="90" cy="50" r="3"/></g>'
        '<rect data-anchor="20, 45" x="15" y="45" width="10" height="10"/>'
        '<rect data-anchor="middle" x="45" y="45" width="10" height="10"/>')
    assert [(a.name, a.at, a.parent) for a in stroke.anchors] == [
        ("outer", (100, 50), None), ("inner", (90, 50), 0), ("anchor-3", (20, 45), None),
        ("anchor-4", (50, 50), None)]
    assert [s.anchor for s in stroke.shapes] == ["outer", "inner", "anchor-3", "anchor-4"]


def test_hidden_elements_are_not_flesh():
    stroke = stroke_of('<rect x="0" y="0" width="10" height="10"/>'
                       '<rect x="0" y="20" width="10" height="10" style="display:none"/>'
                       '<g visibility="hidden"><rect x="0" y="40" width="10" height="10"/></g>'
                       '<rect x="0" y="60" width="10" height="10" fill="none"/>')
    assert len(stroke.shapes) == 1


# -- geometry and style --------------------------------------------------------------------


def test_arcs_are_exact_under_a_skewing_transform():
    stroke = stroke_of('<g transform="translate(50 50) skewX(30) scale(2 1)">'
                       '<circle r="10"/><path d="M -10 20 A 10 10 0 0 1 10 20" fill="none" '
                       'stroke="red"/></g>')
    m = np.array([[2.0, math.tan(math.radians(30)) * 1.0], [0.0, 1.0]])
    inverse = np.linalg.inv(m)
    for shape, centre in zip(stroke.shapes, ([0, 0], [0, 20]), strict=True):
        sp = shape.subpaths[0]
        t = np.linspace(0, 1, 7)[1:-1, None]
        c = sp.cubics()
        pts = ((1 - t) ** 3)[..., None] * c[:, 0] + (3 * (1 - t) ** 2 * t)[..., None] * c[:, 1] \
            + (3 * (1 - t) * t ** 2)[..., None] * c[:, 2] + (t ** 3)[..., None] * c[:, 3]
        local = (pts.reshape(-1, 2) - [50, 50]) @ inverse.T
        assert np.abs(np.hypot(*(local - centre).T) - 10).max() < 1e-7


def test_stroke_width_follows_the_transform():
    stroke = stroke_of('<g transform="scale(4 1)"><path d="M 0 10 L 10 10" stroke="red" '
                       'stroke-width="2" fill="none"/></g>'
                       '<path d="M 0 30 L 10 30" stroke="red" stroke-width="2" fill="none" '
                       'vector-effect="non-scaling-stroke" transform="scale(3)"/>',
                       root='viewBox="0 0 100 100" width="400" height="400"')
    first, second = stroke.shapes
    assert first.style.stroke_width == pytest.approx(4)  # 2·sqrt(4·1), not the root's ×4
    assert first.style.stroke_mode == "outline"
    assert second.style.stroke_width == 2 and second.style.stroke_mode == "hairline"


def test_units_and_styles():
    stroke = stroke_of('<rect x="1in" y="0" width="10mm" height="5" fill="#ff000080" '
                       'style="fill-rule:evenodd; stroke:#00f; stroke-linecap:round; '
                       'stroke-miterlimit:7" fill-opacity="0.5" stroke-opacity="0.25"/>')
    shape = stroke.shapes[0]
    nodes = shape.subpaths[0].nodes()
    assert nodes[0] == pytest.approx([96, 0])
    assert np.ptp(nodes[:, 0]) == pytest.approx(96 / 25.4 * 10)
    style = shape.style
    assert (style.fill, style.stroke) == ("#ff000040", "#0000ff40")
    assert (style.fill_rule, style.stroke_linecap, style.stroke_miterlimit) == (
        "evenodd", "round", 7)


def test_gradients_are_read_and_patterns_drawn_flat():
    body = ('<defs><linearGradient id="base"><stop offset="0" style="stop-color:#336699"/>'
            '<stop offset="1" stop-color="white" stop-opacity="0.5"/></linearGradient>'
            '<linearGradient id="g" xlink:href="#base" x1="0" x2="1" spreadMethod="reflect"/>'
            '<radialGradient id="empty"/><pattern id="p" width="4" height="4"/></defs>'
            '<rect id="a" x="5" width="10" height="20" fill="url(#g)"/>'
            '<rect id="b" y="20" width="10" height="10" fill="url(#empty)"/>'
            '<rect id="c" y="40" width="10" height="10" style="fill:url(#p)" '
            'fill-opacity="0.5"/>'
            '<rect id="d" y="60" width="10" height="10" fill="url(#nothing) green"/>')
    with pytest.warns(SVGImportWarning) as record:
        stroke = stroke_of(body)
    gradient, *flat = [s.style.fill for s in stroke.shapes]  # 'b' paints nothing
    assert isinstance(gradient, Gradient) and gradient.spread == "reflect"
    np.testing.assert_allclose(gradient.stops, [[0, 0.2, 0.4, 0.6, 1], [1, 1, 1, 1, 0.5]])
    # bounding-box units: the unit square onto the rectangle
    assert gradient.matrix == pytest.approx((10, 0, 0, 20, 5, 0))
    assert flat == [FALLBACK_COLOUR + "80", "#008000"]
    messages = [str(w.message) for w in record]
    assert len(messages) == 1 and "pattern" in messages[0] and "'c'" in messages[0]


def test_images_are_left_out_with_a_warning():
    with pytest.warns(SVGImportWarning, match="images are left out.*'pic'"):
        stroke = stroke_of('<image id="pic" href="x.png" width="5" height="5"/>'
                           '<rect width="10" height="10"/>')
    assert len(stroke.shapes) == 1


# -- errors ---------------------------------------------------------------------------------


def error_of(body, *, raw: bytes | None = None, **kw) -> str:
    with pytest.raises(InputError) as info:
        parse_svg_stroke(svg(body) if raw is None else raw, "bad.svg", **kw)
    text = str(info.value)
    assert text.startswith("bad.svg: ") and "\n" not in text
    return text


def test_missing_file():
    with pytest.raises(InputError, match=r"nowhere\.svg: cannot read the SVG file"):
        load_svg_stroke(DATA / "nowhere.svg")


@pytest.mark.parametrize("body, raw, fragment", [
    ("", b"<svg><rect></svg>", "malformed SVG: XML error at line 1, column"),
    ("", b"", "malformed SVG"),
    ("", b'<html xmlns="http://www.w3.org/1999/xhtml"/>', "expected an <svg> root element"),
    ('<line id="backbone" x1="0" y1="0" x2="9" y2="0"/>', None, "expected drawable elements"),
    ('<rect width="5" height="5" fill="none"/>', None, "expected drawable elements"),
    ('<path id="backbone" d="M 0 0 C 1 1 2 1 3 0"/><rect width="5" height="5"/>', None,
     "element 'backbone' (backbone): expected a line or a two-point path, got a curve"),
    ('<polyline id="thickness" points="0 0 1 1 2 0"/><rect width="5" height="5"/>', None,
     "element 'thickness' (thickness): expected a line or a two-point path, got 3 points"),
    ('<line id="backbone" x2="9"/><line inkscape:label="backbone" x2="5" '
     'xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape"/><rect width="5" '
     'height="5"/>', None, "expected one backbone element, found 2"),
    ('<rect id="r" width="5" height="5" data-anchor="top"/>', None,
     "element 'r': data-anchor: expected \"start\", \"end\", \"middle\", a fraction or \"x,y\""),
    ('<path id="p" d="M 0 0 L 5 x"/>', None, "element 'p': d: at character 10: expected a number"),
    ('<rect width="5" height="5"/><path d="M 0 0 L 5 5 5"/>', None,
     "element <path> number 1 (without an id): d"),
    ('<path d="M 5 0 L 5 9"/>', None, "the flesh has no width"),
])
def test_bad_input_is_one_clear_error(body, raw, fragment):
    assert fragment in error_of(body, raw=raw)


def test_zero_thickness_is_reported_with_the_file():
    text = error_of('<rect width="5" height="5"/>', thickness=0.0)
    assert "thickness" in text


# -- command line -----------------------------------------------------------------------------


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_applies_an_svg_stroke(capsys, tmp_path):
    out = tmp_path / "arrow.png"
    code, _, err = run(capsys, "apply", INKSCAPE, "--path", "M 0 0 C 50 -40 100 40 150 0",
                       "--width", 12, "-o", out)
    assert (code, err) == (0, "")
    assert ink(decode_png(out.read_bytes())).sum() > 100  # the bent arrow is drawn


def test_cli_backbone_option(capsys, tmp_path):
    out = tmp_path / "arrow.json"
    code, _, err = run(capsys, "apply", INKSCAPE, "--backbone", "10,20,60,20", "--thickness", 8,
                       "--path", "M 0 0 L 100 0", "-o", out)
    assert (code, err) == (0, "")
    # the shaft (x 10..90) reaches past the shortened backbone's end: straight beyond it
    xs = np.array(api.read_json(out)["shapes"][0]["subpaths"][0]["points"])[:, 0]
    assert xs.max() > 150


def test_cli_prints_import_warnings_grouped(capsys, tmp_path):
    source = tmp_path / "g.svg"
    source.write_bytes(svg('<defs><pattern id="p" width="4" height="4"/></defs>'
                           + "".join(f'<rect id="r{k}" x="{5 * k}" width="4" height="10" '
                                     'fill="url(#p)"/>' for k in range(5))
                           + '<path id="m" d="M0 0H9" stroke="red" marker-end="url(#x)"/>'))
    out = tmp_path / "g.svg.png"
    code, _, err = run(capsys, "apply", source, "--path", "M 0 0 L 100 0", "-o", out)
    assert code == 0
    lines = err.splitlines()
    assert len(lines) == 2 and all(line.startswith("skeletal: warning: ") for line in lines)
    assert "pattern" in lines[0] and "5 elements: 'r0', 'r1', 'r2', … (2 more)" in lines[0]
    assert "markers" in lines[1] and "1 element: 'm'" in lines[1]
    code, _, err = run(capsys, "apply", source, "--path", "M 0 0 L 100 0", "-o", out,
                       "--verbose")
    assert code == 0 and len(err.splitlines()) == 6
    assert "element 'r4': fill is a pattern" in err
    code, _, err = run(capsys, "--quiet", "apply", source, "--path", "M 0 0 L 100 0", "-o", out)
    assert (code, err) == (0, "")


@pytest.mark.parametrize("argv, fragment", [
    (["apply", DATA / "nowhere.svg", "--path", "M 0 0 L 1 0"], "cannot read the SVG file"),
    (["apply", DATA / "icons" / "LICENSES.md", "--path", "M 0 0 L 1 0"], "LICENSES.md"),
    (["apply", INKSCAPE, "--backbone", "1,2,3", "--path", "M 0 0 L 1 0"],
     "expected four numbers"),
    (["apply", INKSCAPE, "--backbone", "1,2,1,2", "--path", "M 0 0 L 1 0"],
     "two different points"),
])
def test_cli_bad_svg_input(capsys, tmp_path, argv, fragment):
    out = tmp_path / "out.png"
    code, _, err = run(capsys, *argv, "-o", out)
    assert code == 2 and err.count("\n") == 1 and err.startswith("skeletal: error: ")
    assert fragment in err
    assert not out.exists()


def test_cli_backbone_needs_an_svg_stroke(capsys, tmp_path):
    definition = tmp_path / "bar.json"
    definition.write_text('{"backbone": [[0, 0], [10, 0]], "flesh": [{"type": "polygon", '
                          '"points": [[0, -1], [10, -1], [10, 1], [0, 1]]}]}')
    code, _, err = run(capsys, "apply", definition, "--backbone", "0,0,5,0", "--path",
                       "M 0 0 L 1 0", "-o", tmp_path / "o.png")
    assert code == 2 and "--backbone: is only for SVG and library strokes" in err


def test_structure_svgelements_gets_wrong_is_drawn_as_resvg_draws_it(tmp_path):
    """Nested <svg> viewports, <symbol>/<marker>/<mask> outside <defs> (drawn only
    where used) and opacity on the root (over shapes that do not overlap, where
    multiplying it into each shape is exact)."""
    path = tmp_path / "structure.svg"
    path.write_bytes(svg(
        '<rect width="100" height="8" fill="teal"/>'
        '<svg x="10" y="10" width="20" height="40" viewBox="0 0 10 10">'
        '<rect width="4" height="10"/><circle cx="7.5" cy="5" r="2.5" fill="red"/></svg>'
        '<svg x="50%" y="60" width="30" height="30"><rect width="10" height="10" fill="blue"/>'
        '</svg>'
        '<symbol id="sym"><circle cx="4" cy="4" r="4" fill="orange"/></symbol>'
        '<use href="#sym" x="60" y="20"/>'
        '<marker id="m"><rect width="50" height="50" fill="green"/></marker>'
        '<mask id="k"><rect width="50" height="50" fill="white"/></mask>',
        root='viewBox="0 0 100 100" width="300" height="300" opacity="0.8"'))
    ref, ours = reference_and_ours(path)
    assert np.abs(ref - ours).mean() < MEAN_DIFFERENCE / 4  # mostly flat colour, few edges


def test_use_cycles_and_deep_nesting_are_errors():
    assert "references form a cycle" in error_of('<g id="a"><use href="#a"/></g>')
    deep = "<g>" * 3000 + '<rect width="3" height="3"/>' + "</g>" * 3000
    assert "nested too deeply" in error_of(deep)
    assert "coordinates are out of range" in error_of(
        '<rect width="1e308" height="1e308" transform="scale(1e10)"/>')
