"""Smooth splines through points: interpolation, tangent continuity, no cusps or loops."""

import numpy as np
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from skeletal.geometry.bezier import cubic_derivative, cubic_points
from skeletal.geometry.path import CUBIC, LINE
from skeletal.geometry.spline import smooth_through

POINTS = arrays(np.float64, st.tuples(st.integers(3, 9), st.just(2)),
                elements=st.integers(-50, 50).map(float))


def _reasonable(p, closed):
    """Distinct neighbours and no near-reversals (turns below 170 degrees)."""
    q = np.vstack([p, p[:1]]) if closed else p
    d = np.diff(q, axis=0)
    if np.any(np.linalg.norm(d, axis=1) == 0):
        return False
    a, b = (d, np.roll(d, -1, axis=0)) if closed else (d[:-1], d[1:])
    cos = np.sum(a * b, axis=1) / np.linalg.norm(a, axis=1) / np.linalg.norm(b, axis=1)
    return bool(np.all(cos > np.cos(np.radians(170))))


@settings(max_examples=80, deadline=None)
@given(POINTS, st.booleans())
def test_interpolates_and_is_c1(p, closed):
    assume(_reasonable(p, closed))
    sp = smooth_through(p, closed=closed)
    nodes = sp.nodes()
    np.testing.assert_array_equal(nodes[: len(p)], p)
    if closed:
        assert sp.segment_count == len(p) and np.array_equal(nodes[-1], p[0])
    else:
        assert sp.segment_count == len(p) - 1
    assert np.all(sp.kinds == CUBIC)
    cub = sp.cubics()
    out = cubic_derivative(cub, np.zeros(len(cub)))
    inc = cubic_derivative(cub, np.ones(len(cub)))
    inc, out = (inc, np.roll(out, -1, axis=0)) if closed else (inc[:-1], out[1:])
    # same direction at every interior node, and C1 in the centripetal knot parameter
    cross = inc[:, 0] * out[:, 1] - inc[:, 1] * out[:, 0]
    scale = np.linalg.norm(inc, axis=1) * np.linalg.norm(out, axis=1)
    assert np.all(np.abs(cross) <= 1e-9 * scale)
    assert np.all(np.sum(inc * out, axis=1) > 0)
    knots = np.sqrt(np.linalg.norm(np.diff(nodes, axis=0), axis=1))
    k_in, k_out = (knots, np.roll(knots, -1)) if closed else (knots[:-1], knots[1:])
    np.testing.assert_allclose(inc / k_in[:, None], out / k_out[:, None], rtol=1e-9, atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(POINTS, st.booleans())
def test_no_cusps_or_loops_within_segments(p, closed):
    assume(_reasonable(p, closed))
    cub = smooth_through(p, closed=closed).cubics()
    t = np.linspace(0, 1, 201)[None].repeat(len(cub), 0)
    speed = np.linalg.norm(cubic_derivative(cub, t), axis=-1)
    chord = np.linalg.norm(cub[:, 3] - cub[:, 0], axis=1)
    assert np.all(speed.min(axis=1) > 1e-6 * chord)
    for curve in cubic_points(cub, t):
        assert shapely.LineString(curve).is_simple


def test_small_inputs():
    sp = smooth_through([[1, 2]])
    assert sp.segment_count == 0 and np.array_equal(sp.start, [1, 2])
    sp = smooth_through([[0, 0], [3, 4]])
    assert list(sp.kinds) == [LINE]
    np.testing.assert_allclose(sp.ctrl[0], [[1, 4 / 3], [2, 8 / 3], [3, 4]])
    sp = smooth_through([[0, 0], [0, 0], [3, 4], [3, 4]])
    assert list(sp.kinds) == [LINE]
    sp = smooth_through([[0, 0], [3, 4], [0, 0]], closed=True)
    assert list(sp.kinds) == [LINE, LINE] and sp.closed


def test_symmetric_input_gives_symmetric_curve():
    p = np.array([[-10.0, 0], [-5, 4], [0, 5], [5, 4], [10, 0]])
    cub = smooth_through(p).cubics()
    mirrored = cub[::-1, ::-1] * [-1, 1]
    np.testing.assert_allclose(cub, mirrored, atol=1e-12)
