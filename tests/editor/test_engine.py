"""The engine's packed previews without a browser: each is the library's picture of
the item at the preview's tolerance (an item's own tolerance wins), its rings are the
picture's, the binary message decodes to exactly those float32 coordinates, and equal
keys come only from equal items and definitions."""

from __future__ import annotations

import json
import struct

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import skeletal
from skeletal.editor.engine import Engine, encode

BANDS = {"backbone": [[0, 0], [100, 0]], "thickness": 20, "flesh": [
    {"type": "polygon", "fill": "#c33",
     "points": [[x, -6 + 2 * np.sin(x / 7)] for x in range(0, 101, 5)]
     + [[x, 6 + np.cos(x / 9)] for x in range(100, -1, -5)]},
    {"type": "polyline", "stroke": "#36c", "stroke_width": 1.5,
     "points": [[0, 0], [50, 3], [100, 0]]}]}
CANVAS = {"width": 300, "height": 200}


def decode(message: bytes) -> tuple[dict, np.ndarray]:
    """What the page's socket.js decode() reads: the header and the float32 block."""
    (length,) = struct.unpack_from("<I", message)
    header = json.loads(message[4:4 + length])
    return header, np.frombuffer(message[4 + length:], "<f4").reshape(-1, 2)


def library_picture(item, tolerance):
    doc = skeletal.load({"skeletal": 1, "canvas": CANVAS, "strokes": {"bands": BANDS},
                         "items": [item]})
    return doc.picture(tolerance)


paths = st.lists(st.tuples(st.floats(10, 290), st.floats(10, 190)), min_size=4, max_size=7,
                 unique=True).map(lambda p: "M {} {} C {} {} {} {} {} {}".format(
                     *np.round(np.ravel(p[:4]), 2)))


@settings(max_examples=25, deadline=None)
@given(path=paths, tolerance=st.sampled_from([0.05, 0.2, 0.6]),
       own=st.sampled_from([None, 0.1]), joint=st.sampled_from(["mitre", "round"]))
def test_a_preview_is_the_librarys_picture_at_its_tolerance(path, tolerance, own, joint):
    item = {"type": "application", "stroke": "bands", "path": path, "width": 18,
            "joint": joint}
    if own is not None:
        item["tolerance"] = own
    engine = Engine(".")
    part = engine.render(item, 0, {"bands": BANDS}, CANVAS, tolerance)
    assert part.error is None, part.error
    ref = library_picture(item, tolerance)
    header, coords = decode(encode({"type": "preview"}, [part]))
    assert coords.dtype == np.float32 and coords.shape == ref.coords.shape
    assert np.array_equal(coords, ref.coords.astype(np.float32))
    # the rings sent are the picture's non-empty rings, shape by shape
    offsets, closed = ref.ring_offsets, ref.ring_closed
    want = [[[int(offsets[r]), int(offsets[r + 1] - offsets[r]), bool(closed[r])]
             for r in range(ref.shape_offsets[s], ref.shape_offsets[s + 1])
             if offsets[r + 1] > offsets[r]] for s in range(len(ref.shapes))]
    assert [s["rings"] for s in header["items"][0]["shapes"]] == want
    assert header["items"][0]["base"] == 0
    assert np.allclose(header["items"][0]["bbox"], ref.bounds())


def test_message_of_several_parts_and_an_error():
    engine = Engine(".")
    strokes = {"bands": BANDS}
    a = {"type": "application", "stroke": "bands", "path": "M 10 10 L 200 50", "width": 9}
    b = {"type": "polygon", "points": [[0, 0], [30, 0], [0, 30]]}
    bad = {"type": "application", "stroke": "bands", "path": "M 10 10 L 200", "width": 9}
    parts = [engine.render(x, i, strokes, CANVAS) for i, x in enumerate([a, bad, b])]
    header, coords = decode(encode({"type": "render"}, parts))
    entries = header["items"]
    assert entries[1]["error"] and "/items/1" in entries[1]["error"]
    assert [e["base"] for e in entries] == [0, len(parts[0].coords), len(parts[0].coords)]
    assert np.array_equal(coords, np.vstack([parts[0].coords, parts[2].coords]))


def test_keys_follow_the_item_and_every_definition_it_depends_on():
    engine = Engine(".")
    strokes = {"bands": BANDS, "outer": {"backbone": [[0, 0], [10, 0]], "flesh": [
        {"type": "application", "stroke": "bands", "path": "M 0 0 L 10 0", "width": 2}]}}
    item = {"type": "application", "stroke": "outer", "path": "M 10 10 L 90 40", "width": 9}
    key = engine.item_key(item, strokes, CANVAS, 0.3)
    assert engine.item_key(json.loads(json.dumps(item)), json.loads(json.dumps(strokes)),
                           dict(CANVAS), 0.3) == key  # equal JSON, other objects
    thinner = {**BANDS, "thickness": 19}
    others = [engine.item_key({**item, "width": 9.5}, strokes, CANVAS, 0.3),
              engine.item_key(item, strokes, CANVAS, 0.31),
              engine.item_key(item, strokes, {**CANVAS, "width": 301}, 0.3),
              engine.item_key(item, {**strokes, "bands": thinner}, CANVAS, 0.3)]
    assert len({key, *others}) == 5
    # a definition the item does not depend on leaves its key alone
    assert engine.item_key(item, {**strokes, "other": BANDS}, CANVAS, 0.3) == key
