"""SVG geometry as :class:`~skeletal.geometry.path.Subpath` objects, for
:mod:`skeletal.io.svg_import`: svgelements segments, exact arcs as cubics, and
transform matrices.
"""

from __future__ import annotations

import math

import numpy as np
import svgelements as se

from skeletal.geometry.path import CUBIC, LINE, Subpath, line_ctrl
from skeletal.geometry.svgpath import arc_piece_counts


def matrix(m) -> np.ndarray:
    """A svgelements Matrix as a 3x3 numpy matrix (column vectors)."""
    m = se.Matrix(m)
    return np.array([[m.a, m.c, m.e], [m.b, m.d, m.f], [0.0, 0.0, 1.0]])


def inverse_viewport(doc: se.SVG) -> np.ndarray:
    """The inverse of the root's viewBox-to-viewport map (identity without a viewBox)."""
    try:
        vt = doc.viewbox_transform
    except ZeroDivisionError:
        vt = ""
    m = matrix(vt) if vt else np.eye(3)
    if abs(np.linalg.det(m)) < 1e-300:
        return np.eye(3)
    return np.linalg.inv(m)


def segments_to_subpaths(segments) -> tuple[Subpath, ...]:
    """svgelements path segments (untransformed) as our subpaths, arcs as cubics."""
    out: list[Subpath] = []
    start = cur = None
    kinds: list[np.ndarray] = []
    ctrl: list[np.ndarray] = []

    def finish(closed: bool) -> None:
        if start is not None:
            k = np.concatenate(kinds) if kinds else np.zeros(0, np.int8)
            c = np.concatenate(ctrl) if ctrl else np.zeros((0, 3, 2))
            out.append(Subpath(start, k, c, closed))

    for seg in segments:
        if isinstance(seg, se.Move):
            finish(False)
            start = cur = _pt(seg.end)
            kinds, ctrl = [], []
            continue
        if start is None:
            start = cur = _pt(seg.start)
        if isinstance(seg, se.Close):
            if not np.array_equal(cur, start):
                kinds.append(np.array([LINE], np.int8))
                ctrl.append(line_ctrl(cur[None], start[None]))
            finish(True)
            cur, start, kinds, ctrl = start, None, [], []
            continue
        end = _pt(seg.end)
        if isinstance(seg, se.Line):
            k, c = np.array([LINE], np.int8), line_ctrl(cur[None], end[None])
        elif isinstance(seg, se.QuadraticBezier):
            q = _pt(seg.control)
            c = np.array([[cur + 2 / 3 * (q - cur), end + 2 / 3 * (q - end), end]])
            k = np.array([CUBIC], np.int8)
        elif isinstance(seg, se.CubicBezier):
            c = np.array([[_pt(seg.control1), _pt(seg.control2), end]])
            k = np.array([CUBIC], np.int8)
        elif isinstance(seg, se.Arc):
            k, c = _arc(cur, end, seg)
        else:
            continue
        kinds.append(k)
        ctrl.append(c)
        cur = end
    finish(False)
    return tuple(out)


def _pt(p) -> np.ndarray:
    return np.array([float(p[0]), float(p[1])])


def _arc(start: np.ndarray, end: np.ndarray, arc: se.Arc) -> tuple[np.ndarray, np.ndarray]:
    """An svgelements arc ``centre + cos t·A + sin t·B`` (A, B: centre to prx, pry) as cubics.

    The standard circular-arc cubic pieces mapped through ``[A B]`` (an affine
    map, exact on control points); pieces as :func:`arc_piece_counts`.
    """
    centre = _pt(arc.center)
    basis = np.column_stack([_pt(arc.prx) - centre, _pt(arc.pry) - centre])
    sweep = float(arc.sweep)
    if abs(np.linalg.det(basis)) < 1e-300 or sweep == 0:
        return np.array([LINE], np.int8), line_ctrl(start[None], end[None])
    u = np.linalg.solve(basis, start - centre)
    t0 = math.atan2(u[1], u[0])
    n = int(arc_piece_counts(sweep))
    step = sweep / n
    k = 4.0 / 3.0 * math.tan(step / 4.0)
    a = t0 + step * np.arange(n)
    b = a + step
    p1 = np.column_stack([np.cos(b), np.sin(b)])
    c1 = np.column_stack([np.cos(a), np.sin(a)]) + k * np.column_stack([-np.sin(a), np.cos(a)])
    c2 = p1 - k * np.column_stack([-np.sin(b), np.cos(b)])
    pts = np.stack([c1, c2, p1], axis=1) @ basis.T + centre
    pts[-1, 2] = end
    return np.full(n, CUBIC, np.int8), pts
