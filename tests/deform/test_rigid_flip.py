"""Rigid anchored parts and flips (DESIGN §8) against exact distances and shapely."""

from __future__ import annotations

from itertools import combinations

import numpy as np
import pytest
import shapely
from hypothesis import assume, given, reject, settings
from hypothesis import strategies as st

from skeletal import Application, Stroke, apply
from skeletal.geometry.path import Subpath
from skeletal.model import PathShape
from skeletal.model.stroke import Anchor
from skeletal.model.style import Style

HEAD = np.array([[400, 50], [326, 30], [336, 50], [326, 70]], float)  # tip at the anchor-origin


def arrow(rigid: bool) -> Stroke:
    shaft = PathShape((Subpath.polyline([[0, 47], [330, 47], [330, 53], [0, 53]], True),))
    head = PathShape((Subpath.polyline(HEAD, True),), Style(fill="gray"), "head")
    return Stroke.create([[0, 50], [400, 50]], [shaft, head], thickness=40,
                         anchors=[Anchor("head", (400.0, 50.0), rigid=rigid)])


def pairwise(p: np.ndarray) -> np.ndarray:
    return np.array([np.hypot(*(p[i] - p[j])) for i, j in combinations(range(len(p)), 2)])


PATHS = {
    "curve": "M 0 0 C 80 -120 220 140 300 20",
    "corner near the end": "M 0 0 L 265 0 L 290 -25",  # a corner 35 units before the end
    "tight arc": "M 0 0 A 40 40 0 0 1 80 0",
}


@pytest.mark.parametrize("name", PATHS)
@pytest.mark.parametrize("width", [20.0, -13.0])
def test_rigid_part_keeps_its_shape_scaled_by_K(name, width):
    stroke = arrow(rigid=True)
    app = Application(stroke, PATHS[name], width=width, joint="round")
    pic = apply(app)
    head = pic.ring(1)
    assert len(head) == len(HEAD)  # never refined
    K = abs(width) / 40
    assert np.allclose(pairwise(head), K * pairwise(HEAD), rtol=1e-6, atol=0)
    # its anchor-origin (the tip) lands on the path's end
    end = app.path.ctrl[-1, 2]
    assert np.hypot(*(head[0] - end)) < 1e-9
    # and the part points along the end tangent
    t = app.path.ctrl[-1, 2] - app.path.ctrl[-1, 1]
    axis = head[0] - 0.5 * (head[1] + head[3])
    a, t = axis / np.hypot(*axis), t / np.hypot(*t)
    assert abs(a[0] * t[1] - a[1] * t[0]) < 1e-9 and a @ t > 0


def test_default_anchoring_still_bends_the_part():
    pic = apply(Application(arrow(rigid=False), PATHS["corner near the end"], width=20))
    head = pic.ring(1)
    tip, axis = head[0], head[0] - head.mean(axis=0)
    side = (head - tip) @ np.array([-axis[1], axis[0]])
    dist = np.hypot(*(head - tip).T)
    vanes = dist[side > 0].max(), dist[side < 0].max()
    assert abs(vanes[0] - vanes[1]) > 1.0  # the paper's anchoring skews it at a corner


def test_rigid_ends_of_a_spanning_shaft_meet_the_part():
    """A shaft whose end vertices follow a rigid anchor joins the part without a seam."""
    shaft = PathShape((Subpath.polyline([[0, 45], [336, 45], [336, 55], [0, 55]], True),),
                      anchor=(None, "head", "head", None))
    head = PathShape((Subpath.polyline(HEAD, True),), anchor="head")
    stroke = Stroke.create([[0, 50], [400, 50]], [shaft, head], thickness=40,
                           anchors=[Anchor("head", (400.0, 50.0), rigid=True)])
    pic = apply(Application(stroke, PATHS["curve"], width=20, tolerance=0.02))
    sh, hd = shapely.Polygon(pic.ring(0)), shapely.Polygon(pic.ring(1))
    assert shapely.union_all([sh, hd]).geom_type == "Polygon"
    # the shaft's end corners sit exactly where the rigid map puts them
    K = 0.5
    tip = pic.ring(1)[0]
    for corner in (pic.ring(0)[i] for i in range(len(pic.ring(0)))):
        d = np.hypot(*(corner - tip))
        if abs(d - K * np.hypot(64, 5)) < 1e-6:
            break
    else:
        pytest.fail("no shaft vertex at the rigid offset of (336, 45) from the tip")


def reverse(d_points) -> str:
    pts = d_points[::-1]
    return "M " + " L ".join(f"{x} {y}" for x, y in pts)


def picture_geometry(pic):
    return shapely.union_all([shapely.Polygon(pic.ring(r)) for r in range(pic.ring_count)])


def lopsided() -> Stroke:
    """A flesh unlike its mirror images both along and across."""
    ring = [[0, 0], [100, -30], [100, -10], [40, 10]]
    return Stroke.create([[0, 0], [100, 0]], [PathShape((Subpath.polyline(ring, True),))])


def symmetric() -> Stroke:
    ring = [[0, 0], [30, -20], [100, -5], [100, 5], [30, 20]]
    return Stroke.create([[0, 0], [100, 0]], [PathShape((Subpath.polyline(ring, True),))])


@settings(max_examples=15, deadline=None)
@given(st.lists(st.tuples(st.integers(-200, 200), st.integers(-200, 200)), min_size=2,
                max_size=5, unique=True))
def test_flip_both_is_the_reversed_path_and_along_mirrors(pts):
    pts = [list(p) for p in pts]
    assume(all(np.hypot(*np.subtract(a, b)) >= 1 for a, b in zip(pts[:-1], pts[1:], strict=True)))
    fwd = "M " + " L ".join(f"{x} {y}" for x, y in pts)
    back = reverse(pts)
    kw = {"width": 12.0, "joint": "round", "tolerance": 0.02}
    for stroke, flip_fwd, flip_back in ((lopsided(), "both", "none"),
                                        (lopsided(), "along", "across"),
                                        (symmetric(), "along", "none")):
        a = picture_geometry(apply(Application(stroke, fwd, flip=flip_fwd, **kw)))
        b = picture_geometry(apply(Application(stroke, back, flip=flip_back, **kw)))
        assert a.hausdorff_distance(b) < 0.1
        assert abs(a.area - b.area) < 0.05 * max(a.length, 1)


def test_flip_across_mirrors_over_a_straight_path():
    stroke = lopsided()
    plain = apply(Application(stroke, "M 0 0 L 100 0", width=40))
    across = apply(Application(stroke, "M 0 0 L 100 0", width=40, flip="across"))
    along = apply(Application(stroke, "M 0 0 L 100 0", width=40, flip="along"))
    assert np.allclose(across.coords, plain.coords * [1, -1])
    assert np.allclose(along.coords, [100, 0] + plain.coords * [-1, 1])


def test_flip_keeps_hidden_backfaces_shown():
    ring = PathShape((Subpath.polyline([[0, -5], [100, -5], [100, 5], [0, 5]], True),),
                     backface="hide")
    stroke = Stroke.create([[0, 0], [100, 0]], [ring])
    for flip in ("none", "along", "across", "both"):
        assert apply(Application(stroke, "M 0 0 L 80 30", flip=flip)).shape_count == 1
    assert apply(Application(stroke, "M 0 0 L 80 30", width=-10)).shape_count == 0


@pytest.mark.parametrize("flip", ["none", "along", "across", "both"])
@pytest.mark.parametrize("d", ["M 0 0 L 100 0", "M 0 0 C 30 -40 70 40 100 0"])
def test_point_map_of_recursive_strokes_flips_alike(flip, d):
    from skeletal.deform.mapping import point_map

    stroke = lopsided()
    app = Application(stroke, d, width=30, flip=flip)
    ring = apply(app).ring(0)
    corners = np.array([[0, 0], [100, -30], [100, -10], [40, 10]], float)
    assert np.allclose(point_map(app)(corners[:1]), ring[:1], atol=1e-9)


@settings(max_examples=20, deadline=None)
@given(st.lists(st.tuples(st.integers(-200, 200), st.integers(-200, 200)), min_size=2,
                max_size=6, unique=True), st.floats(4, 60), st.booleans())
def test_rigid_distances_on_random_paths(pts, width, smooth):
    from skeletal.errors import InputError

    try:
        app = Application(arrow(rigid=True), {"points": [list(p) for p in pts],
                                              "smooth": smooth}, width=width)
        head = apply(app).ring(1)
    except InputError:
        reject()  # a degenerate path
    K = width / 40
    assert np.allclose(pairwise(head), K * pairwise(HEAD), rtol=1e-6, atol=0)
    assert np.hypot(*(head[0] - np.asarray(pts[-1], float))) < 1e-9
