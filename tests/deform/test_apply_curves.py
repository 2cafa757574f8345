"""``apply`` writes flesh curves as directly mapped cubics: against the exact map, through
the SVG writer (parsed back by svgelements) and against the PNG (resvg vs skia)."""

from __future__ import annotations

import re

import numpy as np
import pytest
import svgelements
from hypothesis import Phase, given, settings
from hypothesis import strategies as st
from shapely import STRtree, points

from skeletal.api import render_bytes
from skeletal.deform.apply import apply
from skeletal.deform.mapping import point_map
from skeletal.geometry.svgpath import parse_path
from skeletal.model import Application, PathShape, Stroke, Style
from skeletal.render.svg import picture_to_svg
from tests.pixels import decode_png, resvg_pixels

FLESH = "M5 -6 C 30 -14 60 4 95 -6 L 95 6 C 60 12 30 -4 5 6 Z"


def dense(sp, n: int = 400) -> np.ndarray:
    """Points of a subpath's segments at ``n`` parameters each (exact Bézier evaluation)."""
    t = np.linspace(0, 1, n)[:, None]
    out = [((1 - t) ** 3 * c[0] + 3 * (1 - t) ** 2 * t * c[1] + 3 * (1 - t) * t * t * c[2]
            + t**3 * c[3]) for c in sp.cubics()]
    return np.vstack(out)


def drawn_points(ctrl: np.ndarray, spacing: float) -> np.ndarray:
    """Points along cubics ``ctrl`` ``(n, 4, 2)`` at most about ``spacing`` apart."""
    out = []
    for c in ctrl:
        n = int(np.ceil(np.abs(np.diff(c, axis=0)).sum() / spacing)) + 2
        t = np.linspace(0, 1, n)[:, None]
        out.append((1 - t) ** 3 * c[0] + 3 * (1 - t) ** 2 * t * c[1]
                   + 3 * (1 - t) * t * t * c[2] + t**3 * c[3])
    return np.vstack(out)


def directed(a: np.ndarray, b: np.ndarray | STRtree) -> float:
    """Largest distance from a point of ``a`` to the nearest point of dense ``b`` (points, or
    an STRtree of them built once for several queries)."""
    tree = b if isinstance(b, STRtree) else STRtree(points(b))
    _, d = tree.query_nearest(points(a), return_distance=True, all_matches=False)
    return float(d.max())


def hausdorff(a: np.ndarray, b: np.ndarray, a_tree: STRtree | None = None) -> float:
    """Symmetric Hausdorff distance of two dense point sets (nearest points, STRtree)."""
    return max(directed(a, b), directed(b, STRtree(points(a)) if a_tree is None else a_tree))


def stroke(d: str = FLESH) -> Stroke:
    return Stroke.create(((0, 0), (100, 0)), [PathShape(parse_path(d), Style(fill="#246"))], 20.0)


def svg_rings(svg: str, samples: int = 4000) -> list[np.ndarray]:
    """Every subpath of the SVG's ``<path>`` data (page coordinates, no viewBox applied),
    each segment's points computed by svgelements at parameters close enough that
    neighbours are at most ``1/samples`` of the subpath's chord length apart (denser than
    ``samples`` points spread by arc length; svgelements' arc lengths take seconds)."""
    rings = []
    for d in re.findall(r'<path d="([^"]+)"', svg):
        for sub in svgelements.Path(d).as_subpaths():
            segments = [seg for seg in svgelements.Path(sub).segments()
                        if not isinstance(seg, svgelements.Move)]
            assert not any(isinstance(seg, svgelements.Arc) for seg in segments)
            nodes = [np.array([[q.x, q.y] for q in (getattr(seg, name, None) for name in
                                                     ("start", "control", "control1",
                                                      "control2", "end")) if q is not None])
                     for seg in segments]
            spacing = sum(float(np.hypot(*(n[-1] - n[0]))) for n in nodes) / samples
            parts = []
            for seg, n in zip(segments, nodes, strict=True):
                # |B'(t)| ≤ 3 × the longest control-polygon leg (any degree up to 3)
                speed = 3 * float(np.hypot(*np.diff(n, axis=0).T).max(initial=0.0))
                count = int(np.ceil(speed / spacing)) + 2 if spacing > 0 else 2
                parts.append(seg.npoint(np.linspace(0, 1, count)))
            rings.append(np.vstack(parts))
    return rings


@settings(max_examples=10, deadline=None, derandomize=True,
          phases=(Phase.explicit, Phase.reuse, Phase.generate))
@given(joint=st.sampled_from(["mitre", "bevel", "round"]), width=st.floats(4, 40),
       shear=st.floats(-30, 30), tol=st.sampled_from([0.02, 0.05, 0.2]),
       seed=st.integers(0, 2**31 - 1))
def test_curves_are_within_tolerance_of_the_exact_map_and_in_the_svg(joint, width, shear, tol,
                                                                      seed):
    rng = np.random.default_rng(seed)
    pts = np.cumsum(rng.uniform([20, -40], [60, 40], (5, 2)), axis=0)
    path = "M0 0 " + " ".join(f"L{x:.3f} {y:.3f}" if i % 2 else
                              f"Q{x - 20:.3f} {y + 30:.3f} {x:.3f} {y:.3f}"
                              for i, (x, y) in enumerate(pts))
    s = stroke()
    app = Application(s, path, width=width, shear=shear, joint=joint, tolerance=tol,
                      curves=True)
    out = apply(app)
    assert out.curves is not None and out.curves.has.all()
    exact = point_map(app)(dense(s.shapes[0].subpaths[0], 20000))
    step = float(np.hypot(*np.diff(exact, axis=0).T).max())
    ctrl, _ = out.curves.segments(0)
    spacing = 0.05 * tol
    drawn = drawn_points(ctrl, spacing)
    drawn_tree = STRtree(points(drawn))
    half = 0.5 * tol  # the flesh's share; the other half is the path's flattening
    # nearest sample distances: within the tolerance plus half of either sampling's step
    # (a distance to a set moves by at most as much as the point does)
    assert hausdorff(drawn, exact, drawn_tree) <= half * 1.001 + max(step, spacing) / 2
    # the SVG holds these cubics (within its rounding), not a fit of the polyline
    svg = picture_to_svg(out, tolerance=tol)
    (ring,) = svg_rings(svg)
    assert directed(ring, drawn_tree) <= 0.1 * tol + spacing
    (d,) = re.findall(r'<path d="([^"]+)"', svg)
    written = len(svgelements.Path(d)) - 1  # less the move
    assert written in (len(ctrl), len(ctrl) + 1)  # the closing line may be written as Z
    assert svg.count("C") >= 1


def test_svg_and_png_draw_the_same_curved_shape():
    """The SVG's cubics (rasterised by resvg) and the PNG (skia, from the polylines flattened
    from the same cubics) cover the same pixels."""
    app = Application(stroke(), "M10 60 C 80 -40 160 160 240 60 L 300 100", width=30.0,
                      joint="round", curves=True)
    pic = apply(app)
    canvas = {"width": 320, "height": 160, "background": "#ffffff"}
    svg = picture_to_svg(pic, canvas)
    a = resvg_pixels(svg, 640, 320)[..., :3].mean(axis=2) < 128
    b = decode_png(render_bytes(pic, ".png", canvas=canvas, scale=2.0))[..., :3].mean(axis=2) < 128
    assert a.sum() > 5000
    differ = np.logical_xor(a, b).sum()
    edge = np.logical_xor(a, np.roll(a, 1, 0)).sum() + np.logical_xor(a, np.roll(a, 1, 1)).sum()
    assert differ <= 0.25 * edge  # only anti-aliasing at the outline differs


def test_polygon_flesh_keeps_its_vertices_exact_on_a_straight_path():
    """Straight edges along a straight path are single lines through the mapped vertices."""
    ring = np.array([[10.0, -5], [60, 8], [90, -3]])
    s = Stroke.create(((0, 0), (100, 0)),
                      [PathShape(parse_path("M10 -5 L60 8 L90 -3 Z"))], 20.0)
    out = apply(Application(s, "M0 0 L200 100", width=20.0, curves=True))
    expected = point_map(Application(s, "M0 0 L200 100", width=20.0))(ring)
    np.testing.assert_allclose(out.ring(0), expected, atol=1e-9)
    assert out.curves.line.all()


@pytest.mark.parametrize("method", ["naive"])
def test_naive_method_keeps_polylines(method):
    """The naive method (and without ``curves``, every application) keeps polylines."""
    assert apply(Application(stroke(), "M0 0 L100 50 L200 0")).curves is None
    out = apply(Application(stroke(), "M0 0 L100 50 L200 0", method=method, curves=True))
    assert out.curves is None or not out.curves.has.any()
