"""Stroke outlines against shapely's (GEOS) buffer of the same polyline."""

import math

import numpy as np
import pytest
import resvg_py
import shapely
import skia
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from shapely.geometry import LinearRing, LineString, Point, Polygon

from skeletal.errors import InputError
from skeletal.geometry.outline import CAPS, JOINS, stroke_outline

CAP = {"butt": "flat", "round": "round", "square": "square"}
JOIN = {"miter": "mitre", "round": "round", "bevel": "bevel"}

POLYLINES = arrays(np.float64, st.tuples(st.integers(2, 8), st.just(2)),
                   elements=st.integers(-20, 20).map(float))


def _union(rings):
    polys = [Polygon(r) for r in rings]
    for r, poly in zip(rings, polys, strict=True):
        x, y = r[:, 0], r[:, 1]
        assert 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) > 0
        assert poly.is_valid, shapely.is_valid_reason(poly)
    return shapely.union_all(polys)


def _iou(a, b):
    """Area IoU, with snap-rounded overlay (plain overlay can fail on shared hole edges)."""
    grid = 1e-7
    return shapely.intersection(a, b, grid_size=grid).area / shapely.union(
        a, b, grid_size=grid).area


def _distinct(p, closed):
    keep = np.ones(len(p), bool)
    keep[1:] = np.any(p[1:] != p[:-1], axis=1)
    p = p[keep]
    if closed and len(p) > 1 and np.array_equal(p[0], p[-1]):
        p = p[:-1]
    # GEOS buffers a line whose ends meet as a ring (no caps); SVG caps an open one
    assume(closed or not np.array_equal(p[0], p[-1]))
    assume(len(p) >= (3 if closed else 2))
    return p


def _segments(p, closed):
    q = np.vstack([p, p[:1]]) if closed else p
    return q, np.linalg.norm(np.diff(q, axis=0), axis=1)


def _mitre_ratios(p, closed):
    q = np.vstack([p, p[:1]]) if closed else p
    d = np.diff(q, axis=0)
    d /= np.linalg.norm(d, axis=1)[:, None]
    a, b = (d, np.roll(d, -1, axis=0)) if closed else (d[:-1], d[1:])
    cos_turn = np.clip(np.sum(a * b, axis=1), -1, 1)
    with np.errstate(divide="ignore"):
        return 1.0 / np.sqrt((1 + cos_turn) / 2)


def _reference(p, closed, width, join, cap, limit):
    line = LineString(np.vstack([p, p[:1]]) if closed else p)
    return line.buffer(width / 2, cap_style=CAP[cap], join_style=JOIN[join], mitre_limit=limit,
                       quad_segs=64)


def _geos_case(p, closed, frac):
    """Inputs where GEOS's buffer is the SVG stroke: GEOS trims the rectangles of segments
    shorter than the width at the flat caps, and mis-fills self-crossing rings."""
    p = _distinct(p, closed)
    if closed:
        assume(LinearRing(p).is_simple)
    return p, frac * _segments(p, closed)[1].min()


@settings(max_examples=150, deadline=None)
@given(POLYLINES, st.booleans(), st.floats(0.05, 1.0), st.sampled_from(["round", "bevel"]),
       st.sampled_from(list(CAP)))
def test_round_and_bevel_match_shapely(p, closed, frac, join, cap):
    p, width = _geos_case(p, closed, frac)
    rings = stroke_outline(p, closed, width, join, cap, 4.0, 1e-4 * width)
    assert len(rings) == (len(p) if closed else len(p) - 1)
    assert _iou(_union(rings), _reference(p, closed, width, join, cap, 4.0)) >= 0.999


@settings(max_examples=100, deadline=None)
@given(POLYLINES, st.booleans(), st.floats(0.05, 1.0), st.sampled_from(list(CAP)))
def test_mitre_under_limit_matches_shapely(p, closed, frac, cap):
    p, width = _geos_case(p, closed, frac)
    limit = 10.0
    assume(np.all(_mitre_ratios(p, closed) < 0.99 * limit))
    rings = stroke_outline(p, closed, width, "miter", cap, limit, 1e-4 * width)
    assert _iou(_union(rings), _reference(p, closed, width, "miter", cap, limit)) >= 0.999


@settings(max_examples=60, deadline=None)
@given(POLYLINES, st.floats(0.05, 1.0))
def test_self_crossing_closed_round_is_union_of_capsules(p, frac):
    p = _distinct(p, True)
    q, length = _segments(p, True)
    width = frac * length.min()
    rings = stroke_outline(p, True, width, "round", "butt", 4.0, 1e-4 * width)
    capsules = shapely.union_all([LineString(q[i:i + 2]).buffer(width / 2, quad_segs=64)
                                  for i in range(len(q) - 1)])
    assert _iou(_union(rings), capsules) >= 0.999


def _render(body):
    """Alpha coverage (400 x 400 px) of an SVG body in a 200 x 200 viewBox, drawn by resvg."""
    svg = (f'<svg xmlns="http://www.w3.org/2000/svg" width="200" height="200" '
           f'viewBox="0 0 200 200">{body}</svg>')
    png = resvg_py.svg_to_bytes(svg_string=svg, width=400, height=400)
    return skia.Image.MakeFromEncoded(bytes(png)).toarray()[..., 3] / 255.0


def _d(points, closed):
    return "M" + " L".join(f"{float(x)!r},{float(y)!r}" for x, y in points) + (
        " Z" if closed else "")


@settings(max_examples=40, deadline=None)
@given(arrays(np.float64, st.tuples(st.integers(1, 6), st.just(2)),
              elements=st.integers(30, 170).map(float)),
       st.booleans(), st.floats(1, 40), st.sampled_from(JOINS), st.sampled_from(CAPS),
       st.floats(1, 8))
def test_matches_resvg_stroke(p, closed, width, join, cap, limit):
    """resvg's stroker (SVG semantics, incl. short wide segments and bevelled mitres)."""
    style = (f'fill="none" stroke="black" stroke-width="{width!r}" stroke-linejoin="{join}" '
             f'stroke-linecap="{cap}" stroke-miterlimit="{limit!r}"')
    keep = np.ones(len(p), bool)
    keep[1:] = np.any(p[1:] != p[:-1], axis=1)
    q = p[keep]  # resvg drops the start cap after a leading zero-length segment
    d = _d(q, closed) if len(q) > 1 else _d(np.vstack([q, q]), False)  # a zero-length line
    ref = _render(f'<path d="{d}" {style}/>')
    rings = stroke_outline(p, closed, width, join, cap, limit, 0.01)
    fill = " ".join(_d(r, True) for r in rings)
    ours = _render(f'<path d="{fill}" fill="black"/>') if rings else np.zeros_like(ref)
    err = np.abs(ours - ref)
    assert np.count_nonzero(err > 0.5) <= 3  # (near-reversal bevels differ by a sliver)
    # resvg's round caps cover about 2% less than the exact disc (ours are within 0.01)
    assert err.sum() <= 0.01 * ref.sum() + 0.03 * math.pi * width**2 + 2.0


def test_mitre_past_limit_is_bevelled():
    p = np.array([[0.0, 0], [10, 0], [0, 3]])  # a sharp turn: mitre ratio about 6.8
    ratio = _mitre_ratios(p, False)[0]
    assert 6 < ratio < 7
    over = _union(stroke_outline(p, False, 2.0, "miter", "butt", ratio * 0.99, 1e-3))
    bevel = _reference(p, False, 2.0, "bevel", "butt", 1.0)
    assert _iou(over, bevel) >= 0.9999
    under = _union(stroke_outline(p, False, 2.0, "miter", "butt", ratio * 1.01, 1e-3))
    mitre = _reference(p, False, 2.0, "miter", "butt", ratio * 1.01)
    assert _iou(under, mitre) >= 0.9999
    assert under.area > over.area + 1


def test_reversal():
    p = np.array([[0.0, 0], [10, 0], [0, 0]])
    for join in ("miter", "bevel"):
        area = _union(stroke_outline(p, False, 2.0, join, "butt", 4, 1e-3)).area
        assert area == pytest.approx(20.0)
    rnd = _union(stroke_outline(p, False, 2.0, "round", "butt", 4, 1e-4))
    assert rnd.area == pytest.approx(20 + math.pi / 2, abs=1e-3)
    assert rnd.bounds == pytest.approx((0, -1, 11, 1), abs=1e-9)


def test_single_point():
    q = np.array([[3.0, 4.0]])
    assert stroke_outline(q, False, 2.0, "round", "butt", 4, 1e-3) == []
    (sq,) = stroke_outline(q, False, 2.0, "round", "square", 4, 1e-3)
    assert Polygon(sq).equals(Point(3, 4).buffer(1, cap_style="square"))
    (disc,) = stroke_outline(q, True, 2.0, "round", "round", 4, 1e-5)
    ref = Point(3, 4).buffer(1, quad_segs=256)
    assert _iou(Polygon(disc), ref) >= 0.9999
    assert np.hypot(*(disc - [3, 4]).T).max() <= 1 + 1e-12  # inscribed: never outside
    assert stroke_outline(np.array([[1.0, 1], [1, 1]]), False, 2, "round", "round", 4, 0.01)


def test_round_parts_within_tolerance():
    p = np.array([[0.0, 0], [10, 0], [10, 10]])
    tol = 1e-2
    ours = _union(stroke_outline(p, False, 6.0, "round", "round", 4, tol))
    exact = LineString(p).buffer(3.0, quad_segs=1024)
    assert exact.buffer(1e-5).contains(ours)  # exact up to the reference's own chords
    assert ours.buffer(tol * 1.01).contains(exact)


def test_corners_option_rounds_smooth_vertices():
    a = np.linspace(0, np.pi, 40)
    arc = np.c_[np.cos(a), np.sin(a)] * 20
    corners = np.zeros(len(arc), bool)
    corners[[0, -1]] = True
    rings = stroke_outline(arc, False, 4.0, "bevel", "butt", 4, 1e-3, corners=corners)
    ref = _reference(arc, False, 4.0, "round", "butt", 4)
    assert _iou(_union(rings), ref) >= 0.9999


def test_read_only_and_empty():
    rings = stroke_outline([[0, 0], [1, 0]], False, 1.0, "miter", "butt", 4, 0.01)
    with pytest.raises(ValueError):
        rings[0][0, 0] = 5
    assert stroke_outline([[0, 0], [1, 0]], False, 0.0, "miter", "butt", 4, 0.01) == []
    assert stroke_outline(np.zeros((0, 2)), False, 1.0, "miter", "butt", 4, 0.01) == []


@pytest.mark.parametrize(("kwargs", "where"), [
    ({"join": "sharp"}, "join"), ({"cap": "flat"}, "cap"), ({"miterlimit": 0.5}, "miterlimit"),
    ({"width": -1.0}, "width"), ({"tolerance": 0.0}, "tolerance"),
])
def test_bad_parameters(kwargs, where):
    args = {"points": [[0, 0], [1, 0]], "closed": False, "width": 1.0, "join": "miter",
            "cap": "butt", "miterlimit": 4.0, "tolerance": 0.01} | kwargs
    with pytest.raises(InputError) as info:
        stroke_outline(**args)
    assert info.value.where == where
