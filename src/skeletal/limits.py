"""Limits (DESIGN §9): the magnitude bound of numbers and the work budget of a document.

**Magnitudes.** Every coordinate, size and count read from a document or an
SVG file, and every page coordinate a stage produces, lies within
``±MAX_MAGNITUDE`` (``1e9`` page or definition units): far beyond any
drawing (a 1 mm unit gives 1000 km) and small enough that squares, products
of two such numbers and pixel counts stay finite in float64. Sizes that are
divided by (thickness, width, radius, tolerance) are at least ``MIN_SIZE``
(``1e-9``) in magnitude.

**Work budget.** Each piece of work that grows with the input is estimated
*before* it is done and charged to one budget: points (flattening,
refinement, expansion, chaos-game iterations), triangles (image meshes),
pixels (PNG/PDF canvases, image rasters) and pairs (the vertex pairs of a
boolean operation, whose time grows with their square; one byte each, so the
default budget admits a union of about 30,000 vertices, some 10 s). Each
unit is weighted by the bytes of memory it costs at its peak
(:data:`BYTES_PER`, measured on the kernels); when the sum would pass the
limit (default :data:`DEFAULT_LIMIT`, 1 GB) the work is refused with
:class:`~skeletal.errors.LimitError` before it starts.
A budget is opened for a document with :func:`work_budget` (the API does so
for each call; the CLI's ``--limit`` raises it); without an open budget each
single estimate is held against the default limit.
"""

from __future__ import annotations

import contextlib
import math
import re
from collections.abc import Iterator
from contextvars import ContextVar
from dataclasses import dataclass

import numpy as np

from skeletal.errors import GeometryError, InputError, LimitError

#: Largest magnitude of any coordinate, size or count (page or definition units).
MAX_MAGNITUDE = 1e9
#: Smallest magnitude of a size (thickness, width, radius, tolerance, canvas side), so that
#: a ratio of two sizes stays within 1e18 and products with coordinates finite.
MIN_SIZE = 1e-9
#: Default work budget, in bytes of estimated peak memory.
DEFAULT_LIMIT = 1 << 30
#: Estimated peak bytes per unit of work, by kind.
BYTES_PER = {"points": 64, "triangles": 160, "pixels": 10, "iterations": 2, "pairs": 1}
#: Peak bytes per point of the stages whose points cost more than ``BYTES_PER["points"]``
#: (measured on both twins, numpy and compiled, the larger taken, rounded up):
#: ``path`` — flattening an application's path and framing it for bending (the
#: polyline, its temporaries and the 15 per-vertex arrays of a
#: :class:`~skeletal.deform.bend.BendPath`; measured 228); ``split`` — a flesh edge's
#: piece made where it crosses a path vertex, mapped to the page (measured 426);
#: ``halving`` — a point of a halving round (midpoint rows, their mapping and the
#: pieces' bookkeeping; measured 70 to 106, over cumulative rounds).
POINT_BYTES = {"path": 256, "split": 448, "halving": 128}


@dataclass
class Budget:
    """The work budget of one document: ``limit`` bytes, ``used`` so far."""

    limit: float = DEFAULT_LIMIT
    used: float = 0.0

    def charge(self, count: float, kind: str, where: str | None, what: str = "",
               per: float | None = None) -> None:
        """Add ``count`` units of ``kind`` at ``per`` bytes each (default
        ``BYTES_PER[kind]``); :class:`LimitError` at ``where`` if over the limit."""
        cost = float(count) * (BYTES_PER[kind] if per is None else per)
        if not math.isfinite(cost) or self.used + cost > self.limit:
            detail = f" ({what})" if what else ""
            raise LimitError(
                f"needs about {_count(count)} {kind}{detail}, about {format_bytes(cost)} of "
                f"work, and the document's budget has {format_bytes(self.limit - self.used)} "
                f"left of {format_bytes(self.limit)}; raise it with --limit (or limit=)",
                where)
        self.used += cost


_current: ContextVar[Budget | None] = ContextVar("skeletal_budget", default=None)


@contextlib.contextmanager
def work_budget(limit: float | str | None = None) -> Iterator[Budget]:
    """Open a budget of ``limit`` bytes (a number or text such as ``"4G"``; default 1 GB)
    for the work done inside the ``with`` block. Inside an open budget, a call without
    ``limit`` shares it."""
    outer = _current.get()
    if limit is None and outer is not None:
        yield outer
        return
    budget = Budget(DEFAULT_LIMIT if limit is None else parse_limit(limit))
    token = _current.set(budget)
    try:
        yield budget
    finally:
        _current.reset(token)


def charge(count: float, kind: str, where: str | None, what: str = "",
           per: float | None = None) -> None:
    """Charge ``count`` units of ``kind`` (``per`` bytes each, default ``BYTES_PER[kind]``)
    to the open budget (or check it against the default)."""
    budget = _current.get()
    (budget if budget is not None else Budget()).charge(count, kind, where, what, per)


_SIZE = re.compile(r"^\s*(\d+(?:\.\d*)?|\.\d+)\s*([kmgt]?)i?b?\s*$", re.IGNORECASE)
_UNITS = {"": 1, "k": 1 << 10, "m": 1 << 20, "g": 1 << 30, "t": 1 << 40}


def parse_limit(value) -> float:
    """A budget in bytes from a positive number or text like ``"1.5G"``, ``"800M"``, ``"2GB"``."""
    if isinstance(value, str):
        m = _SIZE.match(value)
        if m is None:
            raise InputError(f'expected a size such as "2G" or "500M", got {value!r}', "limit")
        number = float(m.group(1)) * _UNITS[m.group(2).lower()]
    elif isinstance(value, int | float) and not isinstance(value, bool):
        number = float(value)
    else:
        raise InputError(f"expected a size in bytes, got {type(value).__name__}", "limit")
    if not (math.isfinite(number) and number > 0):
        raise InputError(f"expected a positive size, got {value!r}", "limit")
    return number


def format_bytes(n: float) -> str:
    for unit, size in (("TB", 1 << 40), ("GB", 1 << 30), ("MB", 1 << 20), ("kB", 1 << 10)):
        if abs(n) >= size:
            return f"{n / size:.1f} {unit}"
    return f"{n:.0f} bytes"


def _count(n: float) -> str:
    return f"{n:,.0f}" if n < 1e15 else f"{n:.2g}"


def check_magnitude(coords: np.ndarray, where: str | None, what: str = "the result") -> None:
    """:class:`GeometryError` unless every value of ``coords`` is finite and within
    ``±MAX_MAGNITUDE``."""
    a = np.asarray(coords, dtype=np.float64)
    if a.size == 0:
        return
    big = max(float(a.max()), -float(a.min()))  # NaN if any is NaN (max and min propagate it)
    if not big <= MAX_MAGNITUDE:  # also NaN
        shown = "non-finite" if not math.isfinite(big) else f"{big:.3g}"
        raise GeometryError(f"{what} has coordinates of magnitude {shown}; at most "
                            f"{MAX_MAGNITUDE:.0e} are allowed (a width, scale or size too "
                            "large for its stroke?)", where)


def open_budget() -> Budget | None:
    """The budget open in this context, or ``None`` (each charge is then held against the
    default limit alone)."""
    return _current.get()
