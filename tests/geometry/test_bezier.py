"""Cubic kernels against svgelements' evaluation and exact finite differences."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from svgelements import CubicBezier

from skeletal.geometry.bezier import (
    cubic_derivative,
    cubic_points,
    cubic_second_derivative,
    cubic_split,
    end_directions,
    second_derivative_bound,
    uniform_piece_counts,
)

CUBICS = arrays(np.float64, st.tuples(st.integers(1, 5), st.just(4), st.just(2)),
                elements=st.floats(-100, 100, allow_subnormal=False))


def _reference(cub, t):
    """svgelements' points of each cubic at the parameters ``t`` (``(n, k)``)."""
    return np.array([CubicBezier(*[complex(*p) for p in c]).npoint(tt)
                     for c, tt in zip(cub, t, strict=True)])


@settings(max_examples=50, deadline=None)
@given(CUBICS)
def test_points_match_svgelements(cub):
    t = np.linspace(0, 1, 11)[None].repeat(len(cub), 0)
    np.testing.assert_allclose(cubic_points(cub, t), _reference(cub, t), atol=1e-9)
    # (n,) parameters and a shared (1, k) row
    np.testing.assert_allclose(cubic_points(cub, t[:, 3]), _reference(cub, t)[:, 3], atol=1e-9)
    np.testing.assert_allclose(cubic_points(cub, t[:1]), _reference(cub, t), atol=1e-9)


def test_end_points_exact():
    cub = np.array([[[0.1, 0.7], [3.3, 1.1], [2.2, 9.9], [0.3, 0.9]]])
    assert np.array_equal(cubic_points(cub, [0.0])[0], cub[0, 0])
    assert np.array_equal(cubic_points(cub, [1.0])[0], cub[0, 3])


@settings(max_examples=50, deadline=None)
@given(CUBICS, st.floats(0.05, 0.95))
def test_derivatives_by_exact_differences(cub, t0):
    """Five-point and three-point stencils are exact for cubics (up to rounding)."""
    h = 1e-2
    t = t0 + h * np.array([-2, -1, 0, 1, 2])
    f = _reference(cub, t[None].repeat(len(cub), 0))
    d1 = (8 * (f[:, 3] - f[:, 1]) - (f[:, 4] - f[:, 0])) / (12 * h)
    d2 = (f[:, 3] - 2 * f[:, 2] + f[:, 1]) / h**2
    tt = np.full(len(cub), t0)
    np.testing.assert_allclose(cubic_derivative(cub, tt), d1, atol=1e-8)
    np.testing.assert_allclose(cubic_second_derivative(cub, tt), d2, atol=1e-6)


@settings(max_examples=50, deadline=None)
@given(CUBICS, st.floats(0.0, 1.0))
def test_split_reparametrises(cub, t0):
    left, right = cubic_split(cub, t0)
    u = np.linspace(0, 1, 7)[None].repeat(len(cub), 0)
    np.testing.assert_allclose(cubic_points(left, u), _reference(cub, t0 * u), atol=1e-9)
    np.testing.assert_allclose(cubic_points(right, u), _reference(cub, t0 + (1 - t0) * u),
                               atol=1e-9)
    assert np.array_equal(left[:, 3], right[:, 0])


@settings(max_examples=50, deadline=None)
@given(CUBICS)
def test_second_derivative_bound(cub):
    t = np.linspace(0, 1, 101)[None].repeat(len(cub), 0)
    d2 = np.linalg.norm(cubic_second_derivative(cub, t), axis=-1).max(axis=1)
    bound = second_derivative_bound(cub)
    assert np.all(d2 <= bound * (1 + 1e-12) + 1e-12)


def test_piece_counts():
    line = np.array([[[0, 0], [1, 1], [2, 2], [3, 3]]], float)
    assert uniform_piece_counts(line, 0.1).tolist() == [1]
    cub = np.array([[[0, 0], [0, 10], [10, 10], [10, 0]]], float)
    n = uniform_piece_counts(cub, 0.01)[0]
    assert second_derivative_bound(cub)[0] / (8 * n**2) <= 0.01
    assert second_derivative_bound(cub)[0] / (8 * (n - 1) ** 2) > 0.01


def test_end_directions_skip_coincident_controls():
    cub = np.array([[[0, 0], [0, 0], [3, 4], [5, 5]],
                    [[0, 0], [0, 0], [0, 0], [0, 2]],
                    [[1, 1], [1, 1], [1, 1], [1, 1]]], float)
    start, end = end_directions(cub, 1e-12)
    np.testing.assert_allclose(start, [[0.6, 0.8], [0, 1], [0, 0]])
    np.testing.assert_allclose(end, [[2 / np.sqrt(5), 1 / np.sqrt(5)], [0, 1], [0, 0]])
