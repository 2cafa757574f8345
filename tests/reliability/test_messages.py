"""Refusals name the file and the place: a JSON pointer in documents, the element (its id,
Inkscape label, or its tag and number) in SVG files."""

from __future__ import annotations

from tests.reliability.helpers import run_cli

SVG = ('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 20">'
       '<path id="backbone" d="M 0 10 L 100 10"/>{}</svg>')


def _apply(tmp_path, body):
    svg = tmp_path / "stroke.svg"
    svg.write_text(SVG.format(body))
    out = tmp_path / "out.svg"
    outcome = run_cli(["apply", svg, "--path", "M 0 0 L 100 0", "-o", out], out)
    assert outcome.kind == "refused", str(outcome)
    assert outcome.err.startswith(f"skeletal: error: {svg}: "), outcome.err
    return outcome.err


def test_a_flesh_element_past_the_bound_is_named_by_its_id(tmp_path):
    err = _apply(tmp_path, '<path id="wing" d="M 10 10 L 1e12 10"/>')
    assert "element 'wing': " in err and "magnitude" in err


def test_an_element_without_an_id_is_named_by_its_tag_and_number(tmp_path):
    err = _apply(tmp_path, '<rect width="5" height="5"/><path d="M 10 10 L 1e12 10"/>')
    assert "element <path> number " in err, err
