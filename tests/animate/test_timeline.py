"""Time in documents: easings, node-by-node paths, frame times, the document at t."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from skeletal.animate.timeline import document_at, value_at
from skeletal.api import load
from skeletal.errors import PathDataError, ValidationError
from skeletal.geometry.svgpath import parse_path
from skeletal.geometry.tween import commands, tween_path
from skeletal.model.easing import BEZIERS, EASINGS, ease
from skeletal.model.timeline import Timeline


@pytest.mark.parametrize("name", list(BEZIERS))
def test_css_easings_pass_through_their_bezier(name):
    # closed form: the curve (x(s), y(s)); easing(x(s)) must be y(s)
    x1, y1, x2, y2 = BEZIERS[name]
    s = np.linspace(0, 1, 101)
    x = 3 * (1 - s) ** 2 * s * x1 + 3 * (1 - s) * s**2 * x2 + s**3
    y = 3 * (1 - s) ** 2 * s * y1 + 3 * (1 - s) * s**2 * y2 + s**3
    assert np.allclose(ease(name, x), y, atol=1e-9)


@given(st.sampled_from(EASINGS), st.floats(0, 1), st.floats(0, 1))
def test_easings_are_monotonic_from_0_to_1(name, a, b):
    lo, hi = sorted((a, b))
    assert ease(name, lo) <= ease(name, hi) + 1e-12
    assert ease(name, 0.0) == 0.0 and ease(name, 1.0) == 1.0


def test_value_at_holds_outside_and_interpolates_inside():
    track = [[1, 10], [3, 20], [4, 0, "step"], [5, 8]]
    assert value_at(track, 0) == 10 and value_at(track, 9) == 8
    assert value_at(track, 2) == pytest.approx(15)
    assert value_at(track, 4.5) == 0  # a step key holds until the next
    assert value_at(track, 5) == 8
    assert value_at(track, 2, "ease-in") == pytest.approx(10 + 10 * float(ease("ease-in", 0.5)))


def test_paths_interpolate_node_by_node():
    a, b = "M 0 0 L 10 0 C 20 0 20 10 30 10", "M 0 10 L 20 0 C 30 0 30 20 50 10"
    mid = parse_path(tween_path(a, b, 0.25))[0]
    pa, pb = parse_path(a)[0], parse_path(b)[0]
    assert np.allclose(mid.nodes(), 0.75 * pa.nodes() + 0.25 * pb.nodes())
    assert np.allclose(mid.ctrl, 0.75 * pa.ctrl + 0.25 * pb.ctrl)
    assert parse_path(tween_path(a, b, 1.0))[0].nodes().tolist() == pb.nodes().tolist()


def test_paths_with_different_commands_are_refused():
    with pytest.raises(PathDataError, match="command 2 is 'C' instead of 'L'"):
        tween_path("M 0 0 L 1 1", "M 0 0 C 1 1 2 2 3 3", 0.5)
    assert commands("M 0 0 1 1 2 2 a 1 1 0 01 3 3") == ("M", "M", "M", "a01")


@pytest.mark.parametrize("duration, fps, count", [(1, 10, 10), (2.1, 10, 21), (0.5, 24, 12),
                                                  (3, 12.5, 37)])
def test_frame_count_is_duration_times_fps(duration, fps, count):
    tl = Timeline(duration, fps)
    assert tl.frame_count == count == math.floor(duration * fps + 1e-9)
    frames = tl.frames()
    assert [k for k, _ in frames] == list(range(count))
    assert all(t == k / fps for k, t in frames)


def test_from_and_to_select_frames():
    tl = Timeline(2, 10)
    assert [k for k, _ in tl.frames(start=0.5, stop=1.0)] == [5, 6, 7, 8, 9]
    assert [k for k, _ in tl.frames(fps=2)] == [0, 1, 2, 3]


def test_document_at_replaces_tracks_and_keeps_the_input(doc):
    before = repr(doc)
    frame = document_at(doc, 0.25)
    assert repr(doc) == before
    assert "timeline" not in frame and "animate" not in frame["items"][0]
    assert frame["items"][0]["width"] == pytest.approx(10 + 20 * float(ease("linear", 0.5)))
    load(frame)  # a valid static document


def test_static_document_takes_first_values(doc):
    static = load(doc)
    assert static.timeline == Timeline(1.0, 10.0)
    assert static.items[0].width == 10


def test_keyframe_delta_animates():
    definition = {"backbone": [[0, 0], [10, 0]], "thickness": 2,
                  "flesh": [{"type": "polygon", "points": [[0, -1], [10, -1], [5, 1]]}],
                  "keyframes": [{"animate": {"delta": [[0, 1], [1, 2]]},
                                 "flesh": [{"type": "polygon",
                                            "points": [[0, -1], [10, -1], [8, 1]]}]}]}
    doc = {"skeletal": 1, "canvas": {"width": 40, "height": 20},
           "timeline": {"duration": 1, "fps": 2}, "strokes": {"s": definition},
           "items": [{"type": "application", "stroke": "s", "path": "M 5 10 L 25 10"}]}
    a, b = (load(document_at(doc, t)).picture().coords for t in (0, 0.5))
    assert a.shape == b.shape and not np.allclose(a, b)


def _problems(doc) -> dict:
    with pytest.raises(ValidationError) as info:
        load(doc)
    return dict(info.value.problems)


def test_problems_are_collected_with_pointers(doc):
    arm = doc["items"][0]
    arm["animate"]["width"] = [[0.5, 10], [0.2, 5], [1, "wide", "bounce"]]
    arm["animate"]["path"][1][1] = "M 20 60 L 100 100"
    arm["animate"]["colour"] = [[0, 1]]
    arm["animate"]["easing"] = "wobble"
    arm["shear"] = 3
    arm["animate"]["shear"] = [[0, 1]]
    doc["timeline"] = {"duration": -1, "fps": 10}
    problems = _problems(doc)
    assert "expected times in strictly increasing order" in problems[
        "/items/0/animate/width/1/0"]
    assert "/items/0/animate/width/2/1" in problems
    assert "/items/0/animate/width/2/2" in problems
    assert "command 2 is 'L' instead of 'C'" in problems["/items/0/animate/path/1/1"]
    assert "unknown key" in problems["/items/0/animate/colour"]
    assert "/items/0/animate/easing" in problems
    assert "give one" in problems["/items/0/shear"]
    assert "/timeline/duration" in problems


def test_attachment_problems(doc):
    doc["items"][1]["attach"] = {"to": "leg", "anchor": "tip"}
    doc["items"][2]["attach"] = {"to": "arm", "anchor": "elbow"}
    problems = _problems(doc)
    assert 'unknown application id "leg"' in problems["/items/1/attach/to"]
    assert 'unknown anchor "elbow"' in problems["/items/2/attach/anchor"]


def test_attachment_cycles_are_refused(doc):
    doc["items"][0]["attach"] = {"to": "hand", "at": 0.5}
    problems = _problems(doc)
    assert any("without cycles" in m for m in problems.values())


def test_flesh_applications_cannot_attach(doc):
    doc["strokes"]["outer"] = {"backbone": [[0, 0], [10, 0]], "thickness": 4, "flesh": [
        {"type": "application", "stroke": "bar", "path": "M 0 0 L 10 0", "id": "x"}]}
    assert "unknown key" in _problems(doc)["/strokes/outer/flesh/0/id"]


keys = st.lists(st.tuples(st.floats(0, 10), st.floats(-50, 50)), min_size=1, max_size=6,
                unique_by=lambda k: k[0])


@given(keys, st.floats(-1, 12), st.sampled_from(EASINGS))
def test_tracks_pass_through_their_keys_and_stay_between_neighbours(raw, t, easing):
    track = sorted([list(k) for k in raw])
    for tk, value in track:
        assert value_at(track, tk, easing) == value
    v = value_at(track, t, easing)
    times = [k[0] for k in track]
    if t <= times[0] or t >= times[-1]:
        assert v == (track[0][1] if t <= times[0] else track[-1][1])
    else:
        i = max(j for j, tk in enumerate(times) if tk <= t)
        lo, hi = sorted((track[i][1], track[i + 1][1]))
        assert lo - 1e-9 <= v <= hi + 1e-9


def test_profiles_and_reference_points_animate(doc):
    arm = doc["items"][0]
    arm["animate"]["reference_points"] = [[0, [[0.3, 0.2], [0.6, 0.5]]],
                                          [1, [[0.3, 0.5], [0.6, 0.8]]]]
    arm["animate"]["width_profile"] = [[0, [[0, 1], [1, 1]]], [1, [[0, 0.2], [1, 2]]]]
    frame = document_at(doc, 0.5)["items"][0]
    assert frame["reference_points"] == [[0.3, 0.35], [0.6, 0.65]]
    assert frame["width_profile"] == [[0, 0.6], [1, 1.5]]
    a, b = (load(document_at(doc, t)).picture().coords for t in (0.0, 0.5))
    assert a.shape != b.shape or not np.allclose(a, b)
    arm["animate"]["reference_points"][1][1].append([0.9, 0.95])
    assert "expected 2 pairs as in the first key" in _problems(doc)[
        "/items/0/animate/reference_points/1/1"]
