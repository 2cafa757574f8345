"""Every piece of work that grows with the input is charged before it is done (DESIGN §9).

One test per class of work: each builds an input whose work would take minutes
or gigabytes and must end at once in a :class:`~skeletal.errors.LimitError`
naming the item and the work (or, where a fixed cap applies, in that cap's
refusal). Run in-process through the API: a charge placed after its work would
show as a test that does not finish.
"""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

import skeletal
from skeletal.deform.image import grid_mesh
from skeletal.errors import InputError, LimitError
from skeletal.geometry.outline import chord_angle, stroke_outline
from skeletal.limits import work_budget
from tests.reliability.helpers import EXAMPLES, example

BAR = {"skeletal": 1, "canvas": {"width": 200, "height": 100},
       "strokes": {"bar": {"backbone": [[0, 0], [100, 0]], "thickness": 10, "flesh": [
           {"type": "polygon", "points": [[0, -5], [100, -5], [100, 5], [0, 5]]}]}},
       "items": [{"type": "application", "stroke": "bar", "path": "M 10 50 L 190 50",
                  "width": 20}]}


def _refused(doc, *fragments, tolerance=0.05, limit=None, base_dir=None):
    loaded = skeletal.load(doc, name="doc.json", base_dir=base_dir)
    with pytest.raises(LimitError) as caught:
        skeletal.render_bytes(loaded, ".svg", tolerance=tolerance, limit=limit)
    message = str(caught.value)
    assert message.startswith("doc.json: /items/"), message
    for fragment in fragments:
        assert fragment in message, message
    return message


def _path_item(d, **style):
    return {"type": "path", "d": d, "fill": "none", "stroke": "#000", **style}


def test_merging_a_stroke_outline_is_charged_by_its_pairs():
    """The union's time grows with the square of its vertices: charged as pairs."""
    doc = copy.deepcopy(BAR)
    doc["items"] = [_path_item("M 0 50 C 50 0 150 100 200 50 S 300 0 390 50",
                               stroke_width=0.5)]
    _refused(doc, "/items/0: tolerance", "pairs", "merging stroke outlines", tolerance=1e-7)


def test_the_ribbon_figure_at_the_default_tolerance_is_not_refused():
    doc = skeletal.load(EXAMPLES / "gallery" / "fig03_ribbon.json")
    assert skeletal.render_bytes(doc, ".svg").startswith(b"<")


@pytest.mark.parametrize("cap", ["round", "square"])
def test_outlining_a_wide_stroke_at_a_tiny_tolerance(cap):
    doc = copy.deepcopy(BAR)
    doc["items"] = [_path_item("M 0 0 L 100 0", stroke_width=1e9, stroke_linecap=cap,
                               stroke_linejoin="round")]
    if cap == "square":  # no round parts: nothing to refuse
        loaded = skeletal.load(doc, name="doc.json")
        assert skeletal.render_bytes(loaded, ".svg", tolerance=1e-9).startswith(b"<")
        return
    _refused(doc, "/items/0: tolerance", "outlining a stroke of width 1e+09", tolerance=1e-9)


def test_a_round_dot_of_a_huge_width():
    doc = copy.deepcopy(BAR)
    doc["items"] = [_path_item("M 50 50 L 50 50", stroke_width=1e8, stroke_linecap="round")]
    _refused(doc, "/items/0: tolerance", "a round dot", tolerance=1e-9)


def test_the_chord_angle_stays_positive_below_rounding():
    """``1 - tol / h == 1`` in float64 here; the angle must not become 0 (an infinite
    count of arc points, cast to int64 as a huge negative number)."""
    assert chord_angle(5e8, 1e-9) > 0
    assert chord_angle(1.0, 1.0) == pytest.approx(2 * np.arccos(0.0))
    assert chord_angle(1.0, 5.0) == pytest.approx(2 * np.pi)
    rings = stroke_outline([[0, 0], [10, 0]], False, 2.0, "round", "round", 4.0, 0.01)
    for ring in rings:  # every arc point on the circle of radius 1 around an end
        d = np.minimum(np.hypot(ring[:, 0], ring[:, 1]), np.hypot(ring[:, 0] - 10, ring[:, 1]))
        assert np.all(d <= 1.0 + 1e-12)


def test_flattening_a_curve_at_a_tiny_tolerance():
    doc = copy.deepcopy(BAR)
    doc["items"] = [{"type": "path", "d": "M 0 0 C 1e6 0 1e6 1e6 0 1e6", "fill": "#000"}]
    _refused(doc, "/items/0: tolerance", "flattening to tolerance", tolerance=1e-9)


def test_the_grid_of_a_bent_image_is_charged_before_it_is_built():
    corners = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    with work_budget("128M"), pytest.raises(LimitError, match="the mesh of a bent image"):
        grid_mesh(corners, lambda r: r[:, :2], lambda r: r[:, 0],
                  np.linspace(0, 1, 200_001), 0.01)


def test_copies_in_tile_mode():
    doc = copy.deepcopy(BAR)
    doc["items"][0].update(mode="tile", width=1e-6)
    _refused(doc, "/items/0: width", "copies in tile mode")


def test_the_tile_figure_at_a_tiny_width():
    doc = example("gallery/fig25_tile_mode.json")
    doc["items"][1]["width"] = 1e-7
    _refused(doc, "/items/1: width", "copies in tile mode")


def test_chaos_game_points():
    doc = example("circle_ifs.json")
    doc["strokes"]["circle"]["recursion"]["points"] = 10_000_000
    _refused(doc, "/items/0", "recursion/points")


def test_expansion_depth():
    doc = example("tree.json")
    doc["items"] = doc["items"][:1] * 100
    _refused(doc, "/items/", "of 64.0 MB", limit="64M")


def test_dashes_past_their_cap(tmp_path):
    svg = tmp_path / "dash.svg"
    svg.write_text('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 20">'
                   '<path id="backbone" d="M 0 10 L 100 10"/>'
                   '<path d="M 0 10 C 30 0 70 20 100 10" fill="none" stroke="#000" '
                   'stroke-dasharray="0.0001 0.0001"/></svg>')
    doc = copy.deepcopy(BAR)
    doc["strokes"] = {"d": {"svg": str(svg)}}
    doc["items"][0]["stroke"] = "d"
    with pytest.raises(InputError, match="stroke-dasharray.*at most 200,000"):
        skeletal.load(doc, name="doc.json")


def test_text_past_its_cap(tmp_path):
    svg = tmp_path / "text.svg"
    svg.write_text('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 20">'
                   '<path id="backbone" d="M 0 10 L 100 10"/>'
                   f'<text x="0" y="10" font-size="1">{"W" * 100_001}</text></svg>')
    doc = copy.deepcopy(BAR)
    doc["strokes"] = {"t": {"svg": str(svg)}}
    doc["items"][0]["stroke"] = "t"
    with pytest.raises(InputError, match="100,000"):
        skeletal.load(doc, name="doc.json")


def test_a_png_canvas():
    doc = skeletal.load(example("shear.json"), name="doc.json")
    with pytest.raises(LimitError, match="doc.json: /canvas"):
        skeletal.render_bytes(doc, ".png", scale=1000)


def test_frames_of_an_animation_past_their_cap(tmp_path):
    doc = example("gallery/fig16_animation_sequence.json")
    if "timeline" not in doc:
        doc = json.loads((EXAMPLES / "gallery" / "animations" / "fig15_cube_turning.json")
                         .read_text())
    doc["timeline"]["duration"] = 1e6
    with pytest.raises(InputError, match="frames"):
        skeletal.load(doc, name="doc.json")


def test_a_huge_blur_costs_no_more_than_its_canvas(tmp_path):
    """Skia's blur works on the layer's pixels, clipped to the canvas (which is charged):
    a deviation of 1e8 units draws at once."""
    svg = tmp_path / "blur.svg"
    svg.write_text('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 20"><defs>'
                   '<filter id="f"><feGaussianBlur stdDeviation="1e8"/></filter></defs>'
                   '<path id="backbone" d="M 0 10 L 100 10"/>'
                   '<rect width="100" height="10" y="5" fill="#000" filter="url(#f)"/></svg>')
    app = skeletal.Application(skeletal.load_stroke(svg), "M 0 50 L 200 50", width=20)
    png = skeletal.render_bytes(skeletal.apply(app), ".png")
    assert png.startswith(b"\x89PNG")


def test_maps_of_a_chaos_game():
    """Hundreds of self-applications (a fuzzed list item repeated): charged per map before
    any map is prepared."""
    doc = example("circle_ifs.json")
    flesh = doc["strokes"]["circle"]["flesh"]
    first = next(s for s in flesh if s["type"] == "application")
    flesh.extend([first] * 600)
    _refused(doc, "/items/0", "self-applications as chaos-game maps")
