"""Cubic fitting: the fitted curve and the input polyline are within tolerance both ways.

The oracle is shapely's Hausdorff distance between the input polyline and a
dense sampling of the fitted segments, evaluated here from the Bernstein form.
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString

from skeletal.errors import InputError
from skeletal.geometry import fit
from skeletal.geometry.fit import fit_picture_rings, fit_ring
from skeletal.geometry.fit_check import polyline_distances
from skeletal.geometry.path import CUBIC, LINE
from tests.compiled_loops import numpy_and_compiled

#: Every test runs through the numpy passes and the compiled ones (fit_jit).
passes = numpy_and_compiled(fit)

SETTINGS = settings(max_examples=40, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


def dense(sp, tolerance):
    """Points along every segment, spaced so chords stay within tolerance/200 of the curve."""
    cubics = sp.cubics()
    pieces = [sp.start[None, :]]
    for c in cubics:
        second = max(np.hypot(*(c[0] - 2 * c[1] + c[2])), np.hypot(*(c[1] - 2 * c[2] + c[3])))
        n = max(4, math.ceil(math.sqrt(6 * second / (8 * tolerance / 200))))
        t = np.linspace(0, 1, n + 1)[1:, None]
        s = 1 - t
        pieces.append(s**3 * c[0] + 3 * s * s * t * c[1] + 3 * s * t * t * c[2] + t**3 * c[3])
    return np.vstack(pieces)


def deviation(points, closed, sp, tolerance):
    ref = np.vstack([points, points[:1]]) if closed else points
    return LineString(dense(sp, tolerance)).hausdorff_distance(LineString(ref))


def check(points, closed, tolerance):
    points = np.asarray(points, dtype=float)
    sp = fit_ring(points, closed, tolerance)
    assert sp.closed == closed
    assert np.array_equal(sp.start, points[0]) or closed
    if closed:
        assert np.array_equal(sp.ctrl[-1, 2], sp.start)
    assert deviation(points, closed, sp, tolerance) <= tolerance * 1.01
    return sp


# -- strategies ---------------------------------------------------------------------

tolerances = st.sampled_from([0.01, 0.05, 0.2, 1.0])


@st.composite
def circles(draw):
    r = draw(st.floats(1.0, 300.0))
    n = draw(st.integers(12, 1500))
    phase = draw(st.floats(0, 2 * np.pi))
    span = draw(st.sampled_from([2 * np.pi, draw(st.floats(0.3, 6.0))]))
    closed = span == 2 * np.pi
    th = phase + np.linspace(0, span, n, endpoint=not closed)
    cx, cy = draw(st.floats(-500, 500)), draw(st.floats(-500, 500))
    return np.c_[cx + r * np.cos(th), cy + r * np.sin(th)], closed


@st.composite
def sines(draw):
    amp = draw(st.floats(0.5, 80.0))
    period = draw(st.floats(10.0, 300.0))
    length = draw(st.floats(20.0, 600.0))
    n = draw(st.integers(20, 1200))
    x = np.linspace(0, length, n)
    return np.c_[x, amp * np.sin(2 * np.pi * x / period)], False


@st.composite
def cubic_chains(draw):
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    k = draw(st.integers(1, 6))
    smooth = draw(st.booleans())
    per = draw(st.integers(4, 80))
    ctrl = [rng.uniform(-200, 200, 2)]
    pts = []
    for _ in range(k):
        p0 = ctrl[-1]
        if smooth and len(ctrl) > 1:
            c1 = p0 + (p0 - ctrl[-2]) * rng.uniform(0.3, 1.5)
        else:
            c1 = p0 + rng.uniform(-150, 150, 2)
        c2, p3 = p0 + rng.uniform(-200, 200, 2), p0 + rng.uniform(-200, 200, 2)
        t = np.linspace(0, 1, per, endpoint=False)[:, None]
        s = 1 - t
        pts.append(s**3 * p0 + 3 * s * s * t * c1 + 3 * s * t * t * c2 + t**3 * p3)
        ctrl = [c2, p3]
    pts.append(ctrl[-1][None, :])
    return np.vstack(pts), False


@st.composite
def polylines(draw):
    n = draw(st.integers(2, 60))
    coords = draw(st.lists(st.tuples(st.integers(-50, 50), st.integers(-50, 50)),
                           min_size=n, max_size=n))
    scale = draw(st.sampled_from([0.1, 1.0, 10.0]))
    closed = draw(st.booleans())
    return np.array(coords, dtype=float) * scale, closed


@st.composite
def mixed(draw):
    """Straight edges, corners and arcs: a rounded polygon with some sharp corners."""
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    k = draw(st.integers(3, 8))
    ang = np.sort(rng.uniform(0, 2 * np.pi, k))
    verts = np.c_[np.cos(ang), np.sin(ang)] * rng.uniform(50, 150, (k, 1))
    pts = []
    for i in range(k):
        a, b, c = verts[i - 1], verts[i], verts[(i + 1) % k]
        if rng.random() < 0.5:
            pts.append(b[None, :])
            continue
        r = rng.uniform(0.05, 0.45)
        p, q = b + (a - b) * r, b + (c - b) * r
        t = np.linspace(0, 1, draw(st.integers(3, 40)))[:, None]
        pts.append((1 - t) ** 2 * p + 2 * (1 - t) * t * b + t**2 * q)
    return np.vstack(pts), True


# -- properties -------------------------------------------------------------------


@SETTINGS
@given(circles(), tolerances)
def test_circles_within_tolerance(ring, tolerance):
    check(*ring, tolerance)


@SETTINGS
@given(sines(), tolerances)
def test_sines_within_tolerance(ring, tolerance):
    check(*ring, tolerance)


@SETTINGS
@given(cubic_chains(), tolerances)
def test_cubic_chains_within_tolerance(ring, tolerance):
    check(*ring, tolerance)


@SETTINGS
@given(polylines(), tolerances)
def test_polylines_within_tolerance(ring, tolerance):
    points, closed = ring
    keep = np.r_[True, np.any(points[1:] != points[:-1], axis=1)]
    points = points[keep]
    if closed:
        while len(points) > 1 and np.array_equal(points[-1], points[0]):
            points = points[:-1]
    assume(len(points) >= 2)
    check(points, closed, tolerance)


@SETTINGS
@given(mixed(), tolerances)
def test_rounded_polygons_within_tolerance(ring, tolerance):
    check(*ring, tolerance)


# -- compactness and structure --------------------------------------------------------


def test_circle_is_a_few_cubics():
    th = np.linspace(0, 2 * np.pi, 1000, endpoint=False)
    pts = np.c_[100 * np.cos(th), 100 * np.sin(th)]
    sp = check(pts, True, 0.05)
    assert sp.segment_count <= 8
    assert np.all(sp.kinds == CUBIC)


def test_sine_is_about_two_cubics_per_half_period():
    x = np.linspace(0, 300, 500)
    sp = check(np.c_[x, 40 * np.sin(x / 20)], False, 0.05)
    assert sp.segment_count <= 14


def test_collinear_points_are_merged_into_lines():
    edge = np.linspace(0, 100, 51)[:-1]
    square = np.vstack([
        np.c_[edge, 0 * edge], np.c_[0 * edge + 100, edge],
        np.c_[100 - edge, 0 * edge + 100], np.c_[0 * edge, 100 - edge],
    ])
    sp = check(square, True, 0.05)
    assert sp.segment_count == 4
    assert np.all(sp.kinds == LINE)
    corners = {tuple(p) for p in sp.nodes()}
    assert corners == {(0, 0), (100, 0), (100, 100), (0, 100)}


def test_lines_keep_exact_cubic_storage():
    sp = fit_ring(np.array([[0, 0], [30, 0], [30, 60]], float), False, 0.05)
    assert list(sp.kinds) == [LINE, LINE]
    np.testing.assert_allclose(sp.ctrl[0], [[10, 0], [20, 0], [30, 0]])


def test_small_zigzag_becomes_one_line():
    x = np.linspace(0, 100, 101)
    y = np.where(np.arange(101) % 2, 0.01, -0.01)
    sp = check(np.c_[x, y], False, 0.05)
    assert sp.segment_count == 1


def test_corner_below_kink_limit_stays_sharp():
    # a 25° turn between long straight runs is under the corner angle but a kink
    a = np.c_[np.linspace(-100, 0, 50), np.zeros(50)]
    d = np.array([np.cos(np.radians(25)), np.sin(np.radians(25))])
    b = np.linspace(0, 100, 50)[1:, None] * d
    sp = check(np.vstack([a, b]), False, 0.05)
    assert any(np.allclose(n, 0) for n in sp.nodes())
    assert sp.segment_count == 2


def test_line_meets_arc_tangentially():
    th = np.linspace(0, np.pi / 2, 40)
    arc = np.c_[50 + 20 * np.sin(th), 20 - 20 * np.cos(th)]
    pts = np.vstack([[[0, 0]], arc, [[70, 100]]])
    sp = check(pts, False, 0.05)
    assert sp.kinds[0] == LINE and sp.kinds[-1] == LINE
    cubics = sp.cubics()
    for k in range(1, len(cubics)):
        out_dir = cubics[k - 1][3] - cubics[k - 1][2]
        in_dir = cubics[k][1] - cubics[k][0]
        cos = out_dir @ in_dir / np.hypot(*out_dir) / np.hypot(*in_dir)
        assert cos > np.cos(np.radians(1.0))


def test_degenerate_rings():
    one = fit_ring(np.array([[3.0, 4.0]]), True, 0.1)
    assert one.segment_count == 0 and np.array_equal(one.start, [3, 4])
    dup = fit_ring(np.array([[0, 0], [0, 0], [5, 0], [5, 0]], float), False, 0.1)
    assert dup.segment_count == 1
    back = check(np.array([[0, 0], [10, 0]], float), True, 0.1)
    assert back.segment_count == 2


@pytest.mark.parametrize("tolerance", [0, -1, float("nan")])
def test_bad_tolerance(tolerance):
    with pytest.raises(InputError) as e:
        fit_ring(np.zeros((3, 2)), False, tolerance)
    assert e.value.where == "tolerance"


def test_bad_points():
    with pytest.raises(InputError):
        fit_ring(np.zeros((0, 2)), False, 0.1)
    with pytest.raises(InputError):
        fit_ring(np.array([[0, 0], [np.inf, 1]]), False, 0.1)


def test_polyline_distances_match_shapely():
    from shapely.geometry import Point

    rng = np.random.default_rng(7)
    line = np.cumsum(rng.normal(size=(300, 2)), axis=0)
    q = rng.uniform(-20, 20, (500, 2))
    ours = polyline_distances(q, line)
    ref = LineString(line)
    expected = np.array([ref.distance(Point(p)) for p in q])
    np.testing.assert_allclose(ours, expected, atol=1e-9)


# -- the bent-stroke workload ----------------------------------------------------------


def bent_stroke_picture():
    """Three wavy bands (~3,000 vertices) bent along 20 Béziers with 10 corners."""
    from skeletal.deform.apply import apply
    from skeletal.geometry.path import Subpath
    from skeletal.geometry.svgpath import parse_path
    from skeletal.model import Application, PathShape, Stroke, Style

    x = np.linspace(0, 100, 500)
    shapes = []
    for k, y0 in enumerate((-6.0, 0.0, 6.0)):
        top = np.column_stack([x, y0 - 2 + 1.5 * np.sin(x / 4 + k)])
        bot = np.column_stack([x[::-1], y0 + 2 + 1.5 * np.sin(x[::-1] / 5 + k)])
        shapes.append(PathShape((Subpath.polyline(np.vstack([top, bot]), closed=True),),
                                Style(fill="#333")))
    stroke = Stroke.create([[0, 0], [100, 0]], shapes, thickness=20.0)
    parts, x0 = ["M0 0"], 0.0
    rng = np.random.default_rng(1)
    for i in range(20):
        x0 += 60
        y1, y2, y3 = rng.uniform(-60, 60, 3)
        parts.append(f"C {x0 - 40} {y1} {x0 - 20} {y2} {x0} {y3}")
        if i % 2 == 1:
            parts.append(f"L {x0 + 10} {y3 + rng.choice([-40, 40])}")
            x0 += 10
    path = parse_path(" ".join(parts))[0]
    return apply(Application(stroke, path, width=24.0, joint="round"))


def test_bent_stroke_within_tolerance_and_compact():
    pic = bent_stroke_picture()
    tolerance = 0.9 * 0.05
    fitted = fit_picture_rings(pic, tolerance)
    vertices = segments = 0
    for r, sp in enumerate(fitted):
        points, closed = pic.ring(r), bool(pic.ring_closed[r])
        assert sp.closed == closed
        assert deviation(points, closed, sp, tolerance) <= 1.01 * tolerance
        alone = fit_ring(points, closed, tolerance)
        assert np.array_equal(alone.kinds, sp.kinds) and np.array_equal(alone.ctrl, sp.ctrl)
        vertices += len(points)
        segments += sp.segment_count
    assert vertices > 11_500  # the case is large (11,968 vertices)
    # about 11.5 input vertices per segment; checked to stay above 10
    assert segments <= vertices / 10
    assert np.count_nonzero(np.concatenate([sp.kinds for sp in fitted]) == CUBIC) > segments / 2
