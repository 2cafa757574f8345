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

import threading
from collections.abc import Callable, Hashable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol, TypeVar

if TYPE_CHECKING:
    from skeletal.model.picture import Picture
    from skeletal.model.stroke import Stroke

T = TypeVar("T")

#: Entries each store of an :class:`Evaluation`'s cache keeps (least recently used
#: dropped first): enough for every definition of a large document or font at a few
#: tolerances, bounded for an editor that keeps one evaluation alive across edits.
STORE_LIMITS: dict[str, int] = {"prepared": 512, "flesh": 512, "condensation": 512,
                                "bend_path": 512, "expand": 64, "ifs_points": 64,
                                "acyclic": 4096}


class Cache:
    """Memoised values in named stores (``"flesh"``, ``"condensation"``, …).

    Each store is a plain dict from a hashable key (usually ``(stroke,
    tolerance, …)``) to a value computed once by :meth:`get`. A store may be
    given a size limit; when it is full the least recently used entry is
    dropped. ``hits`` and ``misses`` count :meth:`get` calls over all stores.
    Not thread-safe: one evaluation runs in one thread.
    """

    def __init__(self, limits: dict[str, int] | None = None) -> None:
        self._stores: dict[str, dict[Hashable, Any]] = {}
        self._limits = dict(limits or {})
        self._lock = threading.Lock()
        self.hits = 0
        self.misses = 0

    def get(self, store: str, key: Hashable, make: Callable[[], T]) -> T:
        """The value of ``key`` in ``store``, made by ``make()`` the first time."""
        with self._lock:
            entries = self._stores.setdefault(store, {})
            if key in entries:
                self.hits += 1
                found: T = entries.pop(key)
                entries[key] = found  # most recently used last
                return found
            self.misses += 1
        value = make()
        limit = self._limits.get(store)
        with self._lock:
            entries.pop(key, None)
            while limit is not None and entries and len(entries) >= max(limit, 1):
                del entries[next(iter(entries))]
            entries[key] = value
        return value

    def store(self, name: str) -> dict[Hashable, Any]:
        """The dict behind ``name`` (created empty), for callers that manage their own keys;
        trimmed to the store's limit (oldest entries first) each time it is asked for."""
        with self._lock:
            entries = self._stores.setdefault(name, {})
            limit = self._limits.get(name)
            while limit is not None and len(entries) > max(limit, 1):
                del entries[next(iter(entries))]
        return entries

    def clear(self, store: str | None = None) -> None:
        """Forget one store, or everything."""
        with self._lock:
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
    cache of derived values (bounded by :data:`STORE_LIMITS`).

    An evaluation may outlive one drawing: an interactive editor keeps one per
    document and passes it to every ``apply``/``picture`` call, so that
    re-applying a definition along an edited path finds its prepared flesh
    (store ``"prepared"``: flattened flesh, local coordinates, rigid anchors and
    their origins, which rings refine; :mod:`skeletal.deform.prepared`) and pays
    only for framing, bending, refinement and output. Entries are keyed by the
    definition object and the definition-unit tolerance: strokes are frozen and
    compare by identity, so an edited definition (a new :class:`Stroke`) misses
    and its old entries age out. ``cache.hits`` / ``cache.misses`` show the reuse.
    """

    recursion: RecursiveFlesh | None = None
    cache: Cache = field(default_factory=lambda: Cache(STORE_LIMITS))


def evaluation_or_new(evaluation: Evaluation | None) -> Evaluation:
    """``evaluation``, or a fresh one without a recursion renderer."""
    return Evaluation() if evaluation is None else evaluation
