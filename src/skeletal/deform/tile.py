"""Tile mode (DESIGN §8): copies of a stroke laid end to end along the path.

Like Illustrator's pattern brush. Each copy keeps the stroke's own aspect
at the application's width: its length along the path is ``b·|w|/t`` (page
units; ``b`` backbone length, ``t`` thickness). A run of path of length ``R``
holds ``n = max(1, round(R / c))`` copies stretched (or squeezed) slightly to
``R / n`` each; with ``spacing`` the copies keep their length ``c`` and the
run holds as many as fit with gaps of at least ``spacing·c``, the rest of the
run spread evenly over the gaps. Optional start and end tiles take the ends
of the path; a corner tile is centred on every corner of the path (a vertex
without a continuous tangent), and the runs between are filled with copies.

A copy is a piece of the straight frame ``[offset, offset + length]``; the
caller anchors each copy's flesh in its piece and bends all of them in one
kernel call, so neighbours that meet in the straight frame meet on the page.
With corner tiles the path gets extra (smooth) vertices at each corner tile's
ends, so that the mitre joint's turn of the lines across the path happens
inside the corner tile and the copies between stay square to the path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from skeletal.deform.bend import BendPath, prepare
from skeletal.limits import charge
from skeletal.model.application import Application
from skeletal.model.stroke import Stroke

#: Runs shorter than this (page units) hold no copy.
_EMPTY = 1e-9
#: Work charged per copy (points): its piece, sections and frame, besides its flesh.
POINTS_PER_COPY = 64


@dataclass(frozen=True)
class Piece:
    """``stroke`` applied straight along the arc lengths ``offset … offset + length``."""

    stroke: Stroke
    offset: float
    length: float


def copy_length(stroke: Stroke, width: float) -> float:
    """The page length of one copy at its own aspect: ``b·|width|/t``."""
    return stroke.backbone_length * abs(width) / stroke.thickness


def fill(start: float, end: float, c: float, spacing: float | None) -> list[tuple[float, float]]:
    """``(offset, length)`` of the copies of length ``c`` that fill ``[start, end]``."""
    run = end - start
    if run <= _EMPTY:
        return []
    if spacing is None:
        n = _charged(max(1.0, round(run / c)))
        step = run / n
        return [(start + i * step, step) for i in range(n)]
    gap = spacing * c
    n = _charged(max(1.0, math.floor((run + gap) / (c + gap) * (1 + 1e-12))))
    if n == 1:
        return [(start + 0.5 * (run - c), c)]
    gap = (run - n * c) / (n - 1)
    return [(start + i * (c + gap), c) for i in range(n)]


def _charged(copies: float) -> int:
    """``copies`` as an int, charged to the work budget first (each copy is a piece, its
    sections and its share of the bending: :data:`POINTS_PER_COPY` points)."""
    charge(copies * POINTS_PER_COPY, "points", "width",
           f"{copies:,.0f} copies in tile mode; use a larger width or a shorter path")
    return int(copies)


def layout(app: Application, length: float, corners: np.ndarray) -> list[Piece]:
    """The pieces of ``app`` in tile mode along a path of ``length`` page units whose
    corners are at the arc lengths ``corners`` (sorted, interior)."""
    w = app.nominal_width
    c = copy_length(app.stroke, w)
    ends = [0.0 if t is None else copy_length(t, w) for t in (app.start_tile, app.end_tile)]
    if sum(ends) > length:  # end tiles longer than the path share it
        ends = [e * length / sum(ends) for e in ends]
    lo, hi = ends[0], length - ends[1]
    pieces = []
    if app.start_tile is not None:
        pieces.append(Piece(app.start_tile, 0.0, lo))
    bounds = [(lo, lo)]
    if app.corner_tile is not None:
        half = 0.5 * copy_length(app.corner_tile, w)
        at = [float(x) for x in corners if lo < x < hi]
        for k, x in enumerate(at):
            prev = at[k - 1] if k else lo
            nxt = at[k + 1] if k + 1 < len(at) else hi
            h = min(half, x - lo, hi - x, 0.5 * (x - prev), 0.5 * (nxt - x))
            bounds.append((x - h, x + h))
            pieces.append(Piece(app.corner_tile, x - h, 2 * h))
    bounds.append((hi, hi))
    for (_, a), (b, _) in zip(bounds[:-1], bounds[1:], strict=True):
        pieces.extend(Piece(app.stroke, o, ln) for o, ln in fill(a, b, c, app.spacing))
    if app.end_tile is not None:
        pieces.append(Piece(app.end_tile, hi, length - hi))
    return sorted((p for p in pieces if p.length > _EMPTY), key=lambda p: p.offset)


def split_at(bp: BendPath, cuts: npt.ArrayLike, joint: str, mitre_limit: float) -> BendPath:
    """``bp`` with extra smooth vertices at the arc lengths ``cuts`` (those strictly inside
    a segment): the same polyline, whose constant-``X`` lines no longer turn across
    the cut."""
    S = bp.S
    at = np.unique(np.asarray(cuts, dtype=np.float64))
    scale = max(bp.length, 1.0)
    j = np.clip(np.searchsorted(S, at, side="right") - 1, 0, bp.segment_count - 1)
    inside = (at - S[j] > 1e-9 * scale) & (S[j + 1] - at > 1e-9 * scale)
    at, j = at[inside], j[inside]
    if not len(at):
        return bp
    new = bp.points[j] + (at - S[j])[:, None] * bp.T[j]
    key = np.concatenate([S, at])
    order = np.argsort(key, kind="stable")
    pts = np.concatenate([bp.points, new])[order]
    corner = np.concatenate([bp.corner, np.zeros(len(at), bool)])[order]
    ends = [(b[1], -b[0]) for b in (bp.B[0], bp.B[-1])]  # tangents of the end normals
    return prepare(pts, corner, joint, mitre_limit, ends)
