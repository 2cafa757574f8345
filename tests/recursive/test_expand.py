"""``expand``: deterministic recursion against matrix products and ``apply``."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString

from skeletal.api import apply
from skeletal.deform.apply import flesh_picture as _flesh_picture
from skeletal.errors import InputError, LimitError
from skeletal.geometry.path import Subpath
from skeletal.geometry.svgpath import parse_path
from skeletal.model import Application, PathShape, Stroke, Style
from skeletal.model.shapes import ApplicationShape
from skeletal.recursive import evaluation
from skeletal.recursive import expand as expand_module
from skeletal.recursive.expand import mix_white
from skeletal.recursive.ifs import frame_matrices
from tests.recursive.helpers import compose, recursive_stroke


def flesh_picture(stroke, tolerance):
    """The flesh drawn with an evaluation that has the recursion renderer."""
    return _flesh_picture(stroke, tolerance, evaluation())

TWIG = np.array([[8.0, 20.0], [12.0, 20.0], [11.0, -20.0], [9.0, -20.0]])  # up the backbone


def twig(fill="#204060", stroke=None) -> PathShape:
    return PathShape((Subpath.polyline(TWIG, closed=True),),
                     Style(fill=fill, stroke=stroke, stroke_mode="hairline"))


def vertex_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Largest distance from a vertex of either set to the nearest vertex of the other."""
    d = np.hypot(*(a[:, None, :] - b[None, :, :]).transpose(2, 0, 1))
    return float(max(d.min(axis=1).max(), d.min(axis=0).max()))


@st.composite
def maps(draw):
    m = []
    for _ in range(draw(st.integers(1, 3))):
        a = draw(st.floats(0, 2 * np.pi))
        s1, s2 = draw(st.floats(0.3, 0.6)), draw(st.floats(0.3, 0.6))
        lin = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]) @ np.diag([s1, s2])
        m.append(np.column_stack([lin, [draw(st.floats(0, 1)), draw(st.floats(-0.5, 0.5))]]))
    return m


@settings(max_examples=25, deadline=None)
@given(maps(), st.integers(0, 3))
def test_levels_are_the_condensation_set_under_matrix_products(matrices, depth):
    stroke = recursive_stroke(matrices, {"mode": "expand", "depth": depth}, extra=[twig()])
    pic = flesh_picture(stroke, 0.01)
    to_def, to_par = frame_matrices(stroke)
    defs = [compose(to_def, compose(m, to_par)) for m in matrices]
    n = len(TWIG)
    start = 0
    for k in range(depth, -1, -1):  # deepest level first
        expected = []
        for seq in itertools.product(range(len(defs)), repeat=k):
            m = np.array([[1.0, 0, 0], [0, 1.0, 0]])
            for i in seq:
                m = compose(m, defs[i])
            expected.append(TWIG @ m[:, :2].T + m[:, 2])
        expected = np.concatenate(expected)
        got = pic.coords[start:start + len(expected)]
        assert len(expected) == len(defs) ** k * n
        assert vertex_distance(got, expected) <= 1e-9
        start += len(expected)
    assert start == len(pic.coords)


def test_fade_mixes_toward_white_per_level():
    fade = 0.1
    matrices = [np.array([[0.5, 0.0, 0.0], [0.0, 0.5, 0.2]]),
                np.array([[0.5, 0.0, 0.5], [0.0, 0.5, -0.2]])]
    stroke = recursive_stroke(matrices, {"mode": "expand", "depth": 3, "fade": fade},
                              extra=[twig("#204060", "rgba(0, 0, 0, 0.5)")])
    pic = flesh_picture(stroke, 0.01)
    counts = [2**k for k in (3, 2, 1, 0)]
    levels = np.repeat([3, 2, 1, 0], counts)
    base = np.array([0x20, 0x40, 0x60]) / 255
    for info, k in zip(pic.shapes, levels, strict=True):
        amount = 1 - (1 - fade) ** k
        want = np.round(255 * (base + (1 - base) * amount)).astype(int)
        got = [int(info.style.fill[i:i + 2], 16) for i in (1, 3, 5)]
        assert got == list(want)
        grey = round(255 * amount)
        assert info.style.stroke.replace(" ", "") == (
            f"rgba({grey},{grey},{grey},0.5)" if k else "rgba(0,0,0,0.5)")
        assert info.style.opacity == 1.0
    assert mix_white(None, 0.5) is None
    assert mix_white("black", 1.0) == "#ffffff"


def test_bent_self_application_level_equals_apply_of_the_condensation_set():
    """Level 1 of a curved self-application is ``apply`` of the twig along that path."""
    bb = np.array([[0.0, 0.0], [100.0, 0.0]])
    bar = PathShape((Subpath.polyline([[0, -4], [100, -4], [100, 4], [0, 4]], True),))
    path = parse_path("M 20 10 C 40 40 80 40 100 20")[0]
    scope: dict = {}
    stroke = Stroke.create(bb, [bar, ApplicationShape("t", path, {"width": 4.0})],
                           thickness=20.0, recursion={"mode": "expand", "depth": 1},
                           name="t", scope=scope)
    scope["t"] = stroke
    tol = 0.01
    pic = flesh_picture(stroke, tol)
    plain = Stroke.create(bb, [bar], thickness=20.0)
    ref = apply(Application(plain, path, width=4.0, tolerance=1e-4))
    assert pic.ring_count == 2
    a, b = pic.ring(0), ref.ring(0)
    assert LineString(np.vstack([a, a[:1]])).hausdorff_distance(
        LineString(np.vstack([b, b[:1]]))) <= tol
    assert np.allclose(pic.ring(1), [[0, -4], [100, -4], [100, 4], [0, 4]])  # level 0 on top


def test_expansion_past_the_limit_is_refused_quickly(monkeypatch):
    matrices = [np.array([[0.5, 0.0, 0.0], [0.0, 0.5, 0.0]]),
                np.array([[0.5, 0.0, 0.5], [0.0, 0.5, 0.0]]),
                np.array([[0.4, 0.0, 0.3], [0.0, 0.4, 0.3]])]
    stroke = recursive_stroke(matrices, {"mode": "expand", "depth": 14}, extra=[twig()])
    mapped = []  # refused from the estimate, before any level is drawn (counted, not timed)
    monkeypatch.setattr(expand_module, "map_picture", lambda *a: mapped.append(a))
    with pytest.raises(LimitError, match="depth 14") as info:
        flesh_picture(stroke, 0.01)
    assert mapped == []
    assert f"{4 * sum(3**k for k in range(15)):,}" in str(info.value)
    assert "--limit" in str(info.value)


def test_expand_needs_a_condensation_set():
    matrices = [np.array([[0.5, 0.0, 0.0], [0.0, 0.5, 0.0]])]
    stroke = recursive_stroke(matrices, {"mode": "expand", "depth": 2})
    with pytest.raises(InputError, match="condensation"):
        flesh_picture(stroke, 0.01)


def test_depth_zero_is_the_condensation_set():
    matrices = [np.array([[0.5, 0.0, 0.0], [0.0, 0.5, 0.0]])]
    stroke = recursive_stroke(matrices, {"mode": "expand", "depth": 0}, extra=[twig()])
    assert np.allclose(flesh_picture(stroke, 0.01).coords, TWIG)


def test_recursive_stroke_applied_along_a_path():
    matrices = [np.array([[0.6, 0.0, 0.4], [0.0, 0.6, 0.0]]),
                np.array([[0.4, -0.2, 0.3], [0.2, 0.4, 0.1]])]
    stroke = recursive_stroke(matrices, {"mode": "expand", "depth": 3, "fade": 0.1},
                              extra=[twig()])
    path = parse_path("M 0 0 C 100 -80 200 80 300 0")[0]
    out = apply(Application(stroke, path, width=60.0))
    flesh = flesh_picture(stroke, 0.01)
    assert out.shape_count == flesh.shape_count
    assert [s.style for s in out.shapes] == [s.style for s in flesh.shapes]
    assert np.all(np.isfinite(out.coords))
