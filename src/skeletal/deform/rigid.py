"""Rigid anchored parts (DESIGN §8): a part that follows the path's frame at its
anchor-origin instead of bending.

An anchored point's straight-frame place is ``(X, Y)`` and its anchor-origin's
``(Xa, Ya)`` (both from the paper's anchoring, so ``(X − Xa, Y − Ya)`` is the
definition's offset scaled by ``K``, mirrored by any flip). A rigid point goes
to ``Pa + (X − Xa)·T + (Y − Ya)·N``: ``Pa`` the bent anchor-origin (on the
path for an origin on the backbone), ``T`` and ``N`` the path's unit tangent
and normal at ``Xa``. The map is a rotation and the uniform scale ``|K|``, so
distances inside the part are the definition's times ``|K|`` exactly.

It is carried as a page-unit correction ``D = rigid − bent`` per vertex, an
extra column of the straight-frame rows: along an edge between a rigid and a
bending vertex ``D`` is interpolated, so such an edge (e.g. a shaft spanning
between anchored parts) joins both without a seam. Rings whose vertices are
all rigid are mapped vertex by vertex, never refined.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from skeletal.model.stroke import Stroke


def rigid_flags(stroke: Stroke, anchors: np.ndarray) -> np.ndarray:
    """Which vertices (anchor indices ``anchors``, -1 for none) belong to a rigid anchor."""
    table = np.array([a.rigid for a in stroke.anchors] + [False], bool)
    return table[np.where(anchors >= 0, anchors, len(stroke.anchors))]


def anchor_origins(stroke: Stroke, ids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The anchor-origins of anchors ``ids`` in definition units along ``u``, ``v``."""
    at = np.array([a.at for a in stroke.anchors], dtype=np.float64).reshape(-1, 2)
    px, py = stroke.local(at)
    return px[ids], py[ids]


def rigid_correction(rigid: np.ndarray, rows: np.ndarray, origin_rows: np.ndarray,
                     page: Callable[[np.ndarray], np.ndarray],
                     theta: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
    """``D`` ``(n, 2)`` (page units) for straight-frame ``rows`` ``(n, 3)`` of which
    ``rigid`` are rigid; ``origin_rows`` ``(n, 3)`` are the rows of each vertex's
    anchor-origin (used where ``rigid``); ``page`` maps rows to the page and
    ``theta(X)`` is the path normal's page angle (radians)."""
    D = np.zeros((len(rows), 2))
    if not rigid.any():
        return D
    r, o = rows[rigid], origin_rows[rigid]
    angle = theta(o[:, 0])
    N = np.stack([np.cos(angle), np.sin(angle)], axis=1)
    T = np.stack([N[:, 1], -N[:, 0]], axis=1)
    dX, dY = r[:, 0] - o[:, 0], r[:, 1] - o[:, 1]
    target = page(o) + dX[:, None] * T + dY[:, None] * N
    D[rigid] = target - page(r)
    return D
