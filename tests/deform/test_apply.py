"""``apply`` end to end against exact maps and geometric oracles."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point

from skeletal.deform.apply import apply
from skeletal.geometry.path import Subpath
from skeletal.geometry.svgpath import parse_path
from skeletal.model import Application, PathShape, PointsShape, Stroke, Style


def poly_stroke(rings, backbone=((0, 0), (100, 0)), thickness=None, closed=True, **kw):
    shapes = [PathShape((Subpath.polyline(r, closed=closed),), Style(**kw)) for r in rings]
    return Stroke.create(backbone, shapes, thickness)


def hausdorff(a: np.ndarray, b: np.ndarray, closed=True) -> float:
    if closed:
        a, b = np.vstack([a, a[:1]]), np.vstack([b, b[:1]])
    return LineString(a).hausdorff_distance(LineString(b))


def test_identity_along_own_backbone(kernel):
    """At width == thickness along its own backbone, a stroke reproduces its flesh."""
    rng = np.random.default_rng(7)
    backbone = np.array([[10.0, 20.0], [110.0, 60.0]])
    rings = [backbone[0] + rng.uniform(-20, 120, (6, 2)) for _ in range(3)]
    curve = parse_path("M20 30 C 40 -10 80 90 100 50 Q 60 20 20 30 Z")
    shapes = [PathShape((Subpath.polyline(r, closed=True),)) for r in rings]
    shapes.append(PathShape(curve))
    stroke = Stroke.create(backbone, shapes)
    app = Application(stroke, Subpath.polyline(backbone), width=stroke.thickness, tolerance=0.01)
    out = apply(app)
    ref = stroke.flesh(1e-4)
    assert out.ring_count == ref.ring_count
    for r in range(out.ring_count):
        assert hausdorff(out.ring(r), ref.ring(r)) <= 0.01


@pytest.mark.parametrize("shear", [0.0, 25.0, -60.0])
def test_straight_path_is_affine(shear):
    rng = np.random.default_rng(3)
    ring = rng.uniform([-10, -15], [110, 15], (9, 2))
    stroke = poly_stroke([ring], thickness=20.0)
    p0, p1 = np.array([30.0, 40.0]), np.array([230.0, -60.0])
    width = 35.0
    out = apply(Application(stroke, Subpath.polyline([p0, p1]), width=width, shear=shear))
    s = np.hypot(*(p1 - p0))
    T = (p1 - p0) / s
    N = np.array([-T[1], T[0]])
    phi = np.radians(shear)
    K = width / 20.0
    X = ring[:, 0] * s / 100.0
    Y = ring[:, 1] * K
    expected = p0 + (X + Y * np.sin(phi))[:, None] * T + (Y * np.cos(phi))[:, None] * N
    got = out.ring(0)
    assert hausdorff(got, expected) < 1e-9
    # and the refined vertices include every original vertex exactly
    d = np.hypot(*(got[None, :, :] - expected[:, None, :]).transpose(2, 0, 1)).min(axis=1)
    assert d.max() < 1e-9


def test_ribbon_reach_follows_fixed_page_direction():
    """Ribbon style: the width arrow keeps its page direction; reach is |w/2 · cos φ|."""
    R, w = 100.0, 40.0
    xs = np.linspace(0.02, 0.98, 60) * 100
    pts = np.column_stack([xs, np.full_like(xs, 10.0)])  # lateral y = t/2
    stroke = Stroke.create([[0, 0], [100, 0]], [PointsShape(pts, 0.1)], thickness=20.0)
    path = f"M0 0 A {R} {R} 0 0 1 0 {2 * R}"  # a half circle: the normal turns through 180°
    for shear in (0.0, 30.0):
        out = apply(Application(stroke, path, width=w, shear=shear, style="ribbon",
                                tolerance=0.01))
        q = out.ring(0)
        line = LineString(np.column_stack([R * np.sin(np.linspace(0, np.pi, 2000)),
                                           R - R * np.cos(np.linspace(0, np.pi, 2000))]))
        reach = np.array([line.distance(Point(p)) for p in q])
        # arrow = N(0) rotated by -shear, fixed on the page; N(X) = rot(T(X))
        n0 = np.array([0.0, 1.0])
        c, s_ = np.cos(np.radians(shear)), np.sin(np.radians(shear))
        arrow = np.array([c * n0[0] + s_ * n0[1], -s_ * n0[0] + c * n0[1]])
        # the arrow is attached at the dot's own path position X (before the shear moves it)
        ang = (xs / 100) * np.pi
        normal = np.column_stack([-np.sin(ang), np.cos(ang)])
        expected = (w / 2) * np.abs(normal @ arrow)
        assert np.max(np.abs(reach - expected)) < 0.05
        assert expected.min() < 1.0 and expected.max() > 19.0  # the reach really varies


def test_twisting_flips_at_zero_crossings():
    xs = np.linspace(1, 99, 99)
    pts = np.column_stack([xs, np.full_like(xs, 5.0)])  # all flesh on the +v side
    stroke = Stroke.create([[0, 0], [100, 0]], [PointsShape(pts, 0.1)], thickness=10.0)
    u = np.linspace(0, 1, 41)
    app = Application(stroke, "M0 0 L200 0", width=10.0,
                      width_profile=np.column_stack([u, np.cos(2 * np.pi * u)]))
    q = apply(app).ring(0)
    side = np.sign(q[:, 1])
    expected = np.sign(np.interp(xs / 100, u, np.cos(2 * np.pi * u)))
    away = np.abs(np.cos(2 * np.pi * xs / 100)) > 0.05
    assert np.array_equal(side[away], expected[away])
    flips = np.flatnonzero(np.diff(side) != 0)
    assert np.allclose(xs[flips] / 100, [0.25, 0.75], atol=0.011)


@pytest.mark.parametrize("path", ["M0 0 L300 0", "M0 0 C 100 -150 200 150 300 0"])
def test_reference_points_land_where_asked(path):
    marks = [np.array([[x, -5.0], [x, 5.0]]) for x in (30.0, 70.0)]
    stroke = Stroke.create([[0, 0], [100, 0]],
                           [PathShape((Subpath.polyline(m),), Style(fill=None, stroke="black",
                                                                    stroke_mode="hairline"))
                            for m in marks], thickness=10.0)
    app = Application(stroke, path, width=10.0, reference_points=[[0.3, 0.5], [0.7, 0.6]],
                      tolerance=0.01)
    out = apply(app)
    line = LineString(np.vstack([out.ring(0), out.ring(1)]))
    sp = parse_path(path)[0]
    from skeletal.geometry.flatten import flatten

    centre, _ = flatten(sp, 1e-4)
    path_line = LineString(centre)
    for r, frac in ((0, 0.5), (1, 0.6)):
        mid = out.ring(r).mean(axis=0)
        assert abs(path_line.project(Point(mid)) / path_line.length - frac) < 1e-3
    assert line.length > 0


def test_backbone_line_follows_curve_within_tolerance():
    """A flesh line on the backbone maps onto the exact curve (exact Bézier evaluation)."""
    stroke = Stroke.create([[0, 0], [100, 0]],
                           [PathShape((Subpath.polyline([[0, 0], [100, 0]]),),
                                      Style(fill=None, stroke="k", stroke_mode="hairline"))],
                           thickness=10.0)
    c = np.array([[0, 0], [50, -120], [150, 160], [220, 10]], float)
    d = "M0 0 C 50 -120 150 160 220 10"
    for tol in (0.5, 0.05):
        q = apply(Application(stroke, d, width=10.0, tolerance=tol)).ring(0)
        t = np.linspace(0, 1, 4001)[:, None]
        exact = ((1 - t) ** 3 * c[0] + 3 * (1 - t) ** 2 * t * c[1] + 3 * (1 - t) * t**2 * c[2]
                 + t**3 * c[3])
        assert LineString(q).hausdorff_distance(LineString(exact)) <= tol


def test_dots_scale_with_width():
    stroke = Stroke.create([[0, 0], [10, 0]], [PointsShape(np.array([[5.0, 0.0]]), 1.0)],
                           thickness=2.0)
    out = apply(Application(stroke, "M0 0 L40 0", width=6.0))
    assert out.shapes[0].radius == pytest.approx(3.0)
    assert np.allclose(out.ring(0), [[20.0, 0.0]])


coord = st.floats(-50, 150, allow_nan=False)


@settings(max_examples=40, deadline=None)
@given(
    ring=st.lists(st.tuples(st.floats(0, 100), st.floats(-10, 10)), min_size=3, max_size=12),
    path=st.lists(st.tuples(coord, coord), min_size=2, max_size=7),
    width=st.floats(0.5, 30),
    shear=st.floats(-60, 60),
    joint=st.sampled_from(["mitre", "bevel", "round"]),
    style=st.sampled_from(["sausage", "ribbon"]),
)
def test_random_applications_are_finite_and_bounded(ring, path, width, shear, joint, style):
    p = np.array(path)
    assume(np.hypot(*np.diff(p, axis=0).T).sum() >= 1e-3)
    stroke = poly_stroke([np.array(ring)], thickness=20.0)
    app = Application(stroke, Subpath.polyline(p), width=width, shear=shear, joint=joint,
                      style=style, tolerance=0.1)
    out = apply(app)
    assert np.all(np.isfinite(out.coords))
    reach = width * app.mitre_limit + 1e-6
    lo, hi = p.min(axis=0) - reach, p.max(axis=0) + reach
    assert np.all(out.coords >= lo) and np.all(out.coords <= hi)


def test_naive_method_folds_where_the_model_does_not():
    from skeletal.errors import InputError

    cells = []
    for i in range(40):
        for k in range(6):
            x0, y0 = i * 2.5, -7.5 + k * 2.5
            cells.append([[x0, y0], [x0 + 2.5, y0], [x0 + 2.5, y0 + 2.5], [x0, y0 + 2.5]])
    stroke = poly_stroke([np.array(c) for c in cells], thickness=15.0)
    zigzag = "M0 0 L30 0 L5 12 L35 24"
    areas = {}
    for method in ("skeletal", "naive"):
        out = apply(Application(stroke, zigzag, width=30.0, method=method))
        areas[method] = out.signed_areas()
    before = Stroke.flesh(stroke, 0.01).signed_areas()
    assert np.all(areas["skeletal"] / before >= -1e-9)
    assert np.min(areas["naive"] / before) < -0.05
    with pytest.raises(InputError, match="method"):
        Application(stroke, zigzag, method="elastic")


@pytest.mark.parametrize("joint", ["mitre", "round"])
def test_far_flesh_along_an_arc_stays_within_tolerance_to_the_ends(joint):
    """A band far from the backbone along a circular arc lands on the exact annular sector."""
    R, tol = 100.0, 0.05
    band = np.array([[0, 24], [100, 24], [100, 30], [0, 30]], float)
    stroke = poly_stroke([band], thickness=60.0)
    out = apply(Application(stroke, f"M0 0 A{R} {R} 0 0 1 {R} {R}", width=60.0, joint=joint,
                            tolerance=tol)).ring(0)
    # exact: centre (0, R); the normal points at the centre, so lateral Y sits at R − Y
    a = np.linspace(0, np.pi / 2, 4001)
    inner = np.column_stack([(R - 30) * np.sin(a), R - (R - 30) * np.cos(a)])
    outer = np.column_stack([(R - 24) * np.sin(a), R - (R - 24) * np.cos(a)])
    exact = np.vstack([outer, inner[::-1]])
    assert hausdorff(out, exact) <= tol


def test_an_absurd_tolerance_is_refused_not_a_hang():
    from skeletal.errors import LimitError
    from skeletal.limits import work_budget

    stroke = poly_stroke([np.array([[0, -5], [100, -5], [100, 5], [0, 5]], float)], thickness=10)
    with pytest.raises(LimitError, match="larger tolerance"), work_budget(5_000 * 160):
        apply(Application(stroke, "M0 0 C 50 -80 150 80 200 0", width=400.0, tolerance=1e-6))
