"""Higher-order strokes: applications inside a flesh, point maps, cycles."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString

from skeletal.deform.apply import apply, flesh_picture
from skeletal.deform.mapping import affine_matrix, point_map
from skeletal.errors import InputError, RecursionLimitError
from skeletal.geometry.path import Subpath
from skeletal.geometry.svgpath import parse_path
from skeletal.model import Anchor, Application, PathShape, PointsShape, Stroke, Style
from skeletal.model.shapes import ApplicationShape


def polygon(points, **style) -> PathShape:
    return PathShape((Subpath.polyline(points, closed=True),), Style(**style))


def hausdorff(a: np.ndarray, b: np.ndarray) -> float:
    a, b = np.vstack([a, a[:1]]), np.vstack([b, b[:1]])
    return LineString(a).hausdorff_distance(LineString(b))


def inner_stroke() -> Stroke:
    # a tapered leaf with a stripe, backbone 0..100 along x
    leaf = polygon([[0, 0], [30, -12], [70, -10], [100, 0], [70, 10], [30, 12]], fill="#336633")
    stripe = polygon([[5, -2], [95, -2], [95, 2], [5, 2]], fill="#ffffff")
    return Stroke.create([[0, 0], [100, 0]], [leaf, stripe], name="leaf")


ZIGZAG = parse_path("M 0 0 L 20 -15 L 40 15 L 60 -15 L 80 15 L 100 0")[0]


def outer_stroke(inner: Stroke, tolerance=None):
    before = polygon([[-5, -25], [105, -25], [105, -20], [-5, -20]], fill="red")
    after = polygon([[-5, 20], [105, 20], [105, 25], [-5, 25]], fill="blue")
    params = {"width": 10.0, "shear": 12.0}
    if tolerance is not None:
        params["tolerance"] = tolerance
    app = ApplicationShape("leaf", ZIGZAG, params)
    return Stroke.create([[0, 0], [100, 0]], [before, app, after], name="zig",
                         scope={"leaf": inner})


CURLY = parse_path("M 20 200 C 80 40 240 40 260 160 C 280 260 400 240 420 120")[0]


def test_nested_application_equals_inner_result_used_as_flesh():
    """Applying the higher-order stroke equals applying the inner stroke first and using
    its result (finely computed) as plain flesh of the same definition, applied with the
    same page tolerance."""
    inner = inner_stroke()
    outer = outer_stroke(inner)
    tol = 0.05
    got = apply(Application(outer, CURLY, width=60.0, tolerance=tol))

    ref_inner = apply(Application(inner, ZIGZAG, width=10.0, shear=12.0, tolerance=1e-5))
    shapes = [outer.shapes[0]]
    for s in range(ref_inner.shape_count):
        rings = tuple(Subpath.polyline(r, closed=True) for r, _ in ref_inner.rings_of(s))
        shapes.append(PathShape(rings, ref_inner.shapes[s].style))
    shapes.append(outer.shapes[2])
    plain = Stroke.create([[0, 0], [100, 0]], shapes, thickness=outer.thickness)
    ref = apply(Application(plain, CURLY, width=60.0, tolerance=tol))

    assert [s.style.fill for s in got.shapes] == ["red", "#336633", "#ffffff", "blue"]
    assert got.ring_count == ref.ring_count
    for r in range(got.ring_count):
        assert hausdorff(got.ring(r), ref.ring(r)) <= tol


def test_flesh_picture_keeps_drawing_order_and_anchors():
    inner = inner_stroke()
    anchored = PathShape((Subpath.polyline([[90, -3], [99, -3], [99, 3], [90, 3]], True),),
                         anchor="tip")
    app = ApplicationShape("leaf", ZIGZAG, {"width": 8.0})
    outer = Stroke.create([[0, 0], [100, 0]], [anchored, app, polygon([[0, 0], [5, 0], [5, 5]])],
                          anchors=[Anchor("tip", (100.0, 0.0))], scope={"leaf": inner})
    pic = flesh_picture(outer, 0.01)
    assert pic.shape_count == 1 + 2 + 1
    n0 = 4
    assert np.all(pic.anchors[:n0] == 0)
    assert np.all(pic.anchors[n0:] == -1)
    # the nested part equals the inner application in definition coordinates
    nested = apply(Application(inner, ZIGZAG, width=8.0, tolerance=0.01))
    assert np.allclose(pic.coords[n0:n0 + len(nested.coords)], nested.coords)


def test_nested_tolerance_follows_the_outer_scale():
    """At a large outer scale the nested result is still within the page tolerance."""
    inner = inner_stroke()
    curved = ApplicationShape("leaf", parse_path("M 0 0 C 30 -40 70 40 100 0")[0],
                              {"width": 10.0})
    outer = Stroke.create([[0, 0], [100, 0]], [curved], scope={"leaf": inner})
    path = Subpath.polyline([[0, 0], [1000, 0]])
    k = 10.0
    coarse = apply(Application(outer, path, width=k * outer.thickness, tolerance=0.05))
    fine = apply(Application(outer, path, width=k * outer.thickness, tolerance=1e-4))
    for r in range(coarse.ring_count):
        assert hausdorff(coarse.ring(r), fine.ring(r)) <= 0.05


def test_cycle_between_strokes_is_reported():
    scope: dict = {}
    a = Stroke.create([[0, 0], [100, 0]], [polygon([[0, -5], [100, -5], [100, 5]]),
                                           ApplicationShape("b", ZIGZAG, {"width": 5.0})],
                      name="a", scope=scope)
    b = Stroke.create([[0, 0], [100, 0]], [ApplicationShape("a", ZIGZAG, {"width": 5.0})],
                      thickness=10.0, name="b", scope=scope)
    scope.update(a=a, b=b)
    with pytest.raises(InputError, match="a → b → a"):
        apply(Application(a, ZIGZAG))
    top = Stroke.create([[0, 0], [100, 0]], [ApplicationShape("a", ZIGZAG, {"width": 5.0})],
                        thickness=10.0, name="top", scope=scope)
    with pytest.raises(InputError, match="a → b → a"):
        flesh_picture(top, 0.01)


def test_self_application_needs_a_recursion_setting():
    scope: dict = {}
    s = Stroke.create([[0, 0], [100, 0]], [polygon([[0, -5], [100, -5], [100, 5]]),
                                           ApplicationShape("s", [[0, 0], [50, 0]], {})],
                      name="s", scope=scope)
    scope["s"] = s
    with pytest.raises(RecursionLimitError, match="recursion"):
        flesh_picture(s, 0.01)


def test_unknown_stroke_in_flesh():
    s = Stroke.create([[0, 0], [100, 0]], [ApplicationShape("nope", ZIGZAG, {"width": 4.0})],
                      thickness=10.0, name="s", scope={})
    with pytest.raises(InputError, match="nope"):
        flesh_picture(s, 0.01)


def test_default_thickness_counts_application_paths_widened():
    inner = inner_stroke()
    plain = polygon([[0, -5], [100, -5], [100, 5], [0, 5]])
    app = ApplicationShape("leaf", [[0, 10], [50, -20], [100, 10]], {"width": 8.0})
    s = Stroke.create([[0, 0], [100, 0]], [plain, app], scope={"leaf": inner})
    # v = rot(u) = (0, 1): lateral offsets are y; nodes at y = 10, -20, 10, widened by 4
    assert s.thickness == pytest.approx((10 + 4) - (-20 - 4))
    # without a width the applied stroke's thickness is used when it is in scope
    app2 = ApplicationShape("leaf", [[0, 0], [100, 30]], {})
    s2 = Stroke.create([[0, 0], [100, 0]], [plain, app2], scope={"leaf": inner})
    h = inner.thickness / 2
    assert s2.thickness == pytest.approx(max(30 + h, 5) - min(0 - h, -5))


@settings(max_examples=40, deadline=None)
@given(st.floats(-60, 60), st.floats(-3, 3).filter(lambda k: abs(k) > 0.05),
       st.floats(0, 2 * np.pi), st.floats(20, 300), st.integers(0, 2**31))
def test_affine_matrix_matches_bend_kernel(shear, k, angle, length, seed):
    """The exact matrix of a straight application agrees with the general point map
    through the bend kernel (the same line given as two collinear segments)."""
    rng = np.random.default_rng(seed)
    stroke = Stroke.create([[10, 5], [60, 25]], [polygon([[10, -5], [60, 5], [30, 30]])],
                           thickness=20.0)
    p0 = rng.uniform(-100, 100, 2)
    p1 = p0 + length * np.array([np.cos(angle), np.sin(angle)])
    straight = Application(stroke, Subpath.polyline([p0, p1]), width=20.0 * k, shear=shear)
    split = Application(stroke, Subpath.polyline([p0, (p0 + p1) / 2, p1]), width=20.0 * k,
                        shear=shear)
    assert affine_matrix(straight) is not None
    assert affine_matrix(split) is None
    q = rng.uniform(-50, 150, (200, 2))
    q = q[(stroke.local(q)[0] >= 0) & (stroke.local(q)[0] <= stroke.backbone_length)]
    assert np.allclose(point_map(straight)(q), point_map(split)(q), atol=1e-9)


def test_point_map_equals_apply_on_points():
    rng = np.random.default_rng(5)
    pts = rng.uniform([-10, -20], [110, 20], (500, 2))
    stroke = Stroke.create([[0, 0], [100, 0]], [PointsShape(pts, radius=0.5)], thickness=40.0)
    app = Application(stroke, CURLY, width=-30.0, shear=20.0, joint="round",
                      width_profile=[[0, 1.0], [1, 0.4]], style="ribbon")
    out = apply(app)
    assert np.allclose(point_map(app)(pts), out.coords, atol=1e-9)
