"""Application paths from what users give: SVG path data, points, or a Subpath."""

from __future__ import annotations

import numpy as np

from skeletal.errors import GeometryError
from skeletal.geometry.path import Subpath
from skeletal.geometry.spline import smooth_through
from skeletal.geometry.svgpath import parse_path


def to_subpath(path: object, where: str = "path") -> Subpath:
    """A path from SVG data, a :class:`Subpath`, points ``(n, 2)`` or ``{"points", "smooth"}``.

    Application paths are one subpath; ``{"smooth": true}`` passes a smooth
    spline through the points.
    """
    if isinstance(path, Subpath):
        sp = path
    elif isinstance(path, str):
        subpaths = parse_path(path, where=where)
        if len(subpaths) != 1:
            raise GeometryError(f"expected one subpath, got {len(subpaths)}", where)
        sp = subpaths[0]
    else:
        smooth = False
        if isinstance(path, dict):
            smooth = bool(path.get("smooth", False))
            path = path.get("points")
        pts = np.asarray(path, dtype=np.float64)
        if pts.ndim != 2 or pts.shape[1] != 2:
            raise GeometryError("expected a list of [x, y] points", where)
        if not np.all(np.isfinite(pts)):
            raise GeometryError("path points must be finite numbers", where)
        if len(pts) < 2:
            raise GeometryError(f"a path needs at least two points, got {len(pts)}", where)
        sp = smooth_through(pts) if smooth else Subpath.polyline(pts)
    if not (np.all(np.isfinite(sp.ctrl)) and np.all(np.isfinite(sp.start))):
        raise GeometryError("path coordinates must be finite", where)
    if sp.segment_count == 0:
        raise GeometryError("a path needs at least two points", where)
    return sp
