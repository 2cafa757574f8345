"""Merged stroke rings against shapely's (GEOS, double precision) union of the same rings."""

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from skeletal.geometry.outline import stroke_outline
from skeletal.geometry.path import Subpath
from skeletal.geometry.union import union_rings
from skeletal.model.drawing import shapes_picture
from skeletal.model.shapes import PathShape
from skeletal.model.style import Style


def _signed_area(r):
    x, y = r[:, 0], r[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _check(rings):
    merged = union_rings(rings)
    exact = shapely.union_all([shapely.Polygon(r) for r in rings])
    ours = shapely.union_all([shapely.Polygon(r) for r in merged if _signed_area(r) > 0])
    holes = [shapely.Polygon(r) for r in merged if _signed_area(r) < 0]
    if holes:
        ours = ours.difference(shapely.union_all(holes))
    scale = max(1.0, float(np.abs(np.concatenate(rings)).max()))
    # the same region, up to single-precision rounding of new vertices
    assert ours.symmetric_difference(exact).area <= 1e-6 * scale * max(exact.length, 1.0)
    # rings do not overlap: their signed areas add up to the union's area
    assert sum(_signed_area(r) for r in merged) == pytest.approx(exact.area, rel=1e-6, abs=1e-9)
    # input vertices come back as the same doubles (not rounded to single precision)
    inputs = np.concatenate(rings)
    out = np.concatenate(merged)
    gap = np.min(np.hypot(*(out[:, None, :] - inputs[None, :, :]).transpose(2, 0, 1)), axis=1)
    near = gap < 1e-5 * scale
    assert np.count_nonzero(gap[near] == 0) >= 0.9 * np.count_nonzero(near), np.sort(gap[near])[:12]
    return merged


@settings(max_examples=40, deadline=None)
@given(st.integers(3, 40), st.booleans(), st.sampled_from(["mitre", "bevel", "round"]),
       st.sampled_from(["butt", "round", "square"]), st.floats(0.2, 8.0),
       st.integers(0, 2**32 - 1))
def test_matches_shapely_union(n, closed, join, cap, width, seed):
    rng = np.random.default_rng(seed)
    pts = np.cumsum(rng.normal(0, 5, (n, 2)), axis=0) + rng.uniform(-1000, 1000, 2)
    rings = stroke_outline(pts, closed, width, join, cap, 4.0, 0.01)
    if len(rings) >= 2:
        _check(list(rings))


def test_closed_polyline_stroke_is_an_annulus():
    t = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    pts = np.column_stack([50 * np.cos(t), 50 * np.sin(t)])
    merged = _check(list(stroke_outline(pts, True, 4.0, "mitre", "butt", 4.0, 0.01)))
    assert len(merged) == 2
    assert sorted(np.sign([_signed_area(r) for r in merged])) == [-1, 1]


def test_picture_of_a_stroked_polyline_has_merged_rings():
    zigzag = np.array([[0, 0], [10, 8], [20, 0], [30, 8], [40, 0]], float)
    shape = PathShape((Subpath.polyline(zigzag),), Style(fill=None, stroke="#000",
                                                         stroke_width=3.0))
    pic = shapes_picture([shape], 0.05)
    assert pic.ring_count == 1
    pieces = stroke_outline(zigzag, False, 3.0, "mitre", "butt", 4.0, 0.05)
    exact = shapely.union_all([shapely.Polygon(r) for r in pieces])
    assert shapely.Polygon(pic.ring(0)).area == pytest.approx(exact.area, rel=1e-6)


def test_single_and_empty_inputs_unchanged():
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    assert [r.tolist() for r in union_rings([square])] == [square.tolist()]
    assert union_rings([]) == []


def _star(n: int, radius: float = 100.0) -> np.ndarray:
    """A star polygon through ``n`` points of a circle, each step almost half way round
    (every edge crosses most others)."""
    a = 2 * np.pi * ((np.arange(n) * (n // 2 - 1)) % n) / n
    return np.c_[radius * np.cos(a), radius * np.sin(a)]


def _crossing_bounds(rings) -> tuple[int, int]:
    """Pairs of edges shapely says cross, and that number plus the pairs it says touch
    (an end on the other edge, where rounding may tip the sign either way): the oracle."""
    edges = [shapely.LineString([r[i], r[(i + 1) % len(r)]]) for r in rings for i in range(len(r))]
    tree = shapely.STRtree(edges)
    cross = touch = 0
    for i, e in enumerate(edges):
        cross += int(np.count_nonzero(tree.query(e, predicate="crosses") > i))
        touch += int(np.count_nonzero(tree.query(e, predicate="touches") > i))
    return cross, cross + touch


@settings(max_examples=15, deadline=None)
@given(st.integers(5, 40), st.booleans(), st.integers(0, 2**32 - 1))
def test_crossing_count_matches_shapely(n, closed, seed):
    """few_crossings' count lies between the pairs of edges shapely says cross and those
    plus the pairs that touch: True with that many allowed, False with fewer."""
    from skeletal.geometry.union import few_crossings

    pts = np.random.default_rng(seed).uniform(-50, 50, (n, 2))
    rings = stroke_outline(pts, closed, 3.0, "mitre", "butt", 4, 0.1)
    low, high = _crossing_bounds(rings)
    assert few_crossings(rings, most=high)
    assert low == 0 or not few_crossings(rings, most=low - 1)


def test_edges_crossing_too_often_are_left_unmerged():
    """A star polygon of 201 vertices visiting 67 points three times stalls Skia's union
    for minutes (77,805 crossings); its rings come back unchanged (the same area under
    nonzero fill), while a 3,000-segment circle's outline is still merged."""
    rings = stroke_outline(_star(201), True, 1.0, "mitre", "butt", 4, 0.05)
    merged = union_rings(rings)
    assert len(merged) == len(rings)
    assert all(np.array_equal(a, b) for a, b in zip(merged, rings, strict=True))
    a = 2 * np.pi * np.arange(400) / 400
    circle = stroke_outline(np.c_[100 * np.cos(a), 100 * np.sin(a)], True, 1.0, "mitre",
                            "butt", 4, 0.05)
    assert len(union_rings(circle)) == 2  # the annulus: outer ring and hole
