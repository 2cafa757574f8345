"""Where points of a stroke's definition land on the page after an application.

These are the handles of 2-D models (DESIGN §7): an anchor-origin goes
through exactly the mapping that a flesh point sitting on it goes through
(anchoring, sections, width profile, shear, bend), so a child attached to it
moves with the anchored parts of the parent's flesh.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from skeletal.deform.frame import anchored_frame, sections, width_shear
from skeletal.deform.mapping import bend_kernel, bend_path, normal_angle
from skeletal.errors import InputError
from skeletal.model.application import Application


def anchor_names(app: Application) -> tuple[str, ...]:
    """The anchor-origins of ``app``'s stroke that are places (not keyframe coefficients)."""
    return tuple(a.name for a in app.stroke.anchors if not a.relative)


def anchor_landings(app: Application, names: Sequence[str] | None = None) -> np.ndarray:
    """Page positions ``(n, 2)`` of the anchor-origins ``names`` (default: all of
    :func:`anchor_names`) after ``app``; exact up to the path's flattening
    (half of ``app.tolerance``)."""
    stroke = app.stroke
    names = anchor_names(app) if names is None else tuple(names)
    known = anchor_names(app)
    for name in names:
        if name not in known:
            have = ", ".join(f'"{n}"' for n in known) or "none"
            raise InputError(f'unknown anchor "{name}" of stroke "{stroke.name}"; it has {have}',
                             "anchor")
    if not names:
        return np.zeros((0, 2))
    ids = np.array([stroke.anchor_index(n) for n in names], dtype=np.int64)
    bp = bend_path(app)
    sec = sections(stroke, app, bp.length)
    at = np.array([stroke.anchors[i].at for i in ids], dtype=np.float64)
    px, py = stroke.local(at)
    X, Y, g = anchored_frame(stroke, app, sec, px, py, ids)
    Xs, Ys = width_shear(app, sec, normal_angle(bp), X, Y, g)
    return np.asarray(bend_kernel(app)(bp, Xs, Ys), dtype=np.float64).reshape(-1, 2)


def path_point(app: Application, fraction: float) -> np.ndarray:
    """The point ``(2,)`` at arc-length ``fraction`` (0 to 1) of ``app``'s path (page
    units, on the path flattened to half of ``app.tolerance``)."""
    bp = bend_path(app)
    X = np.array([float(fraction) * bp.length])
    return np.asarray(bend_kernel(app)(bp, X, np.zeros(1)), dtype=np.float64).reshape(2)
