"""Font designs are checked whole: every problem named by JSON pointer, collected."""

import copy

import pytest

from skeletal.cli import main
from skeletal.errors import ValidationError
from skeletal.font import load_design
from skeletal.font.glyphs import glyph_picture

from .helpers import BAR, app, bar, small_design


def problems(design) -> list[tuple[str, str]]:
    with pytest.raises(ValidationError) as e:
        load_design(design)
    return e.value.problems


def test_every_problem_is_collected_with_its_pointer():
    d = small_design()
    d["glyphs"]["l"]["items"][0]["width"] = "wide"
    d["glyphs"]["o"]["unicode"] = [ord("l")]
    d["glyphs"]["x"]["advance"] = -1
    d["info"]["unitsPerEm"] = "many"
    d["info"]["colour"] = 1
    d["masters"]["Bold"]["strokes"]["nib"] = bar([BAR])
    d["glyphs"]["9bad"] = {"advance": 10}
    found = dict(problems(d))
    assert set(found) >= {"/glyphs/l/items/0/width", "/glyphs/o/unicode", "/glyphs/x/advance",
                          "/info/unitsPerEm", "/info/colour", "/masters/Bold/strokes/nib",
                          "/glyphs/9bad"}
    assert "U+006C" in found["/glyphs/o/unicode"]


def test_unknown_keys_and_strokes_are_reported():
    d = small_design()
    d["glyphs"]["l"]["widht"] = 3
    d["glyphs"]["o"]["items"][0]["stroke"] = "nib"
    d["extra"] = {}
    found = dict(problems(d))
    assert "/glyphs/l/widht" in found and "/extra" in found
    assert "/glyphs/o/items/0/stroke" in found


def test_a_broken_shared_stroke_is_reported_once():
    d = small_design()
    d["strokes"]["bar"]["thickness"] = -1
    found = problems(d)
    assert [p for p, _ in found].count("/strokes/bar/thickness") == 1


def test_exception_stroke_errors_point_into_the_glyph():
    d = small_design()
    d["glyphs"]["l"]["strokes"] = {"bar": {"backbone": [[0, 0], [0, 0]], "flesh": [BAR]}}
    assert "/glyphs/l/strokes/bar/backbone" in dict(problems(d))


def test_masters_need_one_default_and_known_axes():
    d = small_design()
    d["masters"]["Bold"]["location"] = {"wght": 400}
    d["masters"]["Regular"]["location"] = {"wdth": 100}
    found = dict(problems(d))
    assert "/masters/Regular/location/wdth" in found
    d = small_design()
    d["masters"]["Regular"]["location"] = {"wght": 500}
    assert "/masters" in dict(problems(d))
    d = small_design()
    d["masters"]["Bold"]["location"] = {"wght": 900}
    assert "/masters/Bold/location/wght" in dict(problems(d))


def test_an_exception_changes_only_its_glyph():
    d = small_design()
    wide = copy.deepcopy(d)
    wide["glyphs"]["l"]["strokes"] = {"bar": bar([{"type": "polygon", "points": [
        [0, -10], [100, -10], [100, 10], [0, 10]]}])}
    plain, excepted = load_design(d), load_design(wide)
    a = glyph_picture(plain, plain.glyph("l")).bounds()
    b = glyph_picture(excepted, excepted.glyph("l")).bounds()
    assert a[2] - a[0] == pytest.approx(80) and b[2] - b[0] == pytest.approx(160)
    assert (glyph_picture(plain, plain.glyph("o")).bounds()
            == glyph_picture(excepted, excepted.glyph("o")).bounds()).all()


def test_components_are_placed_by_their_paths_keeping_stroke_weight():
    d = small_design()
    d["components"] = {"stem": {"items": [app("M 0 -500 L 0 0", 80)]}}
    d["glyphs"]["ll"] = {"advance": 600, "components": [
        {"name": "stem", "offset": [150, 0]},
        {"name": "stem", "offset": [450, 0], "scale": [1, 1.4]}]}
    design = load_design(d)
    pic = glyph_picture(design, design.glyph("ll"))
    assert pic.shape_count == 4  # a bar and a round end per placed application
    first, second = pic.select([True, False, False, False]), pic.select([False, False, True,
                                                                       False])
    assert first.bounds() == pytest.approx([110, -500, 190, 0])
    assert second.bounds() == pytest.approx([410, -700, 490, 0])


def test_unknown_component_and_bad_scale():
    d = small_design()
    d["glyphs"]["l"]["components"] = [{"name": "nope"}, {"name": "nope", "scale": 0}]
    d["components"] = {"c": {"items": []}}
    d["glyphs"]["o"]["components"] = [{"name": "c", "scale": [1, 0]}]
    found = dict(problems(d))
    assert "/glyphs/l/components/0/name" in found
    assert "/glyphs/o/components/0/scale" in found


def test_cli_writes_a_font_or_one_error_line(tmp_path, capsys):
    import json

    good = tmp_path / "d.json"
    good.write_text(json.dumps(small_design()))
    assert main(["font", str(good), "-o", str(tmp_path / "f.otf")]) == 0
    assert (tmp_path / "f.otf").stat().st_size > 500
    d = small_design()
    d["glyphs"]["l"]["items"][0]["width"] = "wide"
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(d))
    assert main(["font", str(bad), "-o", str(tmp_path / "g.otf")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bad.json" in err[0] and "/glyphs/l/items/0/width" in err[0]
    assert not (tmp_path / "g.otf").exists()
    assert main(["font", str(good), "-o", str(tmp_path / "f.woff")]) == 2
    one = small_design()
    del one["masters"], one["axes"]
    (tmp_path / "one.json").write_text(json.dumps(one))
    assert main(["font", str(tmp_path / "one.json"), "-o", str(tmp_path / "v.ttf"),
                 "--variable"]) == 2
    assert not (tmp_path / "v.ttf").exists()
