"""The public API: ``skeletal.load``, ``skeletal.save`` and friends."""

import json
from pathlib import Path

import numpy as np
import pytest

import skeletal
from skeletal import api
from skeletal.errors import InputError, SkeletalError, ValidationError
from tests.pixels import decode_png, ink_box, over_white, pdf_pixels, resvg_pixels

EXAMPLES = sorted((Path(__file__).parent.parent / "examples").glob("*.json"))

STROKE = {
    "backbone": [[0, 0], [100, 0]],
    "flesh": [{"type": "polygon", "points": [[0, -5], [100, -5], [100, 5], [0, 5]]}],
}


def document(**items) -> dict:
    return {
        "skeletal": 1,
        "canvas": {"width": 200, "height": 100, "background": "white"},
        "strokes": {"bar": STROKE},
        "items": [{"type": "application", "stroke": "bar", "path": "M 10 50 L 190 50",
                   "width": 20, **items}],
    }


def write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


#: The ink of :func:`document` on its 200 × 100 canvas: the bar from x = 10 to 190, 20 wide.
BAR_BOX = (10, 40, 189, 59)


def check_output(path: Path, reference: np.ndarray | None = None) -> None:
    """The file decodes (SVG drawn by resvg, PNG by Pillow, PDF by pdftoppm) to the
    ``reference`` pixels (our PNG of the same document), or without one to
    :func:`document`'s 200 × 100 canvas with the bar where it belongs; geometry
    JSON has its shapes."""
    data = path.read_bytes()
    suffix = path.suffix.lower()
    if suffix in (".svg", ".png", ".pdf"):
        h, w = (100, 200) if reference is None else reference.shape[:2]
        if suffix == ".svg":
            pixels = resvg_pixels(data, w, h)
        elif suffix == ".png":
            pixels = decode_png(data)
        else:
            pixels = pdf_pixels(data, path.parent)
        assert pixels.shape == (h, w, 4)
        if reference is None:
            assert np.abs(np.array(ink_box(pixels)) - BAR_BOX).max() <= 1
        else:
            # mean difference over white, 0..255: under 0.4 for ordinary drawings, up to
            # ~3 for clouds of tiny dots and warped images (rasterisers round them apart);
            # thin tips put the edge of the ink a few pixels apart
            assert np.abs(np.array(ink_box(pixels)) - ink_box(reference)).max() <= 5
            assert np.abs(over_white(pixels) - over_white(reference)).mean() < 4.0
    else:
        geometry = json.loads(data)
        assert geometry["skeletal_geometry"] == 1 and geometry["shapes"]


def test_public_names():
    for name in ("load", "save", "Stroke", "Application", "Picture", "apply", "SkeletalError",
                 "Document"):
        assert hasattr(skeletal, name), name
    assert skeletal.apply.__module__ == "skeletal.api"


def test_there_are_examples():
    assert len(EXAMPLES) >= 6


@pytest.mark.parametrize("example", EXAMPLES, ids=lambda p: p.stem)
def test_every_example_loads_and_renders(example, tmp_path):
    doc = skeletal.load(example)
    assert doc.source == str(example)
    picture = doc.picture()
    assert picture.shape_count > 0
    reference = decode_png(api.render_bytes(picture, ".png", canvas=doc.canvas))
    skeletal.save(doc, tmp_path / "out.svg")
    check_output(tmp_path / "out.svg", reference)
    for fmt in (".png", ".pdf", ".json"):
        out = tmp_path / f"out{fmt}"
        skeletal.save(picture, out, canvas=doc.canvas)
        check_output(out, reference)


def test_load_dict_and_paths(tmp_path):
    path = write(tmp_path / "doc.json", json.dumps(document()))
    for source in (path, str(path)):
        assert len(skeletal.load(source).items) == 1
    assert skeletal.load(document()).source is None
    with pytest.raises(InputError, match="expected a file name or a dict"):
        skeletal.load(42)


def test_relative_files_are_read_from_the_document_folder(tmp_path, monkeypatch):
    import skia

    surface = skia.Surface(2, 2)
    surface.getCanvas().clear(skia.ColorRED)
    folder = tmp_path / "doc"
    folder.mkdir()
    (folder / "dot.png").write_bytes(bytes(surface.makeImageSnapshot().encodeToData()))
    doc = document()
    doc["items"] = [{"type": "image", "href": "dot.png", "x": 0, "y": 0, "width": 10,
                     "height": 10}]
    path = write(folder / "doc.json", json.dumps(doc))
    monkeypatch.chdir(tmp_path)
    (image,) = skeletal.load(path).items
    assert image.pixels.shape == (2, 2, 4)
    with pytest.raises(ValidationError, match='"dot.png": cannot read the image file'):
        skeletal.load(doc)  # a dict: relative to the working directory


@pytest.mark.parametrize("literal", ["NaN", "Infinity", "-Infinity"])
def test_non_finite_literals_are_rejected(literal, tmp_path):
    text = json.dumps(document(width=123456)).replace("123456", literal)
    path = write(tmp_path / "doc.json", text)
    with pytest.raises(ValidationError) as info:
        skeletal.load(path)
    assert info.value.problems == [("/items/0/width",
                                    f"expected a non-zero number, got {literal}")]
    assert info.value.source == str(path)


def test_non_finite_literal_in_points(tmp_path):
    text = json.dumps(document()).replace('"M 10 50 L 190 50"',
                                          '{"points": [[0, 0], [NaN, 1]]}')
    with pytest.raises(ValidationError) as info:
        skeletal.load(write(tmp_path / "doc.json", text))
    assert info.value.problems == [("/items/0/path/points/1/0",
                                    "expected a finite number, got NaN")]


def test_malformed_json_names_file_line_and_column(tmp_path):
    path = write(tmp_path / "bad.json", '{\n  "skeletal": 1,\n  "canvas" {}\n}\n')
    with pytest.raises(InputError) as info:
        skeletal.load(path)
    assert str(info.value) == (f"{path}: invalid JSON at line 3, column 12: "
                               "Expecting ':' delimiter")


def test_not_utf8(tmp_path):
    path = tmp_path / "bad.json"
    path.write_bytes(b'{"skeletal": "\xff"}')
    with pytest.raises(InputError, match="expected UTF-8 text"):
        skeletal.load(path)


def test_missing_file(tmp_path):
    with pytest.raises(OSError):
        skeletal.load(tmp_path / "nowhere.json")


def test_save_formats_by_extension(tmp_path):
    doc = skeletal.load(document())
    for fmt in (".svg", ".PNG", ".pdf", ".json"):
        out = tmp_path / f"out{fmt}"
        skeletal.save(doc, out)
        check_output(out)
    png = skeletal.api.render_bytes(doc, ".png", scale=2.0)
    import skia

    image = skia.Image.MakeFromEncoded(skia.Data.MakeWithCopy(png))
    assert (image.width(), image.height()) == (400, 200)


def test_save_picture_without_canvas(tmp_path):
    picture = skeletal.load(document()).picture()
    skeletal.save(picture, tmp_path / "p.svg", fit=False)
    text = (tmp_path / "p.svg").read_text()
    assert 'viewBox="' in text and "white" not in text


def test_save_rejects_unknown_extension(tmp_path):
    doc = skeletal.load(document())
    for name in ("out.gif", "out"):
        with pytest.raises(InputError, match="expected an output name ending in"):
            skeletal.save(doc, tmp_path / name)
        assert not (tmp_path / name).exists()
    with pytest.raises(InputError, match="expected a Document or a Picture"):
        skeletal.save("text", tmp_path / "out.svg")


def test_failed_save_leaves_the_old_file(tmp_path, monkeypatch):
    out = tmp_path / "out.png"
    out.write_bytes(b"old")

    def broken(*args, **kwargs):
        raise InputError("renderer broke", "picture")

    monkeypatch.setattr(api, "render_png", broken)
    with pytest.raises(SkeletalError, match="renderer broke"):
        skeletal.save(skeletal.load(document()), out)
    assert out.read_bytes() == b"old"
    assert list(tmp_path.iterdir()) == [out]


def test_load_stroke_from_definition_and_documents(tmp_path):
    definition = write(tmp_path / "bar.json", json.dumps(STROKE))
    s = skeletal.load_stroke(definition)
    assert s.name == "bar" and s.thickness == pytest.approx(10)
    assert skeletal.load_stroke(STROKE).name == "stroke"
    one = write(tmp_path / "one.json", json.dumps(document()))
    assert skeletal.load_stroke(one).name == "bar"
    two = document()
    two["strokes"]["other"] = STROKE
    two_path = write(tmp_path / "two.json", json.dumps(two))
    assert skeletal.load_stroke(two_path, "other").name == "other"
    with pytest.raises(InputError, match='exactly one stroke .*got 2: "bar", "other"'):
        skeletal.load_stroke(two_path)
    with pytest.raises(InputError, match='unknown stroke "nope"'):
        skeletal.load_stroke(two_path, "nope")


def test_load_stroke_reports_definition_problems(tmp_path):
    path = write(tmp_path / "bad.json", json.dumps({"backbone": [[0, 0], [1, 0]], "flesh": []}))
    with pytest.raises(ValidationError) as info:
        skeletal.load_stroke(path)
    assert info.value.problems == [("/flesh", "expected at least one item, got an empty list")]


def test_load_stroke_svg_without_drawable_elements(tmp_path):
    path = write(tmp_path / "pen.svg", "<svg/>")
    with pytest.raises(InputError, match="drawable elements"):
        skeletal.load_stroke(path)
