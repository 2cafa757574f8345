"""Glyph outlines of a design: each glyph's document rendered and turned into contours.

Static outlines come from one master; interpolatable outlines from every
master at once, rendered with a fixed subdivision per application (the same
for every master, chosen from the application's path) and checked to have
the same point structure.
"""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

import numpy as np

from skeletal.api import picture
from skeletal.errors import InputError, ValidationError
from skeletal.font.design import FontDesign, GlyphSpec, Master, parse_design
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
    flattened to ``tolerance`` (the path is the same in every master), plus
    ``PROFILE_PIECES`` where width or shear vary along the path (profiles, ribbon)."""
    pts, _ = flatten(app.path, 0.5 * tolerance)
    varying = app.width_profile is not None or app.shear_profile is not None \
        or app.style == "ribbon"
    return int(min(MAX_SUBDIVISION, len(pts) + (PROFILE_PIECES if varying else 0)))


#: Extra pieces per flesh edge of an application whose width or shear varies.
PROFILE_PIECES = 48


def static_glyph(design: FontDesign, glyph: GlyphSpec, master: Master | None = None, *,
                 tolerance: float = TOLERANCE) -> list[Contour]:
    """Overlap-free, fitted, integer contours of the glyph in ``master``."""
    return static_contours(glyph_picture(design, glyph, master, tolerance=tolerance),
                           tolerance)


def static_glyphs(design: FontDesign, master: Master | None = None, *,
                  tolerance: float = TOLERANCE, workers: int = 1) -> dict[str, list[Contour]]:
    """:func:`static_glyph` of every glyph by name, in ``workers`` processes.

    Workers are started fresh (``spawn``: no locks or threads inherited) and each
    checks the design's JSON once; problems of glyph items found anywhere are
    raised together as one ``ValidationError``.
    """
    names = [g.name for g in design.glyphs]
    master_name = (master or design.default).name
    if workers <= 1 or len(names) < 4 * workers:
        parts = [_chunk(design, master_name, tolerance, names)]
    else:
        size = max(1, min(_CHUNK, len(names) // (4 * workers)))
        chunks = [names[i:i + size] for i in range(0, len(names), size)]
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(workers, mp_context=context, initializer=_start,
                                 initargs=(design.raw, design.base_dir, design.source)) as pool:
            parts = list(pool.map(_worker_chunk, chunks, [master_name] * len(chunks),
                                  [tolerance] * len(chunks)))
    problems = [p for part in parts for _, c in part if isinstance(c, tuple) for p in c]
    if problems:
        raise ValidationError(list(dict.fromkeys(problems)), design.source)
    return {n: c for part in parts for n, c in part if not isinstance(c, tuple)}  # none are


#: Glyphs per task of a parallel build; the design a worker process checked.
_CHUNK = 64
_WORKER_DESIGN: FontDesign | None = None


def _start(raw: dict, base_dir, source) -> None:
    global _WORKER_DESIGN
    _WORKER_DESIGN = parse_design(raw, base_dir=base_dir, source=source, check_glyphs=False)


def _worker_chunk(names: list[str], master_name: str,
                  tolerance: float) -> list[tuple[str, list[Contour] | tuple]]:
    assert _WORKER_DESIGN is not None  # set by the pool's initializer
    return _chunk(_WORKER_DESIGN, master_name, tolerance, names)


def _chunk(design: FontDesign, master_name: str, tolerance: float,
           names: list[str]) -> list[tuple[str, list[Contour] | tuple]]:
    """Contours of the named glyphs, or the problems of their items (a tuple of
    ``(pointer, message)``: plain data, so that it crosses process boundaries)."""
    by_name = {g.name: g for g in design.glyphs}
    master = next(m for m in design.masters if m.name == master_name)
    out: list[tuple[str, list[Contour] | tuple]] = []
    for n in names:
        try:
            out.append((n, static_glyph(design, by_name[n], master, tolerance=tolerance)))
        except ValidationError as e:
            out.append((n, tuple(e.problems)))
    return out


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
