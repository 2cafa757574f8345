"""Direct cubic mapping (``deform/cubic_map.py``) against the exact deformation.

The oracle is the bend kernel itself, sampled densely along every flesh edge:
each output cubic is compared with ``D`` at 200 matching parameters, and the
drawn curve with the densely sampled image both ways (shapely's Hausdorff
distance), on curves, corners, cusps, joints and widths drawn at random.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import Phase, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString

from skeletal.deform.bend import prepare
from skeletal.deform.cubic_map import CORNER_TURN, Stages, map_runs, segment_runs
from skeletal.deform.kernel import bend_many
from skeletal.deform.mapping import point_map
from skeletal.geometry.path import Subpath
from skeletal.model import Application, PathShape, Stroke

DENSE = 200
#: Failures are reported as found (shrinking these examples takes minutes).
FAST = (Phase.explicit, Phase.reuse, Phase.generate)


def bezier(c: np.ndarray, s: np.ndarray) -> np.ndarray:
    r, t = 1.0 - s[:, None], s[:, None]
    return r**3 * c[0] + 3 * r * r * t * c[1] + 3 * r * t * t * c[2] + t**3 * c[3]


def flesh_point(runs, run: int, u: np.ndarray) -> np.ndarray:
    """Independent evaluation of a run at parameters ``u`` (segment by segment)."""
    lo, hi = runs.offsets[run], runs.offsets[run + 1]
    k = np.minimum(np.floor(u).astype(int), hi - lo - 1)
    c = runs.ctrl[lo + k]
    r, t = 1.0 - (u - k)[:, None], (u - k)[:, None]
    return r**3 * c[:, 0] + 3 * r * r * t * c[:, 1] + 3 * r * t * t * c[:, 2] + t**3 * c[:, 3]


def worst_errors(runs, mapped, D) -> tuple[float, float]:
    """Largest distance at matching parameters, and the largest Hausdorff distance
    between a drawn piece and its densely sampled image."""
    sizes = np.diff(runs.offsets)
    for r in range(runs.runs):
        mine = np.flatnonzero(mapped.run == r)
        assert len(mine), "every run gives pieces"
        assert mapped.u0[mine[0]] == 0.0 and mapped.u1[mine[-1]] == sizes[r]
        assert np.array_equal(mapped.u1[mine[:-1]], mapped.u0[mine[1:]]), "pieces tile the run"
        # consecutive pieces share their end points exactly
        assert np.array_equal(mapped.ctrl[mine[:-1], 3], mapped.ctrl[mine[1:], 0])
    s = np.linspace(0.0, 1.0, DENSE)
    u = mapped.u0[:, None] + s * (mapped.u1 - mapped.u0)[:, None]
    run = np.repeat(mapped.run, DENSE)
    pts = np.empty((len(run), 2))
    for r in range(runs.runs):
        at = run == r
        pts[at] = flesh_point(runs, r, u.ravel()[at])
    exact = D(pts).reshape(len(mapped.run), DENSE, 2)
    c = mapped.ctrl
    a, t = (1.0 - s)[None, :, None], s[None, :, None]
    drawn = (a**3 * c[:, None, 0] + 3 * a * a * t * c[:, None, 1] + 3 * a * t * t * c[:, None, 2]
             + t**3 * c[:, None, 3])
    param = float(np.hypot(*(drawn - exact).reshape(-1, 2).T).max())
    haus = 0.0
    for p, q in zip(drawn, exact, strict=True):  # piece by piece (Hausdorff is quadratic)
        if np.ptp(p, axis=0).max() > 0 and np.ptp(q, axis=0).max() > 0:
            haus = max(haus, LineString(p).hausdorff_distance(LineString(q)))
    return param, haus


def line_ctrl(p: np.ndarray) -> np.ndarray:
    d = p[1:] - p[:-1]
    return np.stack([p[:-1], p[:-1] + d / 3, p[:-1] + 2 * d / 3, p[1:]], axis=1)


def straight_frame_map(bp):
    """``D`` of straight-frame points: the bend kernel, ``X`` the arc length."""
    return lambda q, run=None: (bend_many(bp, q[:, 0], q[:, 1]), q[:, 0])


def straight_frame_stages(bp):
    """The same map in its two steps (points are their own straight frame)."""
    return Stages(lambda q, run: (q[:, 0].copy(), q[:, 1].copy()),
                  lambda X, Y: bend_many(bp, X, Y), bp, None)


@st.composite
def paths(draw):
    n = draw(st.integers(2, 6))
    turns = draw(st.lists(st.floats(-170, 170), min_size=n - 1, max_size=n - 1))
    lengths = draw(st.lists(st.floats(20, 120), min_size=n, max_size=n))
    angle, p, pts = 0.0, np.zeros(2), [np.zeros(2)]
    for k in range(n):
        if k:
            angle += np.radians(turns[k - 1])
        p = p + lengths[k] * np.array([np.cos(angle), np.sin(angle)])
        pts.append(p)
    return np.array(pts)


@settings(max_examples=30, deadline=None, phases=FAST, derandomize=True)
@given(path=paths(), joint=st.sampled_from(["mitre", "bevel", "round"]),
       half=st.floats(2.0, 25.0), tol=st.sampled_from([0.01, 0.05, 0.2]),
       seed=st.integers(0, 2**31 - 1), cusp=st.booleans(), stages=st.booleans())
def test_curves_and_polylines_in_the_straight_frame(path, joint, half, tol, seed, cusp,
                                                    stages):
    """Random cubics and wavy polylines across the whole straight frame, bent along
    random corner paths (cusps included): within ``tol`` of the kernel, both ways; with
    the map's stages (cuts where the kernel's smooth piece changes) and without."""
    if cusp:
        path = np.vstack([path, path[-1] - 0.5 * (path[-1] - path[-2])])
    bp = prepare(path, None, joint, 4.0)
    s = bp.length
    rng = np.random.default_rng(seed)
    k = 3
    cub = np.column_stack([rng.uniform(-0.1 * s, 1.1 * s, (k, 4)),
                           rng.uniform(-half, half, (k, 4))]).reshape(k, 2, 4).transpose(0, 2, 1)
    cub[1:, 0] = cub[:-1, 3]
    x = np.linspace(-0.05 * s, 1.05 * s, 120)
    wave = np.column_stack([x, half * 0.8 * np.sin(x / rng.uniform(3, 30))])
    ctrl = np.concatenate([cub, line_ctrl(wave)])
    line = np.r_[np.zeros(k, bool), np.ones(len(wave) - 1, bool)]
    runs, _ = segment_runs(ctrl, line, np.array([0, k, len(ctrl)]), np.array([False, False]))
    D = straight_frame_map(bp)
    mapped = map_runs(runs, D, tol, bp.S[1:-1], bp.S[1:-1][bp.corner[1:-1]],
                      straight_frame_stages(bp) if stages else None)
    param, haus = worst_errors(runs, mapped, lambda q: D(q)[0])
    assert param <= tol * (1 + 1e-6)
    assert haus <= tol * (1 + 1e-6)


@pytest.mark.parametrize("stages", [False, True])
def test_a_bevelled_cusp_after_a_turn(stages):
    """A case the sampled check once accepted at 1.03× the tolerance (check share 0.8)."""
    inner = test_curves_and_polylines_in_the_straight_frame.hypothesis.inner_test
    inner(path=np.array([[0.0, 0.0], [35.0, 0.0], [94.40238978, -46.21784029],
                         [46.58621469, -50.41467239]]), joint="bevel",
          half=23.21768563615029, tol=0.01, seed=107071, cusp=True, stages=stages)


def test_once_missed_bevelled_cusp():
    """A bevelled cusp right after a straight run, where the sampled check once accepted a
    piece 1.8x the tolerance off; since the legs of sharp corners are kept on their side
    of the bisector the map there is different, and the pieces are within tolerance."""
    inner = test_curves_and_polylines_in_the_straight_frame.hypothesis.inner_test
    inner(path=np.array([[0.0, 0.0], [50.156, 0.0], [79.717, -3.8e-13], [55.396, 100.9],
                         [50.273, 162.592], [30.560, 271.644]]), joint="bevel",
          half=11.86773004225958, tol=0.05, seed=2_147_483_646, cusp=True, stages=False)


def test_the_bevelled_cusp_after_a_straight_run_with_stages():
    """The once-missed cusp above, cut where the kernel's regime changes: within tolerance."""
    inner = test_curves_and_polylines_in_the_straight_frame.hypothesis.inner_test
    inner(path=np.array([[0.0, 0.0], [50.156, 0.0], [79.717, -3.8e-13], [55.396, 100.9],
                         [50.273, 162.592], [30.560, 271.644]]), joint="bevel",
          half=11.86773004225958, tol=0.05, seed=2_147_483_646, cusp=True, stages=True)


@settings(max_examples=20, deadline=None, phases=FAST, derandomize=True)
@given(path=paths(), joint=st.sampled_from(["mitre", "bevel", "round"]),
       width=st.floats(3.0, 40.0), shear=st.floats(-40, 40), seed=st.integers(0, 2**31 - 1))
def test_flesh_of_an_application(path, joint, width, shear, seed):
    """A definition's closed curve and polygon mapped through an application's own point
    map (frame, width, shear, kernel): within the tolerance at matching parameters."""
    rng = np.random.default_rng(seed)
    box = rng.uniform([0, -10], [100, 10], (6, 2))
    curve = np.vstack([box[:4], box[:1]])
    cub = np.stack([curve[:-1], curve[:-1] + rng.uniform(-15, 15, (4, 2)),
                    curve[1:] + rng.uniform(-15, 15, (4, 2)), curve[1:]], axis=1)
    poly = np.vstack([box, box[:1]])
    ctrl = np.concatenate([cub, line_ctrl(poly)])
    line = np.r_[np.zeros(4, bool), np.ones(6, bool)]
    stroke = Stroke.create(((0, 0), (100, 0)), [PathShape((Subpath.polyline(box, True),))], 20.0)
    app = Application(stroke, Subpath.polyline(path), width=width, shear=shear, joint=joint,
                      tolerance=0.05)
    D = point_map(app)
    runs, ring = segment_runs(ctrl, line, np.array([0, 4, 10]), np.array([True, True]))
    mapped = map_runs(runs, lambda q, r: (D(q), np.zeros(len(q))), 0.05, np.zeros(0))
    param, haus = worst_errors(runs, mapped, D)
    assert param <= 0.05 * (1 + 1e-6)
    assert haus <= 0.05 * (1 + 1e-6)


def test_straight_edges_on_a_straight_path_stay_single_lines():
    """An exactly affine map: every polygon edge is one straight piece, ends exact."""
    bp = prepare(np.array([[0.0, 0.0], [200.0, 50.0]]), None, "round", 4.0)
    poly = np.array([[10.0, -5], [60, 8], [150, -3], [190, 9], [10, -5]])
    runs, _ = segment_runs(line_ctrl(poly), np.ones(4, bool), np.array([0, 4]),
                           np.array([True]))
    D = straight_frame_map(bp)
    mapped = map_runs(runs, D, 0.01, np.zeros(0))
    assert mapped.line.all() and len(mapped.run) == 4
    assert np.array_equal(mapped.ctrl[:, 0], D(poly[:-1])[0])


def dense_band():
    """A 2,000-vertex wavy band along a path with round corners: its bend path, runs,
    ring and straight-frame map."""
    path = np.array([[0, 0], [100, 0], [150, 60], [250, 40], [260, 120], [400, 120]], float)
    bp = prepare(path, None, "round", 4.0)
    x = np.linspace(0, bp.length, 1000)
    ring = np.vstack([np.column_stack([x, 8 + 3 * np.sin(x / 7)]),
                      np.column_stack([x[::-1], -8 + 2 * np.sin(x[::-1] / 5)])])
    ring = np.vstack([ring, ring[:1]])
    runs, _ = segment_runs(line_ctrl(ring), np.ones(len(ring) - 1, bool),
                           np.array([0, len(ring) - 1]), np.array([True]))
    D = straight_frame_map(bp)
    return bp, runs, ring, D


def test_a_dense_polyline_becomes_few_cubics():
    """A 2,000-vertex wavy band bent around corners: far fewer pieces than edges."""
    bp, runs, ring, D = dense_band()
    mapped = map_runs(runs, D, 0.02, bp.S[1:-1], bp.S[1:-1][bp.corner[1:-1]])
    assert len(mapped.run) < len(ring) / 5
    param, haus = worst_errors(runs, mapped, lambda q: D(q)[0])
    assert param <= 0.02 * (1 + 1e-6) and haus <= 0.02 * (1 + 1e-6)


@pytest.mark.parametrize("turn", [CORNER_TURN - 5, CORNER_TURN + 5])
def test_chains_break_at_sharp_turns(turn):
    a = np.radians(turn)
    pts = np.array([[0, 0], [10, 0], [20, 0], [20 + 10 * np.cos(a), 10 * np.sin(a)]])
    runs, ring = segment_runs(line_ctrl(pts), np.ones(3, bool), np.array([0, 3]),
                              np.array([False]))
    assert runs.runs == (1 if turn < CORNER_TURN else 2)
    assert (ring == 0).all()


def test_a_closed_smooth_polygon_is_one_loop():
    t = np.linspace(0, 2 * np.pi, 41)
    ring = np.column_stack([np.cos(t), np.sin(t)]) * 30
    ring[-1] = ring[0]
    runs, _ = segment_runs(line_ctrl(ring), np.ones(40, bool), np.array([0, 40]),
                           np.array([True]))
    assert runs.runs == 1 and runs.loop[0]
    bp = prepare(np.array([[-50.0, 0], [50, 0], [60, 80]]), None, "mitre", 4.0)
    D = straight_frame_map(bp)
    mapped = map_runs(runs, D, 0.01, bp.S[1:-1], bp.S[1:-1][bp.corner[1:-1]])
    param, _ = worst_errors(runs, mapped, lambda q: D(q)[0])
    assert param <= 0.01 * (1 + 1e-6)


@pytest.mark.parametrize("stages", [False, True])
def test_a_dense_polyline_becomes_few_cubics_either_way(stages):
    """The dense band of :func:`test_a_dense_polyline_becomes_few_cubics`, cut where the
    kernel's regime changes (with stages) or at corner crossings: both within tolerance."""
    bp, runs, ring, D = dense_band()
    corners = bp.S[1:-1][bp.corner[1:-1]]
    mapped = map_runs(runs, D, 0.02, corners, corners,
                      straight_frame_stages(bp) if stages else None)
    assert len(mapped.run) < len(ring) / 5
    param, haus = worst_errors(runs, mapped, lambda q: D(q)[0])
    assert param <= 0.02 * (1 + 1e-6) and haus <= 0.02 * (1 + 1e-6)
