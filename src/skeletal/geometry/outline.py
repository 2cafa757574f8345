"""The area covered by stroking a polyline, as rings to fill (SVG stroke geometry).

Each segment gives one ring: its rectangle, merged with the join piece at its
end vertex (mitre quadrilateral, bevel triangle or round wedge, on the outer
side of the turn) and with the caps of an open polyline's ends. Every ring is a
simple polygon with positive shoelace area; the union of the rings (nonzero
fill) is the stroke. Round parts are inscribed polygons whose chords stay
within ``tolerance`` of the true circle, so the result never covers more than
the exact stroke and misses at most ``tolerance`` (units of the points).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from skeletal.defaults import Cap, Joint
from skeletal.errors import InputError
from skeletal.geometry.flatten import check_tolerance, drop_repeats
from skeletal.limits import charge

JOINS = Joint.accepted()
CAPS = Cap.accepted()

# ring slots, in drawing order (right side forward, end, left side back, start)
_A_RIGHT, _B_RIGHT, _ARC_RIGHT, _B_RIGHT_NEXT, _CENTRE, _B_LEFT_NEXT, _ARC_LEFT, _B_LEFT, \
    _A_LEFT, _ARC_START = range(10)
#: Joins turning by less than this many tolerances (times the half width) are left out.
_NEGLIGIBLE = 1e-3


def stroke_outline(points: npt.ArrayLike, closed: bool, width: float, join: str, cap: str,
                   miterlimit: float, tolerance: float, *,
                   corners: npt.ArrayLike | None = None) -> list[np.ndarray]:
    """Rings ``(k, 2)`` (first point not repeated) whose nonzero union is the stroke's area.

    ``points`` ``(m, 2)`` is the polyline (``closed``: the last point joins the
    first; a repeated first point is ignored), ``width`` the full stroke width,
    ``join`` a :class:`~skeletal.defaults.Joint` (``'mitre'``, also spelt
    ``'miter'``, ``'round'``, ``'bevel'``), ``cap`` ``'butt' | 'round' | 'square'``,
    ``miterlimit`` the SVG ratio of mitre length to width (≥ 1;
    beyond it the join is bevelled). Round joins and caps are flattened to
    ``tolerance``. Every ring has positive shoelace area. Optional ``corners``
    ``(m,)`` bool marks the vertices that are true corners: the others (the
    smooth vertices of a flattened curve) get round joins, the exact limit of
    a curve's stroke. A single point gives a disc (round cap), a square
    (square cap) or nothing (butt cap). Rings are read-only views of one array.
    """
    tol = check_tolerance(tolerance)
    join, cap = Joint.of(join, "join"), Cap.of(cap, "cap")
    miterlimit = _number(miterlimit, 1.0, "miterlimit", "a number ≥ 1")
    width = _number(width, 0.0, "width", "a non-negative number")
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if not np.all(np.isfinite(p)):
        raise InputError("expected finite coordinates", "points")
    flags = np.ones(len(p), bool) if corners is None else np.asarray(corners, bool).reshape(-1)
    if len(flags) != len(p):
        raise InputError(f"expected {len(p)} corner flags, got {len(flags)}", "corners")
    p, flags = drop_repeats(p, flags, closed)
    h = 0.5 * float(width)
    if h == 0 or len(p) == 0:
        return []
    step = chord_angle(h, tol)
    if len(p) == 1:
        return _dot(p[0], h, cap, step)

    seg = _segments(p, closed)
    return _rings(seg, _joins(seg, h, tol, join, miterlimit, None if corners is None else flags),
                  h, cap, step)


class _Segments(NamedTuple):
    """The polyline's segments ``A[i] → B[i]``: unit tangents ``T``, left normals ``n``,
    the next segment's ``T1``, ``n1``, and the turn at ``B`` (its cross product with the
    next tangent, cosine and unsigned angle in radians)."""

    A: np.ndarray
    B: np.ndarray
    T: np.ndarray
    n: np.ndarray
    T1: np.ndarray
    n1: np.ndarray
    cross: np.ndarray
    cos_turn: np.ndarray
    turn: np.ndarray
    closed: bool


def _segments(p: np.ndarray, closed: bool) -> _Segments:
    A = p
    B = np.roll(p, -1, axis=0)
    if not closed:
        A, B = A[:-1], B[:-1]
    T = B - A
    T /= np.linalg.norm(T, axis=1)[:, None]
    n = np.stack([-T[:, 1], T[:, 0]], axis=1)
    nxt = (np.arange(len(A)) + 1) % len(A)
    T1, n1 = T[nxt], n[nxt]
    cross = T[:, 0] * T1[:, 1] - T[:, 1] * T1[:, 0]
    cos_turn = np.sum(T * T1, axis=1)
    return _Segments(A, B, T, n, T1, n1, cross, cos_turn, np.arctan2(np.abs(cross), cos_turn),
                     closed)


class _Joins(NamedTuple):
    """Per segment, the join piece at its end vertex and the caps of an open line."""

    left: np.ndarray  # turns left (outer side on the right)
    right: np.ndarray
    reversal: np.ndarray  # turns back by π: a half disc (round) or nothing
    mitre: np.ndarray
    round_join: np.ndarray
    start_cap: np.ndarray
    end_cap: np.ndarray


def _joins(seg: _Segments, h: float, tol: float, join: Joint, miterlimit: float,
           corner_flags: np.ndarray | None) -> _Joins:
    """Which join each vertex gets: none where the turn is negligible (below
    ``_NEGLIGIBLE·tol`` at half width ``h``), a mitre while ``1/cos(turn/2)`` stays
    within ``miterlimit`` (else a bevel), round for round joins and for vertices
    that ``corner_flags`` marks smooth."""
    nseg = len(seg.A)
    nxt = (np.arange(nseg) + 1) % nseg
    has_join = np.ones(nseg, bool) if seg.closed else np.arange(nseg) < nseg - 1
    has_join &= h * seg.turn > _NEGLIGIBLE * tol
    reversal = has_join & (h * (np.pi - seg.turn) <= _NEGLIGIBLE * tol)
    left = has_join & ~reversal & (seg.cross > 0)
    right = has_join & ~reversal & (seg.cross < 0)
    is_round = np.full(nseg, join == Joint.ROUND)
    if corner_flags is not None:
        is_round |= ~corner_flags[nxt]
    mitre = (join == Joint.MITRE) & ~is_round & (np.cos(0.5 * seg.turn) * miterlimit >= 1.0)
    mitre &= left | right
    start_cap = np.zeros(nseg, bool)
    end_cap = np.zeros(nseg, bool)
    if not seg.closed:
        start_cap[0] = True
        end_cap[-1] = True
    return _Joins(left, right, reversal, mitre, is_round & has_join, start_cap, end_cap)


def _rings(seg: _Segments, joins: _Joins, h: float, cap: Cap, step: float) -> list[np.ndarray]:
    """One ring per segment: its rectangle, join piece and caps, laid out slot by slot
    (round parts as arcs of chord angle at most ``step``)."""
    A, B, T, n, n1 = seg.A, seg.B, seg.T, seg.n, seg.n1
    left, right, mitre, round_join = joins.left, joins.right, joins.mitre, joins.round_join
    start_cap, end_cap = joins.start_cap, joins.end_cap
    nseg = len(A)
    ext_a = np.where(start_cap[:, None] & (cap == Cap.SQUARE), -h * T, 0.0)
    ext_b = np.where(end_cap[:, None] & (cap == Cap.SQUARE), h * T, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        tip = h * (n + n1) / (1.0 + seg.cos_turn)[:, None]  # mitre tip offset from the vertex
    every = np.ones(nseg, bool)
    # single points: (slot, mask, point)
    fixed = [(_A_RIGHT, every, A - h * n + ext_a),
             (_B_RIGHT, every, B - h * n + ext_b),
             (_ARC_RIGHT, mitre & left, B - tip),
             (_B_RIGHT_NEXT, left, B - h * n1),
             (_CENTRE, left | right, B),
             (_B_LEFT_NEXT, right, B + h * n1),
             (_ARC_LEFT, mitre & right, B + tip),
             (_B_LEFT, every, B + h * n + ext_b),
             (_A_LEFT, every, A + h * n + ext_a)]
    # arc interiors: (slot, mask, centre, first unit radius, counter-clockwise sweep)
    half = np.full(nseg, np.pi)
    arcs = [(_ARC_RIGHT, round_join & left, B, -n, seg.turn),
            (_ARC_RIGHT, round_join & joins.reversal, B, -n, half),
            (_ARC_RIGHT, end_cap & (cap == Cap.ROUND), B, -n, half),
            (_ARC_LEFT, round_join & right, B, n1, seg.turn),
            (_ARC_START, start_cap & (cap == Cap.ROUND), A, n, half)]
    # the entries sharing a slot exclude each other, so each slot has one source per ring
    counts = np.zeros((nseg, 10), np.int64)
    for slot, mask, _ in fixed:
        counts[:, slot] += mask
    arc_counts = []
    arc_floats = [np.where(mask, np.maximum(np.ceil(sweep / step), 1) - 1, 0.0)
                  for _, mask, _, _, sweep in arcs]
    charge(float(counts.sum()) + float(sum(k.sum() for k in arc_floats)), "points",
           "tolerance", f"outlining a stroke of width {2 * h:g}; use a larger tolerance")
    for (slot, *_), k_float in zip(arcs, arc_floats, strict=True):
        k = k_float.astype(np.int64)
        counts[:, slot] += k
        arc_counts.append(k)

    offsets = (np.cumsum(counts.ravel()) - counts.ravel()).reshape(counts.shape)
    out = np.empty((int(counts.sum()), 2))
    for slot, mask, pts in fixed:
        out[offsets[mask, slot]] = pts[mask]
    for (slot, _, centre, r0, sweep), k in zip(arcs, arc_counts, strict=True):
        rows = np.repeat(np.arange(nseg), k)
        if len(rows) == 0:
            continue
        j = np.arange(len(rows)) - np.repeat(np.cumsum(k) - k, k) + 1
        angle = sweep[rows] * j / (k[rows] + 1)
        out[offsets[rows, slot] + j - 1] = _on_circle(centre[rows], r0[rows], angle, h)
    out.setflags(write=False)
    return np.split(out, np.cumsum(counts.sum(axis=1))[:-1])


def chord_angle(h: float, tol: float) -> float:
    """The largest angle (radians, at most 2π) of a chord of a circle of radius ``h`` whose
    sagitta ``h (1 - cos(angle / 2))`` is at most ``tol``; written with ``asin`` so that it
    stays positive when ``tol / h`` is below float64 rounding (``1 - tol / h == 1``)."""
    return 4.0 * math.asin(math.sqrt(min(1.0, tol / (2.0 * h))))


def _number(value: object, low: float, where: str, expected: str) -> float:
    try:
        x = float(value)  # type: ignore[arg-type]  # any value: failures are caught
    except (TypeError, ValueError):
        x = math.nan
    if not (math.isfinite(x) and x >= low):
        raise InputError(f"expected {expected}, got {value!r}", where)
    return x


def _on_circle(centre: np.ndarray, r0: np.ndarray, angle: np.ndarray, h: float) -> np.ndarray:
    """``centre + h R(angle) r0`` (counter-clockwise in the shoelace sense)."""
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    perp = np.stack([-r0[:, 1], r0[:, 0]], axis=1)
    on: np.ndarray = centre + h * (c * r0 + s * perp)
    return on


def _dot(q: np.ndarray, h: float, cap: str, step: float) -> list[np.ndarray]:
    """The stroke of a single point: a disc, an axis-aligned square or nothing."""
    if cap == "butt":
        return []
    if cap == "square":
        ring = q + h * np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    else:
        count = max(4.0, math.ceil(2.0 * math.pi / step))
        charge(count, "points", "tolerance", f"a round dot of width {2 * h:g}; use a larger "
               "tolerance")
        k = int(count)
        a = 2.0 * math.pi * np.arange(k) / k
        ring = q + h * np.stack([np.cos(a), np.sin(a)], axis=1)
    ring.setflags(write=False)
    return [ring]
