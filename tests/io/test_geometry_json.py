"""Geometry JSON (DESIGN §3.3): exact round trips and pointed errors."""

import copy
import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from skeletal.errors import GeometryError, InputError, ValidationError
from skeletal.io.geometry_json import (
    geometry_json_bytes,
    geometry_to_picture,
    picture_to_geometry,
)
from skeletal.model.picture import Picture, ShapeInfo
from skeletal.model.shapes import ImageShape
from skeletal.model.style import Style

finite = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)
ring = st.lists(st.tuples(finite, finite), min_size=1, max_size=12)
styles = st.builds(
    Style,
    fill=st.sampled_from(["black", "#ff8000", "rgba(1, 2, 3, 0.5)", None]),
    stroke=st.sampled_from([None, "red"]),
    stroke_width=st.floats(0, 20),
    opacity=st.floats(0, 1),
    fill_rule=st.sampled_from(["nonzero", "evenodd"]),
    stroke_mode=st.sampled_from(["outline", "hairline"]),
    stroke_linejoin=st.sampled_from(["miter", "round", "bevel"]),
    stroke_linecap=st.sampled_from(["butt", "round", "square"]),
    stroke_miterlimit=st.floats(1, 10),
)


@st.composite
def pictures(draw):
    parts = []
    for _ in range(draw(st.integers(0, 4))):
        style, hide = draw(styles), draw(st.booleans())
        if draw(st.booleans()):
            rings = draw(st.lists(st.tuples(ring, st.booleans()), max_size=3))
            parts.append((ShapeInfo("path", style, hide_backface=hide),
                          [(np.array(r, float).reshape(-1, 2), c) for r, c in rings]))
        else:
            pts = np.array(draw(st.lists(st.tuples(finite, finite), max_size=12)), float)
            pts = pts.reshape(-1, 2)
            radius = draw(st.floats(0, 50))
            parts.append((ShapeInfo("points", style, radius, hide_backface=hide), [(pts, False)]))
    return Picture.build(parts)


def assert_same(a: Picture, b: Picture):
    assert np.array_equal(a.coords, b.coords)
    assert np.array_equal(a.ring_offsets, b.ring_offsets)
    assert np.array_equal(a.ring_closed, b.ring_closed)
    assert np.array_equal(a.shape_offsets, b.shape_offsets)
    assert a.shapes == b.shapes


@settings(max_examples=60, deadline=None)
@given(pictures())
def test_round_trip_is_exact(picture):
    data = picture_to_geometry(picture, {"width": 800, "height": 600})
    assert_same(geometry_to_picture(data), picture)
    # and through JSON text
    assert_same(geometry_to_picture(json.loads(json.dumps(data))), picture)
    # and through the bulk writer, which gives the same document
    text = geometry_json_bytes(picture, {"width": 800, "height": 600})
    assert json.loads(text) == json.loads(json.dumps(data))
    assert_same(geometry_to_picture(json.loads(text)), picture)


def test_bulk_writer_refuses_non_finite_coordinates():
    pic = Picture.build([(ShapeInfo("path", Style()), [(np.array([[0, 0], [np.nan, 1.0]]),
                                                         False)])])
    with pytest.raises(GeometryError, match="non-finite"):
        geometry_json_bytes(pic)


def test_layout_matches_design():
    square = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], float)
    pic = Picture.build([
        (ShapeInfo("path", Style(fill="red", fill_rule="evenodd")), [(square, True),
                                                                    (square[:2], False)]),
        (ShapeInfo("points", Style(fill="blue"), 2.5), [(np.array([[1.0, 2.0]]), False)]),
    ])
    data = picture_to_geometry(pic, {"width": 100, "height": 50, "background": "#fff"})
    assert data == {
        "skeletal_geometry": 1,
        "canvas": {"width": 100.0, "height": 50.0, "background": "#fff"},
        "shapes": [
            {"type": "path",
             "subpaths": [{"points": square.tolist(), "closed": True},
                          {"points": [[0.0, 0.0], [10.0, 0.0]], "closed": False}],
             "fill": "red", "stroke": "none", "stroke_width": 1.0, "opacity": 1.0,
             "fill_rule": "evenodd"},
            {"type": "points", "points": [[1.0, 2.0]], "radius": 2.5, "fill": "blue",
             "stroke": "none", "stroke_width": 1.0, "opacity": 1.0, "fill_rule": "nonzero"},
        ],
    }
    json.dumps(data, allow_nan=False)
    assert picture_to_geometry(pic)["canvas"] is None


def test_image_shapes_keep_placement_but_not_pixels():
    img = ImageShape(np.zeros((2, 2, 4), np.uint8), 1.0, 2.0, 30.0, 40.0, href="a.png")
    rect = np.array([[1, 2], [31, 2], [31, 42], [1, 42]], float)
    pic = Picture.build([(ShapeInfo("image", Style(opacity=0.5), image=img), [(rect, True)])])
    data = picture_to_geometry(pic)
    shape = data["shapes"][0]
    assert shape["type"] == "image" and shape["href"] == "a.png"
    assert (shape["x"], shape["y"], shape["width"], shape["height"]) == (1.0, 2.0, 30.0, 40.0)
    back = geometry_to_picture(data)
    assert back.shapes[0].kind == "image" and back.shapes[0].image is None
    assert back.shapes[0].style.opacity == 0.5
    assert np.array_equal(back.coords, rect)


# -- errors ---------------------------------------------------------------------------


def valid():
    return {
        "skeletal_geometry": 1,
        "canvas": {"width": 10, "height": 10},
        "shapes": [
            {"type": "path", "subpaths": [{"points": [[0, 0], [1, 1]], "closed": False}],
             "fill": "none", "stroke": "black", "stroke_width": 1, "opacity": 1,
             "fill_rule": "nonzero"},
            {"type": "points", "points": [[0, 0]], "radius": 1, "fill": "red"},
        ],
    }


def set_at(data, pointer, value):
    keys = [int(k) if k.isdigit() else k for k in pointer.strip("/").split("/")]
    target = data
    for k in keys[:-1]:
        target = target[k]
    target[keys[-1]] = value
    return data


@pytest.mark.parametrize(
    ("pointer", "value", "expected"),
    [
        ("/skeletal_geometry", 2, None),
        ("/canvas", [1, 2], None),
        ("/canvas/width", -1, None),
        ("/canvas/height", "tall", None),
        ("/shapes", {}, None),
        ("/shapes/0", "path", None),
        ("/shapes/0/type", "polygon", None),
        ("/shapes/0/subpaths", "M 0 0", None),
        ("/shapes/0/subpaths/0", [[0, 0]], None),
        ("/shapes/0/subpaths/0/closed", "yes", None),
        ("/shapes/0/subpaths/0/points", [[0, 0], [1]], "/shapes/0/subpaths/0/points/1"),
        ("/shapes/0/subpaths/0/points/1", [1, True], None),
        ("/shapes/0/subpaths/0/points/1", [1, float("nan")], None),
        ("/shapes/0/fill", 3, None),
        ("/shapes/0/stroke_width", -2, None),
        ("/shapes/0/opacity", 1.5, None),
        ("/shapes/0/fill_rule", "odd", None),
        ("/shapes/0/stroke_linejoin", "sharp", None),
        ("/shapes/0/backface", "front", None),
        ("/shapes/1/radius", None, None),
        ("/shapes/1/points", [[0, "1"]], "/shapes/1/points/0"),
        ("/shapes/1/colour", "red", None),
    ],
)
def test_malformed_input_names_the_pointer(pointer, value, expected):
    data = set_at(valid(), pointer, value)
    with pytest.raises(InputError) as e:
        geometry_to_picture(data)
    assert e.value.where == (expected or pointer)
    assert str(e.value).startswith(f"{expected or pointer}: ")


def test_every_problem_is_reported():
    data = valid()
    data["shapes"][0]["opacity"] = 2
    data["shapes"][1]["radius"] = "big"
    with pytest.raises(ValidationError) as e:
        geometry_to_picture(data)
    pointers = [p for p, _ in e.value.problems]
    assert pointers == ["/shapes/0/opacity", "/shapes/1/radius"]


def test_not_an_object():
    with pytest.raises(InputError) as e:
        geometry_to_picture([1, 2])
    assert e.value.where == "/"


def test_valid_reads():
    pic = geometry_to_picture(valid())
    assert pic.shape_count == 2
    assert pic.shapes[0].style.fill is None and pic.shapes[0].style.stroke == "black"
    assert pic.shapes[1].kind == "points" and pic.shapes[1].radius == 1.0
    data = valid()
    data["canvas"] = None
    geometry_to_picture(copy.deepcopy(data))
