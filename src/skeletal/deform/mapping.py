"""The point mapping of one application: its bend path, normal angle, kernel and,
without refinement, the map of definition points to page points (DESIGN §2.3).

:func:`~skeletal.deform.apply.apply` refines through these; the recursive
renderers compose :func:`point_map` and :func:`affine_matrix`.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from skeletal.defaults import Method
from skeletal.deform.bend import BendPath, naive, prepare
from skeletal.deform.frame import Sections, anchored_frame, flipped, sections, width_shear
from skeletal.deform.kernel import bend_many
from skeletal.geometry.bezier import end_directions
from skeletal.geometry.flatten import flatten
from skeletal.geometry.path import LINE
from skeletal.limits import POINT_BYTES
from skeletal.model.application import Application
from skeletal.model.stroke import Stroke

#: Share of the tolerance spent on flattening the path; the rest bounds refinement.
PATH_SHARE = 0.5
#: The path's share when the flesh is mapped directly to cubics (``curves``): the
#: cubics follow the smooth path's Jacobian and are checked against the map along the
#: flattened one, so the two must stay well within the check's share of each other.
CURVE_PATH_SHARE = 0.05
#: Samples of a profile used to bound its largest magnitude.
PROFILE_SAMPLES = 257


def bend_path(app: Application) -> BendPath:
    """The application path flattened (to half the tolerance) and framed for bending.

    The free ends take the curve's own end normals, not the first and last
    flattened segments' (which lag by half a segment's turn: an error that grows
    with the lateral offset).
    """
    sp = app.path
    pts, corner = flatten(sp, path_share(app) * app.tolerance, POINT_BYTES["path"])
    # the first and last segments as cubics (the rows of sp.cubics(), without the rest)
    last_start = sp.ctrl[-2, 2] if len(sp.ctrl) > 1 else sp.start
    ends = np.stack([np.vstack([sp.start, sp.ctrl[0]]), np.vstack([last_start, sp.ctrl[-1]])])
    start, end = end_directions(ends, 1e-12 * _scale(pts))
    return prepare(pts, corner, app.joint, app.mitre_limit, (start[0], end[1]))


def maps_curves(app: Application) -> bool:
    """Whether ``app`` maps its flesh's curves directly to cubics (``curves``, the
    skeletal method, adaptive refinement)."""
    return app.curves and app.method != Method.NAIVE and app.subdivision is None


def path_share(app: Application) -> float:
    """The share of ``app.tolerance`` its path's flattening may use."""
    return CURVE_PATH_SHARE if maps_curves(app) else PATH_SHARE


def _scale(pts: np.ndarray) -> float:
    return max(float(np.abs(pts).max()), 1.0)


#: A bend kernel: straight-frame ``X``, ``Y`` ``(n,)`` to page points ``(n, 2)``.
Kernel = Callable[[BendPath, np.ndarray, np.ndarray], np.ndarray]


def bend_kernel(app: Application) -> Kernel:
    """The bend of ``app.method``: the skeletal model, or naive normal offsets."""
    return naive if app.method == Method.NAIVE else bend_many


def normal_angle(bp: BendPath) -> Callable[[np.ndarray], np.ndarray]:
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

    def angle(X: np.ndarray) -> np.ndarray:
        j, xi = bp.locate(np.asarray(X, dtype=np.float64))
        xi = np.clip(xi, 0.0, 1.0)
        theta_x: np.ndarray = (1.0 - xi) * t_start[j] + xi * t_end[j]
        return theta_x

    return angle


def definition_tolerance(app: Application, stroke: Stroke, sec: Sections) -> float:
    """Definition-unit tolerance of ``stroke`` (the application's or one of its tiles)
    so that its flattened flesh stays within the page tolerance.

    The value is rounded down to a power of ``2^(1/4)`` (at most 19 % finer than
    needed), so that re-applying a stroke along a changed path, which changes
    the stretch a little, finds its flattened flesh in the evaluation's cache
    (the editor's drag-to-redraw pays only for bending and output).
    """
    K = abs(app.nominal_width / stroke.thickness)
    scale = max(K * width_peak(app), float(sec.scale_x.max()), 1e-9)
    exact = (1.0 - PATH_SHARE) * app.tolerance / scale
    return float(2.0 ** (math.floor(4.0 * math.log2(exact)) / 4.0))


def affine_matrix(app: Application) -> np.ndarray | None:
    """The 2x3 matrix ``[[a, c, e], [b, d, f]]`` of an application that is exactly
    affine (one straight segment, no profiles, no reference points), else ``None``.

    It maps definition coordinates of ``app.stroke`` to the application's
    coordinates: ``L = (s/b)·T uᵀ + K·sin φ·T vᵀ + K·cos φ·N vᵀ``, ``B0 ↦ P0``.
    """
    sp = app.path
    if (sp.segment_count != 1 or sp.kinds[0] != LINE or app.width_profile is not None
            or app.shear_profile is not None or app.reference_points or app.flip != "none"):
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
    not anchored; a flip is applied, tile mode is not: it is one map). Exactly
    affine applications use their matrix."""
    m = affine_matrix(app)
    if m is not None:
        lin, off = m[:, :2].copy(), m[:, 2].copy()
        return lambda q: np.asarray(q, dtype=np.float64).reshape(-1, 2) @ lin.T + off
    straight, bp, kernel = point_stages(app)
    return lambda q: kernel(bp, *straight(q))


def point_stages(app: Application) -> tuple[
        Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]], BendPath, Kernel]:
    """:func:`point_map` (bent, also where it is affine) in its two steps: ``straight``
    takes definition points ``(n, 2)`` to straight-frame ``X``, ``Y`` (page units,
    after width and shear), then ``kernel(bp, X, Y)`` bends them along ``bp``."""
    stroke = app.stroke
    bp = bend_path(app)
    sec = sections(stroke, app, bp.length)
    theta = normal_angle(bp)

    def straight(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        q = np.asarray(q, dtype=np.float64).reshape(-1, 2)
        px, py = stroke.local(q)
        X, Y, g = anchored_frame(stroke, app, sec, px, py, np.full(len(q), -1, np.int32))
        X, Y = flipped(app, bp.length, X, Y)
        return width_shear(app, sec, theta, X, Y, g)

    return straight, bp, bend_kernel(app)


def application_scale(app: Application) -> float:
    """An estimate of the largest stretch of ``app`` (page units per definition unit)."""
    K = abs(app.nominal_width / app.stroke.thickness)
    sec = sections(app.stroke, app, bend_path(app).length)
    return float(np.hypot(K * width_peak(app), sec.scale_x.max()))


def width_peak(app: Application) -> float:
    """The largest magnitude of the width profile (sampled at ``PROFILE_SAMPLES`` points
    of ``u``), at least 1: the bound used for every tolerance split."""
    if app.width_profile is None:
        return 1.0
    samples = app.width_profile(np.linspace(0.0, 1.0, PROFILE_SAMPLES))
    return max(1.0, float(np.abs(samples).max()))
