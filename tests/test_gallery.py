"""The gallery (``examples/gallery/figNN_*.json``): every figure renders, and says what it shows.

Every document is drawn at a small scale (PNG, tolerance 0.5) once per test run;
each picture must be non-blank and differ from every other. Figures 9 and 14
are measured: each application's cells (rings) are compared with the stroke
definition's, and a cell whose signed area has the opposite sign has been
turned inside out — the naive method turns some, the deformation model none.

A few figures (1, 6, 12) are also compared with golden SVG text in
``tests/golden/`` (rendered at tolerance 0.5, so the files stay small; numbers
may differ by up to 0.5 page units). Each golden file is drawn by resvg and
compared with our own PNG of the document, both when it is written and in every
run. After an intended change, regenerate them with
``SKELETAL_UPDATE_GOLDEN=1 make test`` and review the diff.
"""

from __future__ import annotations

import html
import itertools
import json
import os
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
import skia

from skeletal import gallery
from skeletal.api import apply, load, render_bytes
from skeletal.cli import main
from skeletal.deform.apply import flesh_picture as _flesh_picture
from skeletal.errors import ValidationError
from skeletal.model.application import Application
from skeletal.recursive import evaluation
from tests.pixels import decode_png, ink, mismatch, resvg_pixels


def flesh_picture(stroke, tolerance):
    """The flesh drawn with an evaluation that has the recursion renderer."""
    return _flesh_picture(stroke, tolerance, evaluation())

ROOT = Path(__file__).parent.parent
GALLERY = ROOT / "examples" / "gallery"
GOLDEN = Path(__file__).parent / "golden"
DOCUMENTS = sorted(GALLERY.glob("fig[0-9][0-9]_*.json"))
NAMES = [p.stem for p in DOCUMENTS]
SCALE = 0.25
TOLERANCE = 0.5
GOLDEN_FIGURES = ("fig01", "fig06", "fig12")
#: Largest difference between a number in a rendered SVG and in its golden file.
GOLDEN_ATOL = 0.5
UPDATE_GOLDEN = bool(os.environ.get("SKELETAL_UPDATE_GOLDEN"))


def figure(number: str) -> Path | None:
    return next((p for p in DOCUMENTS if p.name.startswith(number + "_")), None)


@pytest.fixture(scope="module")
def pngs() -> dict[str, np.ndarray]:
    """Every gallery document drawn small, as RGBA arrays by name."""
    out = {}
    for path in DOCUMENTS:
        fig = gallery.render_figure(path, scale=SCALE, tolerance=TOLERANCE, formats=(".png",))
        out[path.stem] = decode(fig.files[".png"])
    return out


def decode(png: bytes) -> np.ndarray:
    image = skia.Image.MakeFromEncoded(png)
    return np.asarray(image.toarray(colorType=skia.kRGBA_8888_ColorType), dtype=np.float64)


# -- every figure --------------------------------------------------------------------


def test_the_gallery_has_the_papers_first_figures():
    numbers = {p.name[3:5] for p in DOCUMENTS}
    assert {f"{n:02d}" for n in range(1, 13)} <= numbers


@pytest.mark.parametrize("path", DOCUMENTS, ids=NAMES)
def test_every_document_has_a_title_and_a_caption(path):
    document = load(path)
    number = int(path.name[3:5])
    assert isinstance(document.title, str) and document.title.startswith(f"Fig. {number} ")
    assert isinstance(document.caption, str) and len(document.caption) > 40


@pytest.mark.parametrize("name", NAMES)
def test_every_figure_renders_a_picture(pngs, name):
    rgba = pngs[name]
    background = rgba[0, 0]
    differs = np.abs(rgba - background).max(axis=2) > 24
    assert differs.mean() > 0.01, f"{name} is (nearly) blank"


def test_every_figure_differs_from_every_other(pngs):
    for (a, pa), (b, pb) in itertools.combinations(pngs.items(), 2):
        if pa.shape != pb.shape:
            continue
        assert np.abs(pa - pb).mean() > 1.0, f"{a} and {b} look the same"


# -- what Figs. 9 and 14 claim ------------------------------------------------------------


def inverted_cells(app: Application) -> int:
    """Rings of the application whose orientation is the reverse of the definition's."""
    before = flesh_picture(app.stroke, 0.01).signed_areas()
    after = apply(app).signed_areas()
    assert len(after) == len(before)
    expected = np.sign(before) * np.sign(app.nominal_width)
    return int(np.sum(after * expected < -1e-6 * np.abs(before)))


def applications(path: Path) -> list[Application]:
    return [item for item in load(path).items if isinstance(item, Application)]


@pytest.mark.parametrize("number", ["fig09", "fig14"])
def test_the_naive_method_inverts_cells_and_the_model_none(number):
    path = figure(number)
    if path is None:
        pytest.skip(f"no {number} document yet")
    apps = applications(path)
    naive = [a for a in apps if a.method == "naive"]
    model = [a for a in apps if a.method == "skeletal"]
    assert model
    if number == "fig09":
        assert naive, "Fig. 9 compares the naive method with the model"
    for app in naive:
        assert inverted_cells(app) > 0
    for app in model:
        assert inverted_cells(app) == 0


def test_fig09_applies_one_grid_along_the_same_path_both_ways():
    apps = [a for a in applications(figure("fig09")) if a.width and a.width > 60]
    naive, model = (next(a for a in apps if a.method == m) for m in ("naive", "skeletal"))
    assert naive.stroke is model.stroke
    assert len(flesh_picture(model.stroke, 0.05).ring_offsets) > 200  # a fine grid of cells
    shift = model.path.start - naive.path.start
    np.testing.assert_allclose(model.path.ctrl, naive.path.ctrl + shift)


# -- golden SVG --------------------------------------------------------------------------

#: An SVG number: optional sign, digits with an optional fraction or a bare fraction
#: (".5"), optional exponent.
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
#: Largest share of inked pixels that resvg's drawing of a golden file and our own PNG of
#: the document may disagree on (anti-aliased edges only).
GOLDEN_MISMATCH = 0.05


def _split(svg: str) -> tuple[list[str], np.ndarray]:
    return _NUMBER.split(svg), np.array([float(x) for x in _NUMBER.findall(svg)])


@pytest.mark.parametrize(("text", "numbers"), [
    ("M.5-.5", [0.5, -0.5]), ("L1e-3 2E+2", [1e-3, 200.0]), ("C10 3. -4.25", [10, 3, -4.25]),
    ("M0,0l-.5.5", [0, 0, -0.5, 0.5]), ('width="12"', [12]),
])
def test_golden_numbers_are_read_as_svg_writes_them(text, numbers):
    assert _split(text)[1].tolist() == numbers


def _assert_resvg_agrees(svg: str, document) -> None:
    """resvg's drawing of ``svg`` matches our PNG of ``document`` (same canvas)."""
    png = decode_png(render_bytes(document, ".png", tolerance=TOLERANCE))
    h, w = png.shape[:2]
    drawn = resvg_pixels(svg, w, h)
    assert ink(png).sum() > 100, "the figure draws almost nothing"
    assert mismatch(drawn, png) < GOLDEN_MISMATCH


@pytest.mark.parametrize("number", GOLDEN_FIGURES)
def test_golden_svg(number):
    """Golden files are checked by an independent renderer when written and in every run:
    resvg draws them like our PNG of the same document, and the current SVG keeps
    their structure with every number within ``GOLDEN_ATOL``."""
    path = figure(number)
    document = load(path)
    svg = render_bytes(document, ".svg", tolerance=TOLERANCE).decode("utf-8")
    golden = GOLDEN / f"{path.stem}.svg"
    if UPDATE_GOLDEN:
        _assert_resvg_agrees(svg, document)  # never write a file resvg disagrees with
        GOLDEN.mkdir(exist_ok=True)
        golden.write_text(svg, encoding="utf-8")
    assert golden.exists(), f"no {golden}; run SKELETAL_UPDATE_GOLDEN=1 make test"
    want = golden.read_text(encoding="utf-8")
    _assert_resvg_agrees(want, document)
    text, numbers = _split(svg)
    want_text, want_numbers = _split(want)
    assert text == want_text, f"{path.stem}: the SVG's structure changed"
    assert np.abs(numbers - want_numbers).max(initial=0) <= GOLDEN_ATOL, (
        f"{path.stem}: coordinates moved by more than {GOLDEN_ATOL}")


# -- the gallery command and page --------------------------------------------------------


@pytest.fixture
def small_gallery(tmp_path) -> Path:
    source = tmp_path / "source"
    source.mkdir()
    for number in ("fig06", "fig01"):
        shutil.copy(figure(number), source)
    return source


def test_render_gallery_writes_figures_and_an_index(small_gallery, tmp_path):
    out = tmp_path / "out"
    written = gallery.render_gallery(out, small_gallery, scale=SCALE, tolerance=TOLERANCE)
    names = [figure(n).stem for n in ("fig01", "fig06")]
    assert written == [out / f"{n}{ext}" for n in names for ext in (".svg", ".png")] + [
        out / "index.html"]
    page = (out / "index.html").read_text(encoding="utf-8")
    positions = [page.index(f'<figure id="{n}">') for n in names]
    assert positions == sorted(positions)
    for n in names:
        source = (small_gallery / f"{n}.json").read_text(encoding="utf-8")
        document = json.loads(source)
        assert f'<img src="{n}.png"' in page
        assert html.escape(document["title"]) in page
        assert html.escape(document["caption"]) in page
        assert f"<pre><code>{html.escape(source)}</code></pre>" in page
    assert page.count("<details>") == 2
    assert "<script" not in page


def test_index_escapes_the_document_text():
    fig = gallery.Figure("x", "a <b> & c", "</figcaption><script>", {"width": 10, "height": 5},
                         '{"title": "<u>"}', {})
    page = gallery.index_html([fig])
    assert "<script>" not in page and "<u>" not in page
    assert "a &lt;b&gt; &amp; c" in page and "&lt;/figcaption&gt;" in page


def test_gallery_command(small_gallery, tmp_path, capsys):
    out = tmp_path / "out"
    code = main(["gallery", "-o", str(out), "--source", str(small_gallery), "--scale", "0.2",
                 "--tolerance", "0.5"])
    assert code == 0
    assert capsys.readouterr().out.strip() == str(out / "index.html")
    assert sorted(p.name for p in out.iterdir()) == sorted(
        [f"{figure(n).stem}{ext}" for n in ("fig01", "fig06") for ext in (".png", ".svg")]
        + ["index.html"])


def test_gallery_thumbnails(small_gallery, tmp_path):
    out = tmp_path / "thumbs"
    assert main(["gallery", "-o", str(out), "--source", str(small_gallery),
                 "--thumbnails", "120", "--tolerance", "0.5"]) == 0
    for png in out.iterdir():
        assert png.suffix == ".png"
        assert decode(png.read_bytes()).shape[1] == 120


def test_gallery_errors_are_one_line_and_write_nothing(small_gallery, tmp_path, capsys):
    bad = json.loads((small_gallery / f"{figure('fig01').stem}.json").read_text())
    bad["title"] = 12
    (small_gallery / "fig99_bad.json").write_text(json.dumps(bad))
    out = tmp_path / "out"
    assert main(["gallery", "-o", str(out), "--source", str(small_gallery)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("skeletal: error: ")
    assert "fig99_bad.json" in err and "/title: expected a string" in err
    assert not out.exists()
    assert main(["gallery", "-o", str(out), "--source", str(tmp_path / "nowhere")]) == 2
    assert "not a folder of gallery documents" in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    assert main(["gallery", "-o", str(out), "--source", str(tmp_path / "empty")]) == 2
    assert "no gallery documents" in capsys.readouterr().err


def test_the_gallery_is_found_from_the_package(monkeypatch):
    monkeypatch.delenv(gallery.GALLERY_ENV, raising=False)
    assert gallery.gallery_dir().resolve() == GALLERY.resolve()
    assert gallery.documents() == sorted(GALLERY.glob("*.json"), key=lambda p: p.name)


def test_demo_renders_the_gallery_last(tmp_path, capsys):
    from skeletal import demo

    examples = tmp_path / "examples"
    (examples / "gallery").mkdir(parents=True)
    shutil.copy(ROOT / "examples" / "joints.json", examples)
    shutil.copy(figure("fig06"), examples / "gallery")
    assert demo.main([str(examples), str(tmp_path / "out")]) == 0
    printed = capsys.readouterr().out.split()
    assert printed[:2] == [str(tmp_path / "out" / "joints.svg"),
                           str(tmp_path / "out" / "joints.png")]
    assert printed[-1] == str(tmp_path / "out" / "gallery" / "index.html")
    assert (tmp_path / "out" / "gallery" / f"{figure('fig06').stem}.png").stat().st_size > 100


# -- titles and captions in documents -----------------------------------------------------


def test_documents_keep_title_and_caption():
    doc = {"skeletal": 1, "canvas": {"width": 10, "height": 10}, "title": "T", "caption": "C"}
    document = load(doc)
    assert (document.title, document.caption) == ("T", "C")
    untitled = load({"skeletal": 1, "canvas": {"width": 10, "height": 10}})
    assert (untitled.title, untitled.caption) == (None, None)
    with pytest.raises(ValidationError) as e:
        load({**doc, "title": ["T"], "caption": 3})
    assert [p for p, _ in e.value.problems] == ["/title", "/caption"]
