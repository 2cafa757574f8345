"""Glyph outlines from rendered pictures (font units, y up, integer grid).

Static glyphs: every visible shape's rings are simplified with its own fill
rule and all shapes unioned with skia-pathops (overlaps removed, outer
contours counter-clockwise: the PostScript/UFO direction), fitted with lines
and cubics within ``tolerance`` font units (:mod:`skeletal.geometry.fit`),
put on the integer grid and started at their lowest-leftmost on-curve point.

Interpolatable glyphs (variable fonts): the rings are kept as they are
(overlapping, lines only), so that masters rendered with the same point
structure stay compatible; directions and start points are chosen on the
default master and applied to every master.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pathops
from fontTools.cu2qu import curve_to_quadratic

from skeletal.font.grid import snap_polygon, snap_quadratic, snap_ring
from skeletal.geometry.fit import fit_picture_rings
from skeletal.geometry.path import LINE, Subpath
from skeletal.model.picture import Picture, ShapeInfo

#: Segments of a dot's circle (``points`` shapes) per radius unit, at least 8.
_DOT_SEGMENTS = 8
#: Share of ``tolerance`` given to the curve fit (the rest is the rendering's).
FIT_SHARE = 0.5
_FLIP = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


@dataclass(frozen=True, eq=False)
class Contour:
    """A closed contour: ``start`` ``(2,)``, then segments ``kinds`` (``LINE``/``CUBIC``)
    with control points ``ctrl`` ``(n, 3, 2)``; integer values, font units, y up.

    ``quadratic``, when given, holds for every segment its TrueType off-curve
    points ``(m, 2)`` (empty for lines): curves are then drawn as those
    quadratic splines, and ``ctrl`` gives only their ends.
    """

    start: np.ndarray
    kinds: np.ndarray
    ctrl: np.ndarray
    quadratic: tuple[np.ndarray, ...] | None = None

    def draw(self, pen) -> None:
        """Draw with a fontTools segment pen (the closing line is implied)."""
        pen.moveTo(_pt(self.start))
        n = len(self.kinds)
        for k in range(n):
            c1, c2, end = self.ctrl[k]
            if self.kinds[k] == LINE:
                if k < n - 1 or not np.array_equal(end, self.start):
                    pen.lineTo(_pt(end))
            elif self.quadratic is not None:
                pen.qCurveTo(*map(_pt, self.quadratic[k]), _pt(end))
            else:
                pen.curveTo(_pt(c1), _pt(c2), _pt(end))
        pen.closePath()

    def reordered(self, start: np.ndarray, order: np.ndarray) -> Contour:
        """The same contour started at ``start`` with its segments in ``order``."""
        quadratic = None if self.quadratic is None else tuple(self.quadratic[k] for k in order)
        return Contour(start, self.kinds[order], self.ctrl[order], quadratic)


def _pt(p) -> tuple[int, int]:
    return int(p[0]), int(p[1])


def filled_rings(picture: Picture, tolerance: float) -> list[tuple[str, list[np.ndarray]]]:
    """``(fill_rule, rings)`` of every visible shape, in font units (y flipped); dots
    become polygons within ``tolerance``; invisible shapes and open unfilled rings
    are left out."""
    out = []
    flipped = picture.transformed(_FLIP)
    for s, info in enumerate(flipped.shapes):
        if not _inked(info):
            continue
        rings: list[np.ndarray] = []
        for pts, closed in flipped.rings_of(s):
            if info.kind == "points":
                rings.extend(_dot(c, info.radius, tolerance) for c in pts)
            elif len(pts) >= 3 and (closed or info.style.fill is not None):
                rings.append(np.asarray(pts))
        if rings:
            out.append((info.style.fill_rule, rings))
    return out


def _inked(info: ShapeInfo) -> bool:
    return info.kind in ("path", "points") and info.style.fill is not None \
        and info.style.opacity > 0


def _dot(centre: np.ndarray, radius: float, tolerance: float) -> np.ndarray:
    """A circle polygon whose sagitta stays within ``tolerance``; counter-clockwise."""
    step = 2.0 * np.arccos(max(-1.0, 1.0 - tolerance / max(radius, 1e-9)))
    n = max(_DOT_SEGMENTS, int(np.ceil(2 * np.pi / max(step, 1e-3))))
    a = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    return centre + radius * np.stack([np.cos(a), np.sin(a)], axis=1)


# -- static glyphs ---------------------------------------------------------------------


def union_rings(shapes: list[tuple[str, list[np.ndarray]]]) -> list[np.ndarray]:
    """The union of every shape's area as rings (outer counter-clockwise, holes clockwise).

    Each shape is simplified with its own fill rule, then the shapes are unioned
    pairwise in a balanced tree of boolean operations (one ``simplify`` of all
    contours together loses area where many of them overlap).
    """
    paths = []
    for rule, rings in shapes:
        path = pathops.Path(fillType=pathops.FillType.EVEN_ODD if rule == "evenodd"
                            else pathops.FillType.WINDING)
        _add_rings(path, rings)
        path.simplify(fix_winding=True, clockwise=False)
        paths.append(path)
    while len(paths) > 1:
        merged = [pathops.op(a, b, pathops.PathOp.UNION, fix_winding=True, clockwise=False)
                  for a, b in zip(paths[::2], paths[1::2], strict=False)]
        paths = merged + ([paths[-1]] if len(paths) % 2 else [])
    out = []
    for contour in paths[0].contours if paths else ():
        pts = [seg[1][-1] for seg in contour.segments if seg[0] != "closePath"]
        if len(pts) >= 3:
            out.append(np.asarray(pts, dtype=np.float64))
    return out


def _add_rings(path: pathops.Path, rings: list[np.ndarray]) -> None:
    pen = path.getPen()
    for ring in rings:
        pen.moveTo(tuple(ring[0]))
        for q in ring[1:]:
            pen.lineTo(tuple(q))
        pen.closePath()


def static_contours(picture: Picture, tolerance: float, *,
                    quadratic: bool = False) -> list[Contour]:
    """The picture's inked area as fitted contours on the integer grid (overlaps removed).

    Within ``tolerance`` font units of the union before they are put on the grid
    (:mod:`skeletal.font.grid`, which moves each coordinate by less than a
    unit); ``quadratic`` turns the cubics into TrueType quadratic splines
    (cu2qu) within another ``tolerance / 2`` first.
    """
    rings = union_rings(filled_rings(picture, tolerance))
    if not rings:
        return []
    pic = Picture.build([(ShapeInfo(), [(r, True) for r in rings])])
    out = []
    for sp in fit_picture_rings(pic, FIT_SHARE * tolerance):
        contour = None if sp is None else _on_grid(  # every ring here is a path's
            sp, (1 - FIT_SHARE) * tolerance if quadratic else None)
        if contour is not None:
            out.append(_lowest_start(contour))
    return out


def _on_grid(sp: Subpath, quadratic: float | None) -> Contour | None:
    """``sp`` on the integer grid (as quadratic splines within ``quadratic`` font units
    when given); ``None`` when nothing of it is left."""
    kinds = np.asarray(sp.kinds).copy()
    cubics = sp.cubics()
    snapped = snap_ring(cubics, kinds == LINE)
    start, ctrl = snapped[0, 0], snapped[:, 1:]
    quads = None
    if quadratic is not None:
        curved = np.flatnonzero(kinds != LINE)
        splines = [np.array(curve_to_quadratic([tuple(p) for p in cubics[k]], quadratic))
                   for k in curved]
        offs = snap_quadratic(splines, snapped[curved, 0], snapped[curved, 3])
        quads = [np.empty((0, 2))] * len(kinds)
        for k, q in zip(curved, offs, strict=True):
            quads[k] = q
    ends = ctrl[:, 2]
    prev = np.vstack([start, ends[:-1]])
    keep = ~((kinds == LINE) & np.all(ends == prev, axis=1))  # lines that rounded away
    kinds, ctrl = kinds[keep], ctrl[keep]
    if len(kinds) < 2 or (len(kinds) == 2 and np.all(kinds == LINE)):
        return None
    nodes = np.vstack([start, ctrl[:, 2]])
    if abs(_shoelace(nodes)) < 0.5 and np.all(kinds == LINE):
        return None
    kept = None if quads is None else tuple(q for q, k in zip(quads, keep, strict=True) if k)
    return Contour(start, kinds, ctrl, kept)


def _shoelace(p: np.ndarray) -> float:
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _lowest_start(c: Contour) -> Contour:
    """The contour started at its on-curve point with the lowest y, then lowest x."""
    nodes = c.ctrl[:, 2]  # the end of segment k is the start of segment k+1
    k = int(np.lexsort((nodes[:, 0], nodes[:, 1]))[0])
    first = (k + 1) % len(c.kinds)
    order = np.r_[first:len(c.kinds), 0:first]
    return c.reordered(nodes[k].copy(), order)


# -- interpolatable glyphs -----------------------------------------------------------------


def raw_rings(picture: Picture, tolerance: float) -> list[np.ndarray]:
    """Every inked ring (font units, y up), overlapping, in picture order."""
    return [r for _, rings in filled_rings(picture, tolerance) for r in rings]


@dataclass(frozen=True)
class RingPlan:
    """Per-ring choices made on the default master: reverse it, and where to start."""

    reverse: tuple[bool, ...]
    start: tuple[int, ...]


def plan_rings(rings: list[np.ndarray]) -> RingPlan:
    """Counter-clockwise rings (nonzero fill of overlapping rings then adds up), each
    started at its lowest-leftmost point."""
    reverse, start = [], []
    for r in rings:
        rev = _shoelace(r) < 0
        q = r[::-1] if rev else r
        reverse.append(rev)
        start.append(int(np.lexsort((q[:, 0], q[:, 1]))[0]))
    return RingPlan(tuple(reverse), tuple(start))


def planned_contours(rings: list[np.ndarray], plan: RingPlan) -> list[Contour]:
    """Line contours of ``rings`` on the integer grid, oriented and started per ``plan``
    (point counts are kept, so masters stay compatible)."""
    out = []
    for r, rev, k in zip(rings, plan.reverse, plan.start, strict=True):
        q = snap_polygon(r[::-1] if rev else r)
        q = np.roll(q, -k, axis=0)
        nxt = np.vstack([q[1:], q[:1]])
        ctrl = np.stack([q + (nxt - q) / 3.0, q + 2.0 * (nxt - q) / 3.0, nxt], axis=1)
        out.append(Contour(q[0], np.zeros(len(q), np.int8), ctrl))
    return out
