"""The compiled bend kernel agrees with the numpy kernel."""

from __future__ import annotations

import numpy as np
import pytest

from skeletal.deform.bend import bend, prepare

bend_jit = pytest.importorskip("skeletal.deform.bend_jit").bend_jit


@pytest.mark.parametrize("joint", ["mitre", "bevel", "round"])
def test_same_as_numpy(joint):
    rng = np.random.default_rng(5)
    heading = np.cumsum(rng.uniform(-2.5, 2.5, 60))
    steps = rng.uniform(0.5, 10, 60)[:, None] * np.column_stack([np.cos(heading), np.sin(heading)])
    path = np.vstack([[0, 0], np.cumsum(steps, axis=0)])
    path = np.vstack([path, path[-1], path[-2]])  # a zero-length segment and a cusp
    bp = prepare(path, None, joint, 4.0)
    X = rng.uniform(-10, bp.length + 10, 50_000)
    Y = rng.uniform(-8, 8, 50_000)
    # the same doubles (so the kernel chosen for a batch never changes a drawing), also
    # at the vertices, on the path (signed zeros) and far out in the joint zones
    X = np.concatenate([X, bp.S, bp.S, bp.S + 1e-9, [-0.0, 0.0, 0.0]])
    Y = np.concatenate([Y, np.zeros(len(bp.S)), np.full(len(bp.S), -0.0),
                        rng.choice([-0.0, 0.0, 5.0, -5.0, 1e3, -1e3], len(bp.S) + 3)])
    assert bend_jit(bp, X, Y).tobytes() == bend(bp, X, Y).tobytes()


def test_inconsistent_frames_are_refused_once_checked():
    from dataclasses import replace

    from skeletal.deform.bend_jit import _FRAMES
    from skeletal.errors import GeometryError

    bp = prepare(np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]]), None, "round", 4.0)
    bend_jit(bp, np.array([1.0]), np.array([0.5]))
    assert bp in _FRAMES  # frames checked and built once per path
    for bad in (replace(bp, L=bp.L[:-1]), replace(bp, buckets=bp.buckets + 5)):
        with pytest.raises(GeometryError, match="inconsistent"):
            bend_jit(bad, np.array([1.0]), np.array([0.5]))


def test_kernel_switch_reaches_the_compiled_kernel(kernel, monkeypatch):
    """The ``kernel`` fixture really switches: count calls of the compiled entry point."""
    import skeletal.deform.bend_jit as jit
    import skeletal.deform.kernel as dispatch

    calls = []
    real = jit.bend_finite
    monkeypatch.setattr(jit, "bend_finite", lambda *a: calls.append(1) or real(*a))
    getattr(dispatch._compiled, "cache_clear", lambda: None)()
    bp = prepare(np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]]), None, "round", 4.0)
    dispatch.bend_many(bp, np.array([1.0, 12.0]), np.array([0.5, -0.5]))
    assert len(calls) == (1 if kernel == "compiled" else 0)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_input_is_refused(bad):
    from skeletal.errors import GeometryError

    bp = prepare(np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]]), None, "mitre", 4.0)
    with pytest.raises(GeometryError, match="finite"):
        bend_jit(bp, np.array([1.0, bad]), np.array([0.0, 0.0]))
    X = np.linspace(-5.0, 25.0, 300_000)  # the parallel loop counts them too
    for parallel in (False, True):
        for column in (0, 1):
            XY = [X.copy(), np.zeros_like(X)]
            XY[column][123_457] = bad
            with pytest.raises(GeometryError, match="finite"):
                bend_jit(bp, *XY, parallel=parallel)
    with pytest.raises(GeometryError, match="as many"):
        bend_jit(bp, np.array([1.0, 2.0]), np.array([0.0]))


def test_non_finite_points_go_through_numpy(kernel):
    """``bend_many`` with a non-finite point gives numpy's result (NaN where numpy's is)."""
    from skeletal.deform.kernel import bend_many

    bp = prepare(np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]]), None, "round", 4.0)
    X = np.array([1.0, np.nan, 12.0, np.inf, 5.0] * 100)
    Y = np.array([0.5, 0.0, -0.5, 1.0, -np.inf] * 100)
    with np.errstate(invalid="ignore"):
        np.testing.assert_array_equal(bend_many(bp, X, Y), bend(bp, X, Y))


def test_huge_arc_lengths_stay_in_bounds():
    """The loop clamps its bucket index before converting it: a point at 2⁶⁴ (which made
    the float-to-int conversion wrap to a negative index) lands on the last segment."""
    from skeletal.deform.bend_jit import _serial as _kernel
    from skeletal.deform.bend_jit import kernel_frames

    path = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]])
    bp = prepare(path, None, "bevel", 4.0)
    X = np.array([18446744073709551616.0, 1e300, -1e300, 5.0])
    Y = np.array([1.0, -1.0, 0.5, 0.0])
    out = np.empty((len(X), 2))
    assert _kernel(X, Y, kernel_frames(bp), out) == 0
    np.testing.assert_allclose(out, bend(bp, X, Y), rtol=1e-12)
@pytest.mark.parametrize("joint", ["mitre", "round"])
def test_parallel_is_the_serial_kernel(joint):
    rng = np.random.default_rng(6)
    heading = np.cumsum(rng.uniform(-2.0, 2.0, 40))
    path = np.vstack([[0, 0], np.cumsum(5 * np.column_stack([np.cos(heading),
                                                             np.sin(heading)]), axis=0)])
    bp = prepare(path, None, joint, 4.0)
    X = rng.uniform(-5, bp.length + 5, 30_000)
    Y = rng.uniform(-6, 6, 30_000)
    serial = bend_jit(bp, X, Y, parallel=False)
    parallel = bend_jit(bp, X, Y, parallel=True)
    assert serial.tobytes() == parallel.tobytes()
    np.testing.assert_allclose(parallel, bend(bp, X, Y), rtol=0, atol=1e-9)


@pytest.mark.parametrize("scale", [1e-9, 1.0, 1e150])
@pytest.mark.parametrize("joint", ["mitre", "round"])
def test_same_as_numpy_at_the_fold_limit(scale, joint):
    """Offsets at, just inside and just past each segment's fold limit ``L·D²/|c|`` (where
    the compiled loop decides whether to divide), on small, plain and huge paths with a
    cusp (``D = 0`` at its end)."""
    rng = np.random.default_rng(7)
    heading = np.cumsum(rng.uniform(-2.8, 2.8, 40))
    steps = rng.uniform(0.2, 3, 40)[:, None] * np.column_stack([np.cos(heading), np.sin(heading)])
    path = np.vstack([[0, 0], np.cumsum(steps, axis=0)])
    bp = prepare(scale * np.vstack([path, path[-2]]), None, joint, 4.0)
    X = rng.uniform(0, bp.length, 20_000)
    j, xi = bp.locate(X)
    xc = np.clip(xi, 0.0, 1.0)
    D = (1 - xc) * bp.b0[j] + xc * bp.b1[j]
    c = bp.a1[j] * bp.b0[j] - bp.a0[j] * bp.b1[j]
    with np.errstate(divide="ignore", invalid="ignore"):
        fold = bp.L[j] * D * D / np.abs(c)
    fold = np.where(np.isfinite(fold), fold, scale)
    factor = rng.choice([1 - 1e-6, 1 - 1e-7, 1 - 1e-15, 1.0, 1 + 1e-15, 1 + 1e-7, 2.0], len(X))
    Y = -np.sign(c) * fold * factor  # the folding side: Y·c < 0
    Y = np.nextafter(Y, rng.choice([-np.inf, np.inf], len(X)))
    assert bend_jit(bp, X, Y).tobytes() == bend(bp, X, Y).tobytes()
    assert bend_jit(bp, X, Y, parallel=True).tobytes() == bend(bp, X, Y).tobytes()


@pytest.mark.parametrize("scale", [1e-9, 1.0, 1e150])
@pytest.mark.parametrize("joint", ["mitre", "round"])
def test_clamp_skip_bound_is_below_every_limit(scale, joint):
    """The per-segment offset below which the loop skips the clamp is at most the clamp's
    limit anywhere on the segment (numpy's :func:`clamp_terms`), on either side; offsets
    at that bound and one ulp either side bend to numpy's doubles."""
    from skeletal.deform.bend import clamp_terms
    from skeletal.deform.bend_jit import _SAFE, kernel_frames

    rng = np.random.default_rng(8)
    heading = np.cumsum(rng.uniform(-3.0, 3.0, 50))
    steps = rng.uniform(0.05, 4, 50)[:, None] * np.column_stack([np.cos(heading),
                                                                np.sin(heading)])
    path = np.vstack([[0, 0], np.cumsum(steps, axis=0)])
    bp = prepare(scale * np.vstack([path, path[-2]]), None, joint, 4.0)
    hot = kernel_frames(bp)[0]
    X = np.concatenate([rng.uniform(0, bp.length, 20_000), bp.S, bp.S[:-1] + 0.5 * bp.L])
    for sign in (1.0, -1.0):
        j, _, _, _, (seg, vlim, vlim1) = clamp_terms(bp, X, np.full(len(X), sign))
        safe = hot[j, _SAFE + (sign < 0)]
        assert np.all(safe <= np.minimum(seg, np.minimum(vlim, vlim1)))
        Y = sign * np.concatenate([safe, np.nextafter(safe, np.inf),
                                   np.nextafter(safe, -np.inf)])
        Y = np.where(np.isfinite(Y), Y, 0.0)
        XX = np.tile(X, 3)
        assert bend_jit(bp, XX, Y).tobytes() == bend(bp, XX, Y).tobytes()
