"""``ifs``: random iteration against a direct affine chaos game and geometric oracles."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon

from skeletal.api import apply
from skeletal.deform.apply import flesh_picture as _flesh_picture
from skeletal.deform.mapping import affine_matrix
from skeletal.errors import RecursionLimitError
from skeletal.geometry.path import Subpath
from skeletal.geometry.svgpath import parse_path
from skeletal.model import Application, PathShape, Stroke
from skeletal.model.shapes import ApplicationShape
from skeletal.recursive import evaluation
from skeletal.recursive import ifs as ifs_module
from skeletal.recursive.ifs import (
    RADIUS_FRACTION,
    chaos_game,
    coverage,
    frame_matrices,
    ifs_points,
    parametric_maps,
    straight_application,
    weights,
)
from tests.recursive.helpers import (
    BACKBONE,
    BARNSLEY,
    FERN_TO_PAR,
    PAR_TO_FERN,
    THICKNESS,
    compose,
    direct_chaos_game,
    fern_parametric,
    histogram_correlation,
    recursive_stroke,
    to_parametric,
)


def flesh_picture(stroke, tolerance):
    """The flesh drawn with an evaluation that has the recursion renderer."""
    return _flesh_picture(stroke, tolerance, evaluation())

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@st.composite
def affine_maps(draw, contractive=True):
    """A 2x3 matrix: rotation · diag(s1, ±s2) · rotation, offset in the unit square."""
    a1, a2 = draw(st.floats(0, 2 * np.pi)), draw(st.floats(0, 2 * np.pi))
    s1, s2 = draw(st.floats(0.25, 0.7)), draw(st.floats(0.25, 0.7))
    sign = draw(st.sampled_from([1.0, -1.0]))
    off = [draw(st.floats(0, 1)), draw(st.floats(-0.5, 0.5))]

    def rot(a):
        return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])

    lin = rot(a1) @ np.diag([s1, sign * s2]) @ rot(a2)
    return np.column_stack([lin, off])


@settings(max_examples=60, deadline=None)
@given(affine_maps(), st.floats(1, 300), st.floats(0.5, 80), st.floats(0, 2 * np.pi))
def test_straight_application_reproduces_the_map(m, length, thickness, angle):
    """The conversion's application has exactly the requested parametric map."""
    bb = np.array([[3.0, -7.0], [3.0 + length * np.cos(angle), -7.0 + length * np.sin(angle)]])
    stroke = Stroke.create(bb, [PathShape((Subpath.polyline([[0, 0], [1, 1], [0, 1]], True),))],
                           thickness=thickness)
    sa = straight_application(bb, thickness, m)
    app = Application(stroke, Subpath.polyline(sa["path"]), width=sa["width"], shear=sa["shear"])
    to_def, to_par = frame_matrices(stroke)
    got = compose(to_par, compose(affine_matrix(app), to_def))
    assert np.allclose(got, m, atol=1e-9 * max(1.0, np.abs(m).max()))
    assert np.sign(sa["width"]) == np.sign(np.linalg.det(m[:, :2]))


def test_straight_application_rejects_singular_maps():
    with pytest.raises(Exception, match="determinant"):
        straight_application(BACKBONE, THICKNESS, [[0.0, 0.0, 0.0], [0.0, 0.16, 0.0]])


def test_fern_example_holds_barnsleys_maps():
    """The example's numbers are Barnsley's maps (stem widened) to 1e-9."""
    doc = json.loads((EXAMPLES / "fern.json").read_text())
    d = doc["strokes"]["fern"]
    stroke = Stroke.create(d["backbone"], [PathShape((Subpath.polyline([[0, 0], [1, 1]]),))],
                           thickness=d["thickness"])
    to_def, to_par = frame_matrices(stroke)
    # the example's parametric frame is x = fy/10, y = fx/5 in fern coordinates (fx, fy)
    for item, expected in zip(d["flesh"], BARNSLEY, strict=True):
        app = Application(stroke, item["path"]["points"], width=item["width"],
                          shear=item["shear"])
        par = compose(to_par, compose(affine_matrix(app), to_def))
        fern = compose(PAR_TO_FERN, compose(par, FERN_TO_PAR))
        assert np.allclose(fern, expected, atol=1e-9)


def _ours(matrices, n, seed=0, **rec):
    stroke = recursive_stroke(matrices, {"mode": "ifs", "points": n, "seed": seed, **rec})
    return stroke, to_parametric(stroke, ifs_points(stroke))


@settings(max_examples=6, deadline=None)
@given(st.lists(affine_maps(), min_size=2, max_size=4), st.integers(0, 2**31))
def test_distribution_matches_direct_chaos_game(maps, seed):
    n = 400_000
    _, ours = _ours(maps, n, seed)
    ref = direct_chaos_game(maps, n, seed + 1)
    assert histogram_correlation(ours, ref) >= 0.99


def test_fern_distribution_matches_direct_chaos_game():
    maps = fern_parametric()
    n = 400_000
    stroke, ours = _ours(maps, n, 3)
    ref = direct_chaos_game(maps, n, 11)
    assert histogram_correlation(ours, ref) >= 0.99
    # and in Barnsley's own coordinates: the classic fern's extent
    fern = ours @ PAR_TO_FERN[:, :2].T
    assert fern[:, 1].max() == pytest.approx(9.998, abs=0.02)
    assert -2.25 < fern[:, 0].min() < -2.1 and 2.6 < fern[:, 0].max() < 2.75


def test_points_are_kept_in_definition_coordinates_and_applied_as_flesh():
    stroke = recursive_stroke(fern_parametric(), {"mode": "ifs", "points": 5000, "seed": 2})
    pic = flesh_picture(stroke, 0.01)
    assert pic.shape_count == 1 and pic.shapes[0].kind == "points"
    assert pic.shapes[0].radius == pytest.approx(RADIUS_FRACTION * stroke.backbone_length)
    assert len(pic.coords) == 5000
    # along a straight path the application is the frame's affine map of the points
    path = Subpath.polyline([[100.0, 400.0], [300.0, 100.0]])
    app = Application(stroke, path, width=80.0, shear=10.0)
    out = apply(app)
    m = affine_matrix(app)
    assert np.allclose(out.coords, pic.coords @ m[:, :2].T + m[:, 2], atol=1e-9)
    assert out.shapes[0].radius == pytest.approx(pic.shapes[0].radius * 80.0 / THICKNESS)


def test_radius_and_fill_settings():
    stroke = recursive_stroke(fern_parametric(), {"mode": "ifs", "points": 100, "radius": 0.7,
                                                  "fill": "#336699"})
    info = flesh_picture(stroke, 0.01).shapes[0]
    assert info.radius == 0.7 and info.style.fill == "#336699"


def test_coverage_of_affine_maps_is_the_determinant():
    maps = fern_parametric()
    stroke = recursive_stroke(maps, {"mode": "ifs"})
    pm = parametric_maps(stroke)
    dets = np.abs([np.linalg.det(m[:, :2]) for m in maps])
    assert np.allclose(coverage(pm), dets, rtol=1e-12)
    assert np.allclose(weights(pm), dets / dets.sum())


def test_coverage_of_a_bent_map_is_the_area_of_the_bent_square():
    """Oracle: the unit square drawn as flesh and bent by ``apply`` (refined), shapely area."""
    bb = np.array([[0.0, 0.0], [100.0, 0.0]])
    t = 40.0
    bent = parse_path("M 10 5 C 30 -25 60 -25 80 0")[0]
    params = {"width": 12.0, "shear": 15.0}
    scope: dict = {}
    shapes = [ApplicationShape("r", bent, params),
              ApplicationShape("r", [[0, 10], [40, 10]], {"width": 10.0})]
    stroke = Stroke.create(bb, shapes, thickness=t, recursion={"mode": "ifs"}, name="r",
                           scope=scope)
    scope["r"] = stroke
    pm = parametric_maps(stroke)
    assert pm[0].matrix is None and pm[1].matrix is not None
    # the parametric unit square in definition coordinates: [0, b] × [0, t]
    square = PathShape((Subpath.polyline([[0, 0], [100, 0], [100, t], [0, t]], True),))
    proxy = Stroke.create(bb, [square], thickness=t)
    image = apply(Application(proxy, bent, tolerance=1e-3, **params))
    area = Polygon(image.ring(0)).area / (100.0 * t)
    assert coverage(pm)[0] == pytest.approx(area, rel=2e-3)
    assert coverage(pm)[1] == pytest.approx(0.4 * 10.0 / t, rel=1e-12)


def test_same_seed_same_points_other_seed_same_distribution():
    maps = fern_parametric()
    _, a = _ours(maps, 400_000, seed=5)
    _, b = _ours(maps, 400_000, seed=5)
    _, c = _ours(maps, 400_000, seed=6)
    assert np.array_equal(a, b)
    assert not np.allclose(a, c)
    assert histogram_correlation(a, c) >= 0.99


def test_chaos_game_counts_and_chains():
    maps = parametric_maps(recursive_stroke(fern_parametric(), {"mode": "ifs"}))
    p = weights(maps)
    for n, chains in ((1, 8), (10, 4), (1000, 64), (1001, 64)):
        out = chaos_game(maps, p, n, seed=1, burn_in=10, chains=chains)
        assert out.shape == (n, 2) and np.all(np.isfinite(out))


def _raises_within(monkeypatch, fn, most_steps: int) -> str:
    """``fn()`` raises ``RecursionLimitError`` after at most ``most_steps`` steps of the
    random iteration (counted, not timed: a busy machine cannot make this fail)."""
    steps = []
    choose = ifs_module._choose

    def counted(cum, r):
        steps.append(len(r))
        return choose(cum, r)

    monkeypatch.setattr(ifs_module, "_choose", counted)
    with pytest.raises(RecursionLimitError) as info:
        fn()
    assert len(steps) <= most_steps
    return str(info.value)


#: An escape is caught within two checks of the burn-in (plus the steps to get past 1e6).
_ESCAPE_STEPS = 2 * ifs_module._CHECK_EVERY + 64


def test_area_expanding_affine_system_is_rejected_upfront(monkeypatch):
    maps = [np.array([[1.2, 0.0, 0.0], [0.0, 1.1, 0.0]]),
            np.array([[0.5, 0.0, 0.5], [0.0, 0.5, 0.0]])]
    stroke = recursive_stroke(maps, {"mode": "ifs", "points": 1000})
    msg = _raises_within(monkeypatch, lambda: flesh_picture(stroke, 0.01), 0)
    assert "contractive" in msg


def test_escaping_points_raise_instead_of_hanging(monkeypatch):
    """det < 1 but one direction expands: the points run away and are caught."""
    maps = [np.array([[1.6, 0.0, 0.1], [0.0, 0.05, 0.0]]),
            np.array([[1.5, 0.0, -0.1], [0.0, 0.05, 0.3]])]
    stroke = recursive_stroke(maps, {"mode": "ifs", "points": 1_000_000, "burn_in": 5000})
    msg = _raises_within(monkeypatch, lambda: flesh_picture(stroke, 0.01), _ESCAPE_STEPS)
    assert "diverges" in msg


def test_escaping_bent_system_raises(monkeypatch):
    bb = np.array([[0.0, 0.0], [100.0, 0.0]])
    scope: dict = {}
    shapes = [ApplicationShape("r", parse_path("M -100 0 C -50 -80 250 -80 300 0")[0],
                               {"width": 30.0}),
              ApplicationShape("r", [[0, 0], [60, 0]], {"width": 20.0})]
    stroke = Stroke.create(bb, shapes, thickness=40.0,
                           recursion={"mode": "ifs", "points": 100_000, "burn_in": 2000},
                           name="r", scope=scope)
    scope["r"] = stroke
    _raises_within(monkeypatch, lambda: flesh_picture(stroke, 0.01), _ESCAPE_STEPS)


def test_limits_on_settings():
    maps = parametric_maps(recursive_stroke(fern_parametric(), {"mode": "ifs"}))
    with pytest.raises(RecursionLimitError):
        chaos_game(maps, weights(maps), 10**9)
    with pytest.raises(RecursionLimitError):
        chaos_game(maps, weights(maps), 10, burn_in=10**7)
