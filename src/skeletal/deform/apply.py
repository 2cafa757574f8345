"""``apply``: one application of a stroke along a path, to a page Picture; and the
evaluation of a definition's flesh (its nested applications included) that it bends.

Both take an :class:`~skeletal.deform.evaluation.Evaluation`: its cache
memoises flattened flesh and condensation sets for the duration of one drawing,
and its ``recursion`` renderer draws strokes that apply themselves.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from skeletal.defaults import Method, StrokeStyle
from skeletal.deform.bend import BendPath
from skeletal.deform.cubic_map import Stages, map_runs, ring_polylines, segment_runs
from skeletal.deform.evaluation import Evaluation, evaluation_or_new
from skeletal.deform.frame import anchored_frame, flipped, mirrors, sections, width_shear
from skeletal.deform.higher import (
    applications,
    check_cycles,
    is_recursive,
    label,
    nested_application,
    target_stroke,
)
from skeletal.deform.image import warp_images
from skeletal.deform.mapping import (
    PATH_SHARE,
    bend_kernel,
    bend_path,
    definition_tolerance,
    maps_curves,
    normal_angle,
    path_share,
)
from skeletal.deform.paint import bend_paints, relayered
from skeletal.deform.prepared import Prepared, local_points, prepare, shared
from skeletal.deform.refine import PlainMap, refine
from skeletal.deform.rigid import rigid_correction
from skeletal.deform.smooth_path import smooth_path
from skeletal.deform.tile import Piece, layout, split_at
from skeletal.errors import RecursionLimitError
from skeletal.limits import charge, check_magnitude
from skeletal.model.application import Application
from skeletal.model.drawing import shapes_picture
from skeletal.model.picture import Picture, RingCurves, ShapeInfo, ring_signed_areas
from skeletal.model.shapes import ApplicationShape
from skeletal.model.stroke import Stroke
from skeletal.model.tint import tinted

#: Share of the flesh's tolerance that directly mapped cubics may use against the exact
#: map; the rest bounds the polylines flattened from them.
CURVE_SHARE = 0.8


def pieces(app: Application, bp: BendPath) -> list[Piece]:
    """The straight-frame pieces of ``app``: the whole path, or its tiles."""
    if app.brush_mode == "tile":
        return layout(app, bp.length, bp.S[bp.corner])
    return [Piece(app.stroke, 0.0, bp.length)]


#: Straight-frame ``X``, ``Y`` and width-profile weight ``g`` of some points, each ``(n,)``.
_Rows = tuple[np.ndarray, np.ndarray, np.ndarray]


class _Straight:
    """The straight frame of every piece of an application, and its page mapping.

    Rows are ``(X, Y, g, Dx, Dy)``: arc length and lateral offset before width
    and shear, the width-profile weight ``g`` and the rigid correction ``D``
    (page units; :mod:`skeletal.deform.rigid`).
    """

    def __init__(self, app: Application, bp: BendPath, evaluation: Evaluation):
        self.pieces = pieces(app, bp)
        if app.brush_mode == "tile" and app.corner_tile is not None:
            ends = [x for p in self.pieces if p.stroke is app.corner_tile
                    for x in (p.offset, p.offset + p.length)]
            bp = split_at(bp, ends, app.joint, app.mitre_limit)
        self.app, self.bp, self.evaluation = app, bp, evaluation
        self.whole = sections(app.stroke, app, bp.length)
        self.kernel = bend_kernel(app)
        self._memo: dict[tuple[int, float, int, int], tuple[np.ndarray, np.ndarray, _Rows]] = {}
        self.secs = [self.whole if p.stroke is app.stroke and p.length == bp.length
                     else sections(p.stroke, app, p.length) for p in self.pieces]

    @functools.cached_property
    def _normal_angle(self) -> Callable[[np.ndarray], np.ndarray]:
        return normal_angle(self.bp)

    def theta(self, X: np.ndarray) -> np.ndarray:
        """The path normal's page angle (radians) at arc lengths ``X``
        (:func:`~skeletal.deform.mapping.normal_angle`, framed on first use)."""
        return self._normal_angle(X)

    def plain_map(self) -> PlainMap | None:
        """:meth:`page` as data where it can be (constant width and shear, the sausage
        style, the skeletal method), for refinement in one compiled call."""
        app = self.app
        if (app.width_profile is not None or app.shear_profile is not None
                or app.style != StrokeStyle.SAUSAGE or app.method == Method.NAIVE):
            return None
        phi = np.radians(app.shear)  # as width_shear computes it
        return PlainMap(self.bp, np.sin(phi), np.cos(phi))

    def sheared(self, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return width_shear(self.app, self.whole, self.theta, rows[:, 0], rows[:, 1], rows[:, 2])

    def page(self, rows: np.ndarray) -> np.ndarray:
        """Rows ``(n, 3+)`` to page points (rigid correction added when present)."""
        Xs, Ys = self.sheared(rows)
        out = self.kernel(self.bp, Xs, Ys)  # a new array: the correction is added in place
        if rows.shape[1] >= 5:
            out += rows[:, 3:5]
        return out

    def rigid_angle(self, X: np.ndarray) -> np.ndarray:
        """The normal's page angle (radians) that a rigid part at ``X`` turns by: ``θ(X)``,
        but at a corner (within ``1e-9`` of its arc length, relative) the bisector's,
        so that a part anchored on a corner sits square to it."""
        angle = self.theta(X)
        bp = self.bp
        k = np.clip(np.searchsorted(bp.S, X), 0, len(bp.S) - 1)
        k = np.where((k > 0) & (np.abs(bp.S[k - 1] - X) < np.abs(bp.S[k] - X)), k - 1, k)
        at = bp.corner[k] & (np.abs(bp.S[k] - X) <= 1e-9 * max(bp.length, 1.0))
        if at.any():
            B = bp.B[k[at]]
            angle = angle.copy()
            angle[at] = np.arctan2(B[:, 1], B[:, 0])
        return angle

    def frame(self, k: int, px: np.ndarray, py: np.ndarray, ids: np.ndarray,
              memo: bool = True) -> np.ndarray:
        """Rows ``(n, 3)`` of points ``(px, py)`` (along the definition's ``u``, ``v``) with
        anchors ``ids`` in piece ``k``, flipped as the application says.

        Without a width profile a piece's rows depend on its offset only by a shift,
        so copies of one stroke and length share them (memoised per points array,
        unless ``memo`` is false)."""
        piece = self.pieces[k]
        shared = self.app.width_profile is None
        key = (id(piece.stroke), piece.length, id(px), id(ids))
        hit = self._memo.get(key) if shared and memo else None
        if hit is not None and hit[0] is px and hit[1] is ids:
            X, Y, g = hit[2]
        else:
            X, Y, g = anchored_frame(piece.stroke, self.app, self.secs[k], px, py, ids,
                                     0.0 if shared else piece.offset, self.bp.length)
            if shared and memo:
                self._memo[key] = (px, ids, (X, Y, g))
        X, Y = flipped(self.app, self.bp.length, X + piece.offset if shared else X, Y)
        return np.stack([X, Y, g], axis=1)

    def rows(self, k: int, xy: np.ndarray, ids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Full rows ``(n, 5)`` of definition points ``xy`` in piece ``k``, and which of
        them are rigid."""
        px, py, rigid, opx, opy = local_points(self.pieces[k].stroke, xy, ids)
        return self.prepared_rows(k, Prepared(Picture.empty(), px, py, rigid, opx, opy,
                                              np.zeros(0, bool)), ids), rigid

    def prepared_rows(self, k: int, prep: Prepared, ids: np.ndarray) -> np.ndarray:
        """Full rows ``(n, 5)`` of the prepared points ``prep`` (anchors ``ids``) in piece ``k``."""
        base = self.frame(k, prep.px, prep.py, ids)
        origins = base
        if prep.rigid.any():  # only the rigid vertices' origins are used (the frame is per point)
            rigid = prep.rigid
            origins = np.zeros_like(base)
            origins[rigid] = self.frame(k, prep.origin_px[rigid], prep.origin_py[rigid],
                                        ids[rigid], memo=False)
        D = rigid_correction(prep.rigid, base, origins, self.page, self.rigid_angle)
        return np.concatenate([base, D], axis=1)

    def flesh(self) -> tuple[Picture, np.ndarray, np.ndarray, list[int], np.ndarray]:
        """The flesh of every piece in one Picture (definition coordinates), its rows,
        which vertices are rigid, the piece of every shape and which rings refinement
        subdivides."""
        tol: dict[int, float] = {}
        for piece, sec in zip(self.pieces, self.secs, strict=True):
            t = definition_tolerance(self.app, piece.stroke, sec)
            tol[id(piece.stroke)] = min(t, tol.get(id(piece.stroke), t))
        pics, rows, rigid, owner, refine_ = [], [], [], [], []
        for k, piece in enumerate(self.pieces):
            prep = prepared_flesh(piece.stroke, tol[id(piece.stroke)], self.evaluation)
            pic = prep.picture
            charge(len(pic.coords), "points", None, "bending the flesh")
            rows.append(self.prepared_rows(k, prep, pic.vertex_anchors))
            pics.append(pic)
            rigid.append(prep.rigid)
            refine_.append(prep.ring_refine)
            owner.extend([k] * pic.shape_count)
        if not pics:
            return Picture.empty(), np.zeros((0, 5)), np.zeros(0, bool), [], np.zeros(0, bool)
        return (Picture.concat(pics), np.concatenate(rows), np.concatenate(rigid), owner,
                np.concatenate(refine_))


def apply(app: Application, evaluation: Evaluation | None = None) -> Picture:
    """The stroke's flesh bent, stretched, sheared and twisted along the path (page units).

    Output error against the exact mapping of the flesh is bounded by
    ``app.tolerance`` (half for path flattening, half for flesh flattening and
    refinement). Shapes with ``backface == "hide"`` whose rings reverse
    orientation are dropped. In tile mode the flesh of every copy is anchored
    in its own piece of the straight frame and all are bent at once; ``flip``
    mirrors the straight frame; ``tint`` recolours the result. Without an
    ``evaluation`` a fresh one is used (it has no recursion renderer:
    :func:`skeletal.api.apply` supplies one).
    """
    evaluation = evaluation_or_new(evaluation)
    frame = _Straight(app, framed_path(app, evaluation), evaluation)
    bp = frame.bp
    flesh, rows, rigid, owner, ring_refine = frame.flesh()
    if flesh.shape_count == 0:
        return flesh
    tolerance = (1 - PATH_SHARE) * app.tolerance

    def split_x(r: np.ndarray) -> np.ndarray:
        return frame.sheared(r)[0]

    curved = _curve_rings(app, flesh, rigid, ring_refine)
    coords, offsets = refine(*_refined_rings(flesh, rows, ring_refine, ~curved),
                             frame.page, split_x, bp.S[1:-1], tolerance,
                             pieces=app.subdivision, length=bp.length, plain=frame.plain_map())
    coords, offsets, curves = _with_curves(frame, flesh, owner, curved, coords, offsets,
                                           (1 - path_share(app)) * app.tolerance)
    shapes = _scaled_shapes(flesh, [abs(app.nominal_width / frame.pieces[k].stroke.thickness)
                                    for k in owner])
    coords, offsets, shapes = warp_images(
        flesh, rows, coords, offsets, shapes, frame.page, split_x, bp.S[1:-1], tolerance,
        frame=lambda xy, ids, s: frame.rows(owner[s], xy, ids)[0])
    check_magnitude(coords, None, "the bent stroke")
    shapes = bend_paints(flesh, shapes, frame.page, split_x, bp.S[1:-1], tolerance,
                         lambda xy, ids, s: frame.rows(owner[s], xy, ids)[0])
    out = Picture(coords, offsets, flesh.ring_closed, flesh.shape_offsets, shapes,
                  curves=curves)
    out = relayered(flesh, out, abs(app.nominal_width / app.stroke.thickness), owner)
    out = _hide_backfaces(flesh, out, mirrors(app))
    return out if app.tint is None else tinted(out, app.tint)


def framed_path(app: Application, evaluation: Evaluation) -> BendPath:
    """:func:`~skeletal.deform.mapping.bend_path` of ``app``, memoised in ``evaluation``'s
    cache (store ``"bend_path"``) under everything it depends on: the path object (paths
    are frozen), its flattening tolerance, the joint and the mitre limit."""
    key = (app.path, float(path_share(app) * app.tolerance), app.joint,
           float(app.mitre_limit))
    return evaluation.cache.get("bend_path", key, lambda: bend_path(app))


def _refined_rings(flesh: Picture, rows: np.ndarray, ring_refine: np.ndarray,
                   plain: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The rows, ring offsets, closed flags and refine flags of the ``plain`` rings
    (those not mapped to cubics): all of ``flesh``'s as they are where every ring is."""
    if plain.all():
        return rows, flesh.ring_offsets, flesh.ring_closed, ring_refine
    offsets = np.concatenate([[0], np.cumsum(np.diff(flesh.ring_offsets)[plain])])
    return (rows[plain[flesh.vertex_ring()]], offsets, flesh.ring_closed[plain],
            ring_refine[plain])


def _curve_rings(app: Application, flesh: Picture, rigid: np.ndarray,
                 ring_refine: np.ndarray) -> Any:
    """Rings mapped directly to cubics (:mod:`skeletal.deform.cubic_map`): path rings
    that have curves, are refined, follow one anchor and have no rigid vertex, when
    ``app.curves`` asks for it. The naive method and fixed subdivisions keep refined
    polylines."""
    R = flesh.ring_count
    if not maps_curves(app) or flesh.curves is None:
        return np.zeros(R, bool)
    vring = flesh.vertex_ring()
    stiff = np.zeros(R, bool)
    np.logical_or.at(stiff, vring, rigid)
    lo = np.full(R, np.iinfo(np.int32).max)
    hi = np.full(R, np.iinfo(np.int32).min)
    np.minimum.at(lo, vring, flesh.vertex_anchors)
    np.maximum.at(hi, vring, flesh.vertex_anchors)
    return flesh.curves.has & ring_refine & ~stiff & (lo == hi)


def _with_curves(frame: _Straight, flesh: Picture, owner: list[int], curved: np.ndarray,
                 coords: np.ndarray, offsets: np.ndarray, tolerance: float) -> Any:
    """The ``curved`` rings mapped to page cubics within ``CURVE_SHARE·tolerance`` and
    flattened within the rest of ``tolerance``, merged in ring order with the refined
    ``coords``/``offsets`` of the other rings. Returns all rings' points and offsets
    and the page curves (``None`` without curved rings)."""
    if not curved.any():
        return coords, offsets, None
    chosen = np.flatnonzero(curved)
    assert flesh.curves is not None  # curved rings have curves
    src = flesh.curves.select(chosen)
    closed = flesh.ring_closed[chosen]
    runs, run_ring = segment_runs(src.ctrl, src.line, src.offsets, closed)
    ring_piece = np.asarray(owner, np.int64)[flesh.ring_shape()[chosen]]
    ring_anchor = flesh.vertex_anchors[flesh.ring_offsets[:-1][chosen]]
    run_piece, run_anchor = ring_piece[run_ring], ring_anchor[run_ring]
    bp = frame.bp

    def straight(q: np.ndarray, run: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        k, ids = run_piece[run], run_anchor[run]
        rows = np.empty((len(q), 3))
        for kk in (np.unique(k) if len(k) and k.min() != k.max() else k[:1]):
            at = k == kk
            px, py = frame.pieces[kk].stroke.local(q[at])
            rows[at] = frame.frame(int(kk), px, py, ids[at], memo=False)
        return frame.sheared(rows)

    def bend(Xs: np.ndarray, Ys: np.ndarray) -> np.ndarray:
        return frame.kernel(bp, Xs, Ys)

    def point_map(q: np.ndarray, run: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        Xs, Ys = straight(q, run)
        return bend(Xs, Ys), Xs

    app = frame.app
    sp = smooth_path(app.path, path_share(app) * app.tolerance, bp)
    corners = bp.S[1:-1][bp.corner[1:-1]]
    mapped = map_runs(runs, point_map, CURVE_SHARE * tolerance, corners, corners,
                      Stages(straight, bend, bp, sp))
    seg_sizes = np.bincount(run_ring[mapped.run], minlength=len(chosen))
    seg_off = np.concatenate([[0], np.cumsum(seg_sizes)])
    cpts, coff = ring_polylines(mapped.ctrl, mapped.line, seg_off, closed,
                                (1.0 - CURVE_SHARE) * tolerance)
    plain = np.flatnonzero(~curved)
    sizes = np.zeros(flesh.ring_count, np.int64)
    sizes[plain], sizes[chosen] = np.diff(offsets), np.diff(coff)
    ring_of = np.concatenate([np.repeat(plain, np.diff(offsets)),
                              np.repeat(chosen, np.diff(coff))])
    pts = np.concatenate([coords, cpts])[np.argsort(ring_of, kind="stable")]
    all_sizes = np.zeros(flesh.ring_count, np.int64)
    all_sizes[chosen] = seg_sizes
    curves = RingCurves(curved, np.concatenate([[0], np.cumsum(all_sizes)]), mapped.ctrl,
                        mapped.line)
    return pts, np.concatenate([[0], np.cumsum(sizes)]), curves


def _scaled_shapes(flesh: Picture, k: list[float]) -> tuple[ShapeInfo, ...]:
    return tuple(
        ShapeInfo(s.kind, s.style, s.radius * ks, s.image, s.hide_backface)
        if s.kind == "points" else s
        for s, ks in zip(flesh.shapes, k, strict=True)
    )


def _hide_backfaces(before: Picture, after: Picture, mirrored: bool = False) -> Picture:
    """Drop hidden-backface shapes whose rings reversed (relative to the definition,
    mirrored by a flip if ``mirrored``)."""
    hide = np.array([s.hide_backface for s in after.shapes])
    if not hide.any():
        return after
    a0 = ring_signed_areas(before.coords, before.ring_offsets)
    a1 = ring_signed_areas(after.coords, after.ring_offsets)
    turned = np.sign(a0) * np.sign(a1) * (-1.0 if mirrored else 1.0) < 0
    shape_of = after.ring_shape()
    reversed_ = np.zeros(after.shape_count, bool)
    np.logical_or.at(reversed_, shape_of, turned)
    return after.select(~(hide & reversed_))


# -- flesh ----------------------------------------------------------------------------


def flesh_picture(stroke: Stroke, tolerance: float,
                  evaluation: Evaluation | None = None) -> Picture:
    """The stroke's flesh as a Picture in definition coordinates, applications evaluated.

    ``tolerance`` is in definition units: every curve, nested application and
    recursive expansion is within it of its exact shape. Shapes keep their
    drawing order; vertices of nested results have anchor -1. A stroke that
    applies itself is drawn by ``evaluation.recursion``; strokes applying
    each other in a cycle raise ``InputError`` naming the cycle.
    """
    if isinstance(stroke, _GivenFlesh) and stroke.picture is not None:
        return stroke.picture
    evaluation = evaluation_or_new(evaluation)
    key = (stroke, float(tolerance))
    if not applications(stroke):
        return evaluation.cache.get("flesh", key, lambda: stroke.flesh(tolerance))
    check_cycles(stroke, evaluation)
    if not is_recursive(stroke):
        return condensation_picture(stroke, tolerance, evaluation)
    if stroke.recursion is None:
        raise RecursionLimitError(
            f"stroke {label(stroke)} applies itself but has no recursion setting "
            '(give {"mode": "ifs"} or {"mode": "expand"})', "recursion")
    if evaluation.recursion is None:
        raise RecursionLimitError(
            f"stroke {label(stroke)} applies itself; draw it with skeletal.apply (or an "
            "evaluation that has a recursion renderer)", "recursion")
    return evaluation.recursion(stroke, tolerance, evaluation)


def prepared_flesh(stroke: Stroke, tolerance: float,
                   evaluation: Evaluation | None = None) -> Prepared:
    """The flesh of :func:`flesh_picture` prepared for bending
    (:mod:`skeletal.deform.prepared`), memoised in ``evaluation``'s cache under
    ``(stroke, tolerance)``: re-applying a definition along any path at the same
    definition-unit tolerance reuses it. Flesh that applies no stroke is also kept
    beside the definition (:func:`~skeletal.deform.prepared.shared`), for any
    evaluation."""
    evaluation = evaluation_or_new(evaluation)
    if isinstance(stroke, _GivenFlesh) and stroke.picture is not None:
        return prepare(stroke, stroke.picture)

    def make() -> Prepared:
        return prepare(stroke, flesh_picture(stroke, tolerance, evaluation))

    if not applications(stroke):  # the same in every evaluation: kept beside the definition
        return evaluation.cache.get("prepared", (stroke, float(tolerance)),
                                    lambda: shared(stroke, tolerance, make))
    return evaluation.cache.get("prepared", (stroke, float(tolerance)), make)


def condensation_picture(stroke: Stroke, tolerance: float,
                         evaluation: Evaluation | None = None) -> Picture:
    """Every flesh object except the stroke's applications of itself, applications
    of other strokes evaluated (definition coordinates, within ``tolerance``)."""
    evaluation = evaluation_or_new(evaluation)

    def make() -> Picture:
        parts, run = [], []
        for shape in stroke.shapes:
            if not isinstance(shape, ApplicationShape):
                run.append(shape)
                continue
            target = target_stroke(stroke, shape)
            if target is stroke:
                continue
            if run:
                parts.append(shapes_picture(run, tolerance, stroke.anchor_index,
                                              stroke.nearest_anchors))
                run = []
            nested = nested_application(stroke, shape, target, tolerance)
            parts.append(apply(nested, evaluation))  # its vertices carry no anchors (-1)
        if run:
            parts.append(shapes_picture(run, tolerance, stroke.anchor_index,
                                              stroke.nearest_anchors))
        return Picture.concat(parts)

    return evaluation.cache.get("condensation", (stroke, float(tolerance)), make)


def map_picture(app: Application, picture: Picture,
                evaluation: Evaluation | None = None) -> Picture:
    """``picture`` (in ``app.stroke``'s definition coordinates, already flattened) mapped
    through ``app`` by :func:`apply`: refined and bent within ``app.tolerance``.
    Vertex anchors of ``picture`` refer to ``app.stroke``'s anchors."""
    s = app.stroke
    given = _GivenFlesh(s.backbone, s.thickness, s.shapes, s.anchors, (), None, s.name,
                        mode=s.mode, scope=s.scope, picture=picture)
    return apply(replace(app, stroke=given), evaluation)


@dataclass(frozen=True, eq=False)
class _GivenFlesh(Stroke):
    """A stroke whose flesh is a ready Picture (for :func:`map_picture`)."""

    picture: Picture | None = None
