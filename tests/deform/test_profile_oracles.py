"""Width and shear profiles and reference points against the closed forms of DESIGN §2.2,
§2.5 and §2.6, on straight paths (where the bend is the identity, so every mapped
point is known exactly)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from skeletal.deform.apply import apply
from skeletal.geometry.path import Subpath
from skeletal.model.application import Application
from skeletal.model.shapes import PathShape, PointsShape
from skeletal.model.stroke import Anchor, Stroke
from skeletal.model.style import Style

B, T, S = 100.0, 10.0, 300.0  # backbone length, thickness, path length
HAIR = Style(fill=None, stroke="black", stroke_mode="hairline")


def lines_stroke(ys=(-4.0, 0.0, 4.0)) -> Stroke:
    """Horizontal hairlines across the whole backbone at lateral offsets ``ys``."""
    shapes = [PathShape((Subpath.polyline([[0.0, y], [B, y]]),), HAIR) for y in ys]
    return Stroke.create([[0, 0], [B, 0]], shapes, thickness=T)


def ticks_stroke(xs=(10.0, 35.0, 60.0, 90.0), h=4.0) -> Stroke:
    """Vertical hairlines ``x = const`` from ``y = -h`` to ``h``."""
    shapes = [PathShape((Subpath.polyline([[x, -h], [x, h]]),), HAIR) for x in xs]
    return Stroke.create([[0, 0], [B, 0]], shapes, thickness=T)


def wave(u):
    return 1.0 + 0.5 * np.sin(2.0 * np.pi * u)


def wave_scalar(u):
    """The same profile, written for one number at a time (arrays are refused)."""
    if not isinstance(u, float):
        raise TypeError("one number at a time")
    return 1.0 + 0.5 * math.sin(2.0 * math.pi * u)


@pytest.mark.parametrize("profile", [wave, wave_scalar, [[u, float(wave(u))] for u in
                                                        np.linspace(0, 1, 2001)]],
                         ids=["callable", "element-wise callable", "samples"])
def test_width_profile_scales_offsets_by_its_value(profile):
    """``Y' = K·f(X/s)·y``: each line of constant ``y`` becomes the curve ``y·K·f``."""
    K = 20.0 / T
    app = Application(lines_stroke(), f"M0 0 L{S} 0", width=20.0, width_profile=profile,
                      tolerance=1e-3)
    out = apply(app)
    for ring, y in zip(range(out.ring_count), (-4.0, 0.0, 4.0), strict=True):
        q = out.ring(ring)
        assert q[:, 0].min() == pytest.approx(0.0, abs=1e-9)
        assert q[:, 0].max() == pytest.approx(S, abs=1e-9)
        np.testing.assert_allclose(q[:, 1], y * K * wave(q[:, 0] / S), atol=1e-9)
    # the curve is refined: its chords are within the tolerance of the exact curve
    q = out.ring(2)
    mid = 0.5 * (q[1:] + q[:-1])
    assert np.abs(mid[:, 1] - 4.0 * K * wave(mid[:, 0] / S)).max() <= 1e-3


@pytest.mark.parametrize("profile", [[[0.0, 0.0], [1.0, 40.0]], lambda u: 40.0 * u],
                         ids=["samples", "callable"])
@pytest.mark.parametrize("shear", [0.0, -15.0])
def test_shear_profile_tilts_by_the_angle_at_each_place(profile, shear):
    """A tick at ``x`` leans by ``φ = shear + profile(u)``, ``u = X/s``: its ends go to
    ``(X + Y·sin φ, Y·cos φ)`` with ``X = (s/b)·x``, ``Y = K·y``, and it stays straight."""
    K = 1.0
    app = Application(ticks_stroke(), f"M0 0 L{S} 0", width=T, shear=shear,
                      shear_profile=profile, tolerance=1e-4)
    out = apply(app)
    for ring, x in zip(range(out.ring_count), (10.0, 35.0, 60.0, 90.0), strict=True):
        q = out.ring(ring)
        X = S / B * x
        phi = math.radians(shear + 40.0 * X / S)
        for Y, end in ((-4.0 * K, q[0]), (4.0 * K, q[-1])):
            np.testing.assert_allclose(end, [X + Y * math.sin(phi), Y * math.cos(phi)],
                                       atol=1e-9)
        # φ is constant along the tick (same X), so the tick is a straight segment
        d = q - q[0]
        cross = d[:, 0] * (q[-1] - q[0])[1] - d[:, 1] * (q[-1] - q[0])[0]
        assert np.abs(cross).max() < 1e-9


def test_reference_points_with_anchors_follow_their_section():
    """Reference point ``[0.5, 0.8]`` splits the stroke into two sections, each applied
    on its own (DESIGN §2.6): section 1 maps backbone 0..50 onto path 0..240
    (``Δ = 240/50 − 1 = 3.8``), section 2 maps 50..100 onto 240..300 (``Δ = 0.2``).
    An anchored point goes to ``X = X₀ + K·(p − x₀ + (a − x₀)·Δ)`` in the section
    of its anchor-origin ``a`` (``x₀``, ``X₀``: the section's start); its shape keeps
    its size (``K = 1``) even where it reaches into the other section."""
    anchors = (Anchor("left", (25.0, 0.0)), Anchor("edge", (45.0, 0.0)),
               Anchor("right", (75.0, 0.0)))
    dots = {name: np.array([[a.at[0] + dx, dy] for dx in (-5.0, 0.0, 15.0) for dy in (-2.0, 3.0)])
            for name, a in zip(("left", "edge", "right"), anchors, strict=True)}
    free = np.array([[10.0, 1.0], [60.0, -1.0], [95.0, 2.0]])
    shapes = [PointsShape(pts, 0.1, anchor=name) for name, pts in dots.items()]
    shapes.append(PointsShape(free, 0.1))
    stroke = Stroke.create([[0, 0], [B, 0]], shapes, thickness=T, anchors=anchors)
    app = Application(stroke, f"M0 0 L{S} 0", width=T, reference_points=[[0.5, 0.8]],
                      tolerance=1e-4)
    out = apply(app)
    sections = {"left": (0.0, 0.0, 3.8), "edge": (0.0, 0.0, 3.8), "right": (50.0, 240.0, 0.2)}
    for k, (name, pts) in enumerate(dots.items()):
        x0, X0, delta = sections[name]
        a = dict(zip(("left", "edge", "right"), (25.0, 45.0, 75.0), strict=True))[name]
        want = np.column_stack([X0 + (pts[:, 0] - x0) + (a - x0) * delta, pts[:, 1]])
        np.testing.assert_allclose(out.ring(k), want, atol=1e-9)
    # unanchored points stretch with the section of their own x
    want_free = np.array([[10.0 * 240.0 / 50.0, 1.0], [240.0 + 10.0 * 60.0 / 50.0, -1.0],
                          [240.0 + 45.0 * 60.0 / 50.0, 2.0]])
    np.testing.assert_allclose(out.ring(3), want_free, atol=1e-9)
