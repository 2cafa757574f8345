"""Builders for recursive-stroke tests: strokes from affine maps, a direct chaos game."""

from __future__ import annotations

import numpy as np

from skeletal.model import Stroke
from skeletal.model.shapes import ApplicationShape
from skeletal.recursive.ifs import straight_application

BACKBONE = np.array([[10.0, 20.0], [10.0, -80.0]])  # pointing up the page
THICKNESS = 50.0

#: Barnsley's fern in its own coordinates (fx, fy) as [[a, b, e], [c, d, f]], with the
#: stem's zero lateral factor widened to 0.04 (a non-zero determinant), and the
#: parametric frame of the strokes: x = fy / 10 along the backbone, y = fx / 5 across.
BARNSLEY = [
    np.array([[0.04, 0.0, 0.0], [0.0, 0.16, 0.0]]),
    np.array([[0.85, 0.04, 0.0], [-0.04, 0.85, 1.6]]),
    np.array([[0.2, -0.26, 0.0], [0.23, 0.22, 1.6]]),
    np.array([[-0.15, 0.28, 0.0], [0.26, 0.24, 0.44]]),
]
FERN_TO_PAR = np.array([[0.0, 0.1, 0.0], [0.2, 0.0, 0.0]])
PAR_TO_FERN = np.array([[0.0, 5.0, 0.0], [10.0, 0.0, 0.0]])


def compose(outer: np.ndarray, inner: np.ndarray) -> np.ndarray:
    return np.column_stack([outer[:, :2] @ inner[:, :2], outer[:, :2] @ inner[:, 2] + outer[:, 2]])


def fern_parametric() -> list[np.ndarray]:
    return [compose(FERN_TO_PAR, compose(m, PAR_TO_FERN)) for m in BARNSLEY]


def recursive_stroke(matrices, recursion, extra=(), backbone=BACKBONE,
                     thickness=THICKNESS, name="r") -> Stroke:
    """A stroke whose flesh is ``extra`` plus one straight self-application per
    parametric 2x3 matrix."""
    shapes = list(extra)
    for m in matrices:
        sa = straight_application(backbone, thickness, m)
        shapes.append(ApplicationShape(name, sa["path"], {"width": sa["width"],
                                                          "shear": sa["shear"]}))
    scope: dict = {}
    stroke = Stroke.create(backbone, shapes, thickness=thickness, recursion=recursion,
                           name=name, scope=scope)
    scope[name] = stroke
    return stroke


def to_parametric(stroke: Stroke, q: np.ndarray) -> np.ndarray:
    px, py = stroke.local(q)
    return np.column_stack([px / stroke.backbone_length, py / stroke.thickness])


def direct_chaos_game(matrices, n, seed, chains=4096, burn=60) -> np.ndarray:
    """The textbook affine chaos game, probabilities ∝ |det| (independent of the library)."""
    rng = np.random.default_rng(seed)
    A = np.stack([m[:, :2] for m in matrices])
    t = np.stack([m[:, 2] for m in matrices])
    det = np.abs(np.linalg.det(A))
    p = det / det.sum()
    x = np.zeros((chains, 2))
    out = []
    kept = 0
    step = 0
    while kept < n:
        k = rng.choice(len(matrices), size=chains, p=p)
        x = np.einsum("nij,nj->ni", A[k], x) + t[k]
        step += 1
        if step > burn:
            out.append(x.copy())
            kept += chains
    return np.concatenate(out)[:n]


def histogram_correlation(a: np.ndarray, b: np.ndarray, bins=64) -> float:
    lo = np.minimum(a.min(axis=0), b.min(axis=0))
    hi = np.maximum(a.max(axis=0), b.max(axis=0))
    rng = [[lo[0], hi[0]], [lo[1], hi[1]]]
    ha, _, _ = np.histogram2d(a[:, 0], a[:, 1], bins=bins, range=rng)
    hb, _, _ = np.histogram2d(b[:, 0], b[:, 1], bins=bins, range=rng)
    return float(np.corrcoef(ha.ravel(), hb.ravel())[0, 1])
