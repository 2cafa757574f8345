"""Refinement through its numpy and its compiled bookkeeping: the same doubles, and the
halving criterion met by every output piece (checked by inverting an exact polar map)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import skeletal.deform.refine as refine_module
from skeletal.deform.refine import refine
from tests.compiled_loops import numpy_and_compiled

loop = numpy_and_compiled(refine_module)

#: Radius of the polar map: straight-frame X is arc length on this circle, Y the offset.
R = 7.0


def polar(rows: np.ndarray) -> np.ndarray:
    X, Y = rows[:, 0], rows[:, 1]
    return np.column_stack([(R + Y) * np.cos(X / R), (R + Y) * np.sin(X / R)])


def unpolar(q: np.ndarray, turns: np.ndarray) -> np.ndarray:
    """Straight-frame points of page points ``q`` (``turns``: their X's whole turns)."""
    angle = np.arctan2(q[:, 1], q[:, 0]) + 2 * np.pi * turns
    return np.column_stack([angle * R, np.hypot(q[:, 0], q[:, 1]) - R])


def rings(seed: int, n_rings: int = 4) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    sizes = rng.integers(1, 9, n_rings)
    pts = np.column_stack([rng.uniform(0.5, 20.0, sizes.sum()), rng.uniform(-3, 3, sizes.sum()),
                           rng.uniform(0, 1, sizes.sum())])
    return pts, np.concatenate([[0], np.cumsum(sizes)]), rng.random(n_rings) < 0.6


def _run(pts, offsets, closed, partitions, tol, pieces=None):
    return refine(pts, offsets, closed, np.ones(len(offsets) - 1, bool), polar,
                  lambda r: r[:, 0], partitions, tol, pieces=pieces, length=20.0)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("tol", [0.2, 0.01])
def test_every_piece_meets_the_halving_criterion(seed, tol):
    pts, offsets, closed = rings(seed)
    partitions = np.sort(np.random.default_rng(seed).uniform(0, 20, 7))
    q, out_off = _run(pts, offsets, closed, partitions, tol)
    assert len(out_off) == len(offsets)
    for r in range(len(offsets) - 1):
        ring = q[out_off[r]:out_off[r + 1]]
        src = pts[offsets[r]:offsets[r + 1]]
        # every vertex is mapped exactly, in order
        at = [int(np.flatnonzero((ring == v).all(axis=1))[0]) for v in polar(src)]
        assert at == sorted(at) and at[0] == 0
        pairs = len(ring) if closed[r] and len(src) > 1 else len(ring) - 1
        for i in range(pairs):
            p, p1 = ring[i], ring[(i + 1) % len(ring)]
            # the piece's straight-frame ends (the map is one turn at most here: X ≤ 20 < 2πR)
            s = unpolar(np.array([p, p1]), np.zeros(2))
            s[:, 0] %= 2 * np.pi * R
            mid = polar(0.5 * (s[:1] + s[1:]))[0]
            assert np.hypot(*(mid - 0.5 * (p + p1))) <= tol * (1 + 1e-6) + 1e-9


@pytest.mark.parametrize("seed", range(4))
def test_partition_crossings_are_output_points(seed):
    pts, offsets, closed = rings(seed)
    partitions = np.sort(np.random.default_rng(seed + 10).uniform(0, 20, 9))
    q, _ = _run(pts, offsets, closed, partitions, 0.5)
    X = unpolar(q, np.zeros(len(q)))[:, 0] % (2 * np.pi * R)
    for r in range(len(offsets) - 1):
        src = pts[offsets[r]:offsets[r + 1], 0]
        ends = np.column_stack([src, np.roll(src, -1)])[: len(src) if closed[r] else -1]
        for lo, hi in np.sort(ends, axis=1):
            for x in partitions[(partitions > lo) & (partitions < hi)]:
                assert np.abs(X - x).min() < 1e-9


@st.composite
def cases(draw):
    seed = draw(st.integers(0, 2**32 - 1))
    pts, offsets, closed = rings(seed, draw(st.integers(1, 6)))
    rng = np.random.default_rng(seed)
    partitions = np.sort(rng.choice(np.concatenate([pts[:, 0], rng.uniform(0, 20, 8)]),
                                    draw(st.integers(0, 12))))
    pieces = draw(st.sampled_from([None, None, 1, 3, 7]))
    return pts, offsets, closed, partitions, draw(st.sampled_from([0.5, 0.05, 1e-3])), pieces


@settings(max_examples=60, deadline=None)
@given(cases())
def test_compiled_and_numpy_bookkeeping_give_the_same_doubles(case):
    real = refine_module._compiled
    if real() is None:
        pytest.skip("numba is not installed (or this is the numpy run)")
    results = []
    for loops in (lambda: None, real):
        refine_module._compiled = loops
        try:
            results.append(_run(*case))
        finally:
            refine_module._compiled = real
    (q0, o0), (q1, o1) = results
    assert q0.tobytes() == q1.tobytes() and o0.tolist() == o1.tolist()


@settings(max_examples=80, deadline=None)
@given(st.lists(st.sampled_from([-0.0, 0.0, 0.5, 1.0, 2.5, 3.0, 1e-300]), min_size=2,
                max_size=30),
       st.lists(st.sampled_from([0.0, 0.5, 1.0, 1.0, 2.0, 2.5]), max_size=8))
def test_compiled_partition_cuts_are_numpys(xs, parts):
    """Crossings of pieces in both directions, zero-length pieces and partitions at the
    ends: the same pieces, the same fractions (signed zeros included)."""
    loops = refine_module._compiled()
    if loops is None:
        pytest.skip("numba is not installed")
    x = np.array(xs)
    partitions = np.sort(np.array(parts, dtype=np.float64))
    rep, t = refine_module.partition_cuts(x[:-1], x[1:], partitions)
    crep, ct = refine_module._partition_cuts_compiled(loops, x[:-1], x[1:], partitions)
    assert rep.tolist() == crep.tolist() and t.tobytes() == ct.tobytes()


@settings(max_examples=60, deadline=None)
@given(st.sampled_from([0.0, 1e-300, 1e-160, 1e-3, 0.025, 1.0, 1e160, 1e300]),
       st.integers(0, 2**32 - 1))
def test_the_compiled_chord_test_decides_as_hypot(tol, seed):
    """The squared-distance shortcut of ``far_from_chord`` against ``hypot > tolerance``
    at the boundary (distances a few ulps from it), tiny and huge distances."""
    jit = pytest.importorskip("skeletal.deform.refine_jit")
    rng = np.random.default_rng(seed)
    n = 400
    angle = rng.uniform(0, 2 * np.pi, n)
    scale = np.where(rng.random(n) < 0.5, tol, 10.0 ** rng.uniform(-320, 307, n))
    d = scale * np.nextafter(1.0, 1.0 + rng.integers(-1, 2, n)) ** rng.integers(0, 4, n)
    d = d * (1 + rng.integers(-3, 4, n) * np.finfo(float).eps)
    mid = rng.uniform(-1e3, 1e3, (n, 2))
    half = rng.uniform(-1, 1, (n, 2)) * np.minimum(scale, 1e3)[:, None]
    cq0, cq1 = mid - half, mid + half
    qm = 0.5 * (cq0 + cq1) + np.column_stack([d * np.cos(angle), d * np.sin(angle)])
    qm, cq0, cq1 = (np.where(np.isfinite(v), v, 0.0) for v in (qm, cq0, cq1))
    want = np.flatnonzero(np.hypot(*(qm - 0.5 * (cq0 + cq1)).T) > tol)
    bad = np.empty(n, np.int64)
    k = jit.far_from_chord(qm, cq0, cq1, tol, bad)
    assert bad[:k].tolist() == want.tolist()
