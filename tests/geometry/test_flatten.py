"""Flattening: Hausdorff distance to svgelements' exact curves, exact lines, corner flags;
every test runs through the numpy passes and the compiled loops."""

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from svgelements import CubicBezier, Move, Path

import skeletal.geometry.bezier as bezier_module
import skeletal.geometry.flatten as flatten_module
from skeletal.errors import InputError, LimitError
from skeletal.geometry.bezier import end_directions
from skeletal.geometry.flatten import flatten, flatten_path, flatten_points
from skeletal.geometry.path import CUBIC, LINE, Subpath
from skeletal.geometry.svgpath import parse_path
from tests.compiled_loops import numpy_and_compiled

loop = numpy_and_compiled(flatten_module, bezier_module)

# micro-unit grid: GEOS distances break down on coordinates near underflow
COORD = st.integers(-10**8, 10**8).map(lambda i: i / 10**6)


def _dist_to_polyline(q, poly):
    """Distances from points ``q`` (P, 2) to the polyline through ``poly`` (E+1, 2)."""
    line = shapely.Point(poly[0]) if len(poly) == 1 else shapely.LineString(poly)
    return shapely.distance(shapely.points(q), line)


def _along(poly, k=8):
    """Points spread along every edge of ``poly``."""
    if len(poly) == 1:
        return poly
    s = np.linspace(0, 1, k, endpoint=False)[None, :, None]
    return (poly[:-1, None] + s * (poly[1:, None] - poly[:-1, None])).reshape(-1, 2)


def _check_hausdorff(truth, truth_error, pts, closed, tol):
    poly = np.vstack([pts, pts[:1]]) if closed else pts
    assert _dist_to_polyline(truth, poly).max() <= tol * (1 + 1e-9)
    assert _dist_to_polyline(_along(poly), truth).max() <= tol * (1 + 1e-9) + truth_error


@settings(max_examples=60, deadline=None)
@given(arrays(np.float64, (4, 2), elements=COORD),
       st.floats(-3, 1).map(lambda e: 10.0**e))
def test_cubic_within_tolerance(ctrl, tol):
    sp = Subpath(ctrl[0], [CUBIC], ctrl[1:])
    pts, corner = flatten(sp, tol)
    k = 3001
    truth = CubicBezier(*[complex(*p) for p in ctrl]).npoint(np.linspace(0, 1, k))
    d2 = 6 * max(np.linalg.norm(ctrl[0] - 2 * ctrl[1] + ctrl[2]),
                 np.linalg.norm(ctrl[1] - 2 * ctrl[2] + ctrl[3]))
    _check_hausdorff(truth, d2 / (8 * (k - 1) ** 2), pts, False, tol)
    assert corner[0] and corner[-1] and not corner[1:-1].any()
    assert np.array_equal(pts[0], ctrl[0])
    assert np.array_equal(pts[-1], ctrl[3]) or np.array_equal(ctrl[0], ctrl[3])


@pytest.mark.parametrize("d", [
    "M100,200 C100,100 250,100 250,200 S400,300 400,200",
    "M200,300 Q400,50 600,300 T1000,300",
    "M300,200 h-150 a150,150 0 1,0 150,-150 z",
    "M10 80 C 40 10, 65 10, 95 80 S 150 150, 180 80 L 180 10 Z",
])
@pytest.mark.parametrize("tol", [0.01, 0.5])
def test_paths_within_tolerance(d, tol):
    (sp,) = parse_path(d)
    pts, _ = flatten(sp, tol)
    truth = np.vstack([seg.npoint(np.linspace(0, 1, 2001)) for seg in Path(d)
                       if not isinstance(seg, Move)])
    _check_hausdorff(truth, 1e-3 * tol, pts, sp.closed, tol)


def test_lines_stay_exact():
    (sp,) = parse_path("M0 0 L10 0 L10 10 L0 10 Z")
    pts, corner = flatten(sp, 1e-6)
    np.testing.assert_array_equal(pts, [[0, 0], [10, 0], [10, 10], [0, 10]])
    assert corner.all()
    (sp,) = parse_path("M0 0 L10 0 L20 0 L20 5")
    pts, corner = flatten(sp, 1e-6)
    np.testing.assert_array_equal(pts, [[0, 0], [10, 0], [20, 0], [20, 5]])
    assert corner.tolist() == [True, False, True, True]


def test_corners_at_junctions():
    # C then S: the reflection makes the junction smooth
    pts, corner = flatten(parse_path("M0 0 C 10 0 10 10 20 10 S 30 20 40 0")[0], 0.01)
    junction = np.flatnonzero(np.all(pts == [20, 10], axis=1))[0]
    assert not corner[junction]
    assert corner[0] and corner[-1] and corner.sum() == 2
    # C then C with a turned handle: a corner
    pts, corner = flatten(parse_path("M0 0 C 10 0 10 10 20 10 C 20 20 30 20 40 0")[0], 0.01)
    junction = np.flatnonzero(np.all(pts == [20, 10], axis=1))[0]
    assert corner[junction] and corner.sum() == 3


def test_degenerate_handles_use_next_derivative():
    # handle on the end point: the tangent is p2 - p0, along the incoming line
    _, corner = flatten(parse_path("M-10 -10 L0 0 C0 0 10 10 20 10")[0], 0.01)
    assert corner.sum() == 2
    _, corner = flatten(parse_path("M-10 0 L0 0 C0 0 10 10 20 10")[0], 0.01)
    assert corner.sum() == 3


def test_closed_paths():
    (circle,) = parse_path("M10 0 A10 10 0 0 1 -10 0 A10 10 0 0 1 10 0 Z")
    pts, corner = flatten(circle, 0.001)
    assert not np.array_equal(pts[0], pts[-1])
    assert not corner.any()  # smooth everywhere, including the closing join
    np.testing.assert_allclose(np.hypot(pts[:, 0], pts[:, 1]), 10, atol=1e-8)
    mid = 0.5 * (pts + np.roll(pts, -1, axis=0))
    assert 10 - np.hypot(mid[:, 0], mid[:, 1]).min() <= 0.001
    (tear,) = parse_path("M0 0 C 10 -10 20 0 20 10 C 30 20 10 30 0 0 Z")
    _, corner = flatten(tear, 0.01)
    assert corner[0] and corner.sum() == 2  # the closing join and the junction at (20, 10)


def test_duplicates_removed():
    (sp,) = parse_path("M0 0 L0 0 L10 0 L10 0 L20 5 C20 5 20 5 20 5")
    pts, corner = flatten(sp, 0.1)
    np.testing.assert_array_equal(pts, [[0, 0], [10, 0], [20, 5]])
    assert corner.tolist() == [True, True, True]
    pts, corner = flatten(parse_path("M5 5")[0], 0.1)
    np.testing.assert_array_equal(pts, [[5, 5]])
    assert corner.tolist() == [True]


def test_flatten_path_and_read_only():
    out = flatten_path(parse_path("M0 0 L1 0 M 2 2 Q 3 3 4 2"), 0.01)
    assert len(out) == 2
    pts, corner = out[1]
    assert pts.dtype == np.float64 and corner.dtype == bool
    with pytest.raises(ValueError):
        pts[0, 0] = 1


@pytest.mark.parametrize("tol", [0, -1, float("nan"), float("inf"), "a"])
def test_bad_tolerance(tol):
    with pytest.raises(InputError, match="tolerance"):
        flatten(parse_path("M0 0 L1 1")[0], tol)


_coord = st.sampled_from([0.0, -0.0, 1.0, -2.5, 1e-14, 3.25])


@st.composite
def _path_data(draw):
    """Path data mixing lines and curves, with repeated and signed-zero coordinates."""
    d = f"M{draw(_coord)} {draw(_coord)}"
    for cmd in draw(st.lists(st.sampled_from("LLCQ"), min_size=1, max_size=8)):
        n = {"L": 2, "C": 6, "Q": 4}[cmd]
        d += cmd + " ".join(str(draw(_coord)) for _ in range(n))
    return d + draw(st.sampled_from(["", "Z"]))


@settings(max_examples=300, deadline=None)
@given(_path_data(), st.sampled_from([0.01, 0.3]))
def test_flatten_points_are_flattens_doubles(d, tol):
    """The points-only flattening (straight-only fast path included) gives the same
    doubles as :func:`flatten`, signed zeros included."""
    for sp in parse_path(d):
        pts = flatten(sp, tol)[0]
        fast = flatten_points(sp, tol)
        assert fast.shape == pts.shape and fast.tobytes() == pts.tobytes()
        assert not fast.flags.writeable


def test_flatten_points_refuses_what_flatten_refuses():
    sp = Subpath.polyline([[0.0, 0.0], [1.0, 1.0]])
    with pytest.raises(InputError):
        flatten_points(sp, 0.0)


@settings(max_examples=200, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])  # the loop is fixed
@given(_path_data(), st.sampled_from([1e-3, 0.01, 0.3]))
def test_compiled_flattening_gives_numpys_doubles(loop, d, tol):
    """The compiled loops and the numpy passes agree bit for bit (points, corner flags,
    piece counts, end directions), signed zeros included."""
    if loop == "compiled":
        pytest.skip("compares the compiled loops with the numpy passes")
    jit = pytest.importorskip("skeletal.geometry.flatten_jit")
    for sp in parse_path(d):
        cub, kinds, eps = flatten_module.kept_segments(sp)
        pieces = jit.piece_counts(cub, kinds == LINE, tol, bezier_module.MAX_PIECES)
        assert pieces.tolist() == np.where(
            kinds == LINE, 1, bezier_module.uniform_piece_counts(cub, tol)).tolist()
        pts, corner = flatten(sp, tol)
        if len(cub):
            got = jit.polyline(cub, pieces, sp.closed, eps, flatten_module.CORNER_ANGLE)
            assert got[0].tobytes() == pts.tobytes() and got[1].tolist() == corner.tolist()
        for a, b in zip(jit.end_directions(sp.cubics(), 1e-9),
                        end_directions(sp.cubics(), 1e-9), strict=True):
            assert a.tobytes() == b.tobytes()


def test_huge_piece_counts_are_charged_before_any_allocation():
    sp = parse_path("M0 0 C 1e300 0 -1e300 1 1 1")[0]
    with pytest.raises(LimitError, match="tolerance"):
        flatten(sp, 1e-300)
