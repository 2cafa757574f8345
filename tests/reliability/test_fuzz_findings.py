"""Inputs the long fuzz campaign (``python -m tests.fuzz.campaign``) found failing, each kept
as a regression test: every one must end in a clean refusal that names its place."""

from __future__ import annotations

from tests.fuzz.guard import render_svg_stroke, run_case

#: An SVG definition whose flesh collapses under ``scale(0)`` and whose bent result
#: has non-finite coordinates: refused, but without a place, through ``apply``.
COLLAPSED = ('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 0.1 0.1">'
             '<line id="backbone" x1="7" y1="-1e-300" x2="71.6188" y2="1"/>'
             '<rect x="-1e+09" y="1.84467e+19" width="0.131404" height="1e+300" rx="1.1" '
             'transform="scale(0)"/><g data-anchor="1e308,0"><rect width="196.498" '
             'height="1e+09"/></g></svg>')


def test_a_refusal_in_apply_names_the_stroke(tmp_path):
    outcome, detail = run_case(render_svg_stroke(COLLAPSED, tmp_path), ".svg")
    assert outcome == "refused", detail
    assert detail.startswith("apply(stroke): "), detail



def test_round_caps_far_wider_than_the_tolerance():
    """``IndexError: index -9223372036854775806`` (and ``…802`` with a join): where
    ``tolerance / half width`` fell below float64 rounding, the chord angle of the round
    parts became 0, their point counts infinite, cast to int64 as its minimum, and two
    such counts wrapped to a small array indexed by huge negative offsets."""
    import pytest

    from skeletal.errors import LimitError
    from skeletal.geometry.outline import stroke_outline

    for points in ([[0, 0], [1, 0]], [[0, 0], [1, 0], [1, 1]]):
        with pytest.raises(LimitError, match="outlining a stroke of width 1e\\+09"):
            stroke_outline(points, False, 1e9, "round", "round", 4.0, 1e-9)


def test_an_infinite_opacity_in_svg(tmp_path):
    """``OverflowError: cannot convert float infinity to integer`` inside svgelements
    (``fill-opacity`` of ``1e309`` reads as infinity)."""
    text = ('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 20">'
            '<path id="backbone" d="M 0 10 L 100 10"/>'
            '<rect width="50" height="5" style="fill:#c0392b;fill-opacity:1e309"/></svg>')
    outcome, detail = run_case(render_svg_stroke(text, tmp_path), ".svg")
    assert outcome in ("refused", "valid"), detail
    if outcome == "refused":
        assert "stroke.svg: " in detail, detail
