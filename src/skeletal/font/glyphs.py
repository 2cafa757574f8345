"""Glyph outlines of a design: each glyph's document rendered and turned into contours.

Static outlines come from one master; interpolatable outlines from every
master at once, rendered with a fixed subdivision per application (the same
for every master, chosen from the application's path) and checked to have
the same point structure.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from skeletal.api import picture
from skeletal.errors import InputError
from skeletal.font.design import FontDesign, GlyphSpec, Master
from skeletal.font.outline import (
    Contour,
    plan_rings,
    planned_contours,
    raw_rings,
    static_contours,
)
from skeletal.geometry.flatten import flatten
from skeletal.model.application import MAX_SUBDIVISION, Application
from skeletal.model.picture import Picture

#: Default largest outline error, in font units (before rounding to the integer grid).
TOLERANCE = 0.25


def glyph_picture(design: FontDesign, glyph: GlyphSpec, master: Master | None = None, *,
                  tolerance: float = TOLERANCE, fixed: bool = False) -> Picture:
    """The glyph drawn in design units (y down, baseline y = 0), within ``tolerance``.

    ``fixed`` renders every application with a subdivision that depends only on
    its path (see :func:`fixed_pieces`), for interpolation-compatible masters.
    """
    doc = design.document(glyph, master, fixed=fixed)
    if fixed:
        items = tuple(replace(item, subdivision=fixed_pieces(item, tolerance))
                      if isinstance(item, Application) else item for item in doc.items)
        doc = replace(doc, items=items)
    try:
        return picture(doc, tolerance)
    except InputError as e:
        where = f"/glyphs/{glyph.name}" + (f" ({e.where})" if e.where else "")
        raise InputError(e.message, where) from None


def fixed_pieces(app: Application, tolerance: float) -> int:
    """Pieces per flesh edge for ``app``: one more than the segments of its path
    flattened to ``tolerance`` (the path is the same in every master)."""
    pts, _ = flatten(app.path, 0.5 * tolerance)
    return int(min(MAX_SUBDIVISION, max(1, len(pts))))


def static_glyph(design: FontDesign, glyph: GlyphSpec, master: Master | None = None, *,
                 tolerance: float = TOLERANCE) -> list[Contour]:
    """Overlap-free, fitted, integer contours of the glyph in ``master``."""
    return static_contours(glyph_picture(design, glyph, master, tolerance=tolerance),
                           tolerance)


def interpolatable_glyph(design: FontDesign, glyph: GlyphSpec, *,
                         tolerance: float = TOLERANCE) -> dict[str, list[Contour]]:
    """Line contours of the glyph in every master (by master name), point for point
    compatible; raises ``InputError`` naming the glyph and masters if they are not."""
    rings = {m.name: raw_rings(glyph_picture(design, glyph, m, tolerance=tolerance,
                                             fixed=True), tolerance)
             for m in design.masters}
    default = design.default.name
    base = [len(r) for r in rings[default]]
    for name, rs in rings.items():
        sizes = [len(r) for r in rs]
        if sizes != base:
            raise InputError(_incompatible(default, name, base, sizes),
                             f"/glyphs/{glyph.name}")
    plan = plan_rings(rings[default])
    return {name: planned_contours(rs, plan) for name, rs in rings.items()}


def _incompatible(a: str, b: str, sa: list[int], sb: list[int]) -> str:
    if len(sa) != len(sb):
        detail = f"{len(sa)} against {len(sb)} contours"
    else:
        k = int(np.flatnonzero(np.array(sa) != np.array(sb))[0])
        detail = f"contour {k} has {sa[k]} against {sb[k]} points"
    return (f'masters "{a}" and "{b}" are not interpolation-compatible ({detail}); give '
            "their strokes the same flesh topology and the same extent along the backbone")
