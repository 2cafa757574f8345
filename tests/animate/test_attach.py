"""Anchor-origin landing places and attached paths, against closed forms (DESIGN §2.5)."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from skeletal.deform.attach import moved_path
from skeletal.deform.landing import anchor_landings, path_point
from skeletal.geometry.svgpath import parse_path
from skeletal.model import Application, Stroke
from skeletal.model.shapes import PathShape
from skeletal.model.stroke import Anchor

coords = st.floats(-200, 200)


def _stroke(anchors) -> Stroke:
    flesh = (PathShape(parse_path("M 0 -10 L 100 -10 L 100 10 L 0 10 Z")),)
    return Stroke.create([[0, 0], [100, 0]], flesh, 20.0, anchors)


@settings(max_examples=60, deadline=None)
@given(ax=st.floats(-20, 120), ay=st.floats(-15, 15), bx=st.floats(-20, 20), by=st.floats(-5, 5),
       x0=coords, y0=coords, angle=st.floats(-math.pi, math.pi), length=st.floats(20, 400),
       width=st.floats(2, 60), shear=st.floats(-60, 60))
def test_anchor_origins_land_where_the_straight_frame_puts_them(ax, ay, bx, by, x0, y0, angle,
                                                                 length, width, shear):
    # a 0th-order anchor a and a 1st-order anchor b on it: an anchor-origin is a point
    # anchored to itself, so it lands at P = K·(p + ā·Δ) with p = its own place,
    # ā = a for a, ā = b + a·Δ for b; then shear and the straight path's frame
    stroke = _stroke((Anchor("a", (ax, ay)), Anchor("b", (bx, by), parent=0)))
    T = np.array([math.cos(angle), math.sin(angle)])
    N = np.array([-T[1], T[0]])
    start = np.array([x0, y0])
    end = start + length * T
    path = parse_path(f"M {x0!r} {y0!r} L {float(end[0])!r} {float(end[1])!r}")[0]
    app = Application(stroke, path, width=width, shear=shear)
    K, delta = width / 20.0, (length / 100.0) / (width / 20.0) - 1.0
    abar_b = np.array([bx, by]) + np.array([ax, ay]) * delta
    phi = math.radians(shear)
    want = []
    for p, abar in ((np.array([ax, ay]), np.array([ax, ay])), (np.array([bx, by]), abar_b)):
        X, Y = K * (p + abar * delta)
        X, Y = X + Y * math.sin(phi), Y * math.cos(phi)
        want.append(start + X * T + Y * N)
    got = anchor_landings(app, ["a", "b"])
    assert np.allclose(got, want, atol=1e-7 * max(1.0, length, abs(x0), abs(y0)))


@given(f=st.floats(0, 1))
def test_path_fraction_is_arc_length(f):
    stroke = _stroke(())
    app = Application(stroke, parse_path("M 0 0 L 30 0 L 30 40")[0], width=10)
    s = 70 * f
    want = [s, 0] if s <= 30 else [30, s - 30]
    assert np.allclose(path_point(app, f), want, atol=1e-9)


@given(x=coords, y=coords)
def test_moving_a_path_keeps_its_shape(x, y):
    path = parse_path("M 1 2 C 10 0 20 5 30 9 L 40 0")[0]
    moved = moved_path(path, [x, y], "path")
    assert np.allclose(moved.start, [x, y])
    assert np.allclose(moved.cubics() - moved.start, path.cubics() - path.start)
    start_only = moved_path(path, [x, y], "start")
    assert np.allclose(start_only.nodes()[1:], path.nodes()[1:])
    # the start tangent is kept: the first control point moved with the start
    assert np.allclose(start_only.ctrl[0, 0] - start_only.start, path.ctrl[0, 0] - path.start)
