"""The one-pass check of point lists accepts exactly what the item-by-item check
accepts, with the same numbers."""

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from skeletal.io.checks import INVALID, Problems, point, points

scalars = st.one_of(
    st.integers(-10, 10), st.integers(-(10 ** 400), 10 ** 400), st.booleans(),
    st.floats(allow_nan=True, allow_infinity=True), st.floats(-1e6, 1e6), st.text(max_size=2),
    st.none())
items = st.one_of(st.lists(scalars, min_size=2, max_size=2), st.lists(scalars, max_size=3),
                  scalars)


def item_by_item(value):
    p = Problems()
    pts = [p.check(point, q, f"/p/{i}") for i, q in enumerate(value)]
    if p.items or not value:  # at least one point
        return INVALID
    return np.array(pts, dtype=np.float64).reshape(-1, 2)


@given(st.lists(items, max_size=6))
def test_points_agree_with_the_item_by_item_check(value):
    p = Problems()
    got = points(p, value, "/p")
    want = item_by_item(value)
    if want is INVALID:
        assert got is INVALID and p.items
    else:
        assert got is not INVALID and not p.items
        assert got.shape == want.shape and np.array_equal(got, want)


def test_points_of_plain_numbers_and_their_faults():
    p = Problems()
    assert np.array_equal(points(p, [[0, 1], [2.5, -3]], "/p"), [[0, 1], [2.5, -3]])
    for bad, where in (([[0, 1], [True, 2]], "/p/1/0"), ([[0, math.nan]], "/p/0/1"),
                       ([[1e300, 0]], "/p/0/0"), ([[0, 1, 2]], "/p/0")):
        p = Problems()
        assert points(p, bad, "/p") is INVALID and p.items[0][0] == where
