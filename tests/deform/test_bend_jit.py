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
    np.testing.assert_allclose(bend_jit(bp, X, Y), bend(bp, X, Y), rtol=0, atol=1e-9)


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
