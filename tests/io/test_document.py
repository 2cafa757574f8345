"""The JSON document: building it, and reporting every problem with its JSON pointer."""

import base64
import copy

import numpy as np
import pytest

from skeletal import api
from skeletal.deform import apply as deform_apply
from skeletal.errors import InputError, ValidationError
from skeletal.io.document import Document, parse_definition, parse_document
from skeletal.model.application import Application
from skeletal.model.shapes import ApplicationShape, ImageShape, PathShape, PointsShape
from skeletal.model.stroke import Anchor, Stroke

BAR = {"type": "polygon", "points": [[0, -5], [100, -5], [100, 5], [0, 5]]}


def base() -> dict:
    """A small valid document: one stroke, one page shape, one application."""
    return {
        "skeletal": 1,
        "canvas": {"width": 300, "height": 200},
        "strokes": {
            "s": {
                "backbone": [[0, 0], [100, 0]],
                "flesh": [copy.deepcopy(BAR)],
            }
        },
        "items": [
            {"type": "polyline", "points": [[0, 0], [50, 50]]},
            {"type": "application", "stroke": "s", "path": "M 20 100 L 280 100", "width": 20},
        ],
    }


def problems(doc) -> list[tuple[str, str]]:
    with pytest.raises(ValidationError) as info:
        parse_document(doc)
    return info.value.problems


def one_problem(doc) -> tuple[str, str]:
    found = problems(doc)
    assert len(found) == 1, found
    return found[0]


def stroke(doc) -> dict:
    return doc["strokes"]["s"]


def app(doc) -> dict:
    return doc["items"][1]


# -- valid documents ----------------------------------------------------------


def test_base_document_builds():
    doc = parse_document(base(), source="base.json")
    assert isinstance(doc, Document)
    assert doc.source == "base.json"
    assert doc.canvas == {"width": 300.0, "height": 200.0}
    assert set(doc.strokes) == {"s"}
    assert isinstance(doc.strokes["s"], Stroke)
    assert doc.strokes["s"].thickness == pytest.approx(10.0)
    shape, application = doc.items
    assert isinstance(shape, PathShape)
    assert isinstance(application, Application)
    assert application.stroke is doc.strokes["s"]
    assert application.width == 20


def test_picture_draws_every_item_in_order():
    pic = api.picture(parse_document(base()))
    assert pic.shape_count == 2
    first = pic.coords[: pic.ring_offsets[1]]  # the polyline's outline comes first
    assert np.all(np.abs(first[:, 0] - first[:, 1]) < 1.0)
    lo = pic.coords[pic.ring_offsets[1]:].min(axis=0)
    hi = pic.coords[pic.ring_offsets[1]:].max(axis=0)
    np.testing.assert_allclose([lo[0], lo[1], hi[0], hi[1]], [20, 90, 280, 110], atol=1e-9)


def test_picture_tolerance_reaches_applications_without_their_own():
    doc = base()
    doc["items"].append(dict(app(doc), tolerance=0.5))
    d = parse_document(doc)
    assert d.fixed_tolerance == frozenset({2})
    seen = []
    original = deform_apply.apply

    def spy(a, evaluation=None):
        seen.append(a.tolerance)
        return original(a, evaluation)

    deform_apply.apply = spy
    try:
        api.picture(d, tolerance=0.01)
    finally:
        deform_apply.apply = original
    assert seen == [0.01, 0.5]


def test_style_defaults_and_values():
    doc = base()
    doc["items"] = [
        {"type": "polygon", "points": [[0, 0], [1, 0], [1, 1]]},
        {"type": "polyline", "points": [[0, 0], [1, 1]], "fill": "red"},
        {"type": "path", "d": "M 0 0 C 1 0 1 1 2 1"},
        {"type": "path", "d": "M 0 0 L 1 0 L 1 1 Z", "fill": "none", "stroke": "#123",
         "stroke_width": 2, "opacity": 0.5, "fill_rule": "evenodd", "stroke_mode": "hairline",
         "stroke_linejoin": "round", "stroke_linecap": "square", "stroke_miterlimit": 2},
        {"type": "points", "points": [[1, 2]], "radius": 3},
    ]
    polygon, polyline, open_path, closed_path, dots = parse_document(doc).items
    assert polygon.style.fill == "black" and polygon.style.stroke is None
    assert polyline.style.fill == "red" and polyline.style.stroke is None
    assert open_path.style.fill is None and open_path.style.stroke == "black"
    s = closed_path.style
    assert (s.fill, s.stroke, s.stroke_width, s.opacity) == (None, "#123", 2.0, 0.5)
    assert (s.fill_rule, s.stroke_mode, s.stroke_linejoin, s.stroke_linecap) == (
        "evenodd", "hairline", "round", "square")
    assert s.stroke_miterlimit == 2
    assert isinstance(dots, PointsShape) and dots.radius == 3 and dots.style.fill == "black"


def test_polygon_with_repeated_first_point():
    doc = base()
    doc["items"] = [{"type": "polygon", "points": [[0, 0], [1, 0], [1, 1], [0, 0]]}]
    (shape,) = parse_document(doc).items
    assert shape.subpaths[0].segment_count == 3


def test_anchors_resolve_to_definition_points():
    doc = base()
    stroke(doc)["backbone"] = [[10, 0], [110, 0]]
    stroke(doc)["anchors"] = {
        "a": {"at": "start"}, "b": {"at": "end", "parent": "a"}, "c": {"at": "middle"},
        "d": {"at": 0.25, "parent": "c"}, "e": {"at": [3, 4]},
    }
    stroke(doc)["flesh"].append({"type": "polyline", "points": [[0, 0], [5, 5], [9, 9]],
                                 "anchor": ["a", None, "e"], "stroke_mode": "hairline"})
    stroke(doc)["flesh"][0]["anchor"] = "b"
    s = parse_document(doc).strokes["s"]
    assert s.anchors == (
        Anchor("a", (10.0, 0.0), None), Anchor("b", (110.0, 0.0), 0),
        Anchor("c", (60.0, 0.0), None), Anchor("d", (35.0, 0.0), 2), Anchor("e", (3.0, 4.0)),
    )
    assert s.shapes[0].anchor == "b"
    assert s.shapes[1].anchor == ("a", None, "e")


def test_keyframes_backface_and_recursion_are_kept():
    doc = base()
    stroke(doc)["flesh"][0]["backface"] = "hide"
    stroke(doc)["keyframes"] = [
        {"delta": 1, "flesh": [{"type": "polygon", "points": [[0, -9], [100, -9], [100, 9],
                                                               [0, 9]]}]},
    ]
    s = parse_document(doc).strokes["s"]
    assert s.shapes[0].backface == "hide"
    ((delta, shapes),) = s.keyframes
    assert delta == 1 and isinstance(shapes[0], PathShape)


@pytest.mark.parametrize("recursion", [
    {"mode": "ifs", "points": 1000, "seed": 3, "burn_in": 10},
    {"mode": "expand", "depth": 3, "fade": 0.5},
    {"mode": "expand"},
])
def test_recursive_stroke_refers_to_itself(recursion):
    doc = base()
    stroke(doc)["recursion"] = recursion
    stroke(doc)["flesh"].append({"type": "application", "stroke": "s",
                                 "path": "M 0 0 L 50 20", "width": 5, "shear": 10})
    s = parse_document(doc).strokes["s"]
    assert s.recursion == recursion
    inner = s.shapes[1]
    assert isinstance(inner, ApplicationShape)
    assert inner.stroke == "s" and inner.params == {"width": 5.0, "shear": 10.0}
    assert s.scope["s"] is s


def test_strokes_share_one_scope():
    doc = base()
    doc["strokes"]["outer"] = {
        "backbone": [[0, 0], [10, 0]], "thickness": 4,
        "flesh": [{"type": "application", "stroke": "s", "path": {"points": [[0, 0], [10, 0]],
                                                                   "smooth": False}}],
    }
    strokes = parse_document(doc).strokes
    assert strokes["outer"].scope["s"] is strokes["s"]
    assert strokes["outer"].scope is strokes["s"].scope


def test_smooth_points_path():
    doc = base()
    app(doc)["path"] = {"points": [[20, 100], [150, 40], [280, 100]], "smooth": True}
    (_, application) = parse_document(doc).items
    assert application.path.segment_count >= 2


def test_application_parameters_pass_through():
    doc = base()
    app(doc).update(shear=20, style="ribbon", joint="round", mitre_limit=2,
                    width_profile=[[0, 1], [1, 0.5]], shear_profile=[[0, 0], [1, 10]],
                    reference_points=[[0.3, 0.5]], tolerance=0.1)
    a = parse_document(doc).items[1]
    assert (a.shear, a.style, a.joint, a.mitre_limit, a.tolerance) == (20, "ribbon", "round",
                                                                       2, 0.1)
    assert a.reference_points == ((0.3, 0.5),)
    assert a.width_profile(np.array([0.5]))[0] == pytest.approx(0.75)


def test_image_from_data_url():
    import skia

    surface = skia.Surface(3, 2)
    surface.getCanvas().clear(skia.ColorBLUE)
    png = bytes(surface.makeImageSnapshot().encodeToData())
    doc = base()
    doc["items"] = [{"type": "image", "x": 1, "y": 2, "width": 30, "height": 20,
                     "href": "data:image/png;base64," + base64.b64encode(png).decode()}]
    (image,) = parse_document(doc).items
    assert isinstance(image, ImageShape)
    assert image.pixels.shape == (2, 3, 4)
    assert tuple(image.pixels[0, 0]) == (0, 0, 255, 255)


def test_parse_definition_alone_uses_root_pointers():
    with pytest.raises(ValidationError) as info:
        parse_definition({"backbone": [[0, 0], [0, 0]], "flesh": [BAR]}, source="x.json")
    assert info.value.problems == [
        ("/backbone", "expected two different points (a backbone of non-zero length), "
                      "got [[0, 0], [0, 0]]")
    ]
    s = parse_definition({"backbone": [[0, 0], [1, 0]], "flesh": [BAR]}, name="bar")
    assert s.name == "bar"


# -- problems: one clear message at the right pointer --------------------------


def _set(path, value):
    def mutate(doc):
        target = doc
        for key in path[:-1]:
            target = target[key]
        target[path[-1]] = value
    return mutate


def _del(path):
    def mutate(doc):
        target = doc
        for key in path[:-1]:
            target = target[key]
        del target[path[-1]]
    return mutate


S = ("strokes", "s")
A = ("items", 1)
CYCLE = {"a": {"at": "start", "parent": "b"}, "b": {"at": "end", "parent": "a"}}
KEY = [{"delta": 0.5, "flesh": [{"type": "polygon", "points": [[0, 0], [1, 0], [1, 1]]}]}]

CASES = {
    "nan number": (_set(("items", 0, "points", 1, 0), float("nan")),
                   "/items/0/points/1/0", "expected a finite number, got NaN"),
    "infinite width": (_set(A + ("width",), float("inf")),
                       "/items/1/width", "expected a non-zero number, got Infinity"),
    "word width": (_set(A + ("width",), "wide"),
                   "/items/1/width", 'expected a non-zero number, got "wide"'),
    "zero width": (_set(A + ("width",), 0), "/items/1/width", "got 0"),
    "empty flesh": (_set(S + ("flesh",), []),
                    "/strokes/s/flesh", "expected at least one item, got an empty list"),
    "zero-length backbone": (_set(S + ("backbone",), [[5, 5], [5, 5]]),
                             "/strokes/s/backbone", "non-zero length"),
    "one-point backbone": (_set(S + ("backbone",), [[5, 5]]),
                           "/strokes/s/backbone", "expected two points"),
    "zero thickness": (_set(S + ("thickness",), 0),
                       "/strokes/s/thickness", "expected a positive number, got 0"),
    "one-point path": (_set(A + ("path",), {"points": [[1, 2]]}),
                       "/items/1/path/points", "expected at least 2 points, got 1"),
    "moveto-only path": (_set(A + ("path",), "M 1 2"),
                         "/items/1/path", "at least one segment"),
    "zero-length path": (_set(A + ("path",), "M 1 2 L 1 2"),
                         "/items/1/path", "non-zero length"),
    "two subpaths": (_set(A + ("path",), "M 0 0 L 1 0 M 5 5 L 6 6"),
                     "/items/1/path", "expected one subpath, got 2"),
    "unknown joint": (_set(A + ("joint",), "sharp"),
                      "/items/1/joint", 'expected one of "mitre", "bevel", "round", got "sharp"'),
    "unknown style": (_set(A + ("style",), "flat"),
                      "/items/1/style", 'expected one of "sausage", "ribbon", got "flat"'),
    "malformed path data": (_set(A + ("path",), "M 0 0 L 10 x"),
                            "/items/1/path", "at character"),
    "malformed shape path": (_set(("items", 0), {"type": "path", "d": "Q 1 2"}),
                             "/items/0/d", "at character"),
    "unordered reference points": (_set(A + ("reference_points",), [[0.6, 0.5], [0.4, 0.7]]),
                                   "/items/1/reference_points/1/0",
                                   "strictly increasing order, got 0.4 after 0.6"),
    "unordered reference targets": (_set(A + ("reference_points",), [[0.3, 0.5], [0.4, 0.2]]),
                                    "/items/1/reference_points/1/1",
                                    "strictly increasing order, got 0.2 after 0.5"),
    "reference point out of range": (_set(A + ("reference_points",), [[1, 0.5]]),
                                     "/items/1/reference_points/0/0",
                                     "strictly between 0 and 1, got 1"),
    "unknown stroke": (_set(A + ("stroke",), "nope"),
                       "/items/1/stroke", 'unknown stroke "nope"; known strokes: "s"'),
    "unknown top-level key": (_set(("extra",), 1), "/extra", "unknown key"),
    "unknown item key": (_set(("items", 0, "colour"), "red"), "/items/0/colour", "unknown key"),
    "unknown definition key": (_set(S + ("bones",), 1), "/strokes/s/bones", "unknown key"),
    "unknown canvas key": (_set(("canvas", "depth"), 3), "/canvas/depth", "unknown key"),
    "unknown application key": (_set(A + ("fill",), "red"), "/items/1/fill", "unknown key"),
    "anchor on page item": (_set(("items", 0, "anchor"), "a"), "/items/0/anchor",
                            "unknown key"),
    "anchor cycle": (_set(S + ("anchors",), CYCLE),
                     "/strokes/s/anchors/a/parent", "without cycles, got a → b → a"),
    "anchor own parent": (_set(S + ("anchors",), {"a": {"at": "start", "parent": "a"}}),
                          "/strokes/s/anchors/a/parent", "got a → a"),
    "unknown anchor parent": (_set(S + ("anchors",), {"a": {"at": "start", "parent": "z"}}),
                              "/strokes/s/anchors/a/parent", 'defined anchor, got "z"'),
    "bad anchor place": (_set(S + ("anchors",), {"a": {"at": "top"}}),
                         "/strokes/s/anchors/a/at", '"start", "end", "middle"'),
    "unknown anchor": (_set(S + ("flesh", 0, "anchor"), "zz"),
                       "/strokes/s/flesh/0/anchor", 'unknown anchor "zz"'),
    "per-vertex anchors miscounted": (
        lambda d: (_set(S + ("anchors",), {"a": {"at": "end"}})(d),
                   _set(S + ("flesh", 0, "anchor"), ["a", None])(d)),
        "/strokes/s/flesh/0/anchor", "one anchor ID or null per point (4), got 2"),
    "keyframe count mismatch": (_set(S + ("keyframes",), [{"delta": 1, "flesh": [BAR, BAR]}]),
                                "/strokes/s/keyframes/0/flesh",
                                "expected 1 item, as in /strokes/s/flesh, got 2"),
    "keyframe topology mismatch": (_set(S + ("keyframes",), KEY),
                                   "/strokes/s/keyframes/0/flesh/0",
                                   "as /strokes/s/flesh/0, got a path of 1 subpath (closed LLL)"),
    "keyframe zero delta": (_set(S + ("keyframes",), [{"delta": 0, "flesh": [BAR]}]),
                            "/strokes/s/keyframes/0/delta", "non-zero number, got 0"),
    "bad version": (_set(("skeletal",), 2), "/skeletal", "expected 1 (the format version)"),
    "missing canvas": (_del(("canvas",)), "", 'missing required key "canvas"'),
    "zero canvas": (_set(("canvas", "width"), 0), "/canvas/width", "positive number, got 0"),
    "bad background": (_set(("canvas", "background"), "blu"), "/canvas/background",
                       'CSS colour or "none", got "blu"'),
    "unknown item type": (_set(("items", 0, "type"), "circle"), "/items/0/type",
                          'got "circle"'),
    "missing item type": (_del(("items", 0, "type")), "/items/0", 'missing required key "type"'),
    "items not a list": (_set(("items",), {}), "/items", "expected a list of items"),
    "bad fill": (_set(("items", 0, "fill"), 3), "/items/0/fill", "got 3"),
    "bad opacity": (_set(("items", 0, "opacity"), 1.5), "/items/0/opacity", "0 to 1, got 1.5"),
    "negative stroke width": (_set(("items", 0, "stroke_width"), -1), "/items/0/stroke_width",
                              "≥ 0, got -1"),
    "bad fill rule": (_set(("items", 0, "fill_rule"), "odd"), "/items/0/fill_rule",
                      '"nonzero", "evenodd"'),
    "bad linejoin": (_set(("items", 0, "stroke_linejoin"), "sharp"), "/items/0/stroke_linejoin",
                     '"mitre", "bevel", "round"'),
    "polygon of two points": (_set(("items", 0), {"type": "polygon",
                                                  "points": [[0, 0], [1, 1]]}),
                              "/items/0/points", "expected at least 3 points, got 2"),
    "point not a pair": (_set(("items", 0, "points", 1), [1, 2, 3]), "/items/0/points/1",
                         "expected a point [x, y], got [1, 2, 3]"),
    "hidden backface on open shape": (
        _set(S + ("flesh", 0), {"type": "polyline", "points": [[0, 0], [1, 1]],
                                "backface": "hide"}),
        "/strokes/s/flesh/0/backface", "needs a closed shape"),
    "shear out of range": (_set(A + ("shear",), 90), "/items/1/shear",
                           "strictly between -90 and 90 degrees, got 90"),
    "shear profile out of range": (_set(A + ("shear_profile",), [[0, 0], [1, 95]]),
                                   "/items/1/shear_profile/1/1", "got 0 + 95"),
    "unordered width profile": (_set(A + ("width_profile",), [[0, 1], [0, 2]]),
                                "/items/1/width_profile/1/0", "strictly increasing"),
    "empty width profile": (_set(A + ("width_profile",), []), "/items/1/width_profile",
                            "at least one"),
    "small mitre limit": (_set(A + ("mitre_limit",), 0.5), "/items/1/mitre_limit",
                          "≥ 1, got 0.5"),
    "zero tolerance": (_set(A + ("tolerance",), 0), "/items/1/tolerance", "positive"),
    "self application without recursion": (
        lambda d: stroke(d)["flesh"].append({"type": "application", "stroke": "s",
                                             "path": "M 0 0 L 9 0"}),
        "/strokes/s/flesh/1/stroke", 'needs a "recursion" setting'),
    "recursion without self application": (_set(S + ("recursion",), {"mode": "expand"}),
                                           "/strokes/s/recursion", "found no such application"),
    "bad recursion mode": (_set(S + ("recursion",), {"mode": "loop"}),
                           "/strokes/s/recursion/mode", '"ifs", "expand"'),
    "bad ifs points": (_set(S + ("recursion",), {"mode": "ifs", "points": 0}),
                       "/strokes/s/recursion/points", "integer ≥ 1, got 0"),
    "unknown ifs key": (_set(S + ("recursion",), {"mode": "ifs", "depth": 3}),
                        "/strokes/s/recursion/depth", "unknown key"),
    "library stroke": (_set(A + ("stroke",), "library:pen"), "/items/1/stroke",
                       'unknown library stroke "library:pen"'),
    "svg definition": (_set(S, {"svg": "pen.svg"}), "/strokes/s",
                       "cannot read the SVG file"),
    "library name defined": (lambda d: d["strokes"].update({"library:x": stroke(d)}),
                             "/strokes/library:x", 'does not start with "library:"'),
    "missing image file": (_set(("items", 0), {"type": "image", "href": "nowhere.png", "x": 0,
                                               "y": 0, "width": 1, "height": 1}),
                           "/items/0/href", 'cannot read image file "nowhere.png"'),
}


@pytest.mark.parametrize("name", list(CASES))
def test_bad_input_gives_one_clear_problem(name):
    mutate, pointer, message = CASES[name]
    doc = base()
    mutate(doc)
    found_pointer, found_message = one_problem(doc)
    assert found_pointer == pointer
    assert message in found_message


def test_stroke_cycle_names_the_cycle():
    doc = base()
    for name, other in (("a", "b"), ("b", "c"), ("c", "a")):
        doc["strokes"][name] = {"backbone": [[0, 0], [1, 0]], "thickness": 1, "flesh": [
            {"type": "application", "stroke": other, "path": "M 0 0 L 1 0"}]}
    pointer, message = one_problem(doc)
    assert pointer == "/strokes/a/flesh/0/stroke"
    assert message.endswith("got a → b → c → a")


def test_not_an_object():
    assert problems([1, 2]) == [("", "expected a document object, got [1, 2]")]


def test_every_problem_is_reported():
    doc = base()
    doc["skeletal"] = 3
    doc["canvas"]["width"] = -1
    stroke(doc)["flesh"] = []
    app(doc)["width"] = "wide"
    app(doc)["joint"] = "sharp"
    doc["items"][0]["points"][0][0] = float("nan")
    doc["items"].append({"type": "blob"})
    found = problems(doc)
    assert [p for p, _ in found] == [
        "/skeletal", "/canvas/width", "/strokes/s/flesh", "/items/0/points/0/0",
        "/items/1/width", "/items/1/joint", "/items/2/type",
    ]


def test_validation_error_text_lists_problems():
    doc = base()
    app(doc)["width"] = "wide"
    doc["items"][0]["stroke_width"] = -2
    with pytest.raises(ValidationError) as info:
        parse_document(doc, source="doc.json")
    text = str(info.value)
    assert text.startswith("doc.json: 2 problems in document")
    assert '/items/1/width: expected a non-zero number, got "wide"' in text
    assert isinstance(info.value, InputError)


def test_pointer_escapes_keys():
    doc = base()
    doc["strokes"]["a/b~c"] = {"backbone": [[0, 0], [1, 0]], "flesh": [], }
    pointer, _ = one_problem(doc)
    assert pointer == "/strokes/a~1b~0c/flesh"


def test_picture_errors_name_the_item(monkeypatch):
    d = parse_document(base(), source="doc.json")

    def fail(application, evaluation=None):
        raise InputError("went wrong", "width")

    monkeypatch.setattr(deform_apply, "apply", fail)
    with pytest.raises(InputError, match=r"^doc.json: /items/1: width: went wrong$"):
        api.picture(d)


def test_a_flesh_of_applications_takes_its_default_thickness_from_the_applied_stroke():
    """Strokes are built after the strokes they apply, whatever their order in the file."""
    doc = base()
    doc["strokes"] = {"t": {"backbone": [[0, 0], [1, 0]], "flesh": [
        {"type": "application", "stroke": "s", "path": "M 0 0 L 1 0"}]}, **doc["strokes"]}
    built = parse_document(doc).strokes
    assert built["t"].thickness == pytest.approx(built["s"].thickness)


def test_strokes_in_a_cycle_report_only_the_cycle():
    doc = base()
    for a, b in (("a", "b"), ("b", "a")):
        doc["strokes"][a] = {"backbone": [[0, 0], [1, 0]], "flesh": [
            {"type": "application", "stroke": b, "path": "M 0 0 L 1 0"}]}
    (pointer, message), = problems(doc)
    assert "cycle" in message and "a → b → a" in message
