"""``apply``: one application of a stroke along a path, to a page Picture."""

from __future__ import annotations

import numpy as np

from skeletal.deform.bend import BendPath, naive, prepare
from skeletal.deform.frame import (
    Sections,
    anchored_frame,
    flipped,
    mirrors,
    sections,
    width_shear,
)
from skeletal.deform.higher import flesh_picture
from skeletal.deform.image import warp_images
from skeletal.deform.kernel import bend_many
from skeletal.deform.refine import refine
from skeletal.deform.rigid import anchor_origins, rigid_correction, rigid_flags
from skeletal.deform.tile import Piece, layout, split_at
from skeletal.geometry.bezier import end_directions
from skeletal.geometry.flatten import flatten
from skeletal.model.application import Application
from skeletal.model.picture import Picture, ShapeInfo, ring_signed_areas
from skeletal.model.stroke import Stroke
from skeletal.model.tint import tinted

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


def _definition_tolerance(app: Application, stroke: Stroke, sec: Sections) -> float:
    """Definition-unit tolerance so that flattened flesh stays within the page tolerance."""
    K = abs(app.nominal_width / stroke.thickness)
    fmax = 1.0
    if app.width_profile is not None:
        fmax = max(1.0, float(np.abs(app.width_profile(np.linspace(0, 1, _PROFILE_SAMPLES))).max()))
    scale = max(K * fmax, float(sec.scale_x.max()), 1e-9)
    return (1.0 - _PATH_SHARE) * app.tolerance / scale


def pieces(app: Application, bp: BendPath) -> list[Piece]:
    """The straight-frame pieces of ``app``: the whole path, or its tiles."""
    if app.brush_mode == "tile":
        return layout(app, bp.length, bp.S[bp.corner])
    return [Piece(app.stroke, 0.0, bp.length)]


class _Straight:
    """The straight frame of every piece of an application, and its page mapping.

    Rows are ``(X, Y, g, Dx, Dy)``: arc length and lateral offset before width
    and shear, the width-profile weight ``g`` and the rigid correction ``D``
    (page units; :mod:`skeletal.deform.rigid`).
    """

    def __init__(self, app: Application, bp: BendPath):
        self.pieces = pieces(app, bp)
        if app.brush_mode == "tile" and app.corner_tile is not None:
            ends = [x for p in self.pieces if p.stroke is app.corner_tile
                    for x in (p.offset, p.offset + p.length)]
            bp = split_at(bp, ends, app.joint, app.mitre_limit)
        self.app, self.bp = app, bp
        self.whole = sections(app.stroke, app, bp.length)
        self.theta = normal_angle(bp)
        self.kernel = bend_kernel(app)
        self.secs = [sections(p.stroke, app, p.length) for p in self.pieces]

    def sheared(self, rows: np.ndarray):
        return width_shear(self.app, self.whole, self.theta, rows[:, 0], rows[:, 1], rows[:, 2])

    def page(self, rows: np.ndarray) -> np.ndarray:
        """Rows ``(n, 3+)`` to page points (rigid correction added when present)."""
        Xs, Ys = self.sheared(rows)
        out = self.kernel(self.bp, Xs, Ys)
        return out + rows[:, 3:5] if rows.shape[1] >= 5 else out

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

    def frame(self, k: int, xy: np.ndarray, ids: np.ndarray) -> np.ndarray:
        """Rows ``(n, 3)`` of definition points ``xy`` with anchors ``ids`` in piece ``k``,
        flipped as the application says."""
        piece = self.pieces[k]
        px, py = piece.stroke.local(xy)
        X, Y, g = anchored_frame(piece.stroke, self.app, self.secs[k], px, py, ids,
                                 piece.offset, self.bp.length)
        X, Y = flipped(self.app, self.bp.length, X, Y)
        return np.stack([X, Y, g], axis=1)

    def rows(self, k: int, xy: np.ndarray, ids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Full rows ``(n, 5)`` of points in piece ``k``, and which of them are rigid."""
        stroke = self.pieces[k].stroke
        base = self.frame(k, xy, ids)
        rigid = rigid_flags(stroke, ids)
        origins = base
        if rigid.any():
            ox, oy = anchor_origins(stroke, np.where(rigid, ids, 0))
            u, v = stroke.axes
            oxy = stroke.backbone[0] + ox[:, None] * u + oy[:, None] * v
            origins = self.frame(k, oxy, ids)
        D = rigid_correction(rigid, base, origins, self.page, self.rigid_angle)
        return np.concatenate([base, D], axis=1), rigid

    def flesh(self) -> tuple[Picture, np.ndarray, np.ndarray, list[int]]:
        """The flesh of every piece in one Picture (definition coordinates), its rows,
        which vertices are rigid, and the piece of every shape."""
        tol: dict[int, float] = {}
        for piece, sec in zip(self.pieces, self.secs, strict=True):
            t = _definition_tolerance(self.app, piece.stroke, sec)
            tol[id(piece.stroke)] = min(t, tol.get(id(piece.stroke), t))
        pics, rows, rigid, owner = [], [], [], []
        for k, piece in enumerate(self.pieces):
            pic = flesh_picture(piece.stroke, tol[id(piece.stroke)])
            r, rg = self.rows(k, pic.coords, pic.anchors)
            pics.append(pic)
            rows.append(r)
            rigid.append(rg)
            owner.extend([k] * pic.shape_count)
        if not pics:
            return Picture.empty(), np.zeros((0, 5)), np.zeros(0, bool), []
        return (Picture.concat(pics), np.concatenate(rows), np.concatenate(rigid), owner)


def apply(app: Application) -> Picture:
    """The stroke's flesh bent, stretched, sheared and twisted along the path (page units).

    Output error against the exact mapping of the flesh is bounded by
    ``app.tolerance`` (half for path flattening, half for flesh flattening and
    refinement). Shapes with ``backface == "hide"`` whose rings reverse
    orientation are dropped. In tile mode the flesh of every copy is anchored
    in its own piece of the straight frame and all are bent at once; ``flip``
    mirrors the straight frame; ``tint`` recolours the result.
    """
    frame = _Straight(app, bend_path(app))
    bp = frame.bp
    flesh, rows, rigid, owner = frame.flesh()
    if flesh.shape_count == 0:
        return flesh
    kinds = np.array([s.kind for s in flesh.shapes])
    ring_refine = np.zeros(0, bool)
    if flesh.ring_count:
        ring_refine = (kinds[flesh.ring_shape()] != "points") & ~_one_rigid_part(flesh, rigid)
    tolerance = (1 - _PATH_SHARE) * app.tolerance

    def split_x(r):
        return frame.sheared(r)[0]

    coords, offsets = refine(rows, flesh.ring_offsets, flesh.ring_closed, ring_refine,
                             frame.page, split_x, bp.S[1:-1], tolerance,
                             pieces=app.subdivision, length=bp.length)
    shapes = _scaled_shapes(flesh, [abs(app.nominal_width / frame.pieces[k].stroke.thickness)
                                    for k in owner])
    coords, offsets, shapes = warp_images(
        flesh, rows, coords, offsets, shapes, frame.page, split_x, bp.S[1:-1], tolerance,
        frame=lambda xy, ids, s: frame.rows(owner[s], xy, ids)[0])
    out = Picture(coords, offsets, flesh.ring_closed, flesh.shape_offsets, shapes)
    out = _hide_backfaces(flesh, out, mirrors(app))
    return out if app.tint is None else tinted(out, app.tint)


def _one_rigid_part(flesh: Picture, rigid: np.ndarray) -> np.ndarray:
    """Rings whose vertices all follow one rigid anchor (mapped exactly, never refined)."""
    vring = flesh.vertex_ring()
    ids = np.where(rigid, flesh.anchors, -1).astype(np.int64)
    lo = np.full(flesh.ring_count, np.iinfo(np.int64).max)
    hi = np.full(flesh.ring_count, -1)
    np.minimum.at(lo, vring, ids)
    np.maximum.at(hi, vring, ids)
    return (lo == hi) & (hi >= 0)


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
