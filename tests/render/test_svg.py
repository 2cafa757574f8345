"""SVG output: read back by svgelements and xml.etree, compared with the picture."""

import io
import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Polygon
from svgelements import SVG, Arc, Close, Color, CubicBezier, Line, Move, Path

from skeletal.errors import InputError
from skeletal.model.picture import Picture, ShapeInfo
from skeletal.model.style import Style
from skeletal.render.svg import picture_to_svg

NS = "{http://www.w3.org/2000/svg}"
SETTINGS = settings(max_examples=25, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


def paths_of(text):
    """svgelements Path elements in document order, in the SVG's user units."""
    return [e for e in SVG.parse(io.StringIO(text)).elements() if isinstance(e, Path)]


def view_origin(text):
    return np.array([float(v) for v in ET.fromstring(text).get("viewBox").split()[:2]])


def sample_subpath(sub, n=400):
    """Dense points along one svgelements subpath (lines exact, curves at n steps)."""
    pts = []
    for seg in sub:
        if isinstance(seg, Move):
            pts.append([seg.end.x, seg.end.y])
        elif isinstance(seg, (Line, Close)):
            pts.append([seg.end.x, seg.end.y])
        else:
            pts.extend([[p[0], p[1]] for p in seg.npoint(np.linspace(0, 1, n + 1)[1:])])
    return np.array(pts, dtype=float)


def ring_line(ring, closed):
    return LineString(np.vstack([ring, ring[:1]]) if closed else ring)


def assert_geometry_matches(picture, text, tolerance):
    """Every ring of every path shape is within tolerance of its svg subpath."""
    origin = view_origin(text)
    elements = paths_of(text)
    shapes = [s for s in range(picture.shape_count) if picture.shapes[s].kind == "path"]
    assert len(elements) == len(shapes)
    for s, element in zip(shapes, elements, strict=True):
        rings = list(picture.rings_of(s))
        subs = list(element.as_subpaths())
        assert len(subs) == len(rings)
        for (ring, closed), sub in zip(rings, subs, strict=True):
            drawn = sample_subpath(sub) + origin
            if len(drawn) < 2:
                drawn = np.vstack([drawn, drawn])
            d = LineString(drawn).hausdorff_distance(ring_line(ring, closed))
            assert d <= tolerance * 1.01


# -- strategies ---------------------------------------------------------------------


@st.composite
def rings(draw):
    kind = draw(st.sampled_from(["circle", "wave", "polygon"]))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    if kind == "circle":
        n = draw(st.integers(8, 600))
        th = np.linspace(0, 2 * np.pi, n, endpoint=False)
        r = rng.uniform(1, 200)
        return np.c_[r * np.cos(th), r * np.sin(th)] + rng.uniform(-300, 300, 2), True
    if kind == "wave":
        x = np.linspace(0, rng.uniform(10, 400), draw(st.integers(10, 500)))
        return np.c_[x, rng.uniform(1, 50) * np.sin(x / rng.uniform(3, 60))], False
    pts = rng.integers(-100, 100, (draw(st.integers(3, 30)), 2)).astype(float)
    keep = np.r_[True, np.any(pts[1:] != pts[:-1], axis=1)]
    return pts[keep], draw(st.booleans())


styles = st.builds(
    Style,
    fill=st.sampled_from(["black", "#ff8000", "rgb(10, 20, 30)", None]),
    stroke=st.sampled_from([None, "red"]),
    stroke_width=st.sampled_from([0.5, 1.0, 3.25]),
    opacity=st.sampled_from([1.0, 0.5, 0.125]),
    fill_rule=st.sampled_from(["nonzero", "evenodd"]),
).filter(lambda s: s.visible)


@st.composite
def pictures(draw):
    parts = []
    for _ in range(draw(st.integers(1, 3))):
        style = draw(styles)
        parts.append((ShapeInfo("path", style), draw(st.lists(rings(), min_size=1, max_size=3))))
    return Picture.build(parts)


# -- geometry -----------------------------------------------------------------------


@SETTINGS
@given(pictures(), st.sampled_from([0.01, 0.05, 0.5]), st.booleans())
def test_paths_within_tolerance_of_picture(picture, tolerance, fit):
    text = picture_to_svg(picture, fit=fit, tolerance=tolerance)
    ET.fromstring(text)
    assert_geometry_matches(picture, text, tolerance)


@SETTINGS
@given(pictures())
def test_unfitted_output_has_no_curves(picture):
    text = picture_to_svg(picture, fit=False)
    for d in re.findall(r' d="([^"]*)"', text):
        assert not re.search(r"[CcSsQqTtAa]", d)


def test_circle_is_written_as_few_cubics():
    th = np.linspace(0, 2 * np.pi, 1000, endpoint=False)
    pic = Picture.build([(ShapeInfo("path", Style()), [(np.c_[100 * np.cos(th),
                                                              100 * np.sin(th)], True)])])
    text = picture_to_svg(pic, {"width": 300, "height": 300}, tolerance=0.05)
    (d,) = re.findall(r' d="([^"]*)"', text)
    assert d.count("C") == 1 and d.endswith("Z")
    assert len(re.findall(r"-?\d*\.?\d+", d)) <= 2 + 8 * 6
    assert_geometry_matches(pic, text, 0.05)


def test_decimals_follow_tolerance():
    pic = Picture.build([(ShapeInfo("path", Style()),
                          [(np.array([[0.123456, 0.5], [1.0 / 3, -0.25], [2, 2]]), True)])])
    text = picture_to_svg(pic, {"width": 10, "height": 10}, fit=False, tolerance=0.05)
    (d,) = re.findall(r' d="([^"]*)"', text)
    assert d == "M.123.5.333-.25 2 2Z"
    numbers = re.findall(r"\d*\.(\d+)", picture_to_svg(pic, fit=False, tolerance=0.5))
    assert all(len(n) <= 2 for n in numbers)


def test_canvas_and_background():
    ring = np.array([[1, 1], [2, 1], [2, 2]], float)
    pic = Picture.build([(ShapeInfo("path", Style()), [(ring, True)])])
    root = ET.fromstring(picture_to_svg(pic, {"width": 800, "height": 600,
                                              "background": "#ffffff"}))
    assert root.tag == NS + "svg" and root.get("version") == "1.1"
    assert (root.get("width"), root.get("height"), root.get("viewBox")) == ("800", "600",
                                                                           "0 0 800 600")
    rect = root.find(NS + "rect")
    assert rect is not None and rect.get("fill") == "#ffffff"
    assert (rect.get("width"), rect.get("height")) == ("800", "600")
    with pytest.raises(InputError):
        picture_to_svg(pic, {"width": 0, "height": 10})


def test_default_view_box_covers_picture():
    pic = Picture.build([
        (ShapeInfo("path", Style(stroke="red", stroke_width=4)),
         [(np.array([[-50, 10], [30, 10], [30, 90]]), False)]),
        (ShapeInfo("points", Style(), 5.0), [(np.array([[100.0, -20.0]]), False)]),
    ])
    x, y, w, h = map(float, ET.fromstring(picture_to_svg(pic)).get("viewBox").split())
    assert x < -52 and y < -25 and x + w > 105 and y + h > 92


# -- style ----------------------------------------------------------------------------


def test_styles_survive():
    ring = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], float)
    pic = Picture.build([
        (ShapeInfo("path", Style(fill="#ff8000", opacity=0.25, fill_rule="evenodd")),
         [(ring, True), (ring / 2 + 2, True)]),
        (ShapeInfo("path", Style(fill=None, stroke="blue", stroke_width=2.5,
                                 stroke_linejoin="round", stroke_linecap="square")),
         [(ring, False)]),
        (ShapeInfo("path", Style(fill="rgba(0, 128, 0, 0.5)")), [(ring, True)]),
    ])
    text = picture_to_svg(pic, {"width": 20, "height": 20})
    a, b, c = paths_of(text)
    assert a.fill == Color("#ff8000")
    assert a.values["fill-rule"] == "evenodd"
    assert float(a.values["opacity"]) == 0.25
    assert b.fill.value is None or b.values["fill"] == "none"
    assert b.stroke == Color("blue") and b.stroke_width == 2.5
    assert b.values["stroke-linejoin"] == "round" and b.values["stroke-linecap"] == "square"
    assert c.fill.red == 0 and c.fill.green == 128 and abs(c.fill.alpha - 128) <= 1
    elems = ET.fromstring(text).findall(NS + "path")
    assert "fill-rule" not in elems[2].attrib and "opacity" not in elems[2].attrib
    assert "stroke" not in elems[0].attrib


def test_attribute_values_are_escaped():
    pic = Picture.build([(ShapeInfo("path", Style(fill='url("#a")&<b>')),
                          [(np.array([[0, 0], [1, 0], [1, 1]]), True)])])
    elem = ET.fromstring(picture_to_svg(pic)).find(NS + "path")
    assert elem.get("fill") == 'url("#a")&<b>'


def test_invisible_and_image_shapes_are_skipped():
    ring = np.array([[0, 0], [1, 0], [1, 1]], float)
    pic = Picture.build([
        (ShapeInfo("path", Style(opacity=0.0)), [(ring, True)]),
        (ShapeInfo("image", Style()), [(ring, True)]),
        (ShapeInfo("path", Style(fill=None, stroke=None)), [(ring, True)]),
        (ShapeInfo("path", Style(fill="red")), [(ring, True)]),
    ])
    elems = ET.fromstring(picture_to_svg(pic)).findall(NS + "path")
    assert len(elems) == 1 and elems[0].get("fill") == "#ff0000"


def test_empty_picture_is_a_valid_document():
    root = ET.fromstring(picture_to_svg(Picture.empty()))
    assert root.tag == NS + "svg" and len(root) == 0


# -- dots -----------------------------------------------------------------------------


def test_dots_are_circles():
    centres = np.array([[10.0, 20.0], [30.5, -4.0], [0.0, 0.0]])
    pic = Picture.build([(ShapeInfo("points", Style(fill="green"), 2.0), [(centres, False)])])
    text = picture_to_svg(pic, {"width": 50, "height": 50})
    (element,) = paths_of(text)
    subs = list(element.as_subpaths())
    assert len(subs) == 3
    for c, sub in zip(centres, subs, strict=True):
        assert sum(isinstance(s, Arc) for s in sub) == 2
        pts = sample_subpath(sub)
        np.testing.assert_allclose(np.hypot(*(pts - c).T), 2.0, atol=1e-3)


def test_many_dots_are_squares_of_equal_area():
    rng = np.random.default_rng(0)
    centres = rng.uniform(0, 1000, (20_001, 2))
    pic = Picture.build([(ShapeInfo("points", Style(), 1.0), [(centres, False)])])
    text = picture_to_svg(pic, {"width": 1000, "height": 1000}, tolerance=0.01)
    (d,) = re.findall(r' d="([^"]*)"', text)
    assert "a" not in d and d.count("M") == len(centres)
    first = re.match(r"M([-.\d]+) ([-.\d]+)h([-.\d]+)v", d)
    side = float(first.group(3))
    assert abs(side * side - np.pi) < 0.01
    square = Polygon([(0, 0), (side, 0), (side, side), (0, side)])
    assert abs(square.area - np.pi) < 0.01
    x, y = float(first.group(1)) + side / 2, float(first.group(2)) + side / 2
    np.testing.assert_allclose([x, y], centres[0], atol=0.01)


def test_bad_tolerance():
    with pytest.raises(InputError):
        picture_to_svg(Picture.empty(), tolerance=0)


def test_no_curve_letters_in_default_numbers():
    # numbers never use exponent notation, which would read as a command letter
    pic = Picture.build([(ShapeInfo("path", Style()),
                          [(np.array([[1e-9, 2e7], [3.0, 1e-12], [5, 5]]), True)])])
    text = picture_to_svg(pic, fit=False)
    (d,) = re.findall(r' d="([^"]*)"', text)
    assert "e" not in d.lower()
    ET.fromstring(text)


def test_curve_commands_only_when_fitting():
    th = np.linspace(0, 2 * np.pi, 100, endpoint=False)
    pic = Picture.build([(ShapeInfo("path", Style()), [(np.c_[np.cos(th), np.sin(th)] * 50,
                                                        True)])])
    assert "C" in picture_to_svg(pic, fit=True)
    assert "C" not in picture_to_svg(pic, fit=False)


def test_cubic_segment_types_parse():
    th = np.linspace(0, np.pi, 100)
    pic = Picture.build([(ShapeInfo("path", Style(fill=None, stroke="black")),
                          [(np.c_[np.cos(th), np.sin(th)] * 50, False)])])
    (element,) = paths_of(picture_to_svg(pic, {"width": 100, "height": 100}))
    assert any(isinstance(s, CubicBezier) for s in element)
