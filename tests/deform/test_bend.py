"""The bend kernel against oracles: shapely's buffer, signed areas, exact geometry."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Polygon

from skeletal.deform.bend import BEVEL, MITRE, ROUND, bend, prepare
from tests.deform.helpers import bend_rings, grid_cells, naive, shoelace

JOINS = {"mitre": "mitre", "bevel": "bevel", "round": "round"}


def random_polyline(rng: np.random.Generator, width: float, segments: int) -> np.ndarray:
    """A polyline with segments long against ``width``, turns up to 120°, no near-self-contact."""
    while True:
        heading = rng.uniform(0, 2 * np.pi)
        pts = [np.zeros(2)]
        for _ in range(segments):
            length = rng.uniform(4, 10) * width
            pts.append(pts[-1] + length * np.array([np.cos(heading), np.sin(heading)]))
            heading += np.radians(rng.uniform(15, 120)) * rng.choice([-1, 1])
        p = np.array(pts)
        segs = [LineString(p[i : i + 2]) for i in range(len(p) - 1)]
        ok = all(
            segs[i].distance(segs[k]) > 1.5 * width
            for i in range(len(segs))
            for k in range(i + 2, len(segs))
        )
        if ok:
            return p


@pytest.mark.parametrize("joint", ["mitre", "bevel", "round"])
def test_rectangle_equals_postscript_thick_stroke(joint, kernel):
    """Paper's claim: a rectangular flesh bends into the thick stroke of the same joint."""
    rng = np.random.default_rng({"mitre": 1, "bevel": 2, "round": 3}[joint])
    worst = 1.0
    for _ in range(25):
        width = rng.uniform(2, 20)
        path = random_polyline(rng, width, int(rng.integers(2, 7)))
        bp = prepare(path, None, joint, 4.0)
        rect = np.array([[0, -width / 2], [bp.length, -width / 2], [bp.length, width / 2],
                         [0, width / 2]])
        (q, _), _ = bend_rings(path, joint, rect, np.array([0, 4]), tolerance=width * 1e-3)
        ours = Polygon(q)
        assert ours.is_valid
        ref = LineString(path).buffer(width / 2, cap_style="flat", join_style=JOINS[joint],
                                      mitre_limit=4.0, quad_segs=128)
        iou = ours.intersection(ref).area / ours.union(ref).area
        worst = min(worst, iou)
    assert worst >= 0.999


SHARP_PATHS = {
    "zigzag": [[0, 0], [40, 0], [0, 15], [40, 30], [0, 45]],
    "cusp": [[0, 0], [50, 0], [10, 0], [10, 40]],
    "tight": [[0, 0], [30, 0], [35, 5], [35, 30], [0, 30]],
    "hairpin": [[0, 0], [60, 0], [60.5, 2], [0, 4]],
}


@pytest.mark.parametrize("joint", ["mitre", "bevel", "round"])
@pytest.mark.parametrize("name", sorted(SHARP_PATHS))
def test_no_cell_folds(name, joint, kernel):
    path = np.array(SHARP_PATHS[name], float)
    bp = prepare(path, None, joint, 4.0)
    cells, off = grid_cells(bp.length, 30, 160, 12)
    before = shoelace(cells, off)
    (q, o2), _ = bend_rings(path, joint, cells, off)
    assert np.all(np.isfinite(q))
    after = shoelace(q, o2)
    # cells may be compressed to zero, never inverted (1e-9 of a cell: rounding only)
    assert np.all(after / before >= -1e-9)
    # and the naive method (offsets along interpolated normals) inverts cells on the same input
    (qn, o3), _ = bend_rings(path, joint, cells, off, method=naive)
    assert np.min(shoelace(qn, o3) / before) < -0.01


def test_joint_codes_and_mitre_limit():
    path = np.array([[0, 0], [10, 0], [10, 10], [10.5, 0]])  # 90° then ~177° turn
    assert list(prepare(path, None, "mitre", 4.0).joint) == [0, MITRE, BEVEL, 0]
    assert list(prepare(path, None, "mitre", 1e9).joint) == [0, MITRE, MITRE, 0]
    assert list(prepare(path, None, "round").joint) == [0, ROUND, ROUND, 0]
    smooth = prepare(path, [True, False, True, True], "round")
    assert list(smooth.joint) == [0, 0, ROUND, 0]


def test_cusp_is_finite_and_round_gives_half_disc():
    path = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 0.0]])
    bp = prepare(path, None, "round")
    X = np.linspace(-2, 22, 481)
    for Y in (-3.0, 0.0, 3.0):
        q = bend(bp, X, np.full_like(X, Y))
        assert np.all(np.isfinite(q)) and np.abs(q).max() < 30
    # the convex side of the reversal is a half circle of radius |Y| about the cusp
    q = bend(bp, np.array([10.0]), np.array([3.0]))
    assert np.allclose(q, [[13.0, 0.0]])


def test_zero_length_segments_dropped():
    path = np.array([[0, 0], [5, 0], [5, 0], [5, 0], [5, 5]])
    bp = prepare(path)
    assert bp.segment_count == 2
    q = bend(bp, np.array([2.5, 7.5]), np.array([1.0, 1.0]))
    assert np.all(np.isfinite(q))


def test_free_ends_continue_straight():
    bp = prepare(np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]]))
    q = bend(bp, np.array([-5.0, 25.0]), np.array([2.0, 2.0]))
    assert np.allclose(q, [[-5.0, 2.0], [8.0, 15.0]])


@settings(max_examples=60, deadline=None)
@given(
    pts=st.lists(st.tuples(st.floats(-100, 100), st.floats(-100, 100)), min_size=2, max_size=8),
    ys=st.lists(st.floats(-40, 40), min_size=1, max_size=20),
    joint=st.sampled_from(["mitre", "bevel", "round"]),
)
def test_kernel_is_finite_and_bounded(pts, ys, joint):
    p = np.array(pts, float)
    assume(np.hypot(*np.diff(p, axis=0).T).sum() >= 1e-6)
    bp = prepare(p, None, joint, 4.0)
    Y = np.array(ys)
    X = np.linspace(0, bp.length, len(Y))
    q = bend(bp, X, Y)
    assert np.all(np.isfinite(q))
    lo, hi = p.min(axis=0), p.max(axis=0)
    reach = np.abs(Y).max() * 4.0 + 1e-6
    assert np.all(q >= lo - reach) and np.all(q <= hi + reach)


@settings(max_examples=40, deadline=None)
@given(
    pts=st.lists(st.tuples(st.floats(-60, 60), st.floats(-60, 60)), min_size=3, max_size=7),
    y=st.floats(-25, 25),
    joint=st.sampled_from(["mitre", "bevel", "round"]),
)
def test_lines_of_constant_y_do_not_tear(pts, y, joint):
    """The map is continuous: neighbouring segments agree on their shared bisector."""
    p = np.array(pts, float)
    seg = np.hypot(*np.diff(p, axis=0).T)
    assume(seg.min() >= 0.5)
    bp = prepare(p, None, joint, 4.0)
    # a segment retraced at both ends: its convex side collapses onto two cusps
    assume(not np.any((bp.b0 < 1e-9) & (bp.b1 < 1e-9)))
    # inside a segment the formulas are continuous (joint zones meet the mitre map on the
    # segment's end normal); a tear can only sit on a shared bisector, i.e. at a vertex
    eps = 1e-12 * max(1.0, bp.length)
    X = np.concatenate([bp.S[1:-1] - eps, bp.S[1:-1] + eps])
    q = bend(bp, X, np.full_like(X, y))
    k = len(bp.S) - 2
    gap = np.hypot(*(q[:k] - q[k:]).T)
    # near a reversal the map stays continuous but its slope grows like 1/cos²(turn/2),
    # beyond what a fixed eps can resolve; check the vertices where it is resolvable
    steep = bp.b1[:-1] < 0.05
    assert np.all((gap < 1e-5 * (1 + abs(y))) | steep)
