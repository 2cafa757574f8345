"""Tile mode (DESIGN §8) against shapely: copy counts, equal extents, seamless joins."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import given, reject, settings
from hypothesis import strategies as st

from skeletal import Application, Stroke, apply
from skeletal.errors import InputError
from skeletal.geometry.path import Subpath
from skeletal.model import PathShape
from skeletal.model.style import Style

TOL = 0.05


def band(length=30.0, half=5.0, fill="black") -> Stroke:
    """A rectangle exactly over its backbone: copies of it tile without overlap."""
    ring = [[0, -half], [length, -half], [length, half], [0, half]]
    return Stroke.create([[0, 0], [length, 0]],
                         [PathShape((Subpath.polyline(ring, True),), Style(fill=fill))])


def cubic_points(p, n=4000) -> np.ndarray:
    """Dense samples of one cubic Bézier (Bernstein form, independent of the library)."""
    t = np.linspace(0, 1, n)[:, None]
    p = np.asarray(p, float)
    return ((1 - t) ** 3 * p[0] + 3 * (1 - t) ** 2 * t * p[1] + 3 * (1 - t) * t ** 2 * p[2]
            + t ** 3 * p[3])


CURVE = [[0, 0], [100, -80], [200, 80], [300, 0]]
CURVE_D = "M 0 0 C 100 -80 200 80 300 0"
CORNERED = [[0, 0], [120, 0], [120, 90], [260, 30]]
CORNERED_D = "M 0 0 L 120 0 L 120 90 L 260 30"


def polygons(pic):
    return [shapely.Polygon(pic.ring(r)) for r in range(pic.ring_count)]


@pytest.mark.parametrize("d, centre", [(CURVE_D, cubic_points(CURVE)),
                                       (CORNERED_D, np.array(CORNERED, float))])
def test_copies_count_extent_and_seams(d, centre):
    stroke = band()
    line = shapely.LineString(centre)
    width = 10.0
    copy = stroke.backbone_length * width / stroke.thickness
    n = round(line.length / copy)
    pic = apply(Application(stroke, d, width=width, mode="tile", joint="mitre", tolerance=TOL))
    assert pic.shape_count == n
    polys = polygons(pic)
    # each copy's extent along the path: its share of the centre line
    extents = [p.intersection(line).length for p in polys]
    assert max(extents) - min(extents) < 4 * TOL
    assert abs(np.mean(extents) - line.length / n) < 4 * TOL
    # seams: no overlap (areas add up) and no gap (the union is the stretched band)
    union = shapely.union_all(polys)
    assert sum(p.area for p in polys) - union.area < TOL * 20
    whole = apply(Application(stroke, d, width=width, mode="stretch", tolerance=TOL))
    single = shapely.Polygon(whole.ring(0))
    assert union.symmetric_difference(single).area < TOL * single.length
    assert union.buffer(TOL).geom_type == "Polygon"  # one piece


@settings(max_examples=25, deadline=None)
@given(length=st.floats(5, 900), width=st.floats(2, 40))
def test_count_is_round_of_length_over_copy(length, width):
    stroke = band()
    pic = apply(Application(stroke, f"M 0 0 L {length} 0", width=width, mode="tile"))
    copy = 30.0 * width / 10.0
    assert pic.shape_count == max(1, round(length / copy))
    xs = [pic.ring(r)[:, 0] for r in range(pic.ring_count)]
    assert xs[0].min() == pytest.approx(0, abs=1e-9)
    assert xs[-1].max() == pytest.approx(length, rel=1e-12)
    ext = [x.max() - x.min() for x in xs]
    assert np.allclose(ext, length / len(ext), rtol=1e-9)


def test_spacing_keeps_copy_length_and_spreads_gaps():
    stroke = band()
    pic = apply(Application(stroke, "M 0 0 L 200 0", width=10, mode="tile", spacing=0.5))
    boxes = sorted((pic.ring(r)[:, 0].min(), pic.ring(r)[:, 0].max())
                   for r in range(pic.ring_count))
    # copies of 30 with gaps of at least 15: (200 + 15) // 45 = 4 copies, gaps (200-120)/3
    assert len(boxes) == 4
    assert all(hi - lo == pytest.approx(30) for lo, hi in boxes)
    gaps = [b[0] - a[1] for a, b in zip(boxes[:-1], boxes[1:], strict=True)]
    assert gaps == pytest.approx([80 / 3] * 3)
    assert boxes[0][0] == pytest.approx(0) and boxes[-1][1] == pytest.approx(200)


def test_start_end_and_corner_tiles():
    main, start, end = band(fill="black"), band(20, fill="red"), band(10, fill="blue")
    corner = band(16, fill="green")
    app = Application(main, "M 0 0 L 200 0 L 200 150", width=10, mode="tile",
                      start_tile=start, end_tile=end, corner_tile=corner, joint="mitre")
    pic = apply(app)
    fills = [s.style.fill for s in pic.shapes]
    assert fills[0] == "red" and fills[-1] == "blue" and fills.count("green") == 1
    line = shapely.LineString([[0, 0], [200, 0], [200, 150]])
    polys = polygons(pic)
    span = {}
    for p, f in zip(polys, fills, strict=True):
        part = p.intersection(line)
        ends = [line.project(shapely.Point(c)) for c in part.boundary.geoms]
        span.setdefault(f, []).append((min(ends), max(ends)))
    assert span["red"] == [pytest.approx((0, 20), abs=1e-6)]
    assert span["blue"] == [pytest.approx((340, 350), abs=1e-6)]
    assert span["green"] == [pytest.approx((192, 208), abs=1e-6)]
    # runs between tiles hold round(run / 30) copies each: (192-20)/30 → 6, (340-208)/30 → 4
    assert fills.count("black") == round(172 / 30) + round(132 / 30)
    union = shapely.union_all(polys).buffer(1e-6)
    assert union.geom_type == "Polygon"


def test_stroke_default_mode_and_bad_values():
    stroke = Stroke.create([[0, 0], [30, 0]], band().shapes, mode="tile")
    assert apply(Application(stroke, "M 0 0 L 300 0")).shape_count == 10
    assert apply(Application(stroke, "M 0 0 L 300 0", mode="stretch")).shape_count == 1
    with pytest.raises(InputError, match='did you mean "tile"'):
        Application(stroke, "M 0 0 L 300 0", mode="tiles")
    with pytest.raises(InputError, match="spacing"):
        Application(stroke, "M 0 0 L 300 0", mode="tile", spacing=-1)
    with pytest.raises(InputError, match="mode"):
        Stroke.create([[0, 0], [30, 0]], band().shapes, mode="pattern")


def test_copies_between_corner_tiles_stay_square_to_the_path():
    main, corner = band(), band(16, fill="green")
    pic = apply(Application(main, "M 0 0 L 200 0 L 200 150", width=10, mode="tile",
                            corner_tile=corner))
    for r, info in enumerate(pic.shapes):
        if info.style.fill == "black":
            poly = shapely.Polygon(pic.ring(r))
            assert shapely.oriented_envelope(poly).area == pytest.approx(poly.area, rel=1e-9)


def test_a_rigid_part_on_a_corner_sits_on_its_bisector():
    from skeletal.model.stroke import Anchor

    bar = PathShape((Subpath.polyline([[0, -1], [16, -1], [16, 1], [0, 1]], True),))
    dot = PathShape((Subpath.polyline([[7, -6], [9, -6], [9, -4], [7, -4]], True),),
                    anchor="c")
    corner = Stroke.create([[0, 0], [16, 0]], [bar, dot], thickness=10,
                           anchors=[Anchor("c", (8.0, 0.0), rigid=True)])
    pic = apply(Application(band(), "M 0 0 L 200 0 L 200 150", width=10, mode="tile",
                            corner_tile=corner))
    square = next(pic.ring(r) for r in range(pic.ring_count) if len(pic.ring(r)) == 4
                  and np.allclose(pairwise_sides(pic.ring(r)), 2.0))
    # its centre, 5 across from the anchor-origin, lies on the corner's bisector
    centre = square.mean(axis=0) - [200, 0]
    assert abs(abs(centre[0]) - abs(centre[1])) < 1e-9
    assert np.hypot(*centre) == pytest.approx(5, rel=1e-12)


def pairwise_sides(ring):
    return np.hypot(*(np.roll(ring, -1, axis=0) - ring).T)


@settings(max_examples=15, deadline=None)
@given(st.lists(st.tuples(st.integers(-150, 150), st.integers(-150, 150)), min_size=4,
                max_size=4, unique=True), st.sampled_from(["mitre", "bevel", "round"]))
def test_seams_close_along_random_curves(ctrl, joint):
    (x0, y0), (x1, y1), (x2, y2), (x3, y3) = ctrl
    d = f"M {x0} {y0} C {x1} {y1} {x2} {y2} {x3} {y3}"
    stroke = band()
    try:
        tiled = apply(Application(stroke, d, width=10, mode="tile", joint=joint, tolerance=TOL))
    except InputError:
        reject()  # a degenerate (zero-length) curve
    # neighbours share their seam: the end of one copy is the start of the next, vertex
    # for vertex (no gap, no overlap)
    for r in range(tiled.ring_count - 1):
        a, b = tiled.ring(r), tiled.ring(r + 1)
        near = np.hypot(*(a[:, None, :] - b[None, :, :]).transpose(2, 0, 1))
        shared_a = np.flatnonzero(near.min(axis=1) < 1e-9)
        assert len(shared_a) >= 2
        seam_b = np.flatnonzero(near.min(axis=0) < 1e-9)
        assert len(seam_b) == len(shared_a)
    whole = apply(Application(stroke, d, width=10, joint=joint, tolerance=TOL))
    single = shapely.Polygon(whole.ring(0))
    if single.is_valid:  # a band that does not overlap itself: the copies cover it exactly
        union = shapely.union_all([shapely.make_valid(p) for p in polygons(tiled)])
        assert union.symmetric_difference(single).area < 2 * TOL * single.length
