"""Picture as a Python value: repr, equality, concatenation and __geo_interface__
(shapely as the reader)."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
import shapely.geometry

from skeletal import Application, Picture, Stroke, apply
from skeletal.geometry.path import Subpath
from skeletal.model import PathShape
from skeletal.model.picture import ShapeInfo
from skeletal.model.style import Style

SQUARE = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], float)
HOLE = np.array([[3, 3], [3, 7], [7, 7], [7, 3]], float)


def donut(rule="evenodd") -> Picture:
    return Picture.build([(ShapeInfo("path", Style(fill="red", fill_rule=rule)),
                           [(SQUARE, True), (HOLE, True)])])


def test_repr_summarises():
    text = repr(donut())
    assert text.startswith("<Picture: 1 shape (1 path), 2 rings, 8 vertices, bounds [0, 0, 10, 10")
    assert repr(Picture.empty()) == "<Picture: 0 shapes (no shapes), 0 rings, 0 vertices>"


def test_equality_is_exact_and_equals_exact_takes_a_tolerance():
    a, b = donut(), donut()
    assert a == b and hash(a) == hash(b) and a != donut("nonzero")
    moved = a.transformed([[1, 0, 1e-7], [0, 1, 0]])
    assert moved != a
    assert moved.equals_exact(a, 1e-6) and not moved.equals_exact(a, 1e-8)
    assert not a.equals_exact(Picture.concat([a, a]), 1.0)
    assert a != "a picture"
    stroke = Stroke.create([[0, 0], [10, 0]], [PathShape((Subpath.polyline(SQUARE - [0, 5],
                                                                            True),))])
    p1 = apply(Application(stroke, "M 0 0 C 10 -10 20 10 30 0"))
    assert p1 == apply(Application(stroke, "M 0 0 C 10 -10 20 10 30 0"))


def test_concat_forms():
    a, b = donut(), donut().transformed([[1, 0, 20], [0, 1, 0]])
    both = Picture.concat([a, b])
    assert both == Picture.concat(a, b) == a + b
    assert both.shape_count == 2 and both.ring_count == 4
    assert Picture.concat([]) == Picture.empty()
    with pytest.raises(TypeError):
        Picture.concat([a, "b"])


@pytest.mark.parametrize("rule", ["evenodd", "nonzero"])
def test_geo_interface_is_read_by_shapely(rule):
    geom = shapely.geometry.shape(donut(rule))
    assert geom.geom_type == "GeometryCollection"
    poly = geom.geoms[0]
    assert poly.geom_type == "Polygon" and poly.is_valid
    # evenodd: the inner ring is a hole; nonzero: it is a hole because it winds the other way
    assert poly.area == pytest.approx(100 - 16)


def test_geo_interface_of_an_application_matches_its_rings():
    stroke = Stroke.create([[0, 0], [100, 0]], [
        PathShape((Subpath.polyline([[0, -5], [100, -5], [100, 5], [0, 5]], True),)),
        PathShape((Subpath.polyline([[0, 0], [100, 0]]),), Style(fill=None, stroke="blue",
                                                                 stroke_mode="hairline")),
    ])
    pic = apply(Application(stroke, "M 0 0 C 40 -60 80 60 120 0", width=10))
    geom = shapely.geometry.shape(pic)
    band, line = geom.geoms
    assert band.geom_type == "Polygon" and line.geom_type == "LineString"
    assert band.area == pytest.approx(abs(pic.signed_areas()[0]), rel=1e-12)
    assert np.allclose(np.asarray(line.coords), pic.ring(1))
    features = pic.geo_features["features"]
    assert [f["properties"]["stroke"] for f in features] == [None, "blue"]
    assert shapely.geometry.shape(features[0]["geometry"]).equals(band)


def test_dots_become_multipoints():
    pic = Picture.build([(ShapeInfo("points", Style(), radius=2.0),
                          [(np.array([[0, 0], [5, 5]], float), False)])])
    geom = shapely.geometry.shape(pic).geoms[0]
    assert geom.geom_type == "MultiPoint" and len(geom.geoms) == 2
