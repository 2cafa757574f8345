"""Shared builders for the deformation tests."""

from __future__ import annotations

import numpy as np

from skeletal.deform.bend import naive, prepare
from skeletal.deform.kernel import bend_many
from skeletal.deform.refine import refine


def shoelace(coords: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """Independent per-ring signed area (plain loop, not the library's kernel)."""
    out = []
    for i in range(len(offsets) - 1):
        r = coords[offsets[i] : offsets[i + 1]]
        x, y = r[:, 0], r[:, 1]
        out.append(0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)))
    return np.array(out)


def grid_cells(s: float, w: float, nx: int, ny: int):
    """Square-ish cells covering ``[0, s] × [-w/2, w/2]`` of the straight frame."""
    xs = np.linspace(0, s, nx + 1)
    ys = np.linspace(-w / 2, w / 2, ny + 1)
    x0, y0 = (a.ravel() for a in np.meshgrid(xs[:-1], ys[:-1], indexing="ij"))
    x1, y1 = (a.ravel() for a in np.meshgrid(xs[1:], ys[1:], indexing="ij"))
    rings = np.stack([np.stack(p, 1) for p in ((x0, y0), (x1, y0), (x1, y1), (x0, y1))], 1)
    return rings.reshape(-1, 2), np.arange(0, 4 * len(x0) + 1, 4)


def bend_rings(path, joint, coords, offsets, *, method=bend_many, mitre_limit=4.0,
               tolerance=0.01):
    """Refine and bend closed straight-frame rings along a polyline path (by default with
    the kernel the ``kernel`` fixture selects)."""
    bp = prepare(np.asarray(path, float), None, joint, mitre_limit)
    n = len(offsets) - 1
    rows = np.column_stack([coords, np.ones(len(coords))])
    return refine(rows, offsets, np.ones(n, bool), np.ones(n, bool),
                  lambda r: method(bp, r[:, 0], r[:, 1]), lambda r: r[:, 0], bp.S[1:-1],
                  tolerance), bp


__all__ = ["bend_rings", "grid_cells", "naive", "shoelace"]
