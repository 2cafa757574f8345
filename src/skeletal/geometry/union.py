"""The union of overlapping polygon rings (nonzero fill) as rings that do not overlap.

Boolean operations are skia-pathops' (Skia's path ops), which compute in
single precision: vertices of the input come back as the exact doubles they
were (looked up by their single-precision value), new vertices where edges
cross are rounded to single precision (relative error below 1e-7 of the
coordinates' magnitude, after centring on the rings' bounding box).
"""

from __future__ import annotations

import numpy as np

from skeletal.limits import charge


def union_rings(rings: list[np.ndarray]) -> list[np.ndarray]:
    """Rings ``(k, 2)`` (first point not repeated) covering the nonzero union of ``rings``.

    Outer rings keep the orientation of the input's positive rings, holes
    have the opposite one, and no two output rings overlap, so nonzero and
    even-odd fill agree. Fewer than two rings, or input the library refuses,
    come back unchanged.
    """
    rings = [np.asarray(r, dtype=np.float64).reshape(-1, 2) for r in rings]
    rings = [r for r in rings if len(r) >= 3]
    if len(rings) < 2:
        return rings
    import pathops  # imported on first use: outlines are the only boolean operation

    every = np.concatenate(rings)
    charge_union(len(every))
    centre = 0.5 * (every.min(axis=0) + every.max(axis=0))
    local = [r - centre for r in rings]
    path = pathops.Path()
    pen = path.getPen()
    for r in local:
        pts = r.tolist()
        pen.moveTo(pts[0])
        for q in pts[1:]:
            pen.lineTo(q)
        pen.closePath()
    try:
        merged = pathops.simplify(path, fix_winding=True, keep_starting_points=False)
    except pathops.PathOpsError:
        return rings
    verbs = np.array([int(v) for v in merged.verbs], np.int8)
    points = np.array(merged.points, dtype=np.float64).reshape(-1, 2)
    if not len(points) or np.any((verbs != 0) & (verbs != 1) & (verbs != 5)):
        return rings  # only lines are expected back from polygons
    points = _exact_inputs(points, np.concatenate(local), every, centre)
    move = np.flatnonzero(verbs[verbs != 5] == 0)  # one point per move/line verb
    return [ring for ring in np.split(points, move[1:]) if len(ring) >= 3]


def charge_union(points: int) -> None:
    """Charge the union of rings with ``points`` vertices in all to the work budget.

    Skia's path ops hold about four points' worth of memory per vertex, and
    their time grows with the square of the vertex count (edges are compared
    pairwise where their bounds overlap, and the per-segment rings of a
    stroke outline all overlap their neighbours): measured 0.2 s for 4,000
    vertices, 9 s for 19,500 and 47 s for 47,500. The square is charged as
    ``pairs``.
    """
    what = f"merging stroke outlines of {points:,} points; use a larger tolerance"
    charge(4 * points, "points", "tolerance", what)
    charge(float(points) ** 2, "pairs", "tolerance", what)


def _exact_inputs(points: np.ndarray, inputs: np.ndarray, originals: np.ndarray,
                  centre: np.ndarray) -> np.ndarray:
    """``points + centre``, where a point equals an (centred) input vertex in single
    precision, that vertex's original double instead."""
    def key(a: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(a.astype(np.float32)).view(np.uint64).ravel()

    keys = key(inputs)
    order = np.argsort(keys, kind="stable")
    sorted_keys = keys[order]
    found = key(points)
    at = np.minimum(np.searchsorted(sorted_keys, found), len(sorted_keys) - 1)
    hit = sorted_keys[at] == found
    out: np.ndarray = points + centre
    out[hit] = originals[order[at[hit]]]
    return out
