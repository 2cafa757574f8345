"""Built fonts are valid (sanitizer, fontTools, HarfBuzz) and draw what the engine draws."""

import numpy as np
import pytest
import ufoLib2
from fontTools.pens.areaPen import AreaPen
from fontTools.ttLib import TTFont
from fontTools.varLib.instancer import instantiateVariableFont

from skeletal.font import build, load_design
from skeletal.font.compile import compile_static, master_ufos
from skeletal.font.glyphs import glyph_picture

from .helpers import font_glyph_path, iou, mask, picture_paths, sanitize, shaped, small_design

TEXT = "lox l"
EXPECTED = [("l", 300), ("o", 600), ("x", 500), ("space", 250), ("l", 300)]


@pytest.fixture(scope="module")
def design():
    return load_design(small_design())


@pytest.fixture(scope="module")
def built(design, tmp_path_factory):
    out = tmp_path_factory.mktemp("fonts")
    paths = {fmt: build(design, out / f"test{fmt}") for fmt in (".otf", ".ttf", ".ufo")}
    paths["var"] = build(design, out / "test-var.ttf", variable=True)
    return paths


@pytest.mark.parametrize("kind", [".otf", ".ttf", "var"])
def test_binary_passes_sanitizer_reloads_and_shapes(built, kind, tmp_path):
    path = built[kind]
    sanitize(path, tmp_path)
    font = TTFont(str(path))
    assert font.getGlyphOrder() == [".notdef", "l", "o", "x", "space"]
    assert font.getBestCmap() == {108: "l", 111: "o", 120: "x", 32: "space"}
    assert font["head"].unitsPerEm == 1000
    assert font["OS/2"].sxHeight == 500 and font["OS/2"].sCapHeight == 700
    assert font["name"].getDebugName(1) == "Skeletal Test"
    assert shaped(path, TEXT) == EXPECTED
    assert ("CFF " in font) == (kind == ".otf")


@pytest.mark.parametrize("kind", [".otf", ".ttf", "var"])
@pytest.mark.parametrize("glyph", ["l", "o", "x"])
def test_glyph_matches_engine_rendering(design, built, kind, glyph):
    font = TTFont(str(built[kind]))
    engine = mask(picture_paths(glyph_picture(design, design.glyph(glyph))))
    drawn = mask([font_glyph_path(font, glyph)])
    assert engine.sum() > 10_000
    assert iou(engine, drawn) >= 0.99


def test_bold_instance_matches_bold_engine_rendering(design, built):
    font = TTFont(str(built["var"]))
    bold = design.masters[1]
    for glyph in ("l", "o", "x"):
        engine = mask(picture_paths(glyph_picture(design, design.glyph(glyph), bold)))
        drawn = mask([font_glyph_path(font, glyph, {"wght": 700})])
        assert iou(engine, drawn) >= 0.99


def test_ufo_outlines_are_integer_overlap_free_and_counter_clockwise(built):
    ufo = ufoLib2.Font.open(built[".ufo"])
    assert ufo.glyphOrder == [".notdef", "l", "o", "x", "space"]
    x = ufo["x"]
    assert len(x.contours) == 1  # the two bars of x are one outline
    for glyph in (ufo["l"], ufo["o"], x):
        for contour in glyph.contours:
            for p in contour.points:
                assert p.x == int(p.x) and p.y == int(p.y)
            first = contour.points[0]
            assert first.type is not None  # starts on-curve
    o = ufo["o"]
    areas = []
    for contour in o.contours:
        pen = AreaPen()
        contour.draw(pen)
        areas.append(pen.value)
    assert len(areas) == 2 and max(areas) > 0 > min(areas)  # outer CCW, counter CW
    assert any(p.type == "curve" for c in o.contours for p in c.points)


def test_variable_instances_at_masters_equal_the_masters(design, built):
    vf = TTFont(str(built["var"]))
    for master, ufo in zip(design.masters, master_ufos(design), strict=True):
        static = compile_static(ufo, ".ttf")
        inst = instantiateVariableFont(TTFont(str(built["var"])), dict(master.location))
        for name in ("l", "o", "x"):
            a = inst["glyf"][name].getCoordinates(inst["glyf"])[0]
            b = static["glyf"][name].getCoordinates(static["glyf"])[0]
            assert np.array_equal(np.array(a), np.array(b)), (master.name, name)
            assert inst["hmtx"][name][0] == static["hmtx"][name][0]
    assert vf["fvar"].axes[0].axisTag == "wght"
    assert vf["glyf"]["x"].flags[0] & 0x40  # overlaps are flagged


def test_instance_between_masters_is_between(built):
    font = TTFont(str(built["var"]))
    area = {}
    for w in (400, 550, 700):
        area[w] = mask([font_glyph_path(font, "l", {"wght": w})]).sum()
    assert area[400] < area[550] < area[700]


def test_variable_ufo_build_writes_a_designspace_that_fontmake_can_build(design, built,
                                                                         tmp_path):
    import ufo2ft
    from fontTools.designspaceLib import DesignSpaceDocument

    path = build(design, tmp_path / "test.ufo", variable=True)
    assert path == tmp_path / "test.designspace"
    doc = DesignSpaceDocument.fromfile(str(path))
    assert [(a.tag, a.name, a.minimum, a.default, a.maximum) for a in doc.axes] == [
        ("wght", "Weight", 400, 400, 700)]
    assert [s.filename for s in doc.sources] == ["test-Regular.ufo", "test-Bold.ufo"]
    assert [s.location for s in doc.sources] == [{"Weight": 400}, {"Weight": 700}]
    assert [(i.styleName, i.location) for i in doc.instances] == [
        ("Regular", {"Weight": 400}), ("Bold", {"Weight": 700})]
    doc.loadSourceFonts(ufoLib2.Font.open)
    assert "gvar" in ufo2ft.compileVariableTTF(doc)  # as fontmake builds it
    theirs = ufo2ft.compileVariableTTF(doc, optimizeGvar=False)  # as we build it
    ours = TTFont(str(built["var"]))
    assert theirs.getGlyphOrder() == ours.getGlyphOrder()
    for name in ("l", "o", "x"):
        a = theirs["glyf"][name].getCoordinates(theirs["glyf"])[0]
        b = ours["glyf"][name].getCoordinates(ours["glyf"])[0]
        assert np.array_equal(np.array(a), np.array(b)), name
        assert theirs["gvar"].variations[name] == ours["gvar"].variations[name]
    names = [ours["name"].getDebugName(i.subfamilyNameID) for i in ours["fvar"].instances]
    assert names == ["Regular", "Bold"]
    assert [i.coordinates for i in ours["fvar"].instances] == [{"wght": 400}, {"wght": 700}]
