"""The built-in brush library, its use from documents and the command line, and the sheet."""

import warnings

import numpy as np
import pytest
import skia

from skeletal import library
from skeletal.api import apply, load, save
from skeletal.cli import main
from skeletal.errors import InputError, ValidationError
from skeletal.io.svg_xml import parse_xml
from skeletal.library.sheet import sheet, text_shape
from skeletal.model.application import Application
from skeletal.render.raster import render_png

NAMES = library.names()
TEST_PATH = "M 20 120 C 80 20 160 200 280 60"


def ink_pixels(png: bytes) -> int:
    image = skia.Image.MakeFromEncoded(skia.Data.MakeWithCopy(png))
    rgba = image.toarray(colorType=skia.kRGBA_8888_ColorType)
    return int((rgba[..., 3] > 32).sum())


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_at_least_twelve_strokes():
    assert len(NAMES) >= 12
    assert NAMES == sorted(NAMES)
    for kind in ("calligraphic-nib", "bristle-brush", "arrow", "rope", "chain", "leaf", "ribbon",
                 "serif-stem", "dashed-tape", "tapered-ink", "feather"):
        assert kind in NAMES


@pytest.mark.parametrize("name", NAMES)
def test_each_stroke_loads_applies_and_draws(name):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the library's own files import without a compromise
        stroke = library.load(name)
    assert stroke.name == name
    length = 400 if stroke.mode == "stretch" else stroke.backbone_length  # a tile is short
    assert np.allclose(stroke.backbone, [[0, 50], [length, 50]])
    pic = apply(Application(stroke, TEST_PATH, width=30, tolerance=0.1))
    assert np.all(np.isfinite(pic.coords))
    png = render_png(pic, {"width": 300, "height": 180, "background": "#ffffff00"})
    assert ink_pixels(png) > 1500


@pytest.mark.parametrize("name", NAMES)
def test_each_file_is_titled_and_described(name):
    data = (library._folder() / f"{name}.svg").read_bytes()
    root = parse_xml(data, name)
    tags = [child.tag.rsplit("}", 1)[-1] for child in root]
    assert tags[:2] == ["title", "desc"]
    line = library.describe(name)
    assert line and "\n" not in line and line.endswith(".")
    assert library.title(name)[0].isupper()


def test_anchored_strokes():
    arrow = library.load("arrow")
    assert {a.name: a.at for a in arrow.anchors} == {"tail": (0, 50), "head": (400, 50)}
    assert all(a.rigid for a in arrow.anchors)
    assert library.load("chain").mode == "tile"
    serif = library.load("serif-stem")
    assert [a.name for a in serif.anchors] == ["serif-start", "serif-end"]
    assert serif.thickness == 20  # the stem weight


def test_overrides_make_a_new_stroke():
    stroke = library.load("leaf", backbone=[[0, 50], [200, 50]], thickness=10)
    assert stroke.thickness == 10 and stroke.backbone[1, 0] == 200
    assert library.load("leaf").thickness == 60  # the cached one is unchanged


def test_unknown_stroke():
    with pytest.raises(InputError, match=r"unknown library stroke 'pen'; known: arrow, "):
        library.load("pen")
    with pytest.raises(InputError, match="unknown library stroke"):
        library.describe("pen")


def test_library_strokes_in_documents():
    doc = load({"skeletal": 1, "canvas": {"width": 300, "height": 200},
                "items": [{"type": "application", "stroke": "library:rope", "path": TEST_PATH,
                           "width": 20}]})
    assert ink_pixels(render_png(doc.picture(0.1), doc.canvas)) > 1000
    with pytest.raises(ValidationError) as info:
        load({"skeletal": 1, "canvas": {"width": 3, "height": 2},
              "items": [{"type": "application", "stroke": "library:pen", "path": TEST_PATH}]})
    (pointer, message), = info.value.problems
    assert pointer == "/items/0/stroke"
    assert message.startswith('unknown library stroke "library:pen"; known: arrow')


# -- the sheet and its labels ------------------------------------------------------------


def test_sheet_holds_every_stroke_and_its_label():
    pic, canvas = sheet(NAMES[:4], columns=2)
    assert canvas == {"width": 600, "height": 340, "background": "#ffffff"}
    strokes = sum(apply(Application(library.load(n), TEST_PATH, width=1)).shape_count
                  for n in NAMES[:4])
    labels = sum(1 for n in NAMES[:4] if text_shape(n, 0, 0) is not None)
    assert labels == 4
    assert pic.shape_count >= strokes + labels
    xmin, ymin, xmax, ymax = pic.bounds()
    assert xmin >= 0 and ymin >= 0 and xmax <= 600 and ymax <= 340


def test_label_font_covers_names():
    for name in NAMES:
        shape = text_shape(name, 0, 0)
        glyphs = sum(1 for ch in name if ch != " ")
        assert len(shape.subpaths) >= glyphs


def test_sheet_renders(tmp_path):
    out = tmp_path / "sheet.png"
    pic, canvas = sheet()
    save(pic, out, canvas=canvas)
    assert ink_pixels(out.read_bytes()) > 50_000


# -- command line ------------------------------------------------------------------------------


def test_cli_lists_strokes(capsys):
    code, out, err = run(capsys, "strokes")
    assert (code, err) == (0, "")
    lines = out.splitlines()
    assert len(lines) == len(NAMES) >= 12
    for line, name in zip(lines, NAMES, strict=True):
        assert line.split()[0] == name
        assert library.describe(name) in line


def test_cli_sheet(capsys, tmp_path):
    out = tmp_path / "sheet.png"
    code, listing, err = run(capsys, "strokes", "--sheet", out, "--scale", 0.5)
    assert (code, err) == (0, "")
    assert len(listing.splitlines()) == len(NAMES)
    assert ink_pixels(out.read_bytes()) > 10_000


def test_cli_applies_a_library_stroke(capsys, tmp_path):
    out = tmp_path / "arrow.svg"
    code, _, err = run(capsys, "apply", "library:arrow", "--path", TEST_PATH, "--width", 20,
                       "-o", out)
    assert (code, err) == (0, "")
    assert out.read_text().startswith("<svg") or "<svg" in out.read_text()
    out2 = tmp_path / "arrow2.png"
    code, _, err = run(capsys, "apply", "library:arrow", "--backbone", "0,50,200,50", "--path",
                       TEST_PATH, "-o", out2)
    assert (code, err) == (0, "")


@pytest.mark.parametrize("argv, fragment", [
    (["apply", "library:pen", "--path", "M 0 0 L 9 0"],
     "library:pen: unknown library stroke 'pen'; known: arrow"),
    (["strokes", "--sheet", "sheet.gif"], "expected an output name ending in"),
])
def test_cli_library_errors(capsys, tmp_path, argv, fragment):
    argv = [tmp_path / a if a.endswith(".gif") else a for a in argv]
    if argv[0] == "apply":
        argv += ["-o", tmp_path / "out.png"]
    code, _, err = run(capsys, *argv)
    assert code == 2 and err.count("\n") == 1 and err.startswith("skeletal: error: ")
    assert fragment in err
    assert not (tmp_path / "out.png").exists()


@pytest.mark.parametrize("name", NAMES)
def test_each_file_draws_the_same_in_another_renderer(name):
    """resvg draws the file (guides removed) as we draw the imported flesh. Measured mean
    differences are 0.00002-0.0076; the largest come from long hair-thin strokes, which
    resvg strokes with a coarser curve approximation."""
    import xml.etree.ElementTree as ET

    import resvg_py

    root = ET.fromstring((library._folder() / f"{name}.svg").read_bytes())
    for child in list(root):
        if child.get("id") == "guides":
            root.remove(child)
    width = float(root.get("width"))  # 400, or a tile's own
    ref = resvg_py.svg_to_bytes(svg_string=ET.tostring(root, encoding="unicode"),
                                width=round(2 * width), height=200)
    ours = render_png(library.load(name).flesh(0.01), {"width": width, "height": 100}, scale=2)
    assert np.abs(_on_white(ref) - _on_white(ours)).mean() < 0.01


def _on_white(png: bytes) -> np.ndarray:
    image = skia.Image.MakeFromEncoded(skia.Data.MakeWithCopy(png))
    a = image.toarray(colorType=skia.kRGBA_8888_ColorType,
                      alphaType=skia.kUnpremul_AlphaType).astype(np.float64) / 255
    return a[..., :3] * a[..., 3:] + (1 - a[..., 3:])
