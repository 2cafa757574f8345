"""Joints against closed forms and shapely: the mitre-to-bevel fallback at every mitre
limit from 1 to 10 and turns up to 179°, and the bevel and round joint zones
(:func:`skeletal.deform.bend.joint_zone_points`) on their own."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely.geometry import LineString, Point

from skeletal.deform.bend import BEVEL, MITRE, ROUND, bend, joint_zone_points, prepare

H = 5.0  # half width
LIMITS = [1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0]
TURNS = [5.0, 20.0, 45.0, 60.0, 90.0, 110.0, 135.0, 150.0, 160.0, 165.0, 170.0, 175.0, 179.0]


def corner_path(turn_deg: float, length: float = 100.0) -> np.ndarray:
    """Two segments of ``length`` meeting at (length, 0) with a left turn of ``turn_deg``."""
    t = math.radians(turn_deg)
    return np.array([[0.0, 0.0], [length, 0.0], [length * (1.0 + math.cos(t)),
                                                 length * math.sin(t)]])


def edge(bp, y: float, n: int = 40001) -> np.ndarray:
    """The straight-frame line ``Y = y`` bent along the whole path."""
    X = np.linspace(0.0, bp.length, n)
    return bend(bp, X, np.full(n, y))


def mitres(turn_deg: float, limit: float) -> bool:
    """SVG's rule: a mitre whose length over the stroke width, ``1/cos(turn/2)``, exceeds
    the limit becomes a bevel."""
    return 1.0 / math.cos(math.radians(turn_deg) / 2.0) <= limit


@pytest.mark.parametrize("limit", LIMITS)
@pytest.mark.parametrize("turn", TURNS)
def test_mitre_limit_against_the_closed_form_and_shapely(turn, limit):
    path = corner_path(turn)
    bp = prepare(path, None, "mitre", limit)
    assert bp.joint[1] == (MITRE if mitres(turn, limit) else BEVEL)
    corner = path[1]
    # the convex side of a left turn is the right side (Y < 0 in the straight frame)
    outer = edge(bp, -H)
    half = math.radians(turn) / 2.0
    bisector = np.array([math.sin(half), -math.cos(half)])  # outward, on the convex side
    reach = ((outer - corner) @ bisector).max()  # how far the join reaches along it
    if mitres(turn, limit):
        assert reach == pytest.approx(H / math.cos(half), rel=1e-9)  # the mitre tip
        ref = LineString(path).buffer(H, cap_style="flat", join_style="mitre",
                                      mitre_limit=1e6)
    else:
        assert reach == pytest.approx(H * math.cos(half), rel=1e-9)  # the bevel chord
        ref = LineString(path).buffer(H, cap_style="flat", join_style="bevel")
    boundary = ref.exterior
    worst = max(boundary.distance(Point(q)) for q in outer[::50])
    assert worst < 1e-6 * H


@pytest.mark.parametrize("turn", [30.0, 90.0, 150.0, 179.0])
@pytest.mark.parametrize("joint", ["bevel", "round"])
def test_joint_zone_points_lie_on_the_bevel_line_or_the_arc(turn, joint):
    path = corner_path(turn, 1000.0)  # long enough for the whole zone of a 179° turn
    bp = prepare(path, None, joint, 4.0)
    assert bp.joint[1] == (BEVEL if joint == "bevel" else ROUND)
    half = math.radians(turn) / 2.0
    for y in (-H, -0.5 * H, -0.1 * H):  # the convex side
        X = np.linspace(0.0, bp.length, 200001)  # sharp turns have wide zones in X
        Y = np.full(len(X), y)
        j, xi = bp.locate(X)
        xc = np.clip(xi, 0.0, 1.0)
        Yp = (1.0 - xc)[:, None] * bp.B[j] + xc[:, None] * bp.B[j + 1]
        base = bp.points[j] + (X - bp.S[j])[:, None] * bp.T[j]
        idx, q = joint_zone_points(bp, j, xi, Y, Yp, base)
        assert len(idx) > 10, "the corner has a joint zone"
        # the zone is exactly where bend() puts the points
        np.testing.assert_allclose(bend(bp, X, Y)[idx], q, atol=1e-12)
        d = np.hypot(*(q - path[1]).T)
        if joint == "round":
            np.testing.assert_allclose(d, abs(y), rtol=1e-9)  # an arc of radius |Y|
        else:
            # a chord perpendicular to the bisector at |Y|·cos(turn/2) from the corner
            bisector = np.array([math.sin(half), -math.cos(half)])
            np.testing.assert_allclose((q - path[1]) @ bisector, abs(y) * math.cos(half),
                                       atol=1e-9)
            assert d.max() <= abs(y) * (1 + 1e-12)
        # the zone sweeps the whole join: from one segment's normal to the next
        a0 = np.arctan2(*(q[0] - path[1])[::-1])
        a1 = np.arctan2(*(q[-1] - path[1])[::-1])
        swept = abs((a1 - a0 + np.pi) % (2 * np.pi) - np.pi)
        step = 3.0 * (X[1] - X[0]) / abs(y)  # the zone's ends fall between samples
        assert swept == pytest.approx(math.radians(turn), abs=step + 1e-3)


def test_no_joint_zones_on_mitres_or_the_concave_side():
    bp = prepare(corner_path(90.0), None, "mitre", 10.0)
    X = np.linspace(90.0, 110.0, 101)
    j, xi = bp.locate(X)
    idx, q = joint_zone_points(bp, j, xi, np.full(101, -H), np.zeros((101, 2)), np.zeros((101, 2)))
    assert len(idx) == 0 and q.shape == (0, 2)
    bp = prepare(corner_path(90.0), None, "round", 4.0)
    j, xi = bp.locate(X)
    Yp = (1.0 - np.clip(xi, 0, 1))[:, None] * bp.B[j] + np.clip(xi, 0, 1)[:, None] * bp.B[j + 1]
    base = bp.points[j] + (X - bp.S[j])[:, None] * bp.T[j]
    idx, _ = joint_zone_points(bp, j, xi, np.full(101, H), Yp, base)  # concave side
    assert len(idx) == 0
