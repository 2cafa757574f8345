"""One evaluation of strokes: the memo it owns and the renderers it is given.

Strokes, applications and pictures are frozen values; whatever is derived
from them while drawing (flattened flesh, condensation sets, expansions, IFS
point clouds, cycle checks) lives in a :class:`Cache` owned by the
:class:`Evaluation` that computes it, and disappears with it. Keys hold the
definition itself (strokes compare by identity), so two definitions with equal
names but different scopes never share an entry.

The renderer of recursive strokes (:mod:`skeletal.recursive`) sits above
:mod:`skeletal.deform` and is passed in as :attr:`Evaluation.recursion`; the
API layer builds evaluations with it.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol, TypeVar

if TYPE_CHECKING:
    from skeletal.model.picture import Picture
    from skeletal.model.stroke import Stroke

T = TypeVar("T")


class Cache:
    """Memoised values in named stores (``"flesh"``, ``"condensation"``, …).

    Each store is a plain dict from a hashable key (usually ``(stroke,
    tolerance, …)``) to a value computed once by :meth:`get`. A store may be
    given a size limit; when it is full the oldest entry is dropped. Not
    thread-safe: one evaluation runs in one thread.
    """

    def __init__(self, limits: dict[str, int] | None = None) -> None:
        self._stores: dict[str, dict[Hashable, Any]] = {}
        self._limits = dict(limits or {})
        self.hits = 0
        self.misses = 0

    def get(self, store: str, key: Hashable, make: Callable[[], T]) -> T:
        """The value of ``key`` in ``store``, made by ``make()`` the first time."""
        entries = self._stores.setdefault(store, {})
        if key in entries:
            self.hits += 1
            found: T = entries[key]
            return found
        self.misses += 1
        value = make()
        limit = self._limits.get(store)
        if limit is not None and len(entries) >= limit:
            del entries[next(iter(entries))]
        entries[key] = value
        return value

    def store(self, name: str) -> dict[Hashable, Any]:
        """The dict behind ``name`` (created empty), for callers that manage their own keys."""
        return self._stores.setdefault(name, {})

    def clear(self, store: str | None = None) -> None:
        """Forget one store, or everything."""
        if store is None:
            self._stores.clear()
        else:
            self._stores.pop(store, None)

    def __len__(self) -> int:
        return sum(len(s) for s in self._stores.values())


class RecursiveFlesh(Protocol):
    """Draws the flesh of a stroke that applies itself (definition coordinates, within
    ``tolerance`` definition units)."""

    def __call__(self, stroke: Stroke, tolerance: float, evaluation: Evaluation) -> Picture: ...


@dataclass(frozen=True, eq=False)
class Evaluation:
    """What one drawing needs beyond its data: the renderer of recursive strokes
    (``None``: a stroke applying itself raises ``RecursionLimitError``) and the
    cache of derived values."""

    recursion: RecursiveFlesh | None = None
    cache: Cache = field(default_factory=Cache)


def evaluation_or_new(evaluation: Evaluation | None) -> Evaluation:
    """``evaluation``, or a fresh one without a recursion renderer."""
    return Evaluation() if evaluation is None else evaluation
