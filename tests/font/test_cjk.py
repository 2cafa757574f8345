"""The CJK font: every median of hanzi-writer-data applied with one set of brushes."""

import json
from pathlib import Path

import numpy as np
import pytest
from fontTools.ttLib import TTFont

from skeletal.cli import main as cli
from skeletal.font import build, parse_design
from skeletal.font.cjk import LICENCE_FILE, choose_brush, cjk_design, median_item, read_characters
from skeletal.font.glyphs import glyph_picture

from .helpers import font_glyph_path, iou, mask, picture_paths, sanitize, shaped

DATA = Path(__file__).parent.parent / "data" / "hanzi"
TEXT = "永字我你好中国人大小山水火木日月天地上下"


@pytest.fixture(scope="module")
def design():
    return parse_design(cjk_design(read_characters(DATA)), check_glyphs=False)


@pytest.fixture(scope="module")
def otf(tmp_path_factory):
    """The font built on a local Dask cluster of two workers (fixed timestamps)."""
    out = tmp_path_factory.mktemp("cjk") / "hanzi.otf"
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("SOURCE_DATE_EPOCH", "1700000000")
        assert cli(["font", "--hanzi", str(DATA), "-o", str(out), "--workers", "2"]) == 0
    return out


def test_font_is_valid_shapes_and_carries_the_licence(otf, tmp_path):
    sanitize(otf, tmp_path)
    font = TTFont(str(otf))
    cmap = font.getBestCmap()
    assert all(cmap[ord(c)] == f"uni{ord(c):04X}" for c in TEXT)
    assert shaped(otf, "永 字") == [("uni6C38", 1024), ("space", 256), ("uni5B57", 1024)]
    assert "Arphic" in font["name"].getDebugName(13)
    assert (otf.parent / LICENCE_FILE).read_bytes() == (DATA / LICENCE_FILE).read_bytes()
    assert font["head"].unitsPerEm == 1024
    assert font["OS/2"].sTypoAscender == 900 and font["OS/2"].sTypoDescender == -124


def test_glyphs_match_the_engine(design, otf):
    font = TTFont(str(otf))
    for char in TEXT:
        name = f"uni{ord(char):04X}"
        engine = mask(picture_paths(glyph_picture(design, design.glyph(name))))
        assert iou(engine, mask([font_glyph_path(font, name)])) >= 0.99, char


def test_one_application_per_median_in_the_data_box(design):
    medians = json.loads((DATA / "永.json").read_text())["medians"]
    glyph = design.glyph("uni6C38")
    assert len(glyph.items_json) == len(medians) == 5
    x0, y0, x1, y1 = glyph_picture(design, glyph).bounds()
    assert -900 <= y0 < y1 <= 124 and 0 <= x0 < x1 <= 1024  # y flipped: design is y down


def test_two_dask_workers_build_the_serial_font_byte_for_byte(otf, tmp_path, monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    serial = tmp_path / "serial.otf"
    assert cli(["font", "--hanzi", str(DATA), "-o", str(serial)]) == 0
    assert serial.read_bytes() == otf.read_bytes()


def test_unreachable_scheduler_exits_2_with_a_message(tmp_path, capsys):
    status = cli(["font", "--hanzi", str(DATA), "--chars", "永", "-o", str(tmp_path / "x.otf"),
                  "--scheduler", "tcp://127.0.0.1:9"])
    assert status == 2  # connecting gives up after skeletal.cluster.CONNECT_TIMEOUT
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--scheduler" in err[0] and "cannot reach" in err[0]
    assert list(tmp_path.iterdir()) == []


def test_brush_choice_by_length_and_direction():
    assert choose_brush(np.array([[0, 0], [60, -60]])) == "dot"
    assert choose_brush(np.array([[500, 800], [300, 400], [100, 200]])) == "sweep"  # pie
    assert choose_brush(np.array([[100, 500], [900, 500], [880, 480]])) == "brush"  # heng
    assert choose_brush(np.array([[500, 800], [500, 100]])) == "brush"  # shu
    item = median_item([[10, 20], [10, 20], [300, 20]])
    assert item["path"]["points"] == [[10.0, -20.0], [300.0, -20.0]]


def test_bad_data_is_one_error_line(tmp_path, capsys):
    (tmp_path / "永.json").write_text('{"strokes": []}')
    assert cli(["font", "--hanzi", str(tmp_path), "-o", str(tmp_path / "x.otf")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "永.json" in err[0] and "medians" in err[0]
    assert cli(["font", "--hanzi", str(tmp_path / "missing"), "-o", str(tmp_path / "x.otf")]) == 2
    assert cli(["font", "-o", str(tmp_path / "x.otf")]) == 2
    assert not (tmp_path / "x.otf").exists()


def test_glyph_problems_found_by_workers_are_collected(tmp_path):
    data = cjk_design(read_characters(DATA))
    data["glyphs"]["uni6C38"]["items"][0]["width"] = "wide"
    data["glyphs"]["uni4E0B"]["items"][1]["stroke"] = "nib"
    design = parse_design(data, check_glyphs=False)
    from skeletal.errors import ValidationError

    with pytest.raises(ValidationError) as e:
        build(design, tmp_path / "x.otf", workers=2)
    where = {p for p, _ in e.value.problems}
    assert where == {"/glyphs/uni6C38/items/0/width", "/glyphs/uni4E0B/items/1/stroke"}
    assert not (tmp_path / "x.otf").exists()
