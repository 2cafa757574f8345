"""Outlines on the integer grid: integers near the original, and closer in shape than
rounding each coordinate (areas measured by shapely)."""

import numpy as np
import shapely
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from skeletal.font.grid import snap_nodes, snap_polygon, snap_ring
from skeletal.geometry.bezier import cubic_points

coords = arrays(np.float64, st.tuples(st.integers(3, 40), st.just(2)),
                elements=st.floats(-2000, 2000, allow_nan=False))


@given(coords)
def test_snapped_points_are_grid_neighbours(p):
    q = snap_polygon(p)
    assert np.array_equal(q, np.rint(q))
    assert np.all(np.abs(q - p) <= 1.0)


@given(coords, arrays(np.float64, (40, 2), elements=st.floats(-1, 1, allow_nan=False)))
def test_nodes_move_across_their_directions_no_more_than_rounding(p, t):
    t = t[: len(p)]
    n = np.stack([-t[:, 1], t[:, 0]], axis=1)
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)

    def across(q):
        return 2 * np.einsum("mj,mj->m", q - p, n) ** 2 + 0.05 * ((q - p) ** 2).sum(1)

    chosen = snap_nodes(p, t, t)
    assert np.all(across(chosen) <= across(np.rint(p)) + 1e-9)


def _circle(cx, cy, r):
    k = 4 * (np.sqrt(2) - 1) / 3
    out = []
    for a in np.arange(4) * np.pi / 2:
        u, v = np.array([np.cos(a), np.sin(a)]), np.array([-np.sin(a), np.cos(a)])
        c = np.array([cx, cy])
        out.append([c + r * u, c + r * (u + k * v), c + r * (v + k * u), c + r * v])
    return np.array(out)


def _polygon(cubics):
    t = np.linspace(0, 1, 65)[1:]
    pts = [cubic_points(np.repeat(c[None], len(t), axis=0), t) for c in cubics]
    return shapely.Polygon(np.vstack(pts))


def test_snapped_circles_are_closer_to_the_circle_than_rounded_ones():
    rng = np.random.default_rng(7)
    snapped, rounded = [], []
    for _ in range(60):
        cubics = _circle(*rng.uniform(-300, 300, 2), rng.uniform(8, 200))
        exact = _polygon(cubics)
        ring = snap_ring(cubics, np.zeros(4, bool))
        assert np.array_equal(ring, np.rint(ring))
        assert np.array_equal(ring[:, 3], np.roll(ring[:, 0], -1, axis=0))  # still closed
        snapped.append(exact.symmetric_difference(_polygon(ring)).area / exact.length)
        rounded.append(exact.symmetric_difference(_polygon(np.rint(cubics))).area / exact.length)
    assert np.mean(snapped) < 0.75 * np.mean(rounded)


def test_lines_keep_their_ends_and_corners_round_to_the_nearest_point():
    square = np.array([[0.4, 0.4], [10.6, 0.3], [10.7, 10.6], [0.2, 10.4]])
    ring = np.stack([square, square + (np.roll(square, -1, 0) - square) / 3,
                     square + 2 * (np.roll(square, -1, 0) - square) / 3,
                     np.roll(square, -1, 0)], axis=1)
    out = snap_ring(ring, np.ones(4, bool))
    assert np.array_equal(out[:, 0], np.rint(square))
