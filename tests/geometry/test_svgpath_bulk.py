"""The bulk path-data reader agrees with the command-by-command reader, bit for bit and error
for error, on every path of the project's corpus and on generated data."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from skeletal.errors import PathDataError
from skeletal.geometry import svgpath, svgpath_tokens
from skeletal.geometry.svgpath import parse_path
from skeletal.geometry.svgpath_scan import parse_path_scanned
from skeletal.geometry.svgpath_tokens import tokenise
from tests.compiled_loops import numpy_and_compiled

from .test_svgpath import MALFORMED, REAL_WORLD

ROOT = Path(__file__).resolve().parents[2]


#: Every test runs with the numpy number reader and with the compiled one (if installed),
#: each with and without the compiled whole-path reader in front of it.
number_reader = numpy_and_compiled(svgpath_tokens)
path_reader = numpy_and_compiled(svgpath)


def _json_paths(value, out):
    if isinstance(value, dict):
        for key, v in value.items():
            if key in ("d", "path") and isinstance(v, str):
                out.append(v)
            else:
                _json_paths(v, out)
    elif isinstance(value, list):
        for v in value:
            _json_paths(v, out)


def _corpus() -> list[str]:
    """Path data of the test data, the examples and the library's SVG strokes."""
    found = list(REAL_WORLD)
    folders = [ROOT / "tests" / "data", ROOT / "examples", ROOT / "src" / "skeletal" / "library"]
    for folder in folders:
        for svg in sorted(folder.rglob("*.svg")):
            for el in ET.parse(svg).getroot().iter():
                if el.tag.rsplit("}", 1)[-1] == "path" and el.get("d"):
                    found.append(el.get("d"))
        for doc in sorted(folder.rglob("*.json")):
            _json_paths(json.loads(doc.read_text()), found)
    return found


CORPUS = _corpus()


def _outcome(fn, d):
    try:
        return fn(d, where="/d")
    except PathDataError as e:
        return ("error", str(e), e.position)


def _assert_same(d):
    ours, ref = _outcome(parse_path, d), _outcome(parse_path_scanned, d)
    if isinstance(ref, tuple) and ref[0] == "error":
        assert ours == ref
        return
    assert not (isinstance(ours, tuple) and ours and ours[0] == "error"), ours
    assert len(ours) == len(ref)
    for a, b in zip(ours, ref, strict=True):
        assert a.closed == b.closed
        # bit for bit: the same doubles, the same segment kinds
        assert a.start.tobytes() == b.start.tobytes()
        assert a.kinds.tobytes() == b.kinds.tobytes()
        assert a.ctrl.tobytes() == b.ctrl.tobytes()


def test_corpus_is_large_and_read_in_bulk():
    assert len(CORPUS) > 300
    bulk = sum(tokenise(d) is not None for d in CORPUS)
    assert bulk >= 0.95 * len(CORPUS)  # only packed arc flags go command by command


def test_corpus_is_read_in_one_compiled_pass(path_reader):
    if path_reader == "numpy":
        pytest.skip("the compiled reader's coverage")
    from skeletal.geometry.svgpath_jit import read_path

    assert sum(read_path(d) is not None for d in CORPUS) >= 0.99 * len(CORPUS)


def test_dense_data_is_read_compiled_and_agrees(path_reader):
    """Commands every 2.5 bytes take the compiled reader's second, larger room."""
    d = "M0 0" + "h1v-1" * 2000 + "zzz"
    _assert_same(d)
    if path_reader == "compiled":
        from skeletal.geometry.svgpath_jit import read_path

        assert read_path(d) is not None


@pytest.mark.parametrize("d", CORPUS)
def test_corpus_agrees(d):
    _assert_same(d)


@pytest.mark.parametrize(("d", "pos"), MALFORMED)
def test_same_errors(d, pos):
    _assert_same(d)


@pytest.mark.parametrize("d", [
    "M0 0L1e 2", "M0 0 1e5e5", "M0 0L1..5 2", "M0 0L.e5 1", "M0 0L-e5 1", "M0 0L+-1 2",
    "M0 0L1 2,", "M0 0,L1 2", "M0 0 z 1 2", "M0 0 Z,", "m0 0 l1\u00a02", "M0 0 Lé 2",
    "M0 0 a1 1 0 11 10 20", "M0 0 a1 1 0 1.5 1 2", "M1e400 0", "M0 0 L1e-400 2",
    "M0 0 L" + "1" * 40 + " 2", "M0 0 L0." + "3" * 30 + " 2", "M1e308 0 l1e308 0",
])
def test_edge_cases_agree(d):
    _assert_same(d)


_SEPARATORS = st.sampled_from([" ", ",", " , ", "\n", "", "\t "])


@st.composite
def _numbers(draw):
    value = draw(st.floats(-1e6, 1e6, allow_nan=False) | st.integers(-10**6, 10**6))
    text = draw(st.sampled_from(["{!r}", "{:.3f}", "{:.0f}", "{:e}", "{:.2E}", "{:g}"])).format(
        float(value) if not isinstance(value, int) else value)
    if draw(st.booleans()):
        text = text.replace("0.", ".", 1)
    return text


@st.composite
def _path_data(draw):
    parts = [draw(st.sampled_from(["M", "m", " M ", "m\n"]))]
    arity = {"M": 2, "L": 2, "H": 1, "V": 1, "C": 6, "S": 4, "Q": 4, "T": 2, "A": 7, "Z": 0}
    first = True
    for _ in range(draw(st.integers(1, 10))):
        cmd = "M" if first else draw(st.sampled_from(list("MmLlHhVvCcSsQqTtAaZz")))
        if not first:
            parts.append(cmd)
        first = False
        for _ in range(0 if cmd in "Zz" else draw(st.integers(1, 3))):
            for k in range(arity[cmd.upper()]):
                parts.append(draw(_SEPARATORS))
                if cmd in "Aa" and k in (3, 4):
                    parts.append(draw(st.sampled_from(["0", "1"])))
                else:
                    parts.append(draw(_numbers()))
        if draw(st.integers(0, 9)) == 0:  # an occasional slip: a missing or extra argument
            parts.append(draw(st.sampled_from([" 5", ",", " x", "e", ".", "-"])))
    return "".join(parts)


@settings(max_examples=150, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(_path_data())
def test_generated_paths_agree(d):
    _assert_same(d)


@settings(max_examples=200, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(_numbers(), min_size=1, max_size=30))
def test_numbers_are_the_doubles_float_reads(texts):
    texts = texts + texts[:1] * (len(texts) % 2)  # pairs for the moveto
    tokens = tokenise("M" + " ".join(texts))
    assert tokens is not None
    expected = np.array([float(t) for t in texts])
    assert tokens.numbers.tobytes() == expected.tobytes()
