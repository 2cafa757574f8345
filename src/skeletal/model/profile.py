"""Width and shear profiles: functions of the path fraction ``u`` in [0, 1]."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from skeletal.arrays import FloatArray
from skeletal.errors import InputError


@dataclass(frozen=True, eq=False)
class Profile:
    """A factor (width) or angle in degrees (shear) along the path.

    Either piecewise-linear ``samples`` ``[(u, value), ...]`` with strictly
    increasing ``u`` (held constant outside the first and last sample), or any
    Python callable of a numpy array of ``u`` values (called element-wise if it
    does not accept arrays).
    """

    samples: np.ndarray | None = None
    function: Callable[..., Any] | None = None

    @staticmethod
    def linear(samples: object, where: str = "profile") -> Profile:
        try:
            a = np.asarray(samples, dtype=np.float64)
        except (TypeError, ValueError):
            raise InputError("expected a list of [u, value] pairs", where) from None
        if a.ndim != 2 or a.shape[1] != 2 or len(a) < 1:
            raise InputError("expected a list of [u, value] pairs", where)
        if not np.all(np.isfinite(a)):
            raise InputError("profile values must be finite numbers", where)
        if np.any(np.diff(a[:, 0]) <= 0):
            raise InputError("profile u values must be strictly increasing", where)
        a.setflags(write=False)
        return Profile(samples=a)

    @staticmethod
    def of(value: object, where: str = "profile") -> Profile | None:
        """A profile from samples, a callable, a ``Profile`` or ``None``."""
        if value is None or isinstance(value, Profile):
            return value
        if callable(value):
            return Profile(function=value)
        return Profile.linear(value, where)

    def __call__(self, u: npt.ArrayLike) -> FloatArray:
        u = np.asarray(u, dtype=np.float64)
        if self.samples is not None:
            sampled: FloatArray = np.interp(u, self.samples[:, 0], self.samples[:, 1])
            return sampled
        function = self.function
        assert function is not None  # a profile has samples or a function
        try:
            out = np.asarray(function(u), dtype=np.float64)
            if out.shape != u.shape:
                out = np.broadcast_to(out, u.shape).astype(np.float64)
        except (TypeError, ValueError):
            out = np.array([float(function(float(x))) for x in u.ravel()]).reshape(u.shape)
        if not np.all(np.isfinite(out)):
            raise InputError("profile function returned a non-finite value", "profile")
        return out

    @property
    def is_constant(self) -> bool:
        return self.samples is not None and bool(np.all(self.samples[:, 1] == self.samples[0, 1]))
