"""End-to-end benchmark: load a document dict, draw it, write SVG (the issue's case).

A ~3,000-vertex curved flesh (``bench_bend``'s three wavy bands, given as
SVG path data so that loading parses it) applied along a path of 20 cubic
Béziers and 10 corners, round joints, tolerance 0.05. Prints, from one run,
each step (``skeletal.load`` of the dict, also with the path readers' numpy
loops as a process without numba runs them, ``.picture()``, SVG bytes with
fitted cubics and with straight segments) beside a baseline measured in the
same run: ``json.loads(json.dumps(doc))`` of the same document (the least
any reader of it must do). ``.picture()`` is timed drawing the loaded document
again (its own evaluation keeps the flattened flesh and the framed
path), with a fresh evaluation (the path framed anew; the definitions' prepared
flesh is kept beside them) and loaded and drawn anew (new definitions:
everything flattened and framed), and drawn
again with refinement returning to Python for each halving round's mapping (the
path before refinement ran in one compiled call) and with every piece's midpoint
bent and tested (before refinement's chord bound) as those rows' baselines. The
default is one thread for numba (the target is per core); pass
``--threads N`` to change it.

Run as ``python bench/bench_pipeline.py``.
"""

from __future__ import annotations

import json
import os
import sys
from dataclasses import replace

import numpy as np
from bench_bend import best, flesh_3000, path_20_beziers_10_corners
from bench_inkscape import segments, written_error
from bench_reapply import without_chord_bound

import skeletal
from skeletal.api import evaluation, render_bytes
from skeletal.deform import refine
from skeletal.deform.apply import apply
from skeletal.geometry import fit, svgpath, svgpath_tokens


def document() -> dict:
    stroke = flesh_3000()
    flesh = []
    for shape in stroke.shapes:
        sp = shape.subpaths[0]
        pts = sp.nodes()[:-1]
        d = "M" + " L".join(f"{x:.4f} {y:.4f}" for x, y in pts) + " Z"
        flesh.append({"type": "path", "d": d, "fill": shape.style.fill})
    return {"skeletal": 1, "canvas": {"width": 1400, "height": 300},
            "strokes": {"bands": {"backbone": [[0, 0], [100, 0]], "thickness": 20,
                                  "flesh": flesh}},
            "items": [{"type": "application", "stroke": "bands",
                       "path": path_20_beziers_10_corners(), "width": 24, "joint": "round"}]}


def without_compiled_readers(fn):
    """``fn()`` with the path readers' compiled loops switched off (numpy only, as in a
    process that never loads numba)."""
    saved = svgpath._compiled, svgpath_tokens._compiled
    svgpath._compiled = svgpath_tokens._compiled = lambda: None
    try:
        return fn()
    finally:
        svgpath._compiled, svgpath_tokens._compiled = saved


def direct_picture(doc: dict):
    """The document's applications drawn with their flesh mapped directly to cubics."""
    loaded = skeletal.load(doc)
    return skeletal.Picture.concat([apply(replace(item, curves=True)) for item in loaded.items])


def without_fused_refinement(measure):
    """``measure()`` with refinement calling back into Python for each halving round's
    mapping (its compiled bookkeeping kept), as before the fused compiled call."""
    fused = refine._fused
    refine._fused = lambda: None
    try:
        return measure()
    finally:
        refine._fused = fused


def numpy_fitter(measure):
    """``measure()`` with the cubic fitter's numpy passes (the default is the compiled
    fitter where numba is installed)."""
    loops = fit._compiled
    fit._compiled = lambda: None
    try:
        return measure()
    finally:
        fit._compiled = loops


def main(threads: int = 1):
    try:
        import numba

        numba.set_num_threads(threads)
    except ImportError:
        pass
    doc = document()
    loaded = skeletal.load(doc)
    pic = loaded.picture()
    render_bytes(pic, ".svg")  # compile and warm up outside the timing
    vertices = sum(d["d"].count("L") + 1 for d in doc["strokes"]["bands"]["flesh"])
    rows = {
        "json round trip of the document (baseline)": best(lambda: json.loads(json.dumps(doc))),
        "load (dict -> Document)": best(lambda: skeletal.load(doc)),
        "load, path readers without numba": without_compiled_readers(
            lambda: best(lambda: skeletal.load(doc))),
        "picture (apply), drawn again": best(lambda: loaded.picture(), 20),
        "picture (apply), fresh evaluation": best(
            lambda: loaded.picture(evaluation=evaluation())),
        "load + picture, definitions new (flattened anew)": best(
            lambda: skeletal.load(doc).picture()),
        "picture (apply), drawn again, refinement mapping per round": without_fused_refinement(
            lambda: best(lambda: loaded.picture(), 20)),
        "picture (apply), drawn again, every midpoint bent and tested": without_chord_bound(
            lambda: best(lambda: loaded.picture(), 20)),
        "SVG, cubics fitted (default)": best(lambda: render_bytes(pic, ".svg")),
        "SVG, cubics fitted by the numpy passes": numpy_fitter(
            lambda: best(lambda: render_bytes(pic, ".svg"))),
        "SVG, straight segments": best(lambda: render_bytes(pic, ".svg", fit=False)),
        "geometry JSON": best(lambda: render_bytes(pic, ".json")),
    }
    rows["load + picture + SVG (end to end)"] = best(
        lambda: render_bytes(skeletal.load(doc).picture(), ".svg"))
    direct = direct_picture(doc)
    rows["picture, flesh mapped to cubics (load + apply)"] = best(lambda: direct_picture(doc))
    rows["SVG of the mapped cubics"] = best(lambda: render_bytes(direct, ".svg"))
    rows["load + picture + SVG, cubics mapped directly"] = best(
        lambda: render_bytes(direct_picture(doc), ".svg"))
    base = rows["json round trip of the document (baseline)"]
    print(f"load: {os.getloadavg()[0]:.1f} (1-minute average, {os.cpu_count()} cores)")
    print(f"End to end: {vertices:,}-vertex flesh along 20 Béziers + 10 corners, "
          f"{len(pic.coords):,} output vertices, {threads} thread(s):")
    for name, t in rows.items():
        print(f"  {name:54s} {t * 1e3:8.2f} ms  {t / base:7.1f}x baseline")
    fit_svg, direct_svg = render_bytes(pic, ".svg").decode(), render_bytes(direct, ".svg").decode()
    fit_nodes, direct_nodes = segments(fit_svg), segments(direct_svg)
    fit_err, direct_err = written_error(doc, fit_svg, False), written_error(doc, direct_svg, True)
    print(f"  segments: fitted {fit_nodes:,}, mapped directly {direct_nodes:,} "
          f"({direct_nodes / fit_nodes:.2f}x); largest distance to the exact deformation, "
          f"both ways: fitted {fit_err:.4f}, mapped directly {direct_err:.4f} (tolerance 0.05)")
    direct_row = rows["picture, flesh mapped to cubics (load + apply)"]
    plain_row = rows["load (dict -> Document)"] + rows["picture (apply), fresh evaluation"]
    print(f"| direct vs polyline load + apply | {direct_row * 1e3:.2f} ms | "
          f"{plain_row * 1e3:.2f} ms | {direct_row / plain_row:.2f}x |")
    print(f"| segments, direct vs fitted | {direct_nodes} | {fit_nodes} | "
          f"{direct_nodes / fit_nodes:.2f}x |")
    print(f"| largest error, direct vs fitted | {direct_err:.4f} | {fit_err:.4f} | |")
    fused_row = rows["picture (apply), drawn again"]
    round_row = rows["picture (apply), drawn again, refinement mapping per round"]
    print(f"| apply drawn again, refinement in one compiled call vs mapping per round | "
          f"{fused_row * 1e3:.2f} ms | {round_row * 1e3:.2f} ms | {round_row / fused_row:.2f}x |")
    every_row = rows["picture (apply), drawn again, every midpoint bent and tested"]
    print(f"| apply drawn again, chord bound vs every midpoint bent and tested | "
          f"{fused_row * 1e3:.2f} ms | {every_row * 1e3:.2f} ms | {every_row / fused_row:.2f}x |")
    print("| step | time | x baseline |")
    print("|---|---|---|")
    for name, t in rows.items():
        print(f"| {name} | {t * 1e3:.2f} ms | {t / base:.1f} |")
    svg = render_bytes(pic, ".svg").decode()
    print(f"  SVG: {len(svg) / 1e3:.0f} kB, {svg.count('C') + svg.count('L'):,} command runs, "
          f"{len(np.unique(pic.ring_offsets))} ring offsets")


if __name__ == "__main__":
    main(int(sys.argv[sys.argv.index("--threads") + 1]) if "--threads" in sys.argv else 1)
