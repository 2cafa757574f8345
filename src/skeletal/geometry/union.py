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

#: Most edge crossings a union is computed for. Skia's time grows quickly with them
#: (measured: 19,500 crossings 0.3 s, 178,500 5 s, 320,000 24 s), and some inputs with
#: coincident crossings of fewer stall it for minutes (a star polygon of 201 vertices
#: that visits 67 points three times: 77,805 crossings). A stroke outline's per-segment
#: rings cross about four times per segment (3,000 for a 3,000-segment circle).
MAX_CROSSINGS = 50_000
#: Most pairs of edges whose extents overlap along the sweep axis that are tested for
#: crossings (the test's time: about 30 ms per million pairs).
MAX_CANDIDATES = 20_000_000
#: Pairs tested at once (memory: about 200 bytes per pair).
_CHUNK = 1 << 19


def union_rings(rings: list[np.ndarray]) -> list[np.ndarray]:
    """Rings ``(k, 2)`` (first point not repeated) covering the nonzero union of ``rings``.

    Outer rings keep the orientation of the input's positive rings, holes
    have the opposite one, and no two output rings overlap, so nonzero and
    even-odd fill agree. Fewer than two rings, input the library refuses, and
    input whose edges cross too often for the library (more than
    :data:`MAX_CROSSINGS` crossings, or more than :data:`MAX_CANDIDATES` pairs
    of edges to test for them) come back unchanged: the same area under
    nonzero fill, not merged.
    """
    rings = [np.asarray(r, dtype=np.float64).reshape(-1, 2) for r in rings]
    rings = [r for r in rings if len(r) >= 3]
    if len(rings) < 2:
        return rings
    import pathops  # imported on first use: outlines are the only boolean operation

    every = np.concatenate(rings)
    charge_union(len(every))
    if not few_crossings(rings):
        return rings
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


def few_crossings(rings: list[np.ndarray], most: int = MAX_CROSSINGS,
                  candidates: int = MAX_CANDIDATES) -> bool:
    """Whether the edges of ``rings`` (closed, first point not repeated) cross each other
    at most ``most`` times, counted by a sweep along the axis where fewer edge extents
    overlap; ``False`` also when that axis has more than ``candidates`` overlapping
    pairs. Crossings are proper ones (each edge's ends strictly on either side of the
    other's line); edges that touch or overlap collinearly are not counted. The count
    stops as soon as it passes ``most``."""
    a = np.concatenate(rings)
    b = np.concatenate([np.roll(r, -1, axis=0) for r in rings])
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    pairs = []
    for ax in (0, 1):
        order = np.argsort(lo[:, ax], kind="stable")
        e = np.searchsorted(lo[order, ax], hi[order, ax], side="right")
        count = np.maximum(e - np.arange(len(e)) - 1, 0)
        pairs.append((int(count.sum()), ax, order, count))
    total, axis, order, count = min(pairs, key=lambda t: t[0])
    if total > candidates:
        return False
    a, b, lo, hi = a[order], b[order], lo[order], hi[order]
    other = 1 - axis
    first = np.concatenate([[0], np.cumsum(count)])
    start, found = 0, 0
    while start < len(count):
        stop = int(np.searchsorted(first, first[start] + _CHUNK, side="right"))
        stop = min(max(stop - 1, start + 1), len(count))
        c = count[start:stop]
        i = np.repeat(np.arange(start, stop), c)
        j = i + 1 + np.arange(len(i)) - np.repeat(first[start:stop] - first[start], c)
        keep = (lo[j, other] <= hi[i, other]) & (lo[i, other] <= hi[j, other])
        i, j = i[keep], j[keep]
        r, s = b[i] - a[i], b[j] - a[j]
        side_j = _cross(r, a[j] - a[i]) * _cross(r, b[j] - a[i])
        side_i = _cross(s, a[i] - a[j]) * _cross(s, b[i] - a[j])
        found += int(np.count_nonzero((side_j < 0) & (side_i < 0)))
        if found > most:
            return False
        start = stop
    return True


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The z component of ``u × v`` for rows of 2-vectors."""
    z: np.ndarray = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    return z
