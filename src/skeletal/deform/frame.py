"""The straight frame (DESIGN §2.2 steps 1–2, §2.5, §2.6).

Flesh points in definition units ``(px, py)`` (along ``u`` and ``v`` from B0)
go to arc length ``X`` and lateral offset ``Y`` on the straightened path:
first sections (reference points) and anchoring, then width profile and
shear. Refinement happens between the two steps, so the width/shear map is
evaluated at every refined point.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from skeletal.defaults import StrokeStyle
from skeletal.model.application import Application
from skeletal.model.stroke import Stroke


@dataclass(frozen=True, eq=False)
class Sections:
    """Backbone breakpoints ``r`` (definition units) and path breakpoints ``R`` (page units)."""

    r: np.ndarray
    R: np.ndarray
    delta: np.ndarray  # Δ per section
    scale_x: np.ndarray  # s_i / b_i per section

    def of(self, x: np.ndarray) -> np.ndarray:
        """Section index of backbone positions ``x`` (definition units; outside → end sections)."""
        return np.clip(np.searchsorted(self.r, x, side="right") - 1, 0, len(self.delta) - 1)


def sections(stroke: Stroke, app: Application, s: float) -> Sections:
    b, t = stroke.backbone_length, stroke.thickness
    K = app.nominal_width / t
    refs = np.array(app.reference_points, dtype=np.float64).reshape(-1, 2)
    r = np.concatenate([[0.0], refs[:, 0], [1.0]]) * b
    R = np.concatenate([[0.0], refs[:, 1], [1.0]]) * s
    scale_x = np.diff(R) / np.diff(r)
    delta = scale_x / abs(K) - 1.0
    return Sections(r, R, delta, scale_x)


def anchor_chains(stroke: Stroke, sec: Sections) -> np.ndarray:
    """``ā`` of every anchor in every section: ``(n_anchors, n_sections, 2)``.

    ``ā⁰ = a⁰`` and ``āⁿ = āⁿ⁻¹·Δ + aⁿ`` (paper, Higher Order Anchoring), in
    definition units along ``u``, ``v``, relative to each section's start.
    """
    n = len(stroke.anchors)
    out = np.zeros((n, len(sec.delta), 2))
    if not n:
        return out
    local = _anchor_local(stroke)
    origin = np.stack([sec.r[:-1], np.zeros(len(sec.delta))], axis=1)
    parent, depth = stroke.anchor_tree()
    placed = np.array([not a.relative for a in stroke.anchors], dtype=np.float64)
    for level in range(int(depth.max()) + 1):
        ids = np.flatnonzero(depth == level)
        out[ids] = local[ids, None, :] - placed[ids, None, None] * origin[None, :, :]
        if level:
            out[ids] += out[parent[ids]] * sec.delta[None, :, None]
    return out


def _anchor_local(stroke: Stroke) -> np.ndarray:
    at = np.array([a.at for a in stroke.anchors], dtype=np.float64).reshape(-1, 2)
    px, py = stroke.local(at)
    return np.stack([px, py], axis=1)


def anchored_frame(stroke: Stroke, app: Application, sec: Sections, px: np.ndarray,
                   py: np.ndarray, anchors: np.ndarray, offset: float = 0.0,
                   length: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Straight-frame ``X``, ``Y`` before width/shear, and per-point weight ``g``.

    Plain points: ``X = x·s``, ``Y = y·t·K`` within their section. Anchored
    points: ``P = K·(p + āⁿ·Δ)`` (relative to the section start); with a width
    profile, the anchor-origin stays at its place ``K·(aⁿ + āⁿ·Δ)`` along the
    path and the local ``K`` (the width at that place) scales the distance
    ``p − aⁿ`` from it and the whole lateral offset; ``|K|`` along the path,
    signed ``K`` across it (negative widths flip, never reverse).
    ``g`` is 1 where the width profile still has to act, 0 where it is
    already inside the anchored point's ``K``. ``offset`` shifts ``X`` (a tile's
    place on the path) and ``length`` is the whole path's (default: the
    sections'), along which the width profile runs.
    """
    K = app.nominal_width / stroke.thickness
    plain = anchors < 0
    X = np.empty(len(px))
    Y = np.empty(len(px))
    if plain.any():
        i = sec.of(px[plain])
        X[plain] = sec.R[i] + (px[plain] - sec.r[i]) * sec.scale_x[i]
        Y[plain] = py[plain] * K
    if not plain.all():
        ids = anchors[~plain]
        local = _anchor_local(stroke)
        relative = np.array([stroke.anchors[k].relative for k in range(len(stroke.anchors))])
        # a point belongs to the section of its anchor-origin (of itself for coefficient chains)
        key_x = np.where(relative[ids], px[~plain], local[ids, 0])
        i = sec.of(key_x)
        d = sec.delta[i]
        abar = anchor_chains(stroke, sec)[ids, i]
        # The anchor-origin's own place on the path: K·(aⁿ + āⁿ·Δ).
        place = sec.R[i] + abs(K) * (key_x - sec.r[i] + abar[:, 0] * d)
        k = np.full(len(ids), K)
        if app.width_profile is not None:
            k = K * app.width_profile((offset + place) / (length or sec.R[-1]))
        # the anchor-origin keeps its place; the local width scales distances from it
        X[~plain] = place + np.abs(k) * (px[~plain] - key_x)
        Y[~plain] = k * (py[~plain] + abar[:, 1] * d)
    return X + offset, Y, plain.astype(np.float64)


def flipped(app: Application, length: float, X: np.ndarray,
            Y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``X``, ``Y`` mirrored as ``app.flip`` says: ``along`` maps ``X`` to ``length − X``,
    ``across`` ``Y`` to ``−Y``, ``both`` does both (a half turn: the reversed path)."""
    if app.flip in ("along", "both"):
        X = length - X
    if app.flip in ("across", "both"):
        Y = -Y
    return X, Y


def mirrors(app: Application) -> bool:
    """Whether ``app.flip`` is a reflection (it reverses every ring's orientation)."""
    return app.flip in ("along", "across")


def width_shear(app: Application, sec: Sections, theta: Callable[[np.ndarray], np.ndarray],
                X: np.ndarray, Y: np.ndarray, g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Apply width profile and shear in the straight frame: returns ``X'``, ``Y'``.

    ``theta(X)`` gives the normal's page angle (radians) for the ribbon style.
    """
    if app.width_profile is None and app.shear_profile is None and app.style == StrokeStyle.SAUSAGE:
        phi = np.radians(app.shear)
        return X + Y * np.sin(phi), Y * np.cos(phi)
    s = sec.R[-1]
    u = X / s
    f = np.ones_like(X) if app.width_profile is None else app.width_profile(u)
    fe = g * f + (1.0 - g)
    phi = np.full_like(X, np.radians(app.shear))
    if app.shear_profile is not None:
        phi = phi + np.radians(app.shear_profile(u))
    if app.style == StrokeStyle.RIBBON:
        # The width arrow keeps the page direction it has at the start.
        phi = phi + (theta(X) - theta(np.zeros(1))[0])
    lat = Y * fe
    return X + lat * np.sin(phi), lat * np.cos(phi)
