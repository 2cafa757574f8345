"""Glyph outlines of a design: each glyph's document rendered and turned into contours.

Static outlines come from one master; interpolatable outlines from every
master at once, rendered with a fixed subdivision per application (the same
for every master, chosen from the application's path) and checked to have
the same point structure.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from skeletal.api import picture
from skeletal.cluster import dask_client, ordered_map
from skeletal.errors import InputError, ValidationError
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
TOLERANCE = 0.1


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
                 tolerance: float = TOLERANCE, quadratic: bool = False) -> list[Contour]:
    """Overlap-free, fitted, integer contours of the glyph in ``master`` (TrueType
    quadratic splines if ``quadratic``)."""
    return static_contours(glyph_picture(design, glyph, master, tolerance=tolerance),
                           tolerance, quadratic=quadratic)


@dataclass(frozen=True)
class GlyphJob:
    """What to make of every glyph: the static contours of master ``master`` (TrueType
    quadratic splines if ``quadratic``), or, when ``master`` is ``None``, the
    interpolatable contours of every master (:func:`interpolatable_glyph`)."""

    master: str | None
    tolerance: float = TOLERANCE
    quadratic: bool = False

    def run(self, design: FontDesign, glyph: GlyphSpec):
        if self.master is None:
            return interpolatable_glyph(design, glyph, tolerance=self.tolerance)
        master = next(m for m in design.masters if m.name == self.master)
        return static_glyph(design, glyph, master, tolerance=self.tolerance,
                            quadratic=self.quadratic)


def static_glyphs(design: FontDesign, master: Master | None = None, *,
                  tolerance: float = TOLERANCE, quadratic: bool = False,
                  workers: int | None = None,
                  scheduler: str | None = None) -> dict[str, list[Contour]]:
    """:func:`static_glyph` of every glyph by name (see :func:`map_glyphs`)."""
    job = GlyphJob((master or design.default).name, tolerance, quadratic)
    return map_glyphs(design, job, workers=workers, scheduler=scheduler)


def map_glyphs(design: FontDesign, job: GlyphJob, *, workers: int | None = None,
               scheduler: str | None = None) -> dict:
    """``job.run`` of every glyph by name: in this process, or in batches of glyphs on a
    Dask cluster (:mod:`skeletal.cluster`: ``workers`` local processes, or the
    cluster of ``scheduler``) with the same result.

    The design goes to every worker once, with its glyph items unchecked (see
    ``check_glyphs``): each worker checks the glyphs it draws. Problems of glyph
    items found anywhere are raised together as one ``ValidationError``.
    """
    if workers is None and scheduler is None:
        return _collected(design, [_batch((design, job), [g.name for g in design.glyphs])])
    with dask_client(workers, scheduler) as client:
        return glyphs_on(client, design, job)


def glyphs_on(client, design: FontDesign, job: GlyphJob) -> dict:
    """:func:`map_glyphs` on the workers of a ``distributed.Client``."""
    names = [g.name for g in design.glyphs]
    size = max(1, min(_BATCH, -(-len(names) // _BATCHES)))
    batches = [names[i:i + size] for i in range(0, len(names), size)]
    fresh = replace(design, _documents={}, _scopes={})  # caches stay behind
    return _collected(design, list(ordered_map(client, _batch, batches, (fresh, job))))


def _collected(design: FontDesign, parts: list) -> dict:
    problems = [p for part in parts for _, c in part if isinstance(c, tuple) for p in c]
    if problems:
        raise ValidationError(list(dict.fromkeys(problems)), design.source)
    return {n: c for part in parts for n, c in part if not isinstance(c, tuple)}  # none are


#: Glyphs per batch on a cluster: at most ``_BATCH``, and ``_BATCHES`` batches or more.
_BATCH = 64
_BATCHES = 16


def _batch(shared: tuple[FontDesign, GlyphJob], names: list[str]) -> list[tuple[str, object]]:
    """``job.run`` of the named glyphs, or the problems of their items (a tuple of
    ``(pointer, message)``: plain data, so that it crosses process boundaries)."""
    design, job = shared
    by_name = {g.name: g for g in design.glyphs}
    out: list[tuple[str, object]] = []
    for n in names:
        try:
            out.append((n, job.run(design, by_name[n])))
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
