"""The document session without a browser: changes, undo/redo, atomic saves,
read-only documents, z-order, and the engine's per-item cache."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import skeletal
from skeletal.editor.define import make_stroke
from skeletal.editor.engine import Engine, dependencies
from skeletal.editor.guard import inside
from skeletal.editor.session import ChangeError, Session, document_text, reorder
from skeletal.errors import InputError

TRIANGLE = {"type": "polygon", "points": [[0, 0], [40, 0], [20, 30]], "fill": "#c33"}
ROPE = {"type": "application", "stroke": "library:rope", "path": "M 10 50 C 60 0 120 90 190 40",
        "width": 14}


def test_changes_undo_redo_and_saves(tmp_path):
    doc = tmp_path / "d.json"
    s = Session(doc)
    assert not doc.exists()
    s.change({"kind": "add", "items": [TRIANGLE]})
    s.change({"kind": "add", "items": [ROPE]})
    assert json.loads(doc.read_text())["items"] == [TRIANGLE, ROPE]
    s.change({"kind": "replace", "items": {"1": {**ROPE, "width": 30}}})
    s.change({"kind": "order", "indices": [1], "to": "back"})
    assert [it["type"] for it in json.loads(doc.read_text())["items"]] == ["application",
                                                                           "polygon"]
    for _ in range(4):
        assert s.undo()
    assert not s.undo()
    assert json.loads(doc.read_text())["items"] == []
    for _ in range(4):
        assert s.redo()
    assert json.loads(doc.read_text())["items"] == [{**ROPE, "width": 30}, TRIANGLE]
    skeletal.load(doc)


def test_a_change_that_breaks_the_document_is_refused(tmp_path):
    doc = tmp_path / "d.json"
    s = Session(doc)
    s.change({"kind": "add", "items": [TRIANGLE]})
    before = doc.read_bytes()
    for bad in ({"kind": "add", "items": [{**ROPE, "width": "wide"}]},
                {"kind": "add", "items": [{**ROPE, "stroke": "nothing"}]},
                {"kind": "delete", "indices": [5]},
                {"kind": "stroke", "name": "library:x", "definition": {}},
                {"kind": "nonsense"}, "not a change"):
        with pytest.raises(ChangeError):
            s.change(bad)
    assert doc.read_bytes() == before
    assert s.items == [TRIANGLE]
    assert not s.change({"kind": "replace", "items": {"0": TRIANGLE}})  # no-op: no step


def test_read_only_documents_are_never_written(tmp_path):
    doc = tmp_path / "bad.json"
    doc.write_text('{"skeletal": 1, "canvas": {"width": 10, "height": 10}, "items": [{"type": 1}]}')
    before = doc.read_bytes()
    s = Session(doc)
    assert s.readonly and s.errors and str(doc) in s.errors[0]
    with pytest.raises(ChangeError):
        s.change({"kind": "add", "items": [TRIANGLE]})
    assert not s.undo()
    s.save()
    assert doc.read_bytes() == before
    (tmp_path / "torn.json").write_text('{"skeletal": 1, "canv')
    assert Session(tmp_path / "torn.json").readonly


def test_document_text_round_trips():
    data = json.loads(json.dumps({"skeletal": 1, "canvas": {"width": 5, "height": 5},
                                  "strokes": {"s": {"backbone": [[0, 0], [1, 0]],
                                                    "flesh": [TRIANGLE]}},
                                  "items": [ROPE, {**ROPE, "width_profile": [[0, 1], [1, 2]]}]}))
    text = document_text(data)
    assert json.loads(text) == data
    assert '"points": [[0, 0], [40, 0], [20, 30]]' in text


@given(n=st.integers(1, 12), data=st.data())
def test_reorder_is_a_permutation_keeping_relative_order(n, data):
    items = list(range(n))
    chosen = data.draw(st.lists(st.integers(0, n - 1), unique=True, min_size=1))
    for to in ("front", "back", "forward", "backward"):
        out = reorder(items, chosen, to)
        assert sorted(out) == items
        picked = [i for i in out if i in chosen]
        assert picked == sorted(chosen)
        if to == "front":
            assert out[-len(chosen):] == sorted(chosen)
        if to == "back":
            assert out[:len(chosen)] == sorted(chosen)


def test_engine_matches_the_cli_and_recomputes_only_changes(tmp_path):
    strokes = {"bar": {"backbone": [[0, 0], [100, 0]], "flesh": [
        {"type": "polygon", "points": [[0, -5], [100, -5], [100, 5], [0, 5]]}]}}
    items = [TRIANGLE, ROPE, {"type": "application", "stroke": "bar",
                              "path": "M 20 120 L 180 140", "width": 8}]
    canvas = {"width": 200, "height": 200}
    engine = Engine(tmp_path)
    parts = [engine.render(it, i, strokes, canvas) for i, it in enumerate(items)]
    assert all(p.error is None for p in parts)
    ref = skeletal.load({"skeletal": 1, "canvas": canvas, "strokes": strokes,
                         "items": items}).picture()
    mine = np.vstack([p.coords for p in parts])
    assert mine.shape == ref.coords.shape
    assert np.max(np.abs(mine - ref.coords)) < 1e-3  # float32 of page units
    again = [engine.render(it, i, strokes, canvas) for i, it in enumerate(items)]
    assert all(a is b for a, b in zip(parts, again, strict=True))  # cached
    thicker = {"bar": {**strokes["bar"], "thickness": 20}}
    changed = [engine.render(it, i, thicker, canvas) for i, it in enumerate(items)]
    assert [a is b for a, b in zip(parts, changed, strict=True)] == [True, True, False]
    assert dependencies(["bar"], thicker) == thicker


def test_engine_reports_errors_as_the_cli_does(tmp_path):
    engine = Engine(tmp_path, "doc.json")
    r = engine.render({**ROPE, "stroke": "library:nope"}, 3, {}, {"width": 9, "height": 9})
    assert r.error.startswith("doc.json") and "/items/3/stroke" in r.error
    assert "unknown library stroke" in r.error


@pytest.mark.parametrize("name", ["../x.svg", "/etc/passwd", "a/../../x", "", "a\x00b",
                                  "C:\\x.svg", "\\\\server\\share\\x.svg"])
def test_inside_refuses_names_outside_the_folder(tmp_path, name):
    with pytest.raises(InputError):
        inside(tmp_path, name, "p")


def test_inside_accepts_names_in_the_folder(tmp_path):
    assert inside(tmp_path, "sub/../x.svg", "p") == (tmp_path / "x.svg").resolve()


def test_gradients_and_images_go_as_the_svg_writers_elements(tmp_path):
    data_dir = __import__("pathlib").Path(__file__).resolve().parents[1] / "data" / "drawings"
    (tmp_path / "g.svg").write_bytes((data_dir / "gradients.svg").read_bytes())
    strokes = {"g": {"svg": "g.svg"}}
    item = {"type": "application", "stroke": "g", "path": "M 10 10 C 50 40 90 0 150 20",
            "width": 30}
    engine = Engine(tmp_path)
    a = engine.render(item, 0, strokes, {"width": 200, "height": 100})
    b = engine.render({**item, "width": 31}, 1, strokes, {"width": 200, "height": 100})
    assert a.error is None and [s["kind"] for s in a.shapes] == ["svg"]
    assert "url(#i" + a.key in a.shapes[0]["svg"] and 'id="i' + a.key in a.shapes[0]["svg"]
    ids = set(__import__("re").findall(r'id="([^"]+)"', a.shapes[0]["svg"] + b.shapes[0]["svg"]))
    assert len(ids) == a.shapes[0]["svg"].count('id="') + b.shapes[0]["svg"].count('id="')
    examples = __import__("pathlib").Path(__file__).resolve().parents[2] / "examples"
    doc = json.loads((examples / "image_flesh.json").read_text())
    engine = Engine(examples)
    parts = [engine.render(it, i, doc.get("strokes", {}), doc["canvas"])
             for i, it in enumerate(doc["items"])]
    assert any("<image" in s.get("svg", "") for p in parts for s in p.shapes)
    assert all(p.error is None for p in parts)


def _define(anchors):
    data = {"skeletal": 1, "canvas": {"width": 200, "height": 100}, "strokes": {},
            "items": [TRIANGLE, ROPE]}
    return make_stroke(data, {"name": "s", "indices": [0], "backbone": [[0, 0], [40, 0]],
                              "anchors": anchors})


@pytest.mark.parametrize("given_, written", [
    ("end", {"at": "end"}), (0.25, {"at": 0.25}), ({"at": "start"}, {"at": "start"}),
    ({"at": "middle", "rigid": True}, {"at": "middle", "rigid": True}),
    ({"at": 1, "rigid": False}, {"at": 1.0})])
def test_make_stroke_anchor_places_and_rigid(given_, written):
    change = _define({"0": given_})
    definition = change["changes"][0]["definition"]
    assert definition["anchors"] == {"a1": written}
    assert definition["flesh"][0]["anchor"] == "a1"


@pytest.mark.parametrize("bad", ["top", 1.5, -0.1, True, {"rigid": True}, {"at": "end", "x": 1},
                                 {"at": "end", "rigid": "yes"}, {"at": 2}])
def test_make_stroke_refuses_bad_anchors(bad):
    with pytest.raises(InputError) as e:
        _define({"0": bad})
    assert e.value.where.startswith("anchors/0")
