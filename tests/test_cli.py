"""The ``skeletal`` command: success writes one file; any bad input is one line and exit 2."""

import copy
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from skeletal import api
from skeletal.cli import main
from skeletal.errors import InputError
from tests.pixels import decode_png, ink

ROOT = Path(__file__).parent.parent
EXAMPLE = ROOT / "examples" / "joints.json"

BAR = {"type": "polygon", "points": [[0, -5], [100, -5], [100, 5], [0, 5]]}
STROKE = {"backbone": [[0, 0], [100, 0]], "flesh": [BAR]}
DOC = {
    "skeletal": 1,
    "canvas": {"width": 200, "height": 100},
    "strokes": {"bar": STROKE},
    "items": [{"type": "application", "stroke": "bar", "path": "M 10 50 L 190 50", "width": 20}],
}


def doc_with(change) -> dict:
    doc = copy.deepcopy(DOC)
    change(doc)
    return doc


def stroke(doc):
    return doc["strokes"]["bar"]


def item(doc):
    return doc["items"][0]


def run(capsys, *argv) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_line_error(code: int, err: str, *fragments: str) -> None:
    assert code == 2
    assert err.endswith("\n") and err.count("\n") == 1, err
    assert err.startswith("skeletal: error: ")
    assert "Traceback" not in err
    for fragment in fragments:
        assert fragment in err, (fragment, err)


# -- success ----------------------------------------------------------------------


@pytest.mark.parametrize("fmt", [".svg", ".png", ".json", ".pdf"])
def test_render(capsys, tmp_path, fmt):
    out = tmp_path / f"joints{fmt}"
    code, stdout, err = run(capsys, "render", EXAMPLE, "-o", out, "--tolerance", "0.1")
    assert (code, err) == (0, "")
    assert out.stat().st_size > 100


def test_render_options(capsys, tmp_path):
    out = tmp_path / "a.svg"
    assert run(capsys, "render", EXAMPLE, "-o", out, "--no-fit", "--scale", "2")[0] == 0
    assert " C" not in out.read_text() and "C" not in out.read_text().split("<path", 1)[1][:200]


def test_apply_definition_file(capsys, tmp_path):
    definition = tmp_path / "bar.json"
    definition.write_text(json.dumps(STROKE))
    out = tmp_path / "bar.svg"
    code, _, err = run(capsys, "apply", definition, "--path", "M 0 0 C 100 -50 200 50 300 0",
                       "--width", "30", "--shear", "10", "--style", "ribbon", "--joint",
                       "round", "--mitre-limit", "2", "-o", out)
    assert (code, err) == (0, "")
    text = out.read_text()
    width = float(text.split('width="')[1].split('"')[0])
    assert 300 < width < 400  # the result's bounds plus a margin


def test_apply_document_stroke(capsys, tmp_path):
    two = copy.deepcopy(DOC)
    two["strokes"]["other"] = STROKE
    (tmp_path / "one.json").write_text(json.dumps(DOC))
    (tmp_path / "two.json").write_text(json.dumps(two))
    out = tmp_path / "out.png"
    assert run(capsys, "apply", tmp_path / "one.json", "--path", "M 0 0 L 50 50", "-o", out) \
        == (0, "", "")
    assert out.exists()
    out.unlink()
    assert run(capsys, "apply", tmp_path / "two.json", "--stroke", "other", "--path",
               "M 0 0 L 50 50", "-o", out)[0] == 0
    assert out.exists()
    out.unlink()
    code, _, err = run(capsys, "apply", tmp_path / "two.json", "--path", "M 0 0 L 5 5",
                       "-o", out)
    assert_one_line_error(code, err, "exactly one stroke", '"bar", "other"')
    assert not out.exists()


# -- bad input: exit 2, one line, no output ------------------------------------------

BAD_DOCUMENTS = {
    "empty flesh": (lambda d: stroke(d).update(flesh=[]), "/strokes/bar/flesh"),
    "zero-length backbone": (lambda d: stroke(d).update(backbone=[[1, 1], [1, 1]]),
                             "/strokes/bar/backbone: expected two different points"),
    "zero thickness": (lambda d: stroke(d).update(thickness=0),
                       "/strokes/bar/thickness: expected a positive number, got 0"),
    "one-point path": (lambda d: item(d).update(path={"points": [[0, 0]]}),
                       "/items/0/path/points: expected at least 2 points, got 1"),
    "unknown joint": (lambda d: item(d).update(joint="sharp"), "/items/0/joint"),
    "unknown style": (lambda d: item(d).update(style="flat"), "/items/0/style"),
    "malformed path data": (lambda d: item(d).update(path="M 0 0 L"), "/items/0/path"),
    "unordered reference points": (
        lambda d: item(d).update(reference_points=[[0.5, 0.5], [0.2, 0.6]]),
        "/items/0/reference_points/1/0"),
    "unknown stroke": (lambda d: item(d).update(stroke="nope"),
                       '/items/0/stroke: unknown stroke "nope"'),
    "unknown key": (lambda d: d.update(extra=True), "/extra: unknown key"),
    "anchor cycle": (lambda d: stroke(d).update(anchors={"a": {"at": 0, "parent": "b"},
                                                         "b": {"at": 1, "parent": "a"}}),
                     "/strokes/bar/anchors/a/parent"),
    "unknown anchor": (lambda d: stroke(d)["flesh"][0].update(anchor="tip"),
                       '/strokes/bar/flesh/0/anchor: unknown anchor "tip"'),
    "keyframe topology": (
        lambda d: stroke(d).update(keyframes=[{"delta": 1, "flesh": [
            {"type": "polygon", "points": [[0, 0], [1, 0], [1, 1]]}]}]),
        "/strokes/bar/keyframes/0/flesh/0"),
    "several problems": (lambda d: (item(d).update(width="wide", joint="x"),
                                    d.update(skeletal=2)),
                         "3 problems: /skeletal: "),
}

BAD_TEXTS = {
    "NaN literal": (json.dumps(DOC).replace('"width": 20}', '"width": NaN}'),
                    "/items/0/width: expected a non-zero number, got NaN"),
    "Infinity literal": (json.dumps(DOC).replace("190", "Infinity").replace(
        '"M 10 50 L Infinity 50"', '{"points": [[10, 50], [Infinity, 50]]}'),
        "/items/0/path/points/1/0: expected a finite number, got Infinity"),
    "malformed JSON": ('{"skeletal": 1,\n "canvas": {"width": 10 "height": 5}}',
                       "invalid JSON at line 2, column 25: Expecting ',' delimiter"),
    "empty file": ("", "invalid JSON at line 1, column 1"),
}


def _bad_files(tmp_path) -> dict[str, tuple[Path, str]]:
    files = {}
    for name, (change, fragment) in BAD_DOCUMENTS.items():
        path = tmp_path / (name.replace(" ", "_") + ".json")
        path.write_text(json.dumps(doc_with(change)))
        files[name] = (path, fragment)
    for name, (text, fragment) in BAD_TEXTS.items():
        path = tmp_path / (name.replace(" ", "_") + ".json")
        path.write_text(text)
        files[name] = (path, fragment)
    return files


@pytest.mark.parametrize("name", list(BAD_DOCUMENTS) + list(BAD_TEXTS))
def test_render_bad_document(capsys, tmp_path, name):
    path, fragment = _bad_files(tmp_path)[name]
    out = tmp_path / "out.svg"
    code, stdout, err = run(capsys, "render", path, "-o", out)
    assert_one_line_error(code, err, str(path), fragment)
    assert stdout == ""
    assert not out.exists()


@pytest.mark.parametrize("argv, fragment", [
    (["render", "{tmp}/nowhere.json", "-o", "{tmp}/out.svg"],
     "nowhere.json: cannot read the JSON file: No such file"),
    (["render", str(EXAMPLE), "-o", "{tmp}/out.gif"], "expected an output name ending in"),
    (["render", str(EXAMPLE), "-o", "{tmp}/out.png", "--scale", "0"], "scale"),
    (["render", str(EXAMPLE), "-o", "{tmp}/out.svg", "--tolerance", "-1"], "tolerance"),
    (["render", str(EXAMPLE), "-o", "{tmp}/missing-folder/out.svg"], "No such file"),
    (["render", str(EXAMPLE)], "the following arguments are required: -o/--output"),
    (["draw", str(EXAMPLE)], "invalid choice: 'draw'"),
    (["apply", "{tmp}/bar.json", "--path", "M 0 0 L", "-o", "{tmp}/out.svg"],
     "--path: at character"),
    (["apply", "{tmp}/bar.json", "--path", "M 0 0", "-o", "{tmp}/out.svg"], "--path"),
    (["apply", "{tmp}/bar.json", "--path", "M 0 0 L 9 9", "--shear", "95", "-o",
      "{tmp}/out.svg"], "--shear: shear must be strictly between -90 and 90"),
    (["apply", "{tmp}/bar.json", "--path", "M 0 0 L 9 9", "--width", "0", "-o",
      "{tmp}/out.svg"], "--width"),
    (["apply", "{tmp}/bar.json", "--path", "M 0 0 L 9 9", "--width", "nan", "-o",
      "{tmp}/out.svg"], "--width"),
    (["apply", "{tmp}/bar.json", "--path", "M 0 0 L 9 9", "--mitre-limit", "0.5", "-o",
      "{tmp}/out.svg"], "--mitre-limit"),
    (["apply", "{tmp}/bar.json", "--path", "M 0 0 L 9 9", "--joint", "sharp", "-o",
      "{tmp}/out.svg"], "invalid choice: 'sharp'"),
    (["apply", "{tmp}/bad_stroke.json", "--path", "M 0 0 L 9 9", "-o", "{tmp}/out.svg"],
     "bad_stroke.json: /flesh: expected at least one item"),
    (["apply", "{tmp}/bar.json", "--path", "M 0 0 L 9 9", "--stroke", "x", "-o",
      "{tmp}/out.svg"], "unknown stroke \"x\""),
])
def test_bad_arguments(capsys, tmp_path, argv, fragment):
    (tmp_path / "bar.json").write_text(json.dumps(DOC))
    (tmp_path / "bad_stroke.json").write_text(json.dumps(dict(STROKE, flesh=[])))
    argv = [a.format(tmp=tmp_path) for a in argv]
    code, _, err = run(capsys, *argv)
    assert_one_line_error(code, err, fragment)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad_stroke.json", "bar.json"]


def test_help_exits_zero(capsys):
    assert main(["--help"]) == 0
    assert "render" in capsys.readouterr().out


# -- failures midway leave no file ------------------------------------------------------


def test_renderer_failure_writes_nothing(capsys, tmp_path, monkeypatch):
    def broken(*args, **kwargs):
        raise InputError("the renderer gave up", "picture")

    monkeypatch.setattr(api, "render_png", broken)
    out = tmp_path / "out.png"
    code, _, err = run(capsys, "render", EXAMPLE, "-o", out)
    assert_one_line_error(code, err, "picture: the renderer gave up")
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []


def test_failure_while_writing_keeps_the_old_file(capsys, tmp_path, monkeypatch):
    def chunks(*args, **kwargs):
        yield b"<?xml half"
        raise InputError("ran out of picture", "picture")

    monkeypatch.setattr(api, "render_bytes", chunks)
    out = tmp_path / "out.svg"
    out.write_text("old")
    code, _, err = run(capsys, "render", EXAMPLE, "-o", out)
    assert_one_line_error(code, err, "ran out of picture")
    assert out.read_text() == "old"
    assert list(tmp_path.iterdir()) == [out]


# -- as a program ---------------------------------------------------------------------


def _program(*argv, cwd=None):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    return subprocess.run([sys.executable, "-m", "skeletal", *map(str, argv)], cwd=cwd,
                          capture_output=True, text=True, env=env, timeout=60)


def test_program_success(tmp_path):
    out = tmp_path / "out.png"
    result = _program("render", EXAMPLE, "-o", out)
    assert (result.returncode, result.stderr) == (0, "")
    pixels = decode_png(out.read_bytes())
    assert pixels.shape[2] == 4 and ink(pixels).sum() > 100


def test_program_bad_inputs(tmp_path):
    files = _bad_files(tmp_path)
    out = tmp_path / "out.svg"
    for name in ("NaN literal", "malformed JSON", "unknown anchor"):
        path, fragment = files[name]
        result = _program("render", path, "-o", out)
        assert_one_line_error(result.returncode, result.stderr, fragment)
        assert result.stdout == ""
        assert not out.exists()
    result = _program("apply", files["empty flesh"][0], "--path", "M 0 0 L 5 5", "-o", out)
    assert_one_line_error(result.returncode, result.stderr, "/strokes/bar/flesh")
    assert not out.exists()


def test_missing_output_folder_names_the_output(capsys, tmp_path):
    out = tmp_path / "no" / "out.svg"
    code, _, err = run(capsys, "render", EXAMPLE, "-o", out)
    assert_one_line_error(code, err, f"{out}: No such file or directory")


# -- the demo ---------------------------------------------------------------------------


def test_demo_renders_examples(capsys, tmp_path):
    from skeletal import demo

    examples = tmp_path / "examples"
    examples.mkdir()
    (examples / "joints.json").write_text(EXAMPLE.read_text())
    assert demo.main([str(examples), str(tmp_path / "out")]) == 0
    printed = capsys.readouterr().out.split()
    assert printed == [str(tmp_path / "out" / "joints.svg"), str(tmp_path / "out" / "joints.png")]
    assert all(Path(p).stat().st_size > 100 for p in printed)


def test_demo_errors(capsys, tmp_path):
    from skeletal import demo

    (tmp_path / "bad.json").write_text("{")
    assert demo.main([str(tmp_path), str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("skeletal.demo: error: ") and "invalid JSON" in err
    assert demo.main([str(tmp_path / "empty"), str(tmp_path / "out")]) == 2
    assert "no example documents" in capsys.readouterr().err
    assert demo.main([]) == 2
