"""The closed-form chord bound refinement uses to skip halving tests
(:mod:`skeletal.deform.refine_bound`): a true bound on the bent piece's distance from
its bent chord (the numpy kernel sampled densely), the same output with and without
it, and the same decisions from its compiled twin."""

from __future__ import annotations

import contextlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import skeletal.deform.refine as refine_module
from skeletal.deform.bend import bend, prepare
from skeletal.deform.refine import PlainMap, refine
from skeletal.deform.refine_bound import chord_bounds, segment_table


def _path(rng: np.random.Generator, m: int) -> np.ndarray:
    """A polyline of ``m`` segments: smooth arcs with a few sharp turns between."""
    turn = rng.normal(0.0, 0.15, m)
    turn[rng.random(m) < 0.2] = rng.uniform(-2.6, 2.6)
    heading = np.cumsum(turn)
    step = rng.uniform(0.3, 3.0, m)[:, None] * np.column_stack([np.cos(heading), np.sin(heading)])
    return np.vstack([[0.0, 0.0], np.cumsum(step, axis=0)])


@st.composite
def pieces(draw):
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    bp = prepare(_path(rng, draw(st.integers(1, 30))),
                 joint=draw(st.sampled_from(["mitre", "bevel", "round"])))
    n = 400
    span = draw(st.sampled_from([0.05, 0.5, 3.0]))
    X = rng.uniform(-1.0, bp.length + 1.0, n)
    half = draw(st.sampled_from([0.2, 2.0, 6.0]))
    a = np.column_stack([X, rng.uniform(-half, half, n)])
    b = a + rng.normal(0.0, span, (n, 2))
    # pieces ending on path vertices, and pieces along the path
    on = rng.random(n) < 0.3
    a[on, 0] = rng.choice(bp.S, int(on.sum()))
    flat = rng.random(n) < 0.3
    b[flat, 1] = a[flat, 1]
    phi = np.radians(draw(st.sampled_from([0.0, 20.0, -50.0])))
    return bp, np.sin(phi), np.cos(phi), a, b


def _bent(bp, s, c, rows):
    return bend(bp, rows[:, 0] + rows[:, 1] * s, rows[:, 1] * c)


@settings(max_examples=60, deadline=None)
@given(pieces())
def test_the_bound_holds_along_the_whole_piece(case):
    bp, s, c, a, b = case
    ce = np.arange(len(a))
    bound = chord_bounds(bp, segment_table(bp), s, c, a, b, ce, np.zeros(len(a)),
                         np.ones(len(a)))
    ok = np.flatnonzero(np.isfinite(bound))  # (that some are bound: the test below)
    q0, q1 = _bent(bp, s, c, a[ok]), _bent(bp, s, c, b[ok])
    for t in np.linspace(0.0, 1.0, 33)[1:-1]:
        q = _bent(bp, s, c, a[ok] + t * (b[ok] - a[ok]))
        off = np.hypot(*(q - ((1 - t) * q0 + t * q1)).T)
        assert (off <= bound[ok] + 1e-9).all(), np.max(off - bound[ok])


def _rings(rng, bp, n_rings=5):
    sizes = rng.integers(2, 12, n_rings)
    n = int(sizes.sum())
    pts = np.column_stack([rng.uniform(-1, bp.length + 1, n), rng.uniform(-5, 5, n),
                           rng.uniform(0, 1, n), rng.uniform(-0.3, 0.3, (n, 2))])
    pts[rng.random(n) < 0.2, 0] = rng.choice(bp.S, int((rng.random(n) < 0.2).sum()) or 1)[0]
    return pts, np.concatenate([[0], np.cumsum(sizes)]), rng.random(n_rings) < 0.7


def _page(plain):
    def page(rows):
        out = _bent(plain.bp, plain.sin_phi, plain.cos_phi, rows)
        if rows.shape[1] >= 5:
            out += rows[:, 3:5]
        return out
    return page


def _refined(pts, offsets, closed, plain, tol, fused):
    page = _page(plain)
    return refine(pts, offsets, closed, np.ones(len(offsets) - 1, bool), page,
                  lambda r: r[:, 0] + r[:, 1] * plain.sin_phi, plain.bp.S[1:-1], tol,
                  length=plain.bp.length, plain=plain if fused else None)


@contextlib.contextmanager
def patched(**attrs):
    """``refine_module``'s ``attrs`` replaced for the block."""
    saved = {name: getattr(refine_module, name) for name in attrs}
    for name, value in attrs.items():
        setattr(refine_module, name, value)
    try:
        yield
    finally:
        for name, value in saved.items():
            setattr(refine_module, name, value)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from(["mitre", "bevel", "round"]),
       st.sampled_from([0.0, 30.0]), st.sampled_from([0.2, 0.01, 1e-4]), st.sampled_from([3, 5]))
def test_skipping_tests_changes_no_point(seed, joint, shear, tol, cols):
    rng = np.random.default_rng(seed)
    bp = prepare(_path(rng, int(rng.integers(1, 25))), joint=joint)
    pts, offsets, closed = _rings(rng, bp)
    pts = pts[:, :cols]
    phi = np.radians(shear)
    plain = PlainMap(bp, np.sin(phi), np.cos(phi))
    # the plain map's halving without the bound: every midpoint mapped and tested
    with patched(_sure=lambda *args: None, _fused=lambda: None, _compiled=lambda: None):
        q0, o0 = _refined(pts, offsets, closed, plain, tol, True)
    results = []
    with patched(_fused=lambda: None, _compiled=lambda: None):
        results.append(_refined(pts, offsets, closed, plain, tol, True))  # numpy, with it
    if refine_module._fused() is not None:
        results.append(_refined(pts, offsets, closed, plain, tol, True))  # fused, with it
    for q1, o1 in results:
        assert q0.tobytes() == q1.tobytes() and o0.tolist() == o1.tolist()


def test_smooth_bends_skip_most_tests():
    t = np.linspace(0.0, 3.0, 200)
    bp = prepare(np.column_stack([30.0 * np.cos(t), 30.0 * np.sin(t)]), np.zeros(200, bool))
    X = np.linspace(0.0, bp.length, 400)
    pts = np.column_stack([np.concatenate([X, X[::-1]]), np.repeat([-3.0, 3.0], 400),
                           np.ones(800)])
    plain = PlainMap(bp, 0.0, 1.0)
    counts, outputs = [], []
    for sure in (True, False):
        rows = []
        page = _page(plain)

        def counted(r, page=page, rows=rows):
            rows.append(len(r))
            return page(r)

        skip = {} if sure else {"_sure": lambda *args: None}
        with patched(_fused=lambda: None, **skip):
            outputs.append(refine(pts, np.array([0, 800]), np.array([True]), np.array([True]),
                                  counted, lambda r: r[:, 0], bp.S[1:-1], 0.01,
                                  length=bp.length, plain=plain)[0])
        counts.append(sum(rows))
    assert counts[0] < 0.6 * counts[1] and outputs[0].tobytes() == outputs[1].tobytes()


def test_the_compiled_filter_makes_the_same_decisions():
    pytest.importorskip("numba")
    from skeletal.deform.refine_bound_jit import uncertain

    rng = np.random.default_rng(5)
    for joint in ("mitre", "bevel", "round"):
        bp = prepare(_path(rng, 20), joint=joint)
        pts, offsets, closed = _rings(rng, bp, 12)
        for cols in (3, 5):
            a = np.ascontiguousarray(pts[:-1, :cols])
            b = np.ascontiguousarray(pts[1:, :cols])
            ce = rng.integers(0, len(a), 300)
            c0 = rng.uniform(0, 0.5, 300)
            c1 = c0 + rng.uniform(0, 0.5, 300)
            table = segment_table(bp)
            for tol in (0.5, 0.01):
                want = np.flatnonzero(~(chord_bounds(bp, table, 0.2, 0.98, a, b, ce, c0, c1)
                                        <= tol))
                got = uncertain(ce, c0, c1, a, b, 0.2, 0.98, bp.S, table, tol, None)
                assert got.tolist() == want.tolist()
