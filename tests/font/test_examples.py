"""The gallery's font designs (Figs. 21-23) build into valid fonts that draw what the
engine draws; changing one stroke definition changes every glyph that applies it."""

from pathlib import Path

import pytest
from fontTools.ttLib import TTFont

from skeletal.font import build, load_design
from skeletal.font.glyphs import glyph_picture

from .helpers import font_glyph_path, iou, mask, picture_paths, sanitize, shaped

FONTS = Path(__file__).parent.parent.parent / "examples" / "fonts"
LETTERS = "kilnohm"


@pytest.fixture(scope="module")
def roman():
    return load_design(FONTS / "roman.json")


@pytest.fixture(scope="module")
def roman_fonts(roman, tmp_path_factory):
    out = tmp_path_factory.mktemp("roman")
    return (build(roman, out / "roman.otf"), build(roman, out / "roman-var.ttf", variable=True),
            build(roman, out / "roman.ttf"))


def test_roman_fonts_are_valid_and_shape(roman_fonts, tmp_path):
    for path in roman_fonts:
        sanitize(path, tmp_path)
        glyphs = shaped(path, "him")
        assert [g for g, _ in glyphs] == ["h", "i", "m"]
        font = TTFont(str(path))
        assert [a for _, a in glyphs] == [font["hmtx"][g][0] for g in "him"]
    assert [a.axisTag for a in TTFont(str(roman_fonts[1]))["fvar"].axes] == ["wght"]


@pytest.mark.parametrize("letter", LETTERS)
def test_roman_glyphs_match_the_engine_in_both_masters(roman, roman_fonts, letter):
    otf, var, ttf = (TTFont(str(p)) for p in roman_fonts)
    regular, bold = roman.masters
    glyph = roman.glyph(letter)
    engine = mask(picture_paths(glyph_picture(roman, glyph)))
    for font in (otf, var, ttf):
        assert iou(engine, mask([font_glyph_path(font, letter)])) >= 0.99
    heavy = mask(picture_paths(glyph_picture(roman, glyph, bold)))
    assert iou(heavy, mask([font_glyph_path(var, letter, dict(bold.location))])) >= 0.99
    assert heavy.sum() > 1.2 * engine.sum()


def test_changing_one_definition_changes_every_glyph_that_applies_it(roman, tmp_path):
    shoes = load_design(FONTS / "fig22_shoes.json")  # Fig. 22: a new "stem" (and h's leg)
    a = TTFont(str(build(roman, tmp_path / "a.otf")))
    b = TTFont(str(build(shoes, tmp_path / "b.otf")))
    for letter in LETTERS:
        same = iou(mask([font_glyph_path(a, letter)]), mask([font_glyph_path(b, letter)]))
        if letter == "o":  # four arches, no stem
            assert same == 1.0
        else:
            assert same < 0.995, letter


def test_composite_places_one_design_in_several_glyphs(tmp_path):
    design = load_design(FONTS / "fig23_composite.json")
    path = build(design, tmp_path / "c.otf")
    sanitize(path, tmp_path)
    assert [g for g, _ in shaped(path, "禾日香")] == ["uni79BE", "uni65E5", "uni9999"]
    fonts = TTFont(str(path)), TTFont(str(build(design, tmp_path / "c.ttf")))
    for glyph in design.glyphs:
        engine = mask(picture_paths(glyph_picture(design, glyph)))
        for font in fonts:
            assert iou(engine, mask([font_glyph_path(font, glyph.name)])) >= 0.99, glyph.name
    he = design.document(design.glyph("uni79BE"))
    xiang = design.document(design.glyph("uni9999"))
    assert len(xiang.items) == len(he.items) + 4  # 禾's five strokes and 日's four
    # placed paths are squeezed, stroke widths are not
    assert [a.width for a in xiang.items[:5]] == [a.width for a in he.items]
    h0 = he.items[2].path.nodes()  # the vertical of 禾
    h1 = xiang.items[2].path.nodes()
    assert abs(h1[-1, 1] - h1[0, 1]) < 0.7 * abs(h0[-1, 1] - h0[0, 1])
