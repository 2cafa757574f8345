"""No bent point crosses a sharp corner's bisector into the other leg's side (paper,
"Consider a sharp bend formed by two straight path segments": flesh beyond the bisector
is compressed down to it), against the closed form of the bisector line."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from skeletal.deform.bend import prepare
from skeletal.deform.kernel import bend_many


def two_legs(turn: float, left: bool, first: float, second: float, pieces: int) -> np.ndarray:
    """A straight leg of length ``first`` along +x (cut into ``pieces`` collinear segments)
    into a corner at the origin turning by ``turn`` degrees, then a leg of ``second``."""
    a = math.radians(turn) * (1.0 if left else -1.0)
    leg = np.linspace(-first, 0.0, pieces + 1)
    return np.vstack([np.column_stack([leg, np.zeros(pieces + 1)]),
                      [[second * math.cos(a), second * math.sin(a)]]])


def bisector_side(points: np.ndarray, turn: float, left: bool) -> np.ndarray:
    """Signed distance of ``points`` from the bisector line of the corner at the origin,
    positive on the outgoing leg's side (closed form: the line through the origin
    along the mean of the two normals, i.e. perpendicular to the mean tangent)."""
    a = math.radians(turn) * (1.0 if left else -1.0)
    t = np.array([1.0 + math.cos(a), math.sin(a)])
    return points @ (t / np.hypot(*t))


@settings(max_examples=40, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(turn=st.floats(60.0, 178.0), left=st.booleans(),
       joint=st.sampled_from(["mitre", "bevel", "round"]), first=st.floats(5.0, 80.0),
       second=st.floats(5.0, 80.0), pieces=st.integers(1, 4), reach=st.floats(0.2, 3.0))
def test_no_point_crosses_the_corner_bisector(kernel, turn, left, joint, first, second,
                                              pieces, reach):
    P = two_legs(turn, left, first, second, pieces)
    bp = prepare(P, None, joint, 10.0)
    corner = pieces  # the vertex at the origin
    w = reach * max(first, second)
    X, Y = (a.ravel() for a in np.meshgrid(np.linspace(0.0, bp.length, 801),
                                           np.linspace(-w, w, 81)))
    side = bisector_side(bend_many(bp, X, Y), turn, left)
    before = X < bp.S[corner]
    scale = 1e-9 * (w + max(first, second))
    assert side[before].max(initial=-np.inf) <= scale
    assert side[~before].min(initial=np.inf) >= -scale


def test_the_leg_next_to_a_corner_is_clamped_onto_the_bisector(kernel):
    """A straight leg from a free end into a 150° corner: its points past the offset
    ``L·D·b₁/|c|`` (closed form: where its mitre lines reach the bisector) land on the
    bisector, at the Yp line's crossing with it; below that offset they stay on their
    own side."""
    P = two_legs(150.0, True, 40.0, 40.0, 1)
    bp = prepare(P, None, "round", 10.0)
    j = 0
    L, a0, b0, a1, b1 = bp.L[j], bp.a0[j], bp.b0[j], bp.a1[j], bp.b1[j]
    c = a1 * b0 - a0 * b1
    xi = np.linspace(0.0, 0.99, 34)
    D = (1.0 - xi) * b0 + xi * b1
    bound = L * D * b1 / abs(c)
    y = -np.sign(c) * bound  # the concave side (Y·c < 0)
    Yp = (1.0 - xi)[:, None] * bp.B[0] + xi[:, None] * bp.B[1]
    base = bp.points[0] + (xi * L)[:, None] * bp.T[0]
    # the Yp line through base meets the bisector where its offset reaches the bound
    on_line = base + (bound / D)[:, None] * Yp * -np.sign(c)
    assert np.abs(bisector_side(on_line, 150.0, True)).max() < 1e-9
    for factor in (1.0, 1.5, 4.0):
        got = bend_many(bp, xi * L, factor * y)
        np.testing.assert_allclose(got, on_line, atol=1e-9)
    inside = bend_many(bp, xi * L, 0.99 * y)
    assert bisector_side(inside, 150.0, True).max() < 0.0
