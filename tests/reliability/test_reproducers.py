"""Hostile inputs found by fuzzing (issue: reliability under hostile input), each kept.

Every case runs the command line in a child process (a crash of the compiled
kernel would otherwise take the test run down) and must end in a clean
refusal: exit 2, one line naming the file and the place, no output file.
"""

from __future__ import annotations

import copy
import os
import stat

import numpy as np
import pytest

from tests.reliability.helpers import EXAMPLES, example, run_cli, write_doc

HUGE = int("9" * 300)  # a 300-digit integer


def _refused(tmp_path, doc, *fragments, output="out.svg", extra=()):
    path = write_doc(tmp_path / "doc.json", doc)
    out = tmp_path / output
    outcome = run_cli(["render", path, "-o", out, *extra], out)
    assert outcome.kind == "refused", str(outcome)
    assert str(path) in outcome.err, outcome.err
    for fragment in fragments:
        assert fragment in outcome.err, outcome.err
    return outcome


# -- magnitudes -------------------------------------------------------------------


def _many_points(n=400):
    """A polygon of ``n`` points (enough for the compiled kernel) along the bar."""
    xs = np.linspace(0, 100, n // 2)
    return [[float(x), -3.0] for x in xs] + [[float(x), 3.0] for x in xs[::-1]]


def test_huge_flesh_coordinate_with_reference_points(tmp_path):
    doc = example("reference_points.json")
    flesh = doc["strokes"]["marked"]["flesh"][0]
    flesh["points"] = _many_points()
    flesh["points"][1][0] = 18446744073709551616
    _refused(tmp_path, doc, "/strokes/marked/flesh/0/points/1/0", "magnitude at most 1e+09")


def test_tiny_thickness_of_an_image_stroke(tmp_path):
    doc = example("image_flesh.json")
    doc["strokes"]["ribbon"]["thickness"] = 1e-300
    for item in [doc["strokes"]["ribbon"]["flesh"][0], doc["items"][-1]]:
        item["href"] = str(EXAMPLES / "image_flesh.png")
    _refused(tmp_path, doc, "/strokes/ribbon/thickness", "at least 1e-09")


@pytest.mark.parametrize("place", [
    ("canvas", "width"), ("items", 0, "width"), ("items", 0, "shear"),
    ("strokes", "bar", "thickness"), ("strokes", "bar", "backbone", 1, 0),
    ("strokes", "bar", "flesh", 0, "points", 2, 1), ("items", 0, "tolerance"),
])
def test_a_300_digit_integer_in_a_number_field(tmp_path, place):
    doc = {"skeletal": 1, "canvas": {"width": 200, "height": 100},
           "strokes": {"bar": {"backbone": [[0, 0], [100, 0]], "thickness": 10, "flesh": [
               {"type": "polygon", "points": [[0, -5], [100, -5], [100, 5], [0, 5]]}]}},
           "items": [{"type": "application", "stroke": "bar", "path": "M 10 50 L 190 50",
                      "width": 20, "shear": 0, "tolerance": 0.05}]}
    target = doc
    for key in place[:-1]:
        target = target[key]
    target[place[-1]] = HUGE
    pointer = "/" + "/".join(map(str, place))
    _refused(tmp_path, doc, pointer, "300 digits")


def test_an_integer_past_python_conversion_limit(tmp_path):
    path = tmp_path / "doc.json"
    path.write_text('{"skeletal": 1, "canvas": {"width": ' + "9" * 5000 + ', "height": 10}}')
    outcome = run_cli(["render", path, "-o", tmp_path / "out.svg"], tmp_path / "out.svg")
    assert outcome.kind == "refused", str(outcome)
    assert "/canvas/width" in outcome.err and "5000 digits" in outcome.err


@pytest.mark.parametrize("output", ["out.json", "out.svg", "out.png"])
def test_an_image_at_1e308(tmp_path, output):
    doc = {"skeletal": 1, "canvas": {"width": 100, "height": 100},
           "items": [{"type": "image", "href": str(EXAMPLES / "image_flesh.png"),
                      "x": 1e308, "y": 0, "width": 1e308, "height": 10}]}
    _refused(tmp_path, doc, "/items/0/x", "/items/0/width", output=output)


def test_a_keyframed_stroke_with_an_int64_minimum(tmp_path):
    doc = example("head_turn.json")
    doc["strokes"]["head"]["flesh"][0]["points"][0][0] = -9223372036854775808
    _refused(tmp_path, doc, "/strokes/head/flesh/0/points/0/0", "a negative integer")


@pytest.mark.parametrize("output", ["out.svg", "out.png", "out.json", "out.pdf"])
def test_a_canvas_of_1e308(tmp_path, output):
    doc = example("shear.json")
    doc["canvas"]["width"] = 1e308
    outcome = _refused(tmp_path, doc, "/canvas/width", output=output)
    assert "warning" not in outcome.err


def test_path_data_past_the_magnitude_bound(tmp_path):
    doc = example("shear.json")
    doc["items"][0]["path"] = "M 0 0 L 1e12 0"
    _refused(tmp_path, doc, "/items/0/path", "magnitude")


# -- the work budget -----------------------------------------------------------------

#: Peak memory a refused blow-up may reach (the interpreter with numpy, numba and
#: skia loaded takes ~70 MB; the default budget is 1 GB).
CHEAP = 700 * 2**20


def _budget_refused(tmp_path, doc, *fragments, extra=()):
    outcome = _refused(tmp_path, doc, "--limit", *fragments, extra=extra)
    assert outcome.peak_bytes < CHEAP, str(outcome)
    return outcome


def test_ten_thousand_copies_of_an_expand_item(tmp_path):
    doc = example("tree.json")
    doc["items"] = doc["items"][:1] * 10_000
    # a quarter of the default budget: refused after a few items rather than sixteen
    _budget_refused(tmp_path, doc, "/items/", "of 256.0 MB", extra=["--limit", "256M"])


def test_a_tiny_backbone_applying_itself(tmp_path):
    doc = {"skeletal": 1, "canvas": {"width": 100, "height": 100},
           "strokes": {"s": {"backbone": [[0, 0], [1e-9, 0]], "recursion": {"mode": "expand"},
                             "flesh": [
                                 {"type": "application", "stroke": "s", "path": "M 0 0 L 1e-9 0"},
                                 {"type": "application", "stroke": "s",
                                  "path": "M 0 0 L 0 1e-9"},
                                 {"type": "polygon",
                                  "points": [[0, 0], [1e-9, 0], [1e-9, 1e-9]]}]}},
           "items": [{"type": "application", "stroke": "s", "path": "M 0 0 L 100 100",
                      "width": 50}]}
    path = write_doc(tmp_path / "doc.json", doc)
    for mode in ("expand", "ifs"):
        doc["strokes"]["s"]["recursion"] = {"mode": mode}
        out = tmp_path / "out.svg"
        outcome = run_cli(["render", write_doc(path, doc), "-o", out], out)
        assert outcome.kind in ("ok", "refused") and outcome.peak_bytes < CHEAP, str(outcome)


def test_a_tiny_tolerance_on_the_ribbon_figure(tmp_path):
    doc = example("gallery/fig03_ribbon.json")
    _budget_refused(tmp_path, doc, "/items/0", "tolerance", extra=["--tolerance", "1e-6"])


def test_ten_million_ifs_points_in_three_items(tmp_path):
    doc = example("circle_ifs.json")
    doc["strokes"]["circle"]["recursion"]["points"] = 10_000_000
    _budget_refused(tmp_path, doc, "/items/0", "recursion/points")


def test_limit_sets_the_budget(tmp_path):
    path = write_doc(tmp_path / "doc.json", example("joints.json"))
    out = tmp_path / "out.svg"
    small = run_cli(["render", path, "-o", out, "--limit", "100k"], out)
    assert small.kind == "refused" and "of 100.0 kB" in small.err and "/items/" in small.err, \
        str(small)
    assert run_cli(["render", path, "-o", out, "--limit", "3G"], out).kind == "ok"
    other = tmp_path / "other.svg"
    bad = run_cli(["render", path, "-o", other, "--limit", "lots"], other)
    assert bad.kind == "refused" and "--limit" in bad.err, str(bad)


def test_the_api_takes_a_limit(tmp_path):
    import skeletal
    from skeletal.errors import LimitError

    doc = skeletal.load(EXAMPLES / "joints.json")
    with pytest.raises(LimitError, match="joints.json: /items/"):
        skeletal.render_bytes(doc, ".svg", limit="100k")
    assert skeletal.render_bytes(doc, ".svg", limit=3 * 2**30).startswith(b"<")


# -- input files ------------------------------------------------------------------


def _special_files(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    folder = tmp_path / "folder.svg"
    folder.mkdir()
    return {"FIFO": fifo, "device": "/dev/zero", "random device": "/dev/urandom",
            "directory": folder}


@pytest.mark.parametrize("kind", ["FIFO", "device", "random device", "directory"])
def test_special_files_named_by_svg_or_href_are_refused(tmp_path, kind):
    name = str(_special_files(tmp_path)[kind])
    doc = {"skeletal": 1, "canvas": {"width": 100, "height": 100},
           "strokes": {"s": {"svg": name}},
           "items": [{"type": "image", "href": name, "x": 0, "y": 0, "width": 10,
                      "height": 10}]}
    outcome = _refused(tmp_path, doc, "/strokes/s", "/items/0/href", name, "regular")
    assert outcome.peak_bytes < CHEAP


@pytest.mark.parametrize("kind", ["FIFO", "device", "directory"])
def test_special_files_as_the_document_are_refused(tmp_path, kind):
    name = _special_files(tmp_path)[kind]
    out = tmp_path / "out.svg"
    outcome = run_cli(["render", name, "-o", out], out, timeout=20)
    assert outcome.kind == "refused", str(outcome)
    assert str(name) in outcome.err and "regular" in outcome.err


def test_an_oversized_json_file_is_refused_before_reading(tmp_path):
    from skeletal.io.files import MAX_FILE_BYTES

    path = tmp_path / "big.json"
    with open(path, "wb") as fh:
        fh.truncate(MAX_FILE_BYTES["JSON"] + 1)  # sparse: no disk used
    out = tmp_path / "out.svg"
    outcome = run_cli(["render", path, "-o", out], out)
    assert outcome.kind == "refused" and "at most 64 MB" in outcome.err, str(outcome)
    assert outcome.peak_bytes < CHEAP
    assert stat.S_ISREG(os.stat(path).st_mode)


# -- messages name the file and the place --------------------------------------------


def test_a_png_too_large_names_the_file_and_the_canvas(tmp_path):
    doc = example("shear.json")
    _refused(tmp_path, doc, "/canvas", extra=["--scale", "1000"], output="out.png")


def test_apply_names_the_option(tmp_path):
    out = tmp_path / "out.svg"
    outcome = run_cli(["apply", "library:ribbon", "--path", "M 0 0 L 1e300 0", "-o", out], out)
    assert outcome.kind == "refused" and "--path" in outcome.err, str(outcome)


def test_unchanged_examples_still_render(tmp_path):
    doc = copy.deepcopy(example("joints.json"))
    path = write_doc(tmp_path / "doc.json", doc)
    out = tmp_path / "out.svg"
    assert run_cli(["render", path, "-o", out], out).kind == "ok"
