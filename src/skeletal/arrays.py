"""Array types shared by every layer: the shapes are documented where they are used.

``FloatArray`` holds coordinates and parameters (float64, e.g. ``(N, 2)`` points in
user units); ``IntArray`` holds indices, offsets and counts (any integer width); ``BoolArray`` holds
masks.
"""

from __future__ import annotations

from typing import Any, TypeAlias

import numpy as np
import numpy.typing as npt

FloatArray: TypeAlias = npt.NDArray[np.float64]
IntArray: TypeAlias = npt.NDArray[np.integer[Any]]
BoolArray: TypeAlias = npt.NDArray[np.bool_]

__all__ = ["BoolArray", "FloatArray", "IntArray"]
