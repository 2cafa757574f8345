"""Written outlines next to sharp corners against the exact deformation.

The exact map is sampled independently of refinement: every flesh segment's image cut
into short chords *and* at every vertex of the bent path (where the map bends: at a
concave corner whose no-fold clamp binds, a line of constant ``Y`` turns back in a
narrow needle whose tip ``C + (m/b)·B`` lies between any two chord samples). The SVG is
parsed back by svgelements and compared both ways with shapely (STRtree distances).
"""

from __future__ import annotations

import math
import re

import numpy as np
import svgelements
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from shapely import STRtree, linestrings, points

from skeletal.deform.apply import apply
from skeletal.deform.bend import bend, prepare
from skeletal.deform.kernel import bend_many
from skeletal.deform.mapping import bend_path, point_stages
from skeletal.deform.smooth_path import kernel_regimes
from skeletal.geometry.svgpath import parse_path
from skeletal.model import Application, PathShape, Stroke, Style
from skeletal.render.svg import picture_to_svg

#: Three wavy bands across the stroke (box 100 × 20): inner edges at several offsets.
BANDS = ("M0 -10 C 30 -12 60 -8 100 -10 L 100 -4 C 60 -6 30 -2 0 -4 Z",
         "M0 -2 C 30 -1 60 -3 100 -2 L 100 2 C 60 3 30 1 0 2 Z",
         "M0 4 C 30 6 60 2 100 4 L 100 10 C 60 12 30 8 0 10 Z")


def bands() -> Stroke:
    shapes = [PathShape(parse_path(d), Style(fill="#246")) for d in BANDS]
    return Stroke.create(((0, 0), (100, 0)), shapes, 20.0)


def _at(c: np.ndarray, t: np.ndarray) -> np.ndarray:
    t = t[:, None]
    s = 1.0 - t
    return s**3 * c[:, 0] + 3 * s * s * t * c[:, 1] + 3 * s * t * t * c[:, 2] + t**3 * c[:, 3]


def exact_chords(app: Application, spacing: float, kinks: bool = True) -> np.ndarray:
    """Chords ``(k, 2, 2)`` of the exact images of every flesh segment: parameter steps
    halved while their image chord exceeds ``spacing`` or (``kinks``) the kernel's
    smooth piece differs at their ends (a vertex of the bent path crossed in ``X``, the
    no-fold clamp starting to bind or changing limit, a joint zone entered:
    :func:`kernel_regimes` with every vertex as a kink), followed down to 1e-14 of the
    parameter. The map is singular where the clamp starts (its tangential derivative
    is zero at the fold limit), so a line crossing there can turn back in a needle."""
    straight, bp, kernel = point_stages(app)
    cubics = np.concatenate([sp.cubics() for sh in app.stroke.shapes for sp in sh.subpaths])
    seg = np.repeat(np.arange(len(cubics)), 16)
    t0 = np.tile(np.arange(16) / 16, len(cubics))
    t1 = t0 + 1 / 16
    out = []
    for _ in range(60):
        X0, Y0 = straight(_at(cubics[seg], t0))
        X1, Y1 = straight(_at(cubics[seg], t1))
        a, b = kernel(bp, X0, Y0), kernel(bp, X1, Y1)
        long = np.hypot(*(b - a).T) > spacing
        if kinks:
            cross = kernel_regimes(bp, bp.S, X0, Y0) != kernel_regimes(bp, bp.S, X1, Y1)
            long |= cross & (t1 - t0 > 1e-14)
        out.append(np.stack([a[~long], b[~long]], axis=1))
        if not long.any():
            break
        mid = 0.5 * (t0[long] + t1[long])
        seg, t0, t1 = (np.concatenate([seg[long], seg[long]]),
                       np.concatenate([t0[long], mid]), np.concatenate([mid, t1[long]]))
    else:
        raise AssertionError("the exact map jumps (a chord stays long after 60 halvings)")
    return np.concatenate(out)


def written_chords(svg: str, spacing: float) -> np.ndarray:
    """Chords of every segment of the SVG's paths (svgelements), each cut into equal
    parameter steps, as many as its control polygon is long in ``spacing`` (at most 64)."""
    ctrl = []
    for d in re.findall(r'<path d="([^"]+)"', svg):
        for seg in svgelements.Path(d):
            if isinstance(seg, svgelements.CubicBezier):
                ctrl.append([seg.start, seg.control1, seg.control2, seg.end])
            elif isinstance(seg, (svgelements.Line, svgelements.Close)):
                ctrl.append([seg.start, seg.start, seg.end, seg.end])
            elif not isinstance(seg, svgelements.Move):
                raise AssertionError(f"unexpected SVG segment {seg!r}")
    c = np.array([[[p.x, p.y] for p in row] for row in ctrl])
    size = np.hypot(*np.diff(c, axis=1).transpose(2, 0, 1)).sum(axis=1)
    n = np.clip(np.ceil(size / spacing), 1, 64).astype(int)
    seg = np.repeat(np.arange(len(c)), n)
    step = np.arange(len(seg)) - np.repeat(np.cumsum(n) - n, n)
    t0 = step / n[seg]
    a, b = _at(c[seg], t0), _at(c[seg], t0 + 1.0 / n[seg])
    return np.stack([a, b], axis=1)


def directed(chords_a: np.ndarray, chords_b: np.ndarray, floor: float) -> float:
    """Largest distance from a chord end of ``a`` to the nearest chord of ``b`` (shapely),
    exact where it exceeds ``floor`` (else an upper bound, at most ``floor``): the
    distance to the nearest chord end of ``b`` first, then to chords where that is
    larger than ``floor``."""
    ends = chords_b.reshape(-1, 2)
    pts = chords_a[:, 0]
    _, d = STRtree(points(ends)).query_nearest(points(pts), return_distance=True,
                                               all_matches=False)
    far = d > floor
    if not far.any():
        return float(d.max())
    tree = STRtree(linestrings(chords_b))
    _, dl = tree.query_nearest(points(pts[far]), return_distance=True, all_matches=False)
    return max(float(dl.max()), float(d[~far].max(initial=0.0)))


def corner_path(turn: float, left: bool, curved: bool, leg: float) -> str:
    """A path into one sharp corner at ``(leg, 0)`` turning by ``turn`` degrees (left on the
    page, y down: towards −y), the first leg a quadratic Bézier where ``curved``."""
    a = math.radians(turn) * (-1.0 if left else 1.0)
    x2, y2 = leg + leg * math.cos(a), leg * math.sin(a)
    first = f"Q {0.5 * leg:.4f} {0.15 * leg:.4f} {leg:.4f} 0" if curved else f"L {leg:.4f} 0"
    return f"M 0 0 {first} L {x2:.4f} {y2:.4f}"


CASES = st.fixed_dictionaries({
    "joint": st.sampled_from(["mitre", "bevel", "round"]),
    "turn": st.floats(100.0, 172.0),
    "left": st.booleans(),
    "curved": st.booleans(),
    "leg": st.floats(40.0, 120.0),
    # widths from well within the no-fold clamp to far past it (the legs are 40-120 long)
    "width": st.sampled_from([6.0, 24.0, 60.0, 140.0]),
    "shear": st.floats(-30.0, 30.0),
    "curves": st.booleans(),
})


def ring_chords(pic) -> np.ndarray:
    """Chords ``(k, 2, 2)`` of the picture's closed rings (its polylines)."""
    out = []
    for i in range(len(pic.ring_offsets) - 1):
        r = pic.coords[pic.ring_offsets[i]:pic.ring_offsets[i + 1]]
        r = np.vstack([r, r[:1]])
        out.append(np.stack([r[:-1], r[1:]], axis=1))
    return np.concatenate(out)


def both_ways(a: np.ndarray, b: np.ndarray, floor: float) -> float:
    return max(directed(a, b, floor), directed(b, a, floor))


@settings(max_examples=10, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow],
          phases=(Phase.explicit, Phase.reuse, Phase.generate))
@given(case=CASES)
def test_written_outlines_are_within_tolerance_next_to_sharp_corners(case):
    """Mapped directly (``curves``): the SVG within the tolerance of the exact map. Fitted:
    the picture's polylines within the tolerance of the exact map and the SVG within the
    tolerance of those polylines (the writer's documented bound, against the picture it
    is given)."""
    tol = 0.05
    app = Application(bands(), corner_path(case["turn"], case["left"], case["curved"],
                                           case["leg"]),
                      width=case["width"], shear=case["shear"], joint=case["joint"],
                      tolerance=tol, mitre_limit=10.0, curves=case["curves"])
    pic = apply(app)
    written = written_chords(picture_to_svg(pic, tolerance=tol), 0.2 * tol)
    exact = exact_chords(app, 0.2 * tol)
    if case["curves"]:
        assert both_ways(written, exact, 0.5 * tol) <= tol
    else:
        polylines = ring_chords(pic)
        assert both_ways(polylines, exact, 0.5 * tol) <= tol
        assert both_ways(written, polylines, 0.5 * tol) <= tol


#: Vertices next to the corner at (190, −56.7) of bench_pipeline's path (its 20 Béziers
#: flattened; the corner, a 147° turn, is a round joint).
BENCH_CORNER = np.array([[186.32653061, -46.06742649], [187.55102041, -49.41553998],
                         [188.7755102, -52.95638006], [190.0, -56.69290641],
                         [191.01694915, -52.36015289], [192.0, -48.2]])


def test_the_tip_at_a_clamped_concave_corner_is_the_closed_form_point(kernel):
    """For ``Y`` at or past a corner's no-fold limit ``m`` on its concave side, the map at
    the corner's arc length is the corner point plus ``(m/b)·B`` (``b = B·N``), from
    either neighbouring segment, and continuous there; the images of constant ``Y`` on
    the two sides leave that tip along nearly one line (a needle), so a chord of the
    image sampled on both sides can be short and still miss the tip by the tolerance."""
    bp = prepare(BENCH_CORNER, np.array([0, 0, 0, 1, 0, 0], bool), "round")
    v = 3
    m = bp.limit_pos[v]  # the concave side is Y > 0 here
    assert bp.a1[v - 1] * bp.b0[v - 1] - bp.a0[v - 1] * bp.b1[v - 1] < 0
    assert 0.2 < m < 0.4 and bp.limit_neg[v] > 100
    tip = bp.points[v] + (m / bp.b1[v - 1]) * bp.B[v]
    Y = np.array([m, m + 0.5, 1.467, 3.0])
    for X in (bp.S[v], np.nextafter(bp.S[v], 0.0)):  # the outgoing and the incoming segment
        got = bend_many(bp, np.full(4, X), Y)
        np.testing.assert_allclose(got, np.broadcast_to(tip, got.shape), atol=1e-9)
    h = np.linspace(0.0, 1.0, 100001)
    branches = [bend_many(bp, bp.S[v] + sign * h, np.full(len(h), 3.0)) for sign in (-1, 1)]
    # continuous: steps of 1e-5 in X move the image by at most 1e-4 on either side
    assert max(float(np.hypot(*np.diff(b, axis=0).T).max()) for b in branches) < 1e-4
    at = [b[np.searchsorted(np.hypot(*(b - tip).T), 0.05)] for b in branches]
    assert float(np.hypot(*(at[0] - at[1]))) < 0.005  # 0.05 from the tip, 0.005 apart


def test_exact_sampling_finds_the_tip_of_a_clamped_corner():
    """The test's sampling of the exact map, on a whole application, reaches the tip."""
    app = Application(bands(), "M 0 0 C 40 -20 70 -30 100 -60 C 90 -20 140 0 200 10",
                      width=24.0, joint="round", tolerance=0.05)
    bp = bend_path(app)
    (v,) = np.flatnonzero(bp.corner[1:-1]) + 1
    m = min(bp.limit_pos[v], bp.limit_neg[v])
    side = 1.0 if bp.limit_pos[v] < bp.limit_neg[v] else -1.0
    tip = bp.points[v] + (m / bp.b1[v - 1]) * bp.B[v]
    np.testing.assert_allclose(bend(bp, np.array([bp.S[v]]), np.array([side * 9.0]))[0], tip,
                               atol=1e-9)
    exact = exact_chords(app, 0.02)
    assert float(np.hypot(*(exact[:, 0] - tip).T).min()) < 1e-6
