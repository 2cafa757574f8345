"""Easing curves for animated parameters (DESIGN §7): named CSS timing functions.

An easing maps the fraction ``u`` of time elapsed between two keyframes to
the fraction of the value change, both in ``[0, 1]``. ``linear`` and
``step`` (hold the earlier value until the next key) are exact; ``ease``,
``ease-in``, ``ease-out`` and ``ease-in-out`` are the CSS cubic Béziers
(CSS Easing Functions Level 1), and a list ``[x1, y1, x2, y2]`` names any
other one. Béziers are inverted by bisection to ``1e-12`` in ``u``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

#: CSS cubic-bezier control points ``(x1, y1, x2, y2)`` of the named easings.
BEZIERS = {
    "ease": (0.25, 0.1, 0.25, 1.0),
    "ease-in": (0.42, 0.0, 1.0, 1.0),
    "ease-out": (0.0, 0.0, 0.58, 1.0),
    "ease-in-out": (0.42, 0.0, 0.58, 1.0),
}
EASINGS = ("linear", "step") + tuple(BEZIERS)
DEFAULT_EASING = "linear"
_BISECTIONS = 42  # 2**-42 < 1e-12


def _bezier(p1: float, p2: float, s: np.ndarray) -> np.ndarray:
    """One coordinate of the cubic Bézier from 0 to 1 with inner controls ``p1``, ``p2``."""
    r = 1.0 - s
    value: np.ndarray = 3.0 * r * r * s * p1 + 3.0 * r * s * s * p2 + s ** 3
    return value


def ease(easing: str | Sequence[float], u: npt.ArrayLike) -> np.ndarray:
    """``easing`` (a name of :data:`EASINGS` or ``[x1, y1, x2, y2]``) at ``u`` in ``[0, 1]``."""
    t: np.ndarray = np.clip(np.asarray(u, dtype=np.float64), 0.0, 1.0)
    if easing == "linear":
        return t
    if easing == "step":
        return np.where(t >= 1.0, 1.0, 0.0)
    x1, y1, x2, y2 = BEZIERS[easing] if isinstance(easing, str) else easing
    lo, hi = np.zeros_like(t), np.ones_like(t)
    for _ in range(_BISECTIONS):  # x(s) is monotonic for 0 <= x1, x2 <= 1
        mid = 0.5 * (lo + hi)
        below = _bezier(x1, x2, mid) < t
        lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
    y = _bezier(y1, y2, 0.5 * (lo + hi))
    return np.where(t <= 0.0, 0.0, np.where(t >= 1.0, 1.0, y))  # exact ends
