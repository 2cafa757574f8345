"""Higher-order strokes (DESIGN §2.7): applications inside a definition's flesh.

An :class:`~skeletal.model.shapes.ApplicationShape` in a flesh is evaluated
in the definition's own coordinates (the named stroke is applied along the
shape's path) and its result is flesh like any other object, in drawing
order. A stroke that applies itself is recursive: its flesh comes from
:mod:`skeletal.recursive`. This module also gives the point mapping of one
application (no refinement), which the recursive renderers compose.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from skeletal.errors import InputError, RecursionLimitError
from skeletal.geometry.path import LINE
from skeletal.model.application import Application
from skeletal.model.drawing import shapes_picture
from skeletal.model.picture import Picture
from skeletal.model.shapes import ApplicationShape
from skeletal.model.stroke import Stroke


def flesh_picture(stroke: Stroke, tolerance: float) -> Picture:
    """The stroke's flesh as a Picture in definition coordinates, applications evaluated.

    ``tolerance`` is in definition units: every curve, nested application and
    recursive expansion is within it of its exact shape. Shapes keep their
    drawing order; vertices of nested results have anchor -1. A stroke that
    applies itself is drawn by its ``recursion`` setting; strokes applying
    each other in a cycle raise ``InputError`` naming the cycle.
    """
    if isinstance(stroke, _GivenFlesh):
        return stroke.picture
    if not any(isinstance(s, ApplicationShape) for s in stroke.shapes):
        return stroke.flesh(tolerance)
    check_cycles(stroke)
    if any(target_stroke(stroke, s) is stroke for s in _applications(stroke)):
        if stroke.recursion is None:
            raise RecursionLimitError(
                f"stroke {_label(stroke)} applies itself but has no recursion setting "
                '(give {"mode": "ifs"} or {"mode": "expand"})', "recursion")
        from skeletal.recursive import recursive_flesh

        return recursive_flesh(stroke, tolerance)
    return condensation_picture(stroke, tolerance)


def condensation_picture(stroke: Stroke, tolerance: float) -> Picture:
    """Every flesh object except the stroke's applications of itself, applications
    of other strokes evaluated (definition coordinates, within ``tolerance``)."""
    key = ("higher", float(tolerance))
    pic = stroke._cache.get(key)
    if pic is not None:
        return pic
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
        parts.append(_apply_picture(_nested(stroke, shape, target, tolerance)))
    if run:
        parts.append(shapes_picture(run, tolerance, stroke.anchor_index,
                                        stroke.nearest_anchors))
    pic = Picture.concat(parts)
    stroke._cache[key] = pic
    return pic


def self_applications(stroke: Stroke, tolerance: float) -> list[Application]:
    """The stroke's applications of itself, in flesh order (paths flattened to
    ``tolerance`` definition units where they are curved)."""
    return [_nested(stroke, s, stroke, tolerance) for s in _applications(stroke)
            if target_stroke(stroke, s) is stroke]


def target_stroke(stroke: Stroke, shape: ApplicationShape) -> Stroke:
    """The stroke that ``shape`` (in ``stroke``'s flesh) applies, from ``stroke.scope``."""
    target = stroke.scope.get(shape.stroke)
    if target is None:
        if shape.stroke == stroke.name:
            return stroke
        known = ", ".join(sorted(map(str, stroke.scope))) or "none"
        raise InputError(f"unknown stroke {shape.stroke!r} applied in the flesh of "
                         f"{_label(stroke)} (known: {known})", "flesh")
    if not isinstance(target, Stroke):
        raise InputError(f"{shape.stroke!r} in the scope of {_label(stroke)} is not a stroke",
                         "flesh")
    return target


def check_cycles(stroke: Stroke) -> None:
    """Raise ``InputError`` if strokes reachable from ``stroke`` apply each other in a
    cycle (a → b → a); a stroke applying itself directly is recursion, not a cycle."""
    if stroke._cache.get("acyclic"):
        return
    done: set[int] = set()

    def visit(s: Stroke, stack: list[Stroke]) -> None:
        stack.append(s)
        for shape in _applications(s):
            t = target_stroke(s, shape)
            if t is s or id(t) in done:
                continue
            if any(t is x for x in stack):
                i = next(k for k, x in enumerate(stack) if x is t)
                names = [_name(x) for x in stack[i:]] + [_name(t)]
                raise InputError("strokes apply each other in a cycle: " + " → ".join(names),
                                 "flesh")
            visit(t, stack)
        stack.pop()
        done.add(id(s))

    visit(stroke, [])
    stroke._cache["acyclic"] = True


# -- point mapping -----------------------------------------------------------------


def affine_matrix(app: Application) -> np.ndarray | None:
    """The 2x3 matrix ``[[a, c, e], [b, d, f]]`` of an application that is exactly
    affine (one straight segment, no profiles, no reference points), else ``None``.

    It maps definition coordinates of ``app.stroke`` to the application's
    coordinates: ``L = (s/b)·T uᵀ + K·sin φ·T vᵀ + K·cos φ·N vᵀ``, ``B0 ↦ P0``.
    """
    sp = app.path
    if (sp.segment_count != 1 or sp.kinds[0] != LINE or app.width_profile is not None
            or app.shear_profile is not None or app.reference_points):
        return None
    stroke = app.stroke
    p0, p1 = sp.start, sp.ctrl[0, 2]
    s = float(np.hypot(*(p1 - p0)))
    if s <= 0:
        return None
    T = (p1 - p0) / s
    N = np.array([-T[1], T[0]])
    u, v = stroke.axes
    K = app.nominal_width / stroke.thickness
    phi = np.radians(app.shear)
    lin = (s / stroke.backbone_length) * np.outer(T, u) + K * (
        np.sin(phi) * np.outer(T, v) + np.cos(phi) * np.outer(N, v))
    return np.column_stack([lin, p0 - lin @ stroke.backbone[0]])


def point_map(app: Application) -> Callable[[np.ndarray], np.ndarray]:
    """A function taking points ``(n, 2)`` in ``app.stroke``'s definition coordinates to
    the application's coordinates: the frame, width, shear and bend of
    :func:`~skeletal.deform.apply.apply` without refinement (points are plain,
    not anchored). Exactly affine applications use their matrix."""
    m = affine_matrix(app)
    if m is not None:
        lin, off = m[:, :2].copy(), m[:, 2].copy()
        return lambda q: np.asarray(q, dtype=np.float64).reshape(-1, 2) @ lin.T + off
    from skeletal.deform.apply import bend_kernel, bend_path, normal_angle
    from skeletal.deform.frame import anchored_frame, sections, width_shear

    stroke = app.stroke
    bp = bend_path(app)
    sec = sections(stroke, app, bp.length)
    theta = normal_angle(bp)
    kernel = bend_kernel(app)

    def mapped(q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, dtype=np.float64).reshape(-1, 2)
        px, py = stroke.local(q)
        X, Y, g = anchored_frame(stroke, app, sec, px, py, np.full(len(q), -1, np.int32))
        Xs, Ys = width_shear(app, sec, theta, X, Y, g)
        return kernel(bp, Xs, Ys)

    return mapped


def application_scale(app: Application) -> float:
    """An estimate of the largest stretch of ``app`` (page units per definition unit)."""
    from skeletal.deform.apply import bend_path
    from skeletal.deform.frame import sections

    K = abs(app.nominal_width / app.stroke.thickness)
    fmax = 1.0
    if app.width_profile is not None:
        fmax = float(np.abs(app.width_profile(np.linspace(0, 1, 257))).max())
    sec = sections(app.stroke, app, bend_path(app).length)
    return float(np.hypot(K * fmax, sec.scale_x.max()))


def map_picture(app: Application, picture: Picture) -> Picture:
    """``picture`` (in ``app.stroke``'s definition coordinates, already flattened) mapped
    through ``app`` by :func:`~skeletal.deform.apply.apply`: refined and bent within
    ``app.tolerance``. Vertex anchors of ``picture`` refer to ``app.stroke``'s anchors."""
    s = app.stroke
    given = _GivenFlesh(s.backbone, s.thickness, s.shapes, s.anchors, (), None, s.name,
                        scope=s.scope, picture=picture)
    return _apply_picture(replace(app, stroke=given))


@dataclass(frozen=True, eq=False)
class _GivenFlesh(Stroke):
    """A stroke whose flesh is a ready Picture (for :func:`map_picture`)."""

    picture: Picture | None = None


# -- helpers -------------------------------------------------------------------------


def _applications(stroke: Stroke) -> list[ApplicationShape]:
    return [s for s in stroke.shapes if isinstance(s, ApplicationShape)]


def _nested(stroke: Stroke, shape: ApplicationShape, target: Stroke,
            tolerance: float) -> Application:
    params = dict(shape.params)
    tol = min(float(tolerance), float(params.pop("tolerance", tolerance)))
    for key in ("start_tile", "end_tile", "corner_tile"):
        if isinstance(params.get(key), str):
            params[key] = target_stroke(stroke, ApplicationShape(params[key], shape.path))
    try:
        return Application(target, shape.path, tolerance=tol, **params)
    except TypeError as e:
        raise InputError(f"bad application parameters in the flesh of {_label(stroke)}: {e}",
                         "flesh") from None


def _apply_picture(app: Application) -> Picture:
    from skeletal.deform.apply import apply

    return apply(app)  # its vertices carry no anchors (-1)


def _name(stroke: Stroke) -> str:
    return stroke.name or "<unnamed>"


def _label(stroke: Stroke) -> str:
    return f'"{stroke.name}"' if stroke.name else "(unnamed)"
