"""``skeletal apply`` brush options (DESIGN §8) and its "did you mean" hints."""

from __future__ import annotations

import json

import pytest

from skeletal.cli import main


def geometry(path):
    return json.loads(path.read_text())["shapes"]


def test_tile_flip_tint_options(tmp_path):
    out = tmp_path / "chain.json"
    assert main(["apply", "library:chain", "--path", "M 0 0 L 700 0", "--width", "20",
                 "--mode", "tile", "--flip", "across", "--tint", "#aa3300",
                 "-o", str(out)]) == 0
    tiled = geometry(out)
    assert main(["apply", "library:chain", "--path", "M 0 0 L 700 0", "--width", "20",
                 "--mode", "stretch", "-o", str(out)]) == 0
    assert len(tiled) > len(geometry(out))
    fills = {s["fill"] for s in tiled if s.get("fill")}
    assert fills and all(f.startswith("#") for f in fills)


def test_tiles_from_the_library(tmp_path):
    out = tmp_path / "t.svg"
    assert main(["apply", "library:rope", "--path", "M 0 0 L 300 0 L 300 200", "--mode", "tile",
                 "--corner-tile", "library:dotted-trail", "--spacing", "0.1",
                 "-o", str(out)]) == 0
    assert out.read_text().startswith("<")


@pytest.mark.parametrize("argv, message", [
    (["apply", "rope"], 'rope: no such file; did you mean "library:rope"?'),
    (["apply", "library:rop"], 'did you mean "library:rope"?'),
    (["apply", "library:rope", "--flip", "acros"], 'did you mean "across"?'),
    (["apply", "library:rope", "--mode", "tiles"], 'did you mean "tile"?'),
    (["apply", "library:rope", "--tint", "bleu"], "tint must be a CSS colour"),
    (["apply", "library:rope", "--spacing", "-2"], "expected a number ≥ 0"),
    (["apply", "library:rope", "--end-tile", "library:nope"], "--end-tile library:nope"),
])
def test_errors_are_one_line_with_a_hint(argv, message, tmp_path, capsys):
    out = tmp_path / "x.png"
    assert main(argv + ["--path", "M 0 0 L 100 0", "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err, err
    assert not out.exists()
