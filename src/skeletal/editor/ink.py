"""Pointer samples to an application: fitted path, width and shear profiles.

A drag gives samples ``[x, y, pressure, tiltX, tiltY]`` (page units, Pointer
Events' pressure in [0, 1] and tilts in degrees). The path is the samples
thinned to half the fitting tolerance, lightly smoothed away from corners,
and fitted with :func:`skeletal.geometry.fit.fit_ring` (few cubics, corners
kept where the pointer turned by more than ``CORNER_ANGLE``).

- Pressure → ``width_profile``: factor ``pressure / 0.5`` (0.5 is what
  Pointer Events report for a pressed mouse button, so a mouse draws the
  nominal width), clamped to [0.05, 2], simplified to within 0.03.
- Tilt → ``shear_profile``: the width arrow points the way the pen leans
  (its azimuth on the page), as a flat nib would; the angle from the path
  normal is kept continuous (period 180°) around (-90°, 90°], smoothed over
  five samples, scaled by how far the pen leans (full
  at 45° and more), clamped to ±75°, simplified to within 1.5°.

Profiles are written only when they vary (a mouse gives neither).
"""

from __future__ import annotations

import math

import numpy as np

from skeletal.errors import InputError
from skeletal.geometry.fit import fit_ring
from skeletal.geometry.path import LINE, Subpath

CORNER_ANGLE = 50.0
REST_PRESSURE = 0.5
WIDTH_RANGE = (0.05, 2.0)
WIDTH_TOLERANCE = 0.03
SHEAR_LIMIT = 75.0
SHEAR_TOLERANCE = 1.5
FULL_TILT = 45.0
#: Most samples one drag may send (about a minute of 120 Hz input).
MAX_SAMPLES = 10_000


def samples_array(samples) -> np.ndarray:
    """``(n, 5)`` float array of checked samples (missing pressure 0.5, tilt 0)."""
    if not isinstance(samples, list) or not 2 <= len(samples) <= MAX_SAMPLES:
        raise InputError(f"expected 2 to {MAX_SAMPLES} samples", "samples")
    rows = []
    for s in samples:
        if not isinstance(s, list) or not 2 <= len(s) <= 5:
            raise InputError("expected samples [x, y, pressure, tiltX, tiltY]", "samples")
        row = [float(v) for v in s] + [REST_PRESSURE, 0.0, 0.0][len(s) - 2:]
        rows.append(row)
    a = np.array(rows, dtype=np.float64)
    if not np.all(np.isfinite(a)) or np.max(np.abs(a[:, :2])) > 1e7:
        raise InputError("expected finite sample coordinates", "samples")
    return a


def path_data(sp: Subpath, digits: int = 2) -> str:
    """SVG path data of one subpath (``M``, ``L``, ``C``, ``Z``)."""
    def pt(p) -> str:
        return f"{_num(p[0], digits)} {_num(p[1], digits)}"

    out = [f"M {pt(sp.start)}"]
    for kind, (c1, c2, end) in zip(sp.kinds, sp.ctrl, strict=True):
        out.append(f"L {pt(end)}" if kind == LINE else f"C {pt(c1)} {pt(c2)} {pt(end)}")
    if sp.closed:
        out.append("Z")
    return " ".join(out)


def _num(v: float, digits: int) -> str:
    s = f"{round(float(v), digits):.{digits}f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def thin(a: np.ndarray, spacing: float) -> np.ndarray:
    """Samples at least ``spacing`` apart (the last one always kept)."""
    keep = [0]
    for i in range(1, len(a)):
        if math.dist(a[i, :2], a[keep[-1], :2]) >= spacing:
            keep.append(i)
    if keep[-1] != len(a) - 1:
        if len(keep) > 1 and math.dist(a[-1, :2], a[keep[-1], :2]) < spacing:
            keep[-1] = len(a) - 1
        else:
            keep.append(len(a) - 1)
    return a[keep]


def _turning(p: np.ndarray, reach: int = 2) -> np.ndarray:
    """Turning angle (degrees) at each point between the chords to ``reach`` neighbours."""
    n = len(p)
    idx = np.arange(n)
    before = p[np.clip(idx - reach, 0, n - 1)] - p
    after = p[np.clip(idx + reach, 0, n - 1)] - p
    dot = np.einsum("ij,ij->i", -before, after)
    norm = np.linalg.norm(before, axis=1) * np.linalg.norm(after, axis=1)
    out = np.zeros(n)
    ok = norm > 0
    out[ok] = np.degrees(np.arccos(np.clip(dot[ok] / norm[ok], -1, 1)))
    return out


def smooth(p: np.ndarray) -> np.ndarray:
    """One pass of ``[1, 2, 1] / 4`` smoothing, leaving the ends and corners in place."""
    if len(p) < 3:
        return p
    out = p.copy()
    out[1:-1] = 0.25 * p[:-2] + 0.5 * p[1:-1] + 0.25 * p[2:]
    corner = _turning(p) > CORNER_ANGLE
    corner[[0, -1]] = True
    out[corner] = p[corner]
    return out


def simplify(u: np.ndarray, v: np.ndarray, tolerance: float) -> list[list[float]]:
    """Piecewise-linear ``(u, v)`` samples within ``tolerance`` of the data
    (Douglas–Peucker on the value), ``u`` strictly increasing."""
    keep = {0, len(u) - 1}
    stack = [(0, len(u) - 1)]
    while stack:
        i, j = stack.pop()
        if j - i < 2:
            continue
        span = u[j] - u[i]
        t = (u[i + 1:j] - u[i]) / span if span > 0 else np.zeros(j - i - 1)
        err = np.abs(v[i + 1:j] - (v[i] + t * (v[j] - v[i])))
        k = int(np.argmax(err))
        if err[k] > tolerance:
            m = i + 1 + k
            keep.add(m)
            stack += [(i, m), (m, j)]
    out, last = [], -1.0
    for i in sorted(keep):
        if u[i] > last:
            out.append([round(float(u[i]), 4), round(float(v[i]), 3)])
            last = u[i]
    return out


def _fractions(p: np.ndarray) -> np.ndarray:
    d = np.linalg.norm(np.diff(p, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(d)])
    return s / s[-1] if s[-1] > 0 else np.linspace(0, 1, len(p))


def width_profile(a: np.ndarray, u: np.ndarray) -> list | None:
    f = np.clip(a[:, 2] / REST_PRESSURE, *WIDTH_RANGE)
    if np.ptp(f) <= WIDTH_TOLERANCE and abs(f[0] - 1) <= WIDTH_TOLERANCE:
        return None
    return simplify(u, f, WIDTH_TOLERANCE)


def shear_profile(a: np.ndarray, p: np.ndarray, u: np.ndarray) -> list | None:
    tx, ty = np.tan(np.radians(np.clip(a[:, 3], -89, 89))), np.tan(np.radians(np.clip(
        a[:, 4], -89, 89)))
    lean = np.degrees(np.arctan(np.hypot(tx, ty)))
    if np.max(lean) < 1.0:
        return None
    idx = np.arange(len(p))
    t = p[np.minimum(idx + 3, len(p) - 1)] - p[np.maximum(idx - 3, 0)]
    t /= np.maximum(np.linalg.norm(t, axis=1, keepdims=True), 1e-12)
    n = np.column_stack([-t[:, 1], t[:, 0]])
    along = tx * t[:, 0] + ty * t[:, 1]
    across = tx * n[:, 0] + ty * n[:, 1]
    phi = np.degrees(np.arctan2(along, across))
    # The arrow is a line: keep the angle continuous over its 180° period,
    # centred on (-90°, 90°], so that it saturates at the limit instead of flipping.
    phi = np.unwrap(phi, period=180.0)
    phi -= 180.0 * np.round(np.median(phi) / 180.0)
    phi = np.convolve(np.pad(phi, 2, mode="edge"), np.ones(5) / 5, mode="valid")
    phi *= np.minimum(1.0, lean / FULL_TILT)
    phi = np.clip(phi, -SHEAR_LIMIT, SHEAR_LIMIT)
    if np.max(np.abs(phi)) < SHEAR_TOLERANCE:
        return None
    return simplify(u, phi, SHEAR_TOLERANCE)


def ink_item(samples, stroke: str, *, width: float | None, tolerance: float,
             pen: bool = True) -> dict:
    """An application item following the drag ``samples`` (see the module).

    ``tolerance`` (page units, > 0) bounds the fitted path's distance from the
    thinned samples; profiles come from pressure and tilt when ``pen`` is true.
    """
    if not (isinstance(tolerance, int | float) and math.isfinite(tolerance) and tolerance > 0):
        raise InputError("expected a positive tolerance", "tolerance")
    a = samples_array(samples)
    a = thin(a, 0.5 * tolerance)
    if len(a) < 2:
        raise InputError("the drag is too short to make a path", "samples")
    p = smooth(a[:, :2])
    sp = fit_ring(p, False, tolerance, corner_angle=CORNER_ANGLE)
    if sp.segment_count == 0:
        raise InputError("the drag is too short to make a path", "samples")
    item: dict = {"type": "application", "stroke": stroke, "path": path_data(sp)}
    if width is not None:
        item["width"] = round(float(width), 3)
    if pen:
        u = _fractions(p)
        wp = width_profile(a, u)
        if wp:
            item["width_profile"] = wp
        shp = shear_profile(a, p, u)
        if shp:
            item["shear_profile"] = shp
    return item
