"""``apply``: one application of a stroke along a path, to a page Picture; and the
evaluation of a definition's flesh (its nested applications included) that it bends.

Both take an :class:`~skeletal.deform.evaluation.Evaluation`: its cache
memoises flattened flesh and condensation sets for the duration of one drawing,
and its ``recursion`` renderer draws strokes that apply themselves.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from skeletal.deform.evaluation import Evaluation, evaluation_or_new
from skeletal.deform.frame import anchored_frame, sections, width_shear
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
    normal_angle,
)
from skeletal.deform.refine import refine
from skeletal.errors import RecursionLimitError
from skeletal.model.application import Application
from skeletal.model.drawing import shapes_picture
from skeletal.model.picture import Picture, ShapeInfo, ring_signed_areas
from skeletal.model.shapes import ApplicationShape
from skeletal.model.stroke import Stroke


def apply(app: Application, evaluation: Evaluation | None = None) -> Picture:
    """The stroke's flesh bent, stretched, sheared and twisted along the path (page units).

    Output error against the exact mapping of the flesh is bounded by
    ``app.tolerance`` (half for path flattening, half for flesh flattening and
    refinement). Shapes with ``backface == "hide"`` whose rings reverse
    orientation are dropped. Without an ``evaluation`` a fresh one is used (it has
    no recursion renderer: :func:`skeletal.api.apply` supplies one).
    """
    evaluation = evaluation_or_new(evaluation)
    stroke = app.stroke
    bp = bend_path(app)
    sec = sections(stroke, app, bp.length)
    flesh = flesh_picture(stroke, definition_tolerance(app, sec), evaluation)
    if flesh.shape_count == 0:
        return flesh
    px, py = stroke.local(flesh.coords)
    X, Y, g = anchored_frame(stroke, app, sec, px, py, flesh.anchors)
    theta = normal_angle(bp)
    kernel = bend_kernel(app)

    def sheared(rows):
        return width_shear(app, sec, theta, rows[:, 0], rows[:, 1], rows[:, 2])

    def mapping(rows):
        Xs, Ys = sheared(rows)
        return kernel(bp, Xs, Ys)

    rows = np.stack([X, Y, g], axis=1)
    kinds = np.array([s.kind for s in flesh.shapes])
    ring_refine = (kinds[flesh.ring_shape()] != "points") if flesh.ring_count else np.zeros(0, bool)
    coords, offsets = refine(rows, flesh.ring_offsets, flesh.ring_closed, ring_refine, mapping,
                             lambda r: sheared(r)[0], bp.S[1:-1], (1 - PATH_SHARE) * app.tolerance)
    shapes = _scaled_shapes(flesh, abs(app.nominal_width / stroke.thickness))
    coords, offsets, shapes = warp_images(
        flesh, rows, coords, offsets, shapes, mapping, lambda r: sheared(r)[0], bp.S[1:-1],
        (1 - PATH_SHARE) * app.tolerance,
        frame=lambda xy, ids: np.stack(
            anchored_frame(stroke, app, sec, *stroke.local(xy), ids), axis=1))
    out = Picture(coords, offsets, flesh.ring_closed, flesh.shape_offsets, shapes)
    return _hide_backfaces(flesh, out)


def _scaled_shapes(flesh: Picture, k: float) -> tuple[ShapeInfo, ...]:
    return tuple(
        ShapeInfo(s.kind, s.style, s.radius * k, s.image, s.hide_backface)
        if s.kind == "points" else s
        for s in flesh.shapes
    )


def _hide_backfaces(before: Picture, after: Picture) -> Picture:
    hide = np.array([s.hide_backface for s in after.shapes])
    if not hide.any():
        return after
    a0 = ring_signed_areas(before.coords, before.ring_offsets)
    a1 = ring_signed_areas(after.coords, after.ring_offsets)
    flipped = (np.sign(a0) * np.sign(a1)) < 0
    shape_of = after.ring_shape()
    reversed_ = np.zeros(after.shape_count, bool)
    np.logical_or.at(reversed_, shape_of, flipped)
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
    if isinstance(stroke, _GivenFlesh):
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
                parts.append(shapes_picture(run, tolerance, stroke.anchor_index))
                run = []
            nested = nested_application(stroke, shape, target, tolerance)
            parts.append(apply(nested, evaluation))  # its vertices carry no anchors (-1)
        if run:
            parts.append(shapes_picture(run, tolerance, stroke.anchor_index))
        return Picture.concat(parts)

    return evaluation.cache.get("condensation", (stroke, float(tolerance)), make)


def map_picture(app: Application, picture: Picture,
                evaluation: Evaluation | None = None) -> Picture:
    """``picture`` (in ``app.stroke``'s definition coordinates, already flattened) mapped
    through ``app`` by :func:`apply`: refined and bent within ``app.tolerance``.
    Vertex anchors of ``picture`` refer to ``app.stroke``'s anchors."""
    s = app.stroke
    given = _GivenFlesh(s.backbone, s.thickness, s.shapes, s.anchors, (), None, s.name, s.scope,
                        picture=picture)
    return apply(replace(app, stroke=given), evaluation)


@dataclass(frozen=True, eq=False)
class _GivenFlesh(Stroke):
    """A stroke whose flesh is a ready Picture (for :func:`map_picture`)."""

    picture: Picture | None = None
