"""The compiled fitter (numba) against the numpy one: the same segments, bit for bit, on
rough rings (corners, near-duplicate points, collinear runs, arcs, zigzags; tiny, huge
and far-off coordinates), and both within tolerance of the input both ways, checked by
shapely's Hausdorff distance to a dense sampling of the curves (not the fitter's check).
"""

from __future__ import annotations

import contextlib

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from skeletal.errors import InputError
from skeletal.geometry import fit
from skeletal.geometry.path import LINE
from tests.geometry.test_fit import bent_stroke_picture, deviation

pytest.importorskip("numba")

SETTINGS = settings(max_examples=60, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


@contextlib.contextmanager
def path(compiled: bool):
    """Every fit in the block through the compiled loops (or the numpy passes)."""
    old, loops = fit.JIT_MIN_NUMBERS, fit._compiled
    fit.JIT_MIN_NUMBERS = 1 if compiled else 2**62
    if not compiled:
        fit._compiled = lambda: None
    try:
        assert compiled == (fit._compiled() is not None)
        yield
    finally:
        fit.JIT_MIN_NUMBERS, fit._compiled = old, loops


def both(points, closed, tolerance):
    with path(False):
        ref = fit.fit_ring(points, closed, tolerance)
    with path(True):
        got = fit.fit_ring(points, closed, tolerance)
    return ref, got


def assert_same(ref, got):
    assert got.closed == ref.closed
    assert np.array_equal(got.start, ref.start)
    assert np.array_equal(got.kinds, ref.kinds)
    assert np.array_equal(got.ctrl, ref.ctrl)  # bit for bit


@st.composite
def rough_rings(draw):
    """A random walk of straight runs, arcs, corners, repeated points and zigzags, in
    base units (about 100 across), scaled by ``scale`` and moved by ``offset``."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    pos, heading = np.zeros(2), rng.uniform(0, 2 * np.pi)
    pts = [pos.copy()]
    for _ in range(draw(st.integers(1, 12))):
        kind = draw(st.sampled_from(["line", "arc", "corner", "repeat", "zigzag"]))
        if kind == "corner":
            heading += rng.choice([-1, 1]) * rng.uniform(0.5, 2.8)
            continue
        if kind == "repeat":
            jitter = rng.choice([0.0, 1e-13, 1e-9, 1e-6])
            pts.extend(pos + rng.normal(size=2) * jitter for _ in range(rng.integers(1, 4)))
            continue
        k = int(rng.integers(2, 60))
        length = rng.uniform(0.5, 60.0)
        if kind == "arc":
            sweep = rng.uniform(-3.0, 3.0)
            h = heading + sweep * np.arange(1, k + 1) / k
            steps = length / k * np.c_[np.cos(h), np.sin(h)]
            heading += sweep
        else:
            steps = np.repeat([[np.cos(heading), np.sin(heading)]], k, axis=0) * length / k
            if kind == "zigzag":
                amp = rng.choice([1e-3, 0.02, 0.5])
                steps += amp * np.c_[-np.sin(heading), np.cos(heading)] * (
                    (-1.0) ** np.arange(k))[:, None]
        walk = pos + np.cumsum(steps, axis=0)
        pts.extend(walk)
        pos = walk[-1]
    scale = draw(st.sampled_from([1e-4, 1.0, 1.0, 30.0, 1e5]))
    offset = draw(st.sampled_from([0.0, 0.0, 1e4, -3e6]))
    tolerance = draw(st.sampled_from([0.01, 0.05, 0.3])) * scale
    return np.array(pts) * scale + offset, draw(st.booleans()), tolerance


def within(points, closed, sp, tolerance):
    if sp.segment_count == 0:  # all points merged into one
        return np.hypot(*(points - sp.start).T).max() <= 1e-9 * tolerance
    # the Hausdorff distance is computed about the origin: far-off rings are moved back
    shift = points.min(axis=0)
    moved = type(sp)(sp.start - shift, sp.kinds, sp.ctrl - shift, sp.closed)
    slack = 1e-14 * np.abs(shift).max()  # rounding of the control points far off
    return deviation(points - shift, closed, moved, tolerance) <= 1.01 * tolerance + slack


@SETTINGS
@given(rough_rings())
def test_compiled_fits_rough_rings_as_numpy_does(ring):
    points, closed, tolerance = ring
    ref, got = both(points, closed, tolerance)
    assert_same(ref, got)
    assert within(points, closed, got, tolerance)


@SETTINGS
@given(st.integers(0, 2**32 - 1), st.sampled_from([0.01, 0.05, 0.5]))
def test_compiled_fits_noisy_circles_as_numpy_does(seed, tolerance):
    # long runs (over 128 points: numpy's pairwise sums split them) with noise
    rng = np.random.default_rng(seed)
    n = int(rng.integers(100, 3000))
    th = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = rng.uniform(5, 500) + rng.normal(size=n) * rng.choice([0.0, 1e-3, 0.03])
    points = np.c_[r * np.cos(th), r * np.sin(th)]
    ref, got = both(points, True, tolerance)
    assert_same(ref, got)
    assert within(points, True, got, tolerance)


def test_compiled_fits_a_bent_stroke_as_numpy_does():
    pic = bent_stroke_picture()
    with path(False):
        ref = fit.fit_picture_rings(pic, 0.045)
    with path(True):
        got = fit.fit_picture_rings(pic, 0.045)
    assert len(ref) == len(got)
    for r, g in zip(ref, got, strict=True):
        assert_same(r, g)


@pytest.mark.parametrize("points, closed, segments", [
    ([[1.0, 2.0]] * 5, True, 0),                    # one point, repeated: nothing to fit
    ([[1.0, 2.0]] * 5, False, 0),
    ([[0.0, 0.0], [3.0, 4.0]], False, 1),           # two points
    ([[0.0, 0.0], [3.0, 4.0]], True, 2),            # there and back
    ([[0.0, 0.0], [1e-12, 0.0], [3.0, 4.0]], False, 1),  # a near-duplicate merged
    ([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [1.0, 0.0]], False, 2),  # doubling back
])
def test_compiled_degenerate_rings(points, closed, segments):
    points = np.array(points)
    ref, got = both(points, closed, 0.05)
    assert_same(ref, got)
    assert got.segment_count == segments
    assert np.all(got.kinds == LINE)


def test_compiled_path_rejects_what_numpy_rejects():
    with path(True):
        with pytest.raises(InputError):
            fit.fit_ring(np.array([[0.0, 0.0], [np.nan, 1.0], [2.0, 2.0]]), False, 0.1)
        with pytest.raises(InputError):
            fit.fit_ring(np.zeros((3, 2)), False, 0.0)


def test_the_shared_rule_picks_the_path(monkeypatch):
    # skeletal.compiled.use_compiled decides, given the coordinate count and the threshold
    asked = []

    def rule(size, threshold):
        asked.append((size, threshold))
        return False

    def fail(*args):
        raise AssertionError("compiled passes used where the rule says numpy")

    monkeypatch.setattr(fit, "use_compiled", rule)
    monkeypatch.setattr(fit, "_compiled", lambda: fail)
    th = np.linspace(0, 6, 200)
    fit.fit_ring(np.c_[np.cos(th), np.sin(th)] * 50, False, 0.05)
    assert asked == [(400, fit.JIT_MIN_NUMBERS)]


# -- the sampled first estimate of long runs ------------------------------------------


@st.composite
def long_runs(draw):
    """Long smooth runs (sampled estimate engaged) with cusps, kinks under the corner
    angles, near-straight wiggles within or just above the tolerance, and tiny scales."""
    kind = draw(st.sampled_from(["cycloid", "kinked", "wiggle", "spiral"]))
    n = draw(st.integers(25, 900))
    t = np.linspace(0.0, draw(st.floats(1.0, 4.0)) * np.pi, n)
    if kind == "cycloid":  # cusps where the speed vanishes
        pts = np.c_[t - np.sin(t), 1.0 - np.cos(t)] * 20.0
    elif kind == "kinked":  # arcs meeting at turns of 5–14°, smooth in between
        turns = np.where(np.arange(n) % draw(st.integers(9, 60)) == 0,
                         np.radians(draw(st.floats(5.0, 14.0))), 0.02)
        h = np.cumsum(turns)
        pts = np.cumsum(np.c_[np.cos(h), np.sin(h)], axis=0)
    elif kind == "wiggle":  # near-straight: a ripple about the tolerance's size
        pts = np.c_[t * 30.0, draw(st.floats(0.005, 0.2)) * np.sin(t * draw(st.floats(1, 40)))]
    else:
        pts = np.c_[np.cos(t), np.sin(t)] * (5.0 + 10.0 * t[:, None])
    scale = draw(st.sampled_from([1e-3, 1.0, 50.0]))
    return pts * scale, draw(st.booleans()), draw(st.sampled_from([0.01, 0.05])) * scale


@SETTINGS
@given(long_runs())
def test_long_runs_fit_alike_and_within_tolerance(ring):
    points, closed, tolerance = ring
    ref, got = both(points, closed, tolerance)
    assert_same(ref, got)
    assert within(points, closed, got, tolerance)


def test_sampled_estimate_agrees_and_splits_at_the_kink():
    from skeletal.geometry import fit_cubic, fit_jit_cubic
    from skeletal.geometry.fit_runs import Points

    # two arcs meeting at a 12° kink (not a corner: under 15°) at point 70 of 122
    h = np.r_[np.full(70, 0.01), np.radians(12.0), np.full(50, 0.01)]
    h = np.cumsum(h) - h[0]
    p = np.vstack([[0.0, 0.0], np.cumsum(np.c_[np.cos(h), np.sin(h)], axis=0)])
    arc = np.r_[0.0, np.cumsum(np.hypot(*np.diff(p, axis=0).T))]
    pts = Points(p, p[:, 0].copy(), p[:, 1].copy(), arc)
    t0, t1 = np.array([[1.0, 0.0]]), np.array([[np.cos(h[-1]), np.sin(h[-1])]])
    a, b = np.array([0]), np.array([len(p) - 1])
    miss, split = fit_cubic.sampled_misses(pts, a, b, t0, t1, 0.05)
    assert miss[0] > 0.05 and split[0] == 70
    ws = np.empty((fit_jit_cubic.WORK_ROWS, 256))
    got = fit_jit_cubic.sampled_miss(p[:, 0].copy(), p[:, 1].copy(), arc, 0, len(p) - 1,
                                     *t0[0], *t1[0], 0.05, ws)
    assert got == (miss[0], split[0])
    # on points of one cubic the estimate lets the full fit run: one cubic
    s = np.linspace(0, 1, 300)[:, None]
    c = np.array([[0, 0], [40, 90], [120, -60], [160, 10]], float)
    one = ((1 - s) ** 3 * c[0] + 3 * (1 - s) ** 2 * s * c[1] + 3 * (1 - s) * s * s * c[2]
           + s**3 * c[3])
    ref, got = both(one, False, 0.05)
    assert_same(ref, got)
    assert got.segment_count == 1


@SETTINGS
@given(long_runs(), st.integers(0, 2**32 - 1))
def test_sampled_estimates_agree_and_split_inside(ring, seed):
    # the estimate of one run straight from both paths: the same error and, where it
    # misses, the same split point, strictly inside the run (a split at an end would not
    # shorten it)
    from skeletal.geometry import fit_cubic, fit_jit_cubic
    from skeletal.geometry.fit_corners import end_tangents
    from skeletal.geometry.fit_runs import Points

    points, _, tolerance = ring
    keep = np.r_[True, np.hypot(*np.diff(points, axis=0).T) > 1e-9 * tolerance]
    p = points[keep]
    rng = np.random.default_rng(seed)
    a = int(rng.integers(0, max(1, len(p) - 25)))
    b = min(len(p) - 1, a + int(rng.integers(24, 400)))
    if b - a + 1 < 2 * fit_cubic.SAMPLES + 1:
        return
    arc = np.r_[0.0, np.cumsum(np.hypot(*np.diff(p, axis=0).T))]
    t0 = end_tangents(p[[a]], p[[a + 1]], p[[a + 2]])
    t1 = -end_tangents(p[[b]], p[[b - 1]], p[[b - 2]])
    pts = Points(p, p[:, 0].copy(), p[:, 1].copy(), arc)
    with np.errstate(all="ignore"):
        miss, split = fit_cubic.sampled_misses(pts, np.array([a]), np.array([b]), t0, t1,
                                               tolerance)
    ws = np.empty((fit_jit_cubic.WORK_ROWS, max(len(p), 256)))
    got = fit_jit_cubic.sampled_miss(pts.x, pts.y, arc, a, b, *t0[0], *t1[0], tolerance, ws)
    assert np.array_equal([got[0]], miss)
    assert a < split[0] < b
    if not miss[0] <= tolerance:  # a split point is only needed (and made) for a miss
        assert got[1] == split[0]
