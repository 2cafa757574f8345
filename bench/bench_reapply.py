"""Re-application benchmark: a stroke applied along a path being edited.

A curved flesh (12 wavy cubic bands, ~16,000 vertices once flattened, and a
rigid anchored head) along the 20-Bézier, 10-corner path of
``bench_bend``, whose middle node is dragged a little per step (the editor's
drag-to-redraw). Prints, from one run: the first application (a fresh
evaluation of a new definition: flattening, preparation, bending, refinement),
a fresh evaluation of a definition prepared before (its prepared flesh is kept
beside the definition), re-application
along the moved path with one evaluation kept across steps (its prepared
flesh reused) and refinement's share of it, the same with refinement returning
to Python for each halving round's mapping (before it ran in one compiled
call) and with every piece's midpoint bent and tested (before the chord
bound of :mod:`skeletal.deform.refine_bound`), and, as the baseline, the bend
kernel alone over the flesh's vertices in the straight frame (the least any
re-application must do).

Run as ``python bench/bench_reapply.py``.
"""

from __future__ import annotations

import os
import time
from dataclasses import replace

import numpy as np
from bench_bend import best, path_20_beziers_10_corners

from skeletal.api import apply, evaluation
from skeletal.deform import apply as apply_module
from skeletal.deform import refine as refine_module
from skeletal.deform.apply import flesh_picture
from skeletal.deform.kernel import bend_many
from skeletal.deform.mapping import bend_path
from skeletal.deform.prepared import prepare
from skeletal.deform.refine_bound import COLUMNS, XHI, XLO
from skeletal.geometry.svgpath import parse_path
from skeletal.model import Application, PathShape, Stroke, Style
from skeletal.model.stroke import Anchor


def curved_stroke() -> Stroke:
    shapes = []
    for k in range(12):
        y = -9 + 1.5 * k
        d = f"M0 {y}" + "".join(
            f" C{x + 1.5} {y - 0.4} {x + 3} {y + 0.4} {x + 4.5} {y}" for x in np.arange(0, 90, 4.5))
        d += f" L90 {y + 0.2}" + "".join(
            f" C{x - 1.5} {y + 0.6} {x - 3} {y - 0.2} {x - 4.5} {y + 0.2}"
            for x in np.arange(90, 0, -4.5)) + " Z"
        shapes.append(PathShape(parse_path(d), Style(fill=f"#{(20 * k) % 256:02x}6699")))
    head = PathShape(parse_path("M100 0 L92 -6 C94 -2 94 2 92 6 Z"), Style(fill="#333"), "head")
    return Stroke.create([[0, 0], [100, 0]], shapes + [head], thickness=20.0,
                         anchors=[Anchor("head", (100.0, 0.0), rigid=True)])


def main(steps: int = 40):
    stroke = curved_stroke()
    app = Application(stroke, parse_path(path_20_beziers_10_corners())[0], width=24.0,
                      joint="round")

    def moved(k: int) -> Application:
        ctrl = app.path.ctrl.copy()
        ctrl[10, 2] += (0.2 * k, -0.1 * k)
        return replace(app, path=replace(app.path, ctrl=ctrl))

    apps = [moved(k) for k in range(1, steps + 1)]
    kept = evaluation()
    apply(app, kept)  # compile, warm up and prepare outside the timing
    flesh = kept.cache.store("prepared")
    (_, tol), prep = next(iter(flesh.items()))
    bp = bend_path(app)
    X = prep.px / stroke.backbone_length * bp.length
    Y = prep.py * 24.0 / 20.0
    drag = iter(apps * 10)
    misses = kept.cache.misses
    rows = {
        "bend kernel over the flesh (baseline)": best(lambda: bend_many(bp, X, Y)),
        "preparation alone (flattening, frame data)": best(
            lambda: prepare(stroke, flesh_picture(stroke, tol, evaluation())), 5),
        "first application (fresh evaluation)": best(
            lambda: apply(replace(app, stroke=replace(stroke)), evaluation()), 5),
        "fresh evaluation, definition prepared before": best(
            lambda: apply(app, evaluation()), 5),
        "re-application, path moved (kept evaluation)": best(lambda: apply(next(drag), kept),
                                                             steps),
        "re-application, refinement mapping per round": without_fused_refinement(
            lambda: best(lambda: apply(next(drag), kept), steps)),
        "re-application, every midpoint bent and tested": without_chord_bound(
            lambda: best(lambda: apply(next(drag), kept), steps)),
    }
    base = rows["bend kernel over the flesh (baseline)"]
    framed = len(kept.cache.store("bend_path")) - 1  # each moved path is framed once
    print(f"Re-application: {len(prep.px):,}-vertex curved flesh along 20 Béziers + 10 "
          f"corners, middle node dragged ({kept.cache.misses - misses - framed} prepared-flesh "
          f"cache misses over {steps} steps):")
    for name, t in rows.items():
        print(f"  {name:46s} {t * 1e3:8.2f} ms  {t / base:6.1f}x baseline")
    first = rows["first application (fresh evaluation)"]
    again = rows["re-application, path moved (kept evaluation)"]
    share = refinement_share(apps, kept)
    before = without_fused_refinement(lambda: refinement_share(apps, kept))
    per_round = rows["re-application, refinement mapping per round"]
    print(f"  load: {os.getloadavg()[0]:.1f} (1-minute average, {os.cpu_count()} cores)")
    print(f"  re-application costs {again / first:.2f} of the first application")
    print(f"  refinement's share of a re-application: {share:.0%} "
          f"(mapping per round: {before:.0%})")
    print(f"  refinement in one compiled call: re-application {per_round / again:.2f}x faster")
    unbound = rows["re-application, every midpoint bent and tested"]
    unbound_share = without_chord_bound(lambda: refinement_share(apps, kept))
    print(f"  chord bound: re-application {unbound / again:.2f}x faster, refinement's share "
          f"{share:.0%} against {unbound_share:.0%} testing every midpoint")
    print("| step | time | x baseline |")
    print("|---|---|---|")
    for name, t in rows.items():
        print(f"| {name} | {t * 1e3:.2f} ms | {t / base:.1f} |")
    print(f"| refinement's share of a re-application | {share:.0%} | |")
    print(f"| the same, refinement mapping per round | {before:.0%} | |")
    print(f"| the same, every midpoint bent and tested | {unbound_share:.0%} | |")


def without_fused_refinement(measure):
    """``measure()`` with refinement calling back into Python for each halving round's
    mapping (its compiled bookkeeping kept), as before the fused compiled call."""
    fused = refine_module._fused
    refine_module._fused = lambda: None
    try:
        return measure()
    finally:
        refine_module._fused = fused


def without_chord_bound(measure):
    """``measure()`` with refinement bending and testing every piece's midpoint (no segment
    of the path bounds its pieces: :mod:`skeletal.deform.refine_bound` switched off)."""
    table = refine_module.segment_table

    def unbounded(bp):
        off = np.zeros((len(bp.L), COLUMNS))
        off[:, XLO], off[:, XHI] = np.inf, -np.inf
        off.setflags(write=False)
        return off

    refine_module.segment_table = unbounded
    try:
        return measure()
    finally:
        refine_module.segment_table = table


def refinement_share(apps, kept) -> float:
    """Time inside ``refine`` over the whole time of re-applying ``apps`` once each."""
    spent = [0.0]
    refine = apply_module.refine

    def timed(*args, **kw):
        t = time.perf_counter()
        try:
            return refine(*args, **kw)
        finally:
            spent[0] += time.perf_counter() - t

    apply_module.refine = timed
    try:
        t = time.perf_counter()
        for a in apps:
            apply(a, kept)
        total = time.perf_counter() - t
    finally:
        apply_module.refine = refine
    return spent[0] / total


if __name__ == "__main__":
    main()
