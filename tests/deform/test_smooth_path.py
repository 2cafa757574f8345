"""The smooth map of a path's own curves (``deform/smooth_path.py``) and the kernel's
smooth pieces: against the curves evaluated independently, the offset curve's
derivative by differences, and properties of the bend kernel itself."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from skeletal.deform.bend import bend, prepare
from skeletal.deform.smooth_path import kernel_regimes, kink_lengths, smooth_path
from skeletal.geometry.bezier import end_directions
from skeletal.geometry.flatten import flatten
from skeletal.geometry.path import Subpath


def cubic_path(seed: int, corners: bool) -> Subpath:
    """Three random cubics, joined smoothly unless ``corners``."""
    rng = np.random.default_rng(seed)
    p = np.zeros(2)
    ctrl = []
    d = np.array([60.0, 0.0])
    for _ in range(3):
        a = p + (d / 3 if not corners else rng.uniform(-30, 30, 2))
        end = p + rng.uniform([40, -40], [120, 40])
        b = end - rng.uniform([5, -20], [40, 20])
        ctrl.append([a, b, end])
        d, p = 3 * (end - b), end
    return Subpath(np.zeros(2), np.ones(3, np.int8), np.array(ctrl))


def framed(sp: Subpath, tol: float):
    """``sp`` flattened within ``tol`` and framed as an application's bend path is (the
    curve's own end tangents)."""
    pts, corner = flatten(sp, tol)
    start, _ = end_directions(sp.cubics()[:1], 1e-12)
    _, end = end_directions(sp.cubics()[-1:], 1e-12)
    return prepare(pts, corner, end_tangents=(start[0], end[0]))


def curve(c: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Point, first and second derivative of cubic ``c`` at ``t`` (Bernstein form)."""
    t = t[:, None]
    s = 1 - t
    P = s**3 * c[0] + 3 * s * s * t * c[1] + 3 * s * t * t * c[2] + t**3 * c[3]
    d1 = 3 * (s * s * (c[1] - c[0]) + 2 * s * t * (c[2] - c[1]) + t * t * (c[3] - c[2]))
    d2 = 6 * (s * (c[2] - 2 * c[1] + c[0]) + t * (c[3] - 2 * c[2] + c[1]))
    return P, d1, d2


@settings(max_examples=25, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2**31 - 1), tol=st.sampled_from([0.001, 0.01, 0.05]),
       Y=st.floats(-15, 15), corners=st.booleans())
def test_the_smooth_map_at_the_vertices_is_the_curve_and_its_offset(seed, tol, Y, corners):
    """At every flattened vertex ``F(S_j, 0)`` is the vertex itself, ``∂F/∂Y`` the curve's
    unit normal and ``∂F/∂X`` the arc-length derivative of the offset curve ``C + Y·N``
    (central differences of the exact curve, independently evaluated)."""
    sp = cubic_path(seed, corners)
    bp = framed(sp, tol)
    smooth = smooth_path(sp, tol, bp)
    assert smooth is not None
    X = bp.S[:-1]
    F0, _, _, _ = smooth.frames(X, np.zeros(len(X)), X + 1e-9)
    np.testing.assert_allclose(F0, bp.points[:-1], atol=1e-9)
    F, FX, FY, ok = smooth.frames(X, np.full(len(X), Y), X + 1e-9)
    assert ok[~smooth.usable].sum() == 0
    for j in np.flatnonzero(ok)[:: max(1, ok.sum() // 40)]:
        c, t = smooth.ctrl[j], np.array([smooth.t0[j]])
        P, d1, _ = curve(c, t)
        N = np.array([-d1[0, 1], d1[0, 0]]) / np.hypot(*d1[0])
        np.testing.assert_allclose(FY[j], N, atol=1e-9)
        np.testing.assert_allclose(F[j], P[0] + Y * N, atol=1e-9)
        h = 1e-6
        tt = np.array([t[0] - h, t[0] + h])
        Pq, dq, _ = curve(c, tt)
        off = Pq + Y * np.stack([-dq[:, 1], dq[:, 0]], 1) / np.hypot(*dq.T)[:, None]
        ds = np.hypot(*d1[0]) * 2 * h
        np.testing.assert_allclose(FX[j], (off[1] - off[0]) / ds, atol=1e-5)


@settings(max_examples=25, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2**31 - 1), tol=st.sampled_from([0.004, 0.04]))
def test_along_the_path_the_kernel_is_within_the_flattening_of_the_smooth_map(seed, tol):
    """Along the path (``Y = 0``) the kernel is within the flattening tolerance of the
    smooth map, and the smooth map applies everywhere on a path without corners."""
    sp = cubic_path(seed, False)
    bp = framed(sp, tol)
    smooth = smooth_path(sp, tol, bp)
    X = np.linspace(0, bp.length, 4000)
    F0, _, _, ok0 = smooth.frames(X, np.zeros(len(X)), X)
    assert ok0.all()
    assert np.hypot(*(F0 - bend(bp, X, np.zeros(len(X)))).T).max() <= tol * (1 + 1e-9)


def test_a_closed_or_mismatched_path_has_no_smooth_map():
    sp = cubic_path(1, False)
    pts, corner = flatten(sp, 0.01)
    assert smooth_path(sp, 0.02, prepare(pts, corner)) is None  # another flattening
    ring = Subpath.polyline([[0, 0], [10, 0], [10, 10]], closed=True)
    assert smooth_path(ring, 0.01, prepare(np.array([[0, 0], [10, 0.0]]))) is None


@settings(max_examples=20, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2**31 - 1), joint=st.sampled_from(["round", "bevel", "mitre"]))
def test_kernel_regimes_follow_the_kernel(seed, joint):
    """The regime codes against the kernel: a clamped point does not move when its offset
    grows, an unclamped one (outside joint zones) does; a point of a round joint zone lies
    on the circle of radius ``|Y|`` about its corner."""
    rng = np.random.default_rng(seed)
    x = np.cumsum(rng.uniform(30, 70, 6))
    y = rng.uniform(20, 50, 6) * (-1.0) ** np.arange(6)
    path = np.column_stack([x, y])  # a zigzag: every corner turns sharply
    bp = prepare(path, None, joint, 4.0)
    X = rng.uniform(-10, bp.length + 10, 4000)
    Y = rng.uniform(-120, 120, 4000)
    code = kernel_regimes(bp, kink_lengths(bp), X, Y)
    clamped, zone = (code // 2) % 4 > 0, code % 2 == 1
    D = bend(bp, X, Y)
    grown = bend(bp, X, Y * 1.05)
    moved = np.hypot(*(grown - D).T)
    assert clamped.any() and (~clamped).any()
    assert np.all(moved[clamped & ~zone] < 1e-9)
    assert np.all(moved[~clamped & ~zone & (np.abs(Y) > 1e-3)] > 1e-6)
    if joint == "round":
        assert zone.any()
        j, _ = bp.locate(X)
        sel = zone & ~clamped
        off = [np.abs(np.hypot(*(D - bp.points[j + e]).T) - np.abs(Y)) for e in (0, 1)]
        assert np.all(np.minimum(*off)[sel] < 1e-7)  # on the arc about one of its ends
    assert kink_lengths(bp)[0] == 0.0 and kink_lengths(bp)[-1] == bp.length
