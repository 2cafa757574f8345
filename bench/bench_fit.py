"""Cubic-fitting benchmark: the rings of a bent stroke fitted back to lines and cubics.

The picture is ``bench_bend``'s ~3,000-vertex curved flesh (three wavy bands)
bent along 20 Béziers with 10 corners; its rings are fitted at ``0.9·0.05``,
the tolerance ``picture_to_svg`` uses by default. Prints, from one run, the
fit time (all rings at once with ``fit_picture_rings``, and ring by ring with
``fit_ring`` as ``picture_to_svg`` does) beside a plain numpy pass over the
same points (``np.diff`` and the edge lengths), and the segment counts. Times
are the best of several repeats (the machine is shared; ratios matter more
than absolute figures).

Run as ``python bench/bench_fit.py``.
"""

from __future__ import annotations

import numpy as np
from bench_bend import best, flesh_3000, path_20_beziers_10_corners

from skeletal.deform.apply import apply
from skeletal.geometry.fit import fit_picture_rings, fit_ring
from skeletal.geometry.path import CUBIC
from skeletal.geometry.svgpath import parse_path
from skeletal.model import Application


def main():
    path = parse_path(path_20_beziers_10_corners())[0]
    pic = apply(Application(flesh_3000(), path, width=24.0, joint="round"))
    tolerance = 0.9 * 0.05
    rings = [(pic.ring(r), bool(pic.ring_closed[r])) for r in range(pic.ring_count)]
    vertices = sum(len(p) for p, _ in rings)

    def baseline():
        for p, _ in rings:
            d = np.diff(p, axis=0)
            np.hypot(d[:, 0], d[:, 1])

    fitted = fit_picture_rings(pic, tolerance)
    t_base = best(baseline, 50)
    t_all = best(lambda: fit_picture_rings(pic, tolerance), 9)
    t_each = best(lambda: [fit_ring(p, c, tolerance) for p, c in rings], 9)
    kinds = np.concatenate([sp.kinds for sp in fitted])
    cubics = int(np.count_nonzero(kinds == CUBIC))
    print(f"Fitting {len(rings)} rings, {vertices:,} vertices of a bent stroke, "
          f"tolerance {tolerance:g}:")
    print(f"  np.diff + edge lengths (baseline) {t_base * 1e3:8.3f} ms")
    print(f"  fit_picture_rings (all at once)   {t_all * 1e3:8.2f} ms"
          f"  {t_all / t_base:7.0f}x baseline")
    print(f"  fit_ring, ring by ring            {t_each * 1e3:8.2f} ms"
          f"  {t_each / t_base:7.0f}x baseline")
    print(f"  segments: {len(kinds):,} ({cubics:,} cubics, {len(kinds) - cubics:,} lines), "
          f"{vertices / len(kinds):.1f} vertices per segment")


if __name__ == "__main__":
    main()
