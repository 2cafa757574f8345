"""The bend kernel to use: compiled (numba) or numpy, which give the same doubles; the
compiled one as :func:`skeletal.compiled.use_compiled` says (numba installed and
already loaded, or a large input)."""

from __future__ import annotations

import functools
import os
from collections.abc import Callable

import numpy as np

from skeletal.compiled import NO_JIT, use_compiled
from skeletal.deform.bend import BendPath, bend

#: Point count from which the compiled kernel (if numba is installed) is used even
#: before numba is loaded; once it is, every call is compiled (its fixed cost, ~20 µs,
#: is below the numpy kernel's, 130–340 µs).
JIT_MIN_NUMBERS = 256


def bend_many(bp: BendPath, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """:func:`bend`, through the compiled kernel when it is available (identical doubles).

    Set the environment variable ``SKELETAL_NO_JIT=1`` to always use numpy.
    """
    if use_compiled(len(X), JIT_MIN_NUMBERS):
        kernel = _compiled()
        bent = None if kernel is None else kernel(bp, X, Y)
        if bent is not None:
            return bent
    return bend(bp, X, Y)  # non-finite points too: their results are refused downstream


@functools.cache
def _compiled() -> Callable[[BendPath, np.ndarray, np.ndarray], np.ndarray | None] | None:
    """The compiled kernel (``None`` for input that is not all finite), if numba is
    installed."""
    if os.environ.get(NO_JIT):
        return None
    try:
        from skeletal.deform.bend_jit import bend_finite
    except ImportError:
        return None
    return bend_finite
