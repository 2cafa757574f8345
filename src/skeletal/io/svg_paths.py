"""SVG geometry helpers for :mod:`skeletal.io.svg_import`: transform matrices, the
root viewport, lengths and bounding boxes.
"""

from __future__ import annotations

import math

import numpy as np
import svgelements as se

from skeletal.geometry.flatten import flatten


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


def length(text: str) -> float:
    """A length (number with an optional absolute unit) in user units; ``ValueError``
    for anything else (percentages included)."""
    text = text.strip()
    try:
        value = float(text)
    except ValueError:
        if text.endswith("%"):
            raise
        try:
            value = float(se.Length(text).value())
        except (TypeError, ValueError):
            raise ValueError(text) from None
    if not math.isfinite(value):
        raise ValueError(text)
    return value


def bounding_box(subpaths) -> tuple[float, float, float, float] | None:
    """The bounding box of curves (flattened to 1e-6 of their control box)."""
    if not subpaths:
        return None
    ctrl = np.concatenate([np.vstack([sp.start[None], sp.ctrl.reshape(-1, 2)])
                           for sp in subpaths])
    size = float(np.max(ctrl.max(axis=0) - ctrl.min(axis=0)))
    pts = np.concatenate([flatten(sp, max(size, 1e-12) * 1e-6)[0] for sp in subpaths])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])
