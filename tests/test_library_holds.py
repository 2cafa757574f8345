"""The brush library holds together (shapely as the oracle): every stroke applied along
straight paths from 0.3× to 20× its backbone length and along a curve gives a picture
with no more separate pieces than its definition, and nothing beyond its reach."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from skeletal import library
from skeletal.deform.apply import apply
from skeletal.model.application import Application

NAMES = library.names()
TOL = 0.1
#: Pieces closer than this (page units) count as touching.
TOUCH = 0.05


def pieces(pic) -> int:
    """Connected pieces of everything the picture paints (its union, by shapely)."""
    parts = []
    for s, info in enumerate(pic.shapes):
        rings = list(pic.rings_of(s))
        if info.kind == "points":
            parts += [shapely.Point(p).buffer(info.radius) for r, _ in rings for p in r]
            continue
        closed = [shapely.make_valid(shapely.Polygon(r)) for r, c in rings if c and len(r) > 2]
        if closed and (info.style.fill is not None or info.kind == "image"):
            if info.style.fill_rule == "evenodd":
                shape = closed[0]
                for poly in closed[1:]:
                    shape = shape.symmetric_difference(poly)
            else:
                shape = shapely.union_all(closed)
            parts.append(shape)
        if info.style.stroke is not None or not closed:
            half = max(0.5 * info.style.stroke_width, TOUCH)
            parts += [shapely.LineString(r).buffer(half) for r, _ in rings if len(r) > 1]
    union = shapely.union_all(parts).buffer(TOUCH)
    geoms = getattr(union, "geoms", [union])
    return sum(1 for g in geoms if g.area > TOUCH ** 2)


def reach(stroke) -> float:
    """The flesh's greatest distance from the backbone segment (definition units)."""
    pic = stroke.flesh(TOL)
    segment = shapely.LineString(stroke.backbone)
    pts = shapely.points(pic.coords)
    radius = max((s.radius for s in pic.shapes if s.kind == "points"), default=0.0)
    return float(shapely.distance(pts, segment).max()) + radius


def check(name, stroke, path, length):
    b = stroke.backbone_length
    own = pieces(apply(Application(stroke, f"M 0 0 L {b} 0", tolerance=TOL)))
    pic = apply(Application(stroke, path, tolerance=TOL))
    assert np.all(np.isfinite(pic.coords))
    got = pieces(pic)
    assert got <= own, f"{name}: {got} pieces, the definition has {own}"
    # nothing beyond reach: the flesh's distance from its backbone, stretched
    far = reach(stroke) * max(1.0, length / b) + 2 * TOL
    line = shapely.LineString(np.asarray(_nodes(path)))
    dist = shapely.distance(shapely.points(pic.coords), line).max()
    assert dist <= far, f"{name}: a part {dist:.1f} from the path (reach {far:.1f})"
    return own


def _nodes(path: str):
    from skeletal.geometry.flatten import flatten
    from skeletal.geometry.path_input import to_subpath

    return flatten(to_subpath(path), 0.01)[0]


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("factor", [0.3, 0.6, 1.0, 3.0, 20.0])
def test_straight_paths(name, factor):
    stroke = library.load(name)
    length = factor * stroke.backbone_length * (400 / stroke.backbone_length
                                                if stroke.mode == "tile" else 1)
    check(name, stroke, f"M 0 0 L {length:.6g} 0", length)


@pytest.mark.parametrize("name", NAMES)
def test_along_a_curve(name):
    stroke = library.load(name)
    path = "M 0 0 C 150 -260 450 260 600 0 S 900 -200 1000 -40"
    check(name, stroke, path, 1400.0)


def test_the_arrow_is_one_piece():
    arrow = library.load("arrow")
    for length in (120, 400, 8000):
        assert pieces(apply(Application(arrow, f"M 0 0 L {length} 0", width=20))) == 1
