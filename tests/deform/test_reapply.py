"""Re-applying a stroke along a changed path reuses its prepared (flattened) flesh."""

import numpy as np

from skeletal.deform.apply import apply
from skeletal.deform.evaluation import Evaluation
from skeletal.geometry.path import Subpath
from skeletal.geometry.svgpath import parse_path
from skeletal.model import Application, PathShape, Stroke, Style


def _stroke():
    d = "M0 -8 C30 -14 70 -2 100 -8 L100 8 C70 14 30 2 0 8 Z"
    return Stroke.create([[0, 0], [100, 0]], [PathShape(parse_path(d), Style(fill="#000"))],
                         thickness=16.0)


def test_dragging_the_path_end_hits_the_flesh_cache():
    stroke, ev = _stroke(), Evaluation()
    misses = []
    for k in range(12):  # the end point dragged a little each frame
        path = Subpath.polyline([[0, 0], [80, 20], [150 + 0.7 * k, 40 - 0.3 * k]])
        apply(Application(stroke, path, width=16.0), ev)
        misses.append(ev.cache.misses)
    assert misses[-1] <= 3  # a few tolerance steps, not one flattening per frame


def test_cached_flesh_keeps_the_output_within_tolerance():
    stroke = _stroke()
    path = Subpath.polyline([[0, 0], [80, 20], [151.3, 39.4]])
    tol = 0.05
    warm = Evaluation()
    apply(Application(stroke, Subpath.polyline([[0, 0], [80, 20], [150, 40]]), width=16.0,
                      tolerance=tol), warm)
    reused = apply(Application(stroke, path, width=16.0, tolerance=tol), warm)
    fine = apply(Application(stroke, path, width=16.0, tolerance=tol / 20))
    # every vertex of the reused result lies within the tolerance of the fine result's rings
    for r in range(reused.ring_count):
        a, b = reused.ring(r), fine.ring(r)
        seg0, seg1 = b, np.roll(b, -1, axis=0)
        d = seg1 - seg0
        t = np.clip(np.einsum("ijk,jk->ij", a[:, None, :] - seg0[None], d)
                    / np.maximum(np.einsum("jk,jk->j", d, d), 1e-300), 0, 1)
        near = seg0[None] + t[..., None] * d[None]
        assert np.min(np.hypot(*(a[:, None, :] - near).transpose(2, 0, 1)), axis=1).max() <= tol
