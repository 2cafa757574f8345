"""Anchoring (paper: Anchoring Mechanism, Higher Order Anchoring) against its formulas."""

from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import LineString, Point

from skeletal.deform.apply import apply
from skeletal.errors import InputError
from skeletal.geometry.path import Subpath
from skeletal.model import Anchor, Application, PathShape, PointsShape, Stroke, Style

HEART = np.array([[45, -4], [50, -1], [55, -4], [57, 0], [50, 6], [43, 0]], float)


def procrustes_residual(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """Best uniform scale + rotation + translation from ``a`` to ``b``: (residual, scale)."""
    a0, b0 = a - a.mean(0), b - b.mean(0)
    u, s, vt = np.linalg.svd(a0.T @ b0)
    scale = s.sum() / (a0**2).sum()
    rot = u @ vt
    return float(np.abs(scale * a0 @ rot - b0).max()), float(scale)


def anchored_stroke(at="middle_point"):
    anchors = (Anchor("mid", (50.0, 0.0)),)
    shapes = [PathShape((Subpath.polyline([[0, -5], [100, -5], [100, 5], [0, 5]], True),),
                        Style(fill="#ccc")),
              PointsShape(HEART, 0.5, anchor="mid")]
    return Stroke.create([[0, 0], [100, 0]], shapes, thickness=10.0, anchors=anchors)


@pytest.mark.parametrize("length", [40.0, 100.0, 250.0, 600.0])
@pytest.mark.parametrize("width", [10.0, 25.0])
def test_anchored_part_keeps_its_shape_on_straight_paths(length, width):
    stroke = anchored_stroke()
    out = apply(Application(stroke, f"M10 20 L{10 + length} 20", width=width))
    heart = out.ring(out.shape_offsets[1])
    residual, scale = procrustes_residual(HEART, heart)
    assert residual < 1e-9
    assert scale == pytest.approx(width / 10.0)
    # the anchor-origin (50, 0) sits at the same fraction (0.5) of the path
    origin = 10 + length * 0.5
    K = width / 10
    assert np.allclose(heart, np.column_stack([origin + K * (HEART[:, 0] - 50),
                                               20 + K * HEART[:, 1]]))


def test_higher_order_chains_match_closed_form():
    rng = np.random.default_rng(11)
    b, t = 80.0, 16.0
    for _ in range(20):
        order = int(rng.integers(0, 5))
        at = rng.uniform(-40, 120, (order + 1, 2))
        anchors = tuple(Anchor(f"a{k}", tuple(at[k]), None if k == 0 else k - 1)
                        for k in range(order + 1))
        p = rng.uniform(-20, 100, (7, 2))
        stroke = Stroke.create([[0, 0], [b, 0]], [PointsShape(p, 0.1, anchor=f"a{order}")],
                               thickness=t, anchors=anchors)
        s, w = rng.uniform(20, 400), rng.uniform(4, 40)
        out = apply(Application(stroke, f"M0 0 L{s} 0", width=w)).ring(0)
        K = w / t
        delta = (s / b) / K - 1
        # P = K(a⁰Δⁿ⁺¹ + a¹Δⁿ + … + aⁿΔ + p)
        poly = p + sum(at[k] * delta ** (order + 1 - k) for k in range(order + 1))
        scale = max(1, np.abs(K * poly).max())
        np.testing.assert_allclose(out, K * poly, rtol=0, atol=1e-9 * scale)


def test_anchoring_survives_bending():
    """Along a curve an anchored feature's arc-length extent scales with K, not with s/b."""
    stroke = anchored_stroke()
    path = "M0 0 C 150 -200 350 200 500 0"
    out = apply(Application(stroke, path, width=10.0, tolerance=0.01))
    heart = out.ring(out.shape_offsets[1])
    from skeletal.geometry.flatten import flatten
    from skeletal.geometry.svgpath import parse_path

    line = LineString(flatten(parse_path(path)[0], 1e-3)[0])
    along = np.array([line.project(Point(q)) for q in heart])
    extent = along.max() - along.min()
    assert extent == pytest.approx(np.ptp(HEART[:, 0]) * 1.0, rel=0.15)  # K = 1
    assert extent < 0.5 * np.ptp(HEART[:, 0]) * line.length / 100  # far from s/b stretching


def test_keyframes_reproduce_each_key():
    square = np.array([[40, -5], [60, -5], [60, 5], [40, 5]], float)
    wide = np.array([[20, -5], [140, -5], [140, 8], [20, 8]], float)  # how it looks at Δ = 1
    tall = np.array([[5, -5], [40, -5], [40, 20], [5, 20]], float)  # at Δ = -0.5
    poly = lambda pts: PathShape((Subpath.polyline(pts, closed=True),))  # noqa: E731
    stroke = Stroke.from_keyframes([[0, 0], [100, 0]], [poly(square)],
                                   [(1.0, [poly(wide)]), (-0.5, [poly(tall)])], thickness=10.0)
    for delta, expected in ((0.0, square), (1.0, wide), (-0.5, tall)):
        out = apply(Application(stroke, f"M0 0 L{100 * (1 + delta)} 0", width=10.0))
        got = out.ring(0)
        # refinement only adds points on the edges: the key's corners are all there
        d = np.hypot(*(got[None] - expected[:, None]).transpose(2, 0, 1)).min(axis=1)
        assert d.max() < 1e-9
    # between keys every vertex follows the fitted quadratic through (0, p), (1, wide), (-.5, tall)
    delta = 0.4
    out = apply(Application(stroke, f"M0 0 L{100 * (1 + delta)} 0", width=10.0)).ring(0)
    for v in range(4):
        c = np.polyfit([0, 1, -0.5], np.stack([square[v], wide[v], tall[v]]), 2)
        expect = np.array([np.polyval(c[:, 0], delta), np.polyval(c[:, 1], delta)])
        assert np.hypot(*(out - expect).T).min() < 1e-9


def test_keyframe_topology_mismatch_is_an_error():
    tri = PathShape((Subpath.polyline([[0, 0], [10, 0], [5, 5]], closed=True),))
    quad = PathShape((Subpath.polyline([[0, 0], [10, 0], [10, 5], [0, 5]], closed=True),))
    with pytest.raises(InputError, match="segments"):
        Stroke.from_keyframes([[0, 0], [10, 0]], [tri], [(1.0, [quad])])
    with pytest.raises(InputError, match="shapes"):
        Stroke.from_keyframes([[0, 0], [10, 0]], [tri], [(1.0, [tri, tri])])
    with pytest.raises(InputError, match="distinct"):
        Stroke.from_keyframes([[0, 0], [10, 0]], [tri], [(1.0, [tri]), (1.0, [tri])])


def test_anchor_errors():
    shape = PointsShape(np.zeros((1, 2)), 1.0, anchor="nowhere")
    with pytest.raises(InputError, match="unknown anchor"):
        Stroke.create([[0, 0], [10, 0]], [shape], thickness=1.0)
    cyc = (Anchor("a", (0, 0), 1), Anchor("b", (1, 0), 0))
    with pytest.raises(InputError, match="cycle"):
        Stroke.create([[0, 0], [10, 0]], [PointsShape(np.zeros((1, 2)), 1.0)], thickness=1.0,
                      anchors=cyc)


def cube_stroke():
    """Three faces of a box; their corners anchored to first-order anchor-origins."""
    # front face: fixed near the start; side face: its far corners move with Δ
    anchors = (
        Anchor("o", (0.0, 0.0)),
        Anchor("f", (0.0, 0.0)),
        Anchor("r0", (10.0, 0.0), 1),
        Anchor("r1", (30.0, 0.0), 0),
    )
    front = PathShape((Subpath.polyline([[0, -10], [20, -10], [20, 10], [0, 10]], True),),
                      Style(fill="#8ac"), ("f", "r0", "r0", "f"), "hide")
    side = PathShape((Subpath.polyline([[20, -10], [30, -15], [30, 5], [20, 10]], True),),
                     Style(fill="#468"), ("r0", "r1", "r1", "r0"), "hide")
    return Stroke.create([[0, 0], [30, 0]], [front, side], thickness=20.0, anchors=anchors)


def test_backface_hiding_changes_at_predicted_delta():
    stroke = cube_stroke()
    # side face x-extent at the reference width: K·((r1 - r0) + ...) — solve where it vanishes
    r0, r1, f = 10.0, 30.0, 0.0
    for length in np.linspace(10, 120, 45):
        out = apply(Application(stroke, f"M0 0 L{length} 0", width=20.0))
        delta = length / 30.0 - 1
        # P_x(vertex anchored to r1, x=30) - P_x(vertex anchored to r0, x=20)
        side_width = (30 + r1 * delta) - (20 + (f * delta + r0) * delta)
        front_width = (20 + (f * delta + r0) * delta) - (0 + f * delta)
        visible = {s.style.fill for s in out.shapes}
        if abs(side_width) > 1e-6:
            assert ("#468" in visible) == (side_width > 0)
        if abs(front_width) > 1e-6:
            assert ("#8ac" in visible) == (front_width > 0)
        # nothing is ever drawn reversed
        assert np.all(out.signed_areas() > -1e-9)


def test_width_profile_does_not_move_anchor_origins():
    """With a tapering width an end-anchored feature stays at the end, scaled by the local K."""
    anchors = (Anchor("end", (100.0, 0.0)), Anchor("mid", (50.0, 0.0)))
    tip = np.array([[96, -3], [100, 0], [96, 3]], float)
    dot = np.array([[49, -1], [51, -1], [51, 1], [49, 1]], float)
    stroke = Stroke.create([[0, 0], [100, 0]], [PointsShape(tip, 0.1, anchor="end"),
                                                PointsShape(dot, 0.1, anchor="mid")],
                           thickness=10.0, anchors=anchors)
    out = apply(Application(stroke, "M0 0 L400 0", width=10.0,
                            width_profile=[[0, 1], [1, 0.5]]))
    got_tip, got_dot = out.ring(0), out.ring(1)
    # the tip's anchor-origin sits at the path's end; the local width there is 0.5
    np.testing.assert_allclose(got_tip, np.column_stack([400 + 0.5 * (tip[:, 0] - 100),
                                                         0.5 * tip[:, 1]]), atol=1e-9)
    f = 1 - 0.5 * 0.5
    np.testing.assert_allclose(got_dot, np.column_stack([200 + f * (dot[:, 0] - 50),
                                                         f * dot[:, 1]]), atol=1e-9)
