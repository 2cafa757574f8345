"""The ``kernel`` fixture: a test that takes it runs once with the compiled (numba) bend
kernel, framing and refinement loops for every call and once with their numpy twins, in the same
process (:func:`tests.compiled_loops.numpy_and_compiled`)."""

from __future__ import annotations

import skeletal.deform.bend as bend_module
import skeletal.deform.kernel as kernel_module
import skeletal.deform.refine as refine_module
from tests.compiled_loops import numpy_and_compiled

kernel = numpy_and_compiled(kernel_module, refine_module, bend_module, autouse=False)
