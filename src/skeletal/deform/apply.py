"""``apply``: one application of a stroke along a path, to a page Picture."""

from __future__ import annotations

import numpy as np

from skeletal.deform.bend import BendPath, naive, prepare
from skeletal.deform.frame import Sections, anchored_frame, sections, width_shear
from skeletal.deform.higher import flesh_picture
from skeletal.deform.image import warp_images
from skeletal.deform.kernel import bend_many
from skeletal.deform.paint import bend_paints, relayered
from skeletal.deform.refine import refine
from skeletal.geometry.bezier import end_directions
from skeletal.geometry.flatten import flatten
from skeletal.model.application import Application
from skeletal.model.picture import Picture, ShapeInfo, ring_signed_areas

#: Share of the tolerance spent on flattening the path; the rest bounds refinement.
_PATH_SHARE = 0.5
#: Samples of a profile used to bound its largest magnitude.
_PROFILE_SAMPLES = 257


def bend_path(app: Application) -> BendPath:
    """The application path flattened (to half the tolerance) and framed for bending.

    The free ends take the curve's own end normals, not the first and last
    flattened segments' (which lag by half a segment's turn: an error that grows
    with the lateral offset).
    """
    pts, corner = flatten(app.path, _PATH_SHARE * app.tolerance)
    start, _ = end_directions(app.path.cubics()[:1], 1e-12 * _scale(pts))
    _, end = end_directions(app.path.cubics()[-1:], 1e-12 * _scale(pts))
    return prepare(pts, corner, app.joint, app.mitre_limit, (start[0], end[0]))


def _scale(pts: np.ndarray) -> float:
    return max(float(np.abs(pts).max()), 1.0)


def bend_kernel(app: Application):
    """The bend of ``app.method``: the skeletal model, or naive normal offsets."""
    return naive if app.method == "naive" else bend_many


def normal_angle(bp: BendPath):
    """θ(X): the path normal's page angle (radians, unwrapped), continuous along smooth
    stretches; at corners it jumps from one segment's normal to the next."""
    theta = np.unwrap(np.arctan2(bp.N[:, 1], bp.N[:, 0]))
    M = len(theta)
    vert = np.empty(M + 1)
    vert[0], vert[-1] = theta[0], theta[-1]
    vert[1:-1] = 0.5 * (theta[:-1] + theta[1:])
    smooth = ~bp.corner
    t_start = np.where(smooth[:-1], vert[:-1], theta)
    t_end = np.where(smooth[1:], vert[1:], theta)
    t_start[0], t_end[-1] = theta[0], theta[-1]
    # the free ends take the end normals B (the curve's own, see bend_path)
    for k, seg, out in ((0, 0, t_start), (-1, -1, t_end)):
        n, b = bp.N[seg], bp.B[k]
        out[k] = theta[seg] + np.arctan2(n[0] * b[1] - n[1] * b[0], n @ b)

    def angle(X):
        j, xi = bp.locate(np.asarray(X, dtype=np.float64))
        xi = np.clip(xi, 0.0, 1.0)
        return (1.0 - xi) * t_start[j] + xi * t_end[j]

    return angle


def _definition_tolerance(app: Application, sec: Sections) -> float:
    """Definition-unit tolerance so that flattened flesh stays within the page tolerance."""
    K = abs(app.nominal_width / app.stroke.thickness)
    fmax = 1.0
    if app.width_profile is not None:
        fmax = max(1.0, float(np.abs(app.width_profile(np.linspace(0, 1, _PROFILE_SAMPLES))).max()))
    scale = max(K * fmax, float(sec.scale_x.max()), 1e-9)
    return (1.0 - _PATH_SHARE) * app.tolerance / scale


def apply(app: Application) -> Picture:
    """The stroke's flesh bent, stretched, sheared and twisted along the path (page units).

    Output error against the exact mapping of the flesh is bounded by
    ``app.tolerance`` (half for path flattening, half for flesh flattening and
    refinement). Shapes with ``backface == "hide"`` whose rings reverse
    orientation are dropped.
    """
    stroke = app.stroke
    bp = bend_path(app)
    sec = sections(stroke, app, bp.length)
    flesh = flesh_picture(stroke, _definition_tolerance(app, sec))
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
                             lambda r: sheared(r)[0], bp.S[1:-1], (1 - _PATH_SHARE) * app.tolerance)
    K = abs(app.nominal_width / stroke.thickness)
    shapes = _scaled_shapes(flesh, K)

    def frame(xy, ids):
        return np.stack(anchored_frame(stroke, app, sec, *stroke.local(xy), ids), axis=1)

    tol = (1 - _PATH_SHARE) * app.tolerance
    coords, offsets, shapes = warp_images(
        flesh, rows, coords, offsets, shapes, mapping, lambda r: sheared(r)[0], bp.S[1:-1],
        tol, frame=frame)
    shapes = bend_paints(flesh, shapes, mapping, lambda r: sheared(r)[0], bp.S[1:-1], tol,
                         frame)
    out = Picture(coords, offsets, flesh.ring_closed, flesh.shape_offsets, shapes)
    return _hide_backfaces(flesh, relayered(flesh, out, K))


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
