"""A definition's flesh prepared for bending: everything about one stroke at one
tolerance that does not depend on the path it is applied along.

Re-applying a stroke along a changed path (the editor's drag-to-redraw, a font's
many applications of one stroke) then pays only for the straight frame, the
bend, refinement and output. :func:`skeletal.deform.apply.prepared_flesh` keeps
one :class:`Prepared` per ``(definition, tolerance)`` in the evaluation's cache
(store ``"prepared"``, bounded: :data:`skeletal.deform.evaluation.STORE_LIMITS`).

A definition whose flesh applies no stroke has the same prepared flesh in every
evaluation (a pure function of the frozen definition and the tolerance), so
:func:`shared` keeps it beside the definition too: a fresh evaluation applying it
again (a document drawn anew, a font's next glyph) pays only the bend and output.
Entries are held by weak reference to the definition (gone with it), at most
:data:`PER_DEFINITION` tolerances each.
"""

from __future__ import annotations

import threading
import weakref
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from skeletal.deform.rigid import anchor_origins, rigid_flags
from skeletal.model.picture import Picture
from skeletal.model.stroke import Stroke


@dataclass(frozen=True, eq=False)
class Prepared:
    """The flattened flesh of one definition and its path-independent per-vertex data.

    ``px``, ``py``: vertex coordinates along the definition's ``u`` and ``v`` from
    B0 (definition units); ``rigid``: vertices following a rigid anchor;
    ``origin_px``, ``origin_py``: each vertex's anchor-origin in the same units
    (0 where not rigid); ``ring_refine``: rings that refinement subdivides (not
    point sets, not rings moved rigidly as one part).
    """

    picture: Picture
    px: np.ndarray
    py: np.ndarray
    rigid: np.ndarray
    origin_px: np.ndarray
    origin_py: np.ndarray
    ring_refine: np.ndarray


#: Tolerances whose prepared flesh :func:`shared` keeps per definition (oldest dropped).
PER_DEFINITION = 4
_SHARED: weakref.WeakKeyDictionary[Stroke, dict[float, Prepared]] = weakref.WeakKeyDictionary()
_LOCK = threading.Lock()


def shared(stroke: Stroke, tolerance: float, make: Callable[[], Prepared]) -> Prepared:
    """The prepared flesh of ``stroke`` at ``tolerance`` (definition units) kept beside the
    definition, made by ``make()`` the first time. Only for definitions whose flesh
    depends on nothing else (no applications of strokes in it)."""
    key = float(tolerance)
    with _LOCK:
        kept = _SHARED.get(stroke)
        found = None if kept is None else kept.get(key)
    if found is not None:
        return found
    value = make()
    with _LOCK:
        kept = _SHARED.setdefault(stroke, {})
        kept.pop(key, None)
        while len(kept) >= PER_DEFINITION:
            del kept[next(iter(kept))]
        kept[key] = value
    return value


def prepare(stroke: Stroke, picture: Picture) -> Prepared:
    """``picture`` (``stroke``'s flattened flesh, definition coordinates) prepared."""
    px, py, rigid, opx, opy = local_points(stroke, picture.coords, picture.vertex_anchors)
    ring_refine = np.zeros(picture.ring_count, bool)
    if picture.ring_count:
        kinds = np.array([s.kind for s in picture.shapes])
        ring_refine = (kinds[picture.ring_shape()] != "points") & ~_one_rigid_part(picture, rigid)
    arrays = [px, py, rigid, opx, opy, ring_refine]
    for a in arrays:
        a.setflags(write=False)
    return Prepared(picture, *arrays)


Arrays5 = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def local_points(stroke: Stroke, coords: np.ndarray, ids: np.ndarray) -> Arrays5:
    """``(px, py, rigid, origin_px, origin_py)`` of definition points ``coords`` with
    anchors ``ids`` (the fields of :class:`Prepared`, for any points)."""
    px, py = stroke.local(coords)
    rigid = rigid_flags(stroke, ids)
    opx, opy = np.zeros(len(ids)), np.zeros(len(ids))
    if rigid.any():
        ox, oy = anchor_origins(stroke, np.where(rigid, ids, 0))
        u, v = stroke.axes
        opx, opy = stroke.local(stroke.backbone[0] + ox[:, None] * u + oy[:, None] * v)
    return px, py, rigid, opx, opy


def _one_rigid_part(flesh: Picture, rigid: np.ndarray) -> np.ndarray:
    """Rings whose vertices all follow one rigid anchor (mapped exactly, never refined)."""
    vring = flesh.vertex_ring()
    ids = np.where(rigid, flesh.vertex_anchors, -1).astype(np.int64)
    lo = np.full(flesh.ring_count, np.iinfo(np.int64).max)
    hi = np.full(flesh.ring_count, -1)
    np.minimum.at(lo, vring, ids)
    np.maximum.at(hi, vring, ids)
    one: np.ndarray = (lo == hi) & (hi >= 0)
    return one
