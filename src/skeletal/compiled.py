"""When a loop with a compiled twin (numba, the optional ``fast`` extra) runs compiled.

One rule for every such loop (path reading, number writing, bending, fitting):
compiled when numba is installed and ``SKELETAL_NO_JIT`` is unset, and either

* numba is already imported in this process: a compiled call then costs a few
  microseconds whatever its size (each loop's machine code is loaded from
  numba's on-disk cache once, on its first call), so it pays even for a
  handful of numbers; or
* the input reaches the loop's own threshold: large enough for one call to
  repay importing numba (about 0.3 s of start-up).

A small document in a fresh process (the command line) therefore never
imports numba, while a process that bends strokes (which imports it for any
flesh of a few hundred points) reads and writes every path compiled.
Whether numba is installed is each caller's ``_compiled()`` (an import that may fail).
"""

from __future__ import annotations

import os
import sys

import numpy as np
import numpy.typing as npt

#: Environment variable that, when set to anything non-empty, keeps every loop in numpy.
NO_JIT = "SKELETAL_NO_JIT"


def use_compiled(size: int, threshold: int) -> bool:
    """Whether a loop of ``size`` items (its threshold ``threshold``) should run compiled."""
    if os.environ.get(NO_JIT):
        return False
    return size >= threshold or "numba" in sys.modules


def read_only(a: npt.ArrayLike, dtype: npt.DTypeLike) -> np.ndarray:
    """``a`` as a C-contiguous ``dtype`` array seen through a read-only view (a copy only
    where ``a`` is not one already). numba compiles a loop once per argument type, and a
    writable and a read-only array are different types: an input a loop only reads is
    passed read-only always, so the loop is compiled once whoever made the array."""
    out = np.ascontiguousarray(a, dtype).view()
    out.flags.writeable = False
    return out
