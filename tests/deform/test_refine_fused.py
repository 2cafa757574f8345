"""Refinement in one compiled call (:class:`~skeletal.deform.refine.PlainMap`) against the
numpy twin (numpy bookkeeping, numpy kernel): the same doubles in the same order, the
same charges and refusals."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import skeletal.deform.refine as refine_module
from skeletal import Application, Stroke, apply
from skeletal.deform.bend import bend, prepare
from skeletal.deform.refine import PlainMap, refine
from skeletal.errors import LimitError
from skeletal.geometry.path import Subpath
from skeletal.limits import work_budget
from skeletal.model import PathShape
from skeletal.model.stroke import Anchor
from skeletal.model.style import Style
from tests.compiled_loops import numpy_and_compiled

loop = numpy_and_compiled(refine_module)


def fused_loops():
    if refine_module._compiled() is None or refine_module._fused() is None:
        pytest.skip("numba is not installed (or this is the numpy run)")


def twin(fn):
    """``fn()`` through the numpy twin: numpy bookkeeping, no fused call."""
    real = refine_module._compiled
    refine_module._compiled = lambda: None
    try:
        return fn()
    finally:
        refine_module._compiled = real


def numpy_page(plain: PlainMap):
    def page(rows):
        out = bend(plain.bp, rows[:, 0] + rows[:, 1] * plain.sin_phi, rows[:, 1] * plain.cos_phi)
        if rows.shape[1] >= 5:
            out += rows[:, 3:5]
        return out

    return page


@st.composite
def cases(draw):
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    m = draw(st.integers(1, 12))
    path = np.cumsum(rng.uniform(-3, 5, (m + 1, 2)) + [6, 0], axis=0)
    bp = prepare(path, joint=draw(st.sampled_from(["mitre", "bevel", "round"])))
    n_rings = draw(st.integers(1, 6))
    sizes = rng.integers(1, 9, n_rings)
    n = int(sizes.sum())
    cols = draw(st.sampled_from([3, 5]))
    pts = np.column_stack([rng.uniform(-2, bp.length + 2, n), rng.uniform(-4, 4, n),
                           rng.uniform(0, 1, n), rng.uniform(-0.3, 0.3, (n, 2))])[:, :cols]
    # repeated vertices: zero-length edges and edges that start on a partition
    dup = rng.random(n) < 0.15
    pts[dup, 0] = rng.choice(bp.S, int(dup.sum()))
    offsets = np.concatenate([[0], np.cumsum(sizes)])
    closed = rng.random(n_rings) < 0.6
    refined = rng.random(n_rings) < 0.85  # the others are dots, mapped vertex by vertex
    phi = np.radians(draw(st.sampled_from([0.0, 25.0, -60.0])))
    plain = PlainMap(bp, np.sin(phi), np.cos(phi))
    pieces = draw(st.sampled_from([None, None, 1, 3, 7]))
    tol = draw(st.sampled_from([0.3, 0.02, 1e-3]))
    return pts, offsets, closed, refined, plain, tol, pieces


def _run(case, fused: bool):
    pts, offsets, closed, refined, plain, tol, pieces = case
    page = numpy_page(plain)
    return refine(pts, offsets, closed, refined, page, lambda r: page_x(r, plain),
                  plain.bp.S[1:-1], tol, pieces=pieces, length=plain.bp.length,
                  plain=plain if fused else None)


def page_x(rows, plain):
    return rows[:, 0] + rows[:, 1] * plain.sin_phi


@settings(max_examples=80, deadline=None)
@given(cases())
def test_fused_refinement_gives_the_numpy_twins_doubles(case):
    fused_loops()
    q0, o0 = twin(lambda: _run(case, fused=False))
    q1, o1 = _run(case, fused=True)
    assert q0.tobytes() == q1.tobytes() and o0.tolist() == o1.tolist()
    # and the compiled bookkeeping with the mapping called back agrees too
    q2, o2 = _run(case, fused=False)
    assert q2.tobytes() == q1.tobytes() and o2.tolist() == o1.tolist()


def test_near_equal_cuts_keep_the_twins_order():
    """Cuts one ulp apart (their sort keys tie) and a tolerance of 0 (rounding noise
    halves pieces down to the depth limit): the order of the twin's stable sort."""
    fused_loops()
    bp = prepare(np.array([[0.0, 0.0], [3.0, 0.5], [3.0 + 1e-9, 0.5 + 1e-9], [6.0, -1.0],
                           [9.0, 2.0]]), joint="round")
    x = np.nextafter(bp.S[1], 0.0)
    pts = np.array([[0.1, 0.2, 1.0], [0.2, -0.1, 1.0], [0.3, 0.1, 1.0], [0.4, 0.3, 1.0],
                    [x, 1.0, 1.0], [bp.S[2], 1.0, 1.0], [8.5, -1.5, 1.0]])
    partitions = np.sort(np.concatenate([bp.S[1:-1], [np.nextafter(bp.S[1], 9.0)]]))
    case = (pts, np.array([0, 4, 7]), np.array([False, True]), np.array([True, True]),
            PlainMap(bp, 0.0, 1.0), 0.0, None)
    pts_, offsets, closed, refined, plain, tol, pieces = case
    page = numpy_page(plain)
    results = []
    for fused in (False, True):
        def run(fused=fused):
            return refine(pts_, offsets, closed, refined, page, lambda r: r[:, 0], partitions,
                          tol, plain=plain if fused else None)
        results.append(twin(run) if not fused else run())
    (q0, o0), (q1, o1) = results
    assert len(q0) > 40 and q0.tobytes() == q1.tobytes() and o0.tolist() == o1.tolist()


@pytest.mark.parametrize("budget, pieces", [(60_000, None), (200_000, None), (30_000, 7)])
def test_the_budget_refuses_alike(budget, pieces):
    fused_loops()
    rng = np.random.default_rng(3)
    bp = prepare(np.column_stack([np.linspace(0, 40, 30), 5 * np.sin(np.linspace(0, 6, 30))]))
    pts = np.column_stack([rng.uniform(0, 40, 60), rng.uniform(-6, 6, 60), np.ones(60)])
    case = (pts, np.array([0, 20, 60]), np.array([True, True]), np.array([True, True]),
            PlainMap(bp, 0.0, 1.0), 1e-4, pieces)
    messages = []
    for fused in (False, True):
        with pytest.raises(LimitError) as err, work_budget(budget) as b:
            b.used = 1000.0
            twin(lambda: _run(case, False)) if not fused else _run(case, True)
        messages.append(str(err.value))
    assert messages[0] == messages[1]


def test_the_budget_is_charged_alike():
    fused_loops()
    rng = np.random.default_rng(4)
    bp = prepare(np.column_stack([np.linspace(0, 40, 9), np.linspace(0, 40, 9) ** 1.2]))
    pts = np.column_stack([rng.uniform(0, 40, 30), rng.uniform(-6, 6, 30), np.ones(30)])
    case = (pts, np.array([0, 30]), np.array([True]), np.array([True]), PlainMap(bp, 0.0, 1.0),
            0.01, None)
    used = []
    for fused in (False, True):
        with work_budget(1e9) as b:
            twin(lambda: _run(case, False)) if not fused else _run(case, True)
            used.append(b.used)
    assert used[0] == used[1] > 0


def test_charge_codes_are_shared():
    fused_loops()
    loops = refine_module._fused()
    codes = (refine_module.EDGES, refine_module.SPLITS, refine_module.FIXED,
             refine_module.HALVING)
    assert codes == (loops.EDGES, loops.SPLITS, loops.FIXED, loops.HALVING)


def arrow() -> Stroke:
    shaft = PathShape((Subpath.polyline([[0, 47], [330, 47], [330, 53], [0, 53]], True),
                       Subpath.polyline([[10, 40], [300, 60]], False)))
    head = PathShape((Subpath.polyline([[400, 50], [326, 30], [336, 50], [326, 70]], True),),
                     Style(fill="gray"), "head")
    return Stroke.create([[0, 50], [400, 50]], [shaft, head], thickness=40,
                         anchors=[Anchor("head", (400.0, 50.0), rigid=True)])


@pytest.mark.parametrize("options", [
    {}, {"shear": 30.0}, {"flip": "along"}, {"subdivision": 5}, {"mode": "tile"},
    {"joint": "bevel", "width": -25.0}])
def test_applications_draw_the_same_doubles(options):
    fused_loops()
    app = Application(arrow(), "M 0 0 C 80 -120 220 140 300 20 L 340 -30",
                      **{"width": 20.0, "joint": "round", **options})
    real = refine_module._fused
    refine_module._fused = lambda: None
    try:
        before = apply(app)
    finally:
        refine_module._fused = real
    after = apply(app)
    assert before.coords.tobytes() == after.coords.tobytes()
    assert before.ring_offsets.tolist() == after.ring_offsets.tolist()


def test_threads_refine_alike():
    """Each thread refines in its own scratch space: concurrent refinements of different
    sizes give what each gives alone."""
    fused_loops()
    from concurrent.futures import ThreadPoolExecutor

    apps = [Application(arrow(), f"M 0 0 C 80 -{60 + 20 * k} 220 140 300 20 L 340 -30",
                        width=20.0 + 3 * k, joint="round", tolerance=0.02 * (k + 1))
            for k in range(4)]
    alone = [apply(app).coords.tobytes() for app in apps]
    with ThreadPoolExecutor(4) as pool:
        for _ in range(3):
            together = list(pool.map(lambda app: apply(app).coords.tobytes(), apps * 3))
            assert together == alone * 3
