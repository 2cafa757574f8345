"""Hostile numeric parameters are refused before their memory is spent (DESIGN §9).

Each case runs the command line in a fresh child process, with the compiled loops
and without them (``SKELETAL_NO_JIT``), and must end in a clean refusal — exit 2,
one line naming the file and the place, no output file — with the child's peak
resident memory (``getrusage(RUSAGE_CHILDREN)``) far below the 1 GB budget: the
work was estimated and refused before it was allocated. A process that only
imports numpy and the package peaks at about 35 MB; with numba loaded, about
100 MB.
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.reliability.helpers import run_cli, write_doc

MB = 1 << 20


def bench_document(tolerance: float) -> dict:
    """bench/bench_pipeline.py's document (three wavy bands of 3,000 vertices in all,
    along 20 Béziers and 10 corners, round joints) at ``tolerance``."""
    x = np.linspace(0, 100, 500)
    flesh = []
    for k, y0 in enumerate((-6.0, 0.0, 6.0)):
        top = np.column_stack([x, y0 - 2 + 1.5 * np.sin(x / 4 + k)])
        bot = np.column_stack([x[::-1], y0 + 2 + 1.5 * np.sin(x[::-1] / 5 + k)])
        pts = np.vstack([top, bot])
        flesh.append({"type": "path", "fill": "#36c",
                      "d": "M" + " L".join(f"{a:.4f} {b:.4f}" for a, b in pts) + " Z"})
    parts, at = ["M0 0"], 0.0
    rng = np.random.default_rng(1)
    for i in range(20):
        at += 60
        y1, y2, y3 = rng.uniform(-60, 60, 3)
        parts.append(f"C {at - 40} {y1} {at - 20} {y2} {at} {y3}")
        if i % 2 == 1:
            parts.append(f"L {at + 10} {y3 + rng.choice([-40, 40])}")
            at += 10
    return {"skeletal": 1, "canvas": {"width": 1400, "height": 300},
            "strokes": {"bands": {"backbone": [[0, 0], [100, 0]], "thickness": 20,
                                  "flesh": flesh}},
            "items": [{"type": "application", "stroke": "bands", "path": " ".join(parts),
                       "width": 24, "joint": "round", "tolerance": tolerance}]}


def refused(tmp_path, doc, place, fragment, bound_mb, no_jit, output="out.svg", extra=()):
    """Run ``skeletal render`` on ``doc``: a clean refusal at ``place`` mentioning
    ``fragment``, its child peaking below ``bound_mb`` megabytes."""
    path = write_doc(tmp_path / "doc.json", doc)
    out = tmp_path / output
    outcome = run_cli(["render", path, "-o", out, *extra], out, no_jit=no_jit)
    assert outcome.kind == "refused", str(outcome)
    assert f"{path}: {place}" in outcome.err, outcome.err
    assert fragment in outcome.err, outcome.err
    assert not out.exists()
    assert outcome.peak_bytes < bound_mb * MB, str(outcome)
    return outcome


JIT = pytest.mark.parametrize("no_jit", [False, True], ids=["compiled", "numpy"])


@JIT
def test_the_path_flattened_at_the_smallest_tolerance(tmp_path, no_jit):
    """8 million path points (some 1.9 GB framed) refused before any is made."""
    refused(tmp_path, bench_document(1e-9), "/items/0: tolerance",
            "flattening to tolerance 5e-10", 150, no_jit)


@JIT
def test_edges_split_at_the_vertices_of_a_fine_path(tmp_path, no_jit):
    """The path (460,000 points, 110 MB charged) fits; splitting the flesh at its vertices
    (2.8 million pieces) is refused before the pieces are made."""
    # with the compiled loops and a cold numba cache the child also compiles them
    refused(tmp_path, bench_document(3e-7), "/items/0: tolerance",
            "splitting edges at the path's vertices", 400 if no_jit else 700, no_jit)


def test_stroked_shape_whose_edges_all_cross_renders_unmerged(tmp_path):
    """A 3,000-vertex star polygon drawn with its stroke outlined: every long edge crosses
    most others (millions of crossings), which the outline merge would spend hours on;
    it is drawn unmerged instead: exit 0 and a whole SVG."""
    n = 3000
    a = 2 * np.pi * ((np.arange(n) * (n // 2 - 1)) % n) / n
    pts = np.round(np.c_[100 * np.cos(a), 100 * np.sin(a)], 6).tolist()
    doc = {"skeletal": 1, "canvas": {"width": 220, "height": 220},
           "items": [{"type": "polygon", "points": pts, "fill": "none", "stroke": "#000",
                      "stroke_width": 0.5}]}
    out = tmp_path / "star.svg"
    r = run_cli(["render", write_doc(tmp_path / "star.json", doc), "-o", out], out)
    assert r.kind == "ok", r
    assert out.read_text().rstrip().endswith("</svg>")
