"""IFS random-iteration benchmark: the fern as a recursive stroke beside plain numpy.

Prints, from one run: iterations per second (one iteration = one point mapped
once) of ``skeletal.recursive.ifs.chaos_game`` on Barnsley's fern built from
four straight self-applications, of a plain numpy affine chaos game with the
same chain count written here, and their ratio; then the same for the fern
with a bend in its longest self-application (the non-affine path through the
bend kernel), and end-to-end ``apply`` of the 50,000-point fern along a
curve. The paper: 10,000 iterations in about 5 s (DECstation 5000).
Times are the best of several repeats.
"""

from __future__ import annotations

import numpy as np
from bench_bend import best

from skeletal.deform.apply import apply
from skeletal.geometry.svgpath import parse_path
from skeletal.model import Application, Stroke
from skeletal.model.shapes import ApplicationShape
from skeletal.recursive.ifs import (
    CHAINS,
    chaos_game,
    parametric_maps,
    straight_application,
    weights,
)

BARNSLEY = [
    [[0.04, 0.0, 0.0], [0.0, 0.16, 0.0]],
    [[0.85, 0.04, 0.0], [-0.04, 0.85, 1.6]],
    [[0.2, -0.26, 0.0], [0.23, 0.22, 1.6]],
    [[-0.15, 0.28, 0.0], [0.26, 0.24, 0.44]],
]
BACKBONE = [[0.0, 0.0], [0.0, -100.0]]
THICKNESS = 50.0


def compose(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return np.column_stack([a[:, :2] @ b[:, :2], a[:, :2] @ b[:, 2] + a[:, 2]])


def fern_stroke(bend: float = 0.0, points: int = 50_000) -> Stroke:
    to_par = [[0, 0.1, 0], [0.2, 0, 0]]
    to_fern = [[0, 5, 0], [10, 0, 0]]
    shapes = []
    for i, m in enumerate(BARNSLEY):
        sa = straight_application(BACKBONE, THICKNESS, compose(to_par, compose(m, to_fern)))
        path = sa["path"]
        if bend and i == 1:
            (x0, y0), (x1, y1) = path
            path = parse_path(f"M {x0} {y0} Q {(x0 + x1) / 2 + bend} {(y0 + y1) / 2} {x1} {y1}")[0]
        shapes.append(ApplicationShape("fern", path, {"width": sa["width"], "shear": sa["shear"]}))
    scope: dict = {}
    stroke = Stroke.create(BACKBONE, shapes, thickness=THICKNESS, name="fern", scope=scope,
                           recursion={"mode": "ifs", "points": points, "seed": 1})
    scope["fern"] = stroke
    return stroke


def plain_chaos_game(matrices, probabilities, points, chains, burn_in, seed=0):
    rng = np.random.default_rng(seed)
    A = np.asarray(matrices)
    cum = np.cumsum(probabilities)
    p = rng.random((chains, 2))
    out = np.empty((points, 2))
    kept = 0
    for step in range(burn_in + -(-points // chains)):
        k = np.minimum(np.searchsorted(cum, rng.random(chains), side="right"), len(A) - 1)
        M = A[k]
        p = np.einsum("nij,nj->ni", M[:, :, :2], p) + M[:, :, 2]
        if step >= burn_in:
            take = min(chains, points - kept)
            out[kept:kept + take] = p[:take]
            kept += take
    return out


def main() -> None:
    points, burn_in = 2_000_000, 64
    chains = CHAINS
    iterations = chains * (burn_in + -(-points // chains))
    stroke = fern_stroke()
    maps = parametric_maps(stroke)
    p = weights(maps)
    ours = best(lambda: chaos_game(maps, p, points, seed=0, burn_in=burn_in))
    mats = [m.matrix for m in maps]
    plain = best(lambda: plain_chaos_game(mats, p, points, chains, burn_in))
    print(f"fern, {points:,} points, {chains:,} chains, burn-in {burn_in}: "
          f"{iterations:,} iterations")
    print(f"  skeletal ifs (affine):     {iterations / ours / 1e6:8.1f} M iterations/s")
    print(f"  plain numpy chaos game:    {iterations / plain / 1e6:8.1f} M iterations/s")
    print(f"  speed ratio skeletal/plain: {plain / ours:7.2f}x")
    print(f"  paper: 10,000 iterations in ~5 s = {10_000 / 5 / 1e6:.3f} M iterations/s")

    bent = fern_stroke(bend=-6.0)
    bmaps = parametric_maps(bent)
    bp = weights(bmaps)
    n_bent = 500_000
    it_bent = chains * (burn_in + -(-n_bent // chains))
    tb = best(lambda: chaos_game(bmaps, bp, n_bent, seed=0, burn_in=burn_in), repeats=3)
    print(f"bent fern (one map through the bend kernel), {it_bent:,} iterations: "
          f"{it_bent / tb / 1e6:.1f} M iterations/s")

    path = parse_path("M 410 545 C 390 390 450 200 600 100")[0]

    def end_to_end():
        s = fern_stroke()  # fresh stroke: no memoised points
        apply(Application(s, path, width=210.0))

    te = best(end_to_end, repeats=3)
    print(f"apply of the 50,000-point fern along a curve (points included): {te * 1e3:.0f} ms")


if __name__ == "__main__":
    main()
