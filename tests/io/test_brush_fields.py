"""Brush fields of documents (DESIGN §8): modes, tiles, flips, tints, rigid and nearest
anchors, and the "did you mean" hints of their problems."""

from __future__ import annotations

import copy

import numpy as np
import pytest

import skeletal
from skeletal import library
from skeletal.errors import ValidationError
from skeletal.io import document
from skeletal.model.application import Application


def parse_document(doc):
    return document.parse_document(doc, resolve=library.resolve)


BAR = {"type": "polygon", "points": [[0, -5], [100, -5], [100, 5], [0, 5]]}


def doc_with(app_fields=None, stroke_fields=None, extra_strokes=None) -> dict:
    strokes = {"s": {"backbone": [[0, 0], [100, 0]], "flesh": [copy.deepcopy(BAR)],
                     **(stroke_fields or {})}, **(extra_strokes or {})}
    item = {"type": "application", "stroke": "s", "path": "M 0 0 L 300 0 L 300 200",
            "width": 10, **(app_fields or {})}
    return {"skeletal": 1, "canvas": {"width": 400, "height": 300}, "strokes": strokes,
            "items": [item]}


def problems(doc) -> list[tuple[str, str]]:
    with pytest.raises(ValidationError) as info:
        parse_document(doc)
    return info.value.problems


def test_brush_fields_reach_the_application():
    doc = doc_with({"mode": "tile", "spacing": 0.25, "flip": "along", "tint": "#336699",
                    "start_tile": "cap", "corner_tile": "library:rope"},
                   extra_strokes={"cap": {"backbone": [[0, 0], [10, 0]],
                                          "flesh": [copy.deepcopy(BAR)]}})
    app = parse_document(doc).items[0]
    assert isinstance(app, Application)
    assert (app.mode, app.spacing, app.flip, app.tint) == ("tile", 0.25, "along", "#336699")
    assert app.start_tile.name == "cap" and app.corner_tile.name == "rope"
    assert app.end_tile is None


def test_definition_mode_is_the_default_of_its_applications():
    app = parse_document(doc_with(stroke_fields={"mode": "tile"})).items[0]
    assert app.mode is None and app.brush_mode == "tile"
    assert parse_document(doc_with()).items[0].brush_mode == "stretch"


def test_rigid_and_nearest_anchors():
    fields = {"anchors": {"head": {"at": "end", "rigid": True}, "tail": {"at": 0.0}},
              "flesh": [dict(BAR, anchor="nearest"),
                        {"type": "polygon", "points": [[90, -8], [100, 0], [90, 8]],
                         "anchor": "head"}]}
    doc = parse_document(doc_with(stroke_fields=fields))
    stroke = doc.strokes["s"]
    assert [a.rigid for a in stroke.anchors] == [True, False]
    pic = stroke.flesh(0.1)
    # the bar's vertices follow the nearer anchor: x = 0 → tail (1), x = 100 → head (0)
    assert list(pic.anchors[:4]) == [1, 0, 0, 1]
    assert skeletal.picture(doc).shape_count == 2


@pytest.mark.parametrize("fields, pointer, hint", [
    ({"mode": "tiles"}, "/items/0/mode", 'did you mean "tile"?'),
    ({"flip": "acros"}, "/items/0/flip", 'did you mean "across"?'),
    ({"joint": "rund"}, "/items/0/joint", 'did you mean "round"?'),
    ({"widht": 3}, "/items/0/widht", 'did you mean "width"?'),
    ({"stroke": "S"}, "/items/0/stroke", 'did you mean "s"?'),
    ({"stroke": "rope"}, "/items/0/stroke", 'did you mean "library:rope"?'),
    ({"stroke": "library:rop"}, "/items/0/stroke", 'did you mean "library:rope"?'),
    ({"start_tile": "cape"}, "/items/0/start_tile", "unknown stroke"),
    ({"tint": "none"}, "/items/0/tint", "key colour"),
    ({"spacing": -1}, "/items/0/spacing", "≥ 0"),
])
def test_problems_name_the_place_and_suggest(fields, pointer, hint):
    found = problems(doc_with(fields))
    assert len(found) == 1, found
    assert found[0][0] == pointer and hint in found[0][1], found


def test_anchor_problems_suggest():
    fields = {"anchors": {"head": {"at": "end", "rigid": "yes"}},
              "flesh": [dict(BAR, anchor="haed")]}
    found = dict(problems(doc_with(stroke_fields=fields)))
    assert "true or false" in found["/strokes/s/anchors/head/rigid"]
    assert 'did you mean "head"?' in found["/strokes/s/flesh/0/anchor"]
    found = dict(problems(doc_with(stroke_fields={"anchors": {"nearest": {"at": "end"}}})))
    assert "other than" in found["/strokes/s/anchors/nearest"]
    found = dict(problems(doc_with(stroke_fields={"mode": "pattern"})))
    assert 'did you mean' not in found["/strokes/s/mode"]


def test_tiles_in_a_flesh_resolve_in_scope():
    inner = {"type": "application", "stroke": "cap", "path": "M 0 0 L 100 0", "width": 4,
             "mode": "tile", "end_tile": "cap"}
    doc = doc_with(stroke_fields={"flesh": [copy.deepcopy(BAR), inner]},
                   extra_strokes={"cap": {"backbone": [[0, 0], [10, 0]],
                                          "flesh": [copy.deepcopy(BAR)]}})
    pic = skeletal.picture(parse_document(doc))
    assert pic.shape_count > 2 and np.all(np.isfinite(pic.coords))
