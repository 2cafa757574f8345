"""The document being edited: changes, unlimited undo/redo, atomic autosave.

The document is kept as its JSON (§3.1) so that nothing is lost or added:
items and definitions are replaced whole, never changed in place, so an
undo step is a cheap snapshot of the item list and the stroke table. Every
accepted change is written at once with :func:`skeletal.io.atomic.write_atomic`
(temporary file, fsync, rename), so the file on disk is always a whole
document: the one before the change or the one after it.

A change is checked before it is accepted: the document it would make must
parse (same messages as the CLI) and the files it names must lie in the
document's folder. A document that does not load opens read-only and is
never written.
"""

from __future__ import annotations

import copy
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from skeletal.api import load, read_json
from skeletal.editor.guard import check_references
from skeletal.errors import InputError, SkeletalError, error_line
from skeletal.io.atomic import write_atomic

#: What a new document starts as (A4-ish landscape canvas in page units).
NEW_DOCUMENT: dict[str, Any] = {"skeletal": 1, "canvas": {"width": 800, "height": 600},
                                "strokes": {}, "items": []}
ORDERS = ("front", "back", "forward", "backward")


@dataclass(frozen=True)
class _State:
    items: tuple
    strokes: dict
    canvas: dict


class ChangeError(SkeletalError):
    """A change from the page that cannot be made; the document is unchanged."""


class Session:
    """One document file: its JSON, undo/redo history, read-only flag and errors."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self.base_dir = self.path.parent
        self.errors: list[str] = []
        self.readonly = False
        self.exists = self.path.exists()
        self.revision = 0
        self._undo: list[_State] = []
        self._redo: list[_State] = []
        self.data = copy.deepcopy(NEW_DOCUMENT)
        if self.exists:
            self._open()

    def _open(self) -> None:
        try:
            data = read_json(self.path)
        except (SkeletalError, OSError) as e:
            self.readonly, self.errors = True, [error_line(e)]
            return
        try:
            load(self.path)
        except (SkeletalError, OSError, RecursionError) as e:
            self.readonly, self.errors = True, [error_line(e)]
        if isinstance(data, dict):
            self.data = data
        shaped = (isinstance(self.data.get("items"), list)
                  and isinstance(self.data.get("strokes", {}), dict)
                  and isinstance(self.data.get("canvas"), dict))
        if not shaped:
            self.readonly = True
            self.data = {**NEW_DOCUMENT, **{k: v for k, v in self.data.items()
                                             if k == "canvas" and isinstance(v, dict)}}

    # -- views --------------------------------------------------------------
    @property
    def items(self) -> list[Any]:
        items: list[Any] = self.data["items"]
        return items

    @property
    def strokes(self) -> dict[str, Any]:
        strokes: dict[str, Any] = self.data.setdefault("strokes", {})
        return strokes

    @property
    def canvas(self) -> dict[str, Any]:
        canvas: dict[str, Any] = self.data["canvas"]
        return canvas

    def can_undo(self) -> bool:
        return bool(self._undo)

    def can_redo(self) -> bool:
        return bool(self._redo)

    def _state(self) -> _State:
        return _State(tuple(self.items), dict(self.strokes), self.canvas)

    def _restore(self, state: _State) -> None:
        self.data["items"] = list(state.items)
        self.data["strokes"] = dict(state.strokes)
        self.data["canvas"] = state.canvas

    # -- changes ------------------------------------------------------------
    def change(self, change: object) -> bool:
        """Apply one change (see :func:`apply_change`) as one undo step and save;
        ``False`` (nothing kept) when it leaves the document as it was.

        Raises ``ChangeError`` (document unchanged) when it is malformed, read-only,
        or would make a document with problems.
        """
        if self.readonly:
            raise ChangeError("the document has errors and is open read-only")
        before = self._state()
        try:
            apply_change(self.data, change)
            check_references(self.data, self.base_dir)
            load(self.data, base_dir=self.base_dir, name=str(self.path))
        except (SkeletalError, RecursionError, KeyError, IndexError, TypeError,
                ValueError) as e:
            self._restore(before)
            raise ChangeError(error_line(e) if isinstance(e, SkeletalError)
                              else f"malformed change: {e}") from None
        if self._state() == before:
            return False
        self._undo.append(before)
        self._redo.clear()
        self._saved()
        return True

    def undo(self) -> bool:
        return self._step(self._undo, self._redo)

    def redo(self) -> bool:
        return self._step(self._redo, self._undo)

    def _step(self, source: list, target: list) -> bool:
        if self.readonly or not source:
            return False
        target.append(self._state())
        self._restore(source.pop())
        self._saved()
        return True

    def _saved(self) -> None:
        self.revision += 1
        self.save()

    def save(self) -> None:
        """Write the document atomically (never when read-only)."""
        if self.readonly:
            return
        write_atomic(self.path, document_text(self.data) + "\n")
        self.exists = True


def document_text(value, depth: int = 0) -> str:
    """JSON text of a document: objects and lists of objects one entry a line
    (two-space indent), lists of numbers and points on one line."""
    pad, inner = "  " * depth, "  " * (depth + 1)
    if isinstance(value, dict) and value:
        body = ",\n".join(f"{inner}{json.dumps(k, ensure_ascii=False)}: "
                          f"{document_text(v, depth + 1)}" for k, v in value.items())
        return "{\n" + body + "\n" + pad + "}"
    if isinstance(value, list) and any(isinstance(v, dict) for v in value):
        body = ",\n".join(inner + document_text(v, depth + 1) for v in value)
        return "[\n" + body + "\n" + pad + "]"
    return json.dumps(value, ensure_ascii=False, allow_nan=False)


def apply_change(data: dict, change: object) -> None:
    """Change the document JSON ``data`` in place by one change object:

    - ``{"kind": "add", "items": [...], "at": i?}`` (default: on top)
    - ``{"kind": "replace", "items": {"INDEX": item, ...}}``
    - ``{"kind": "delete", "indices": [...]}``
    - ``{"kind": "order", "indices": [...], "to": "front"|"back"|"forward"|"backward"}``
    - ``{"kind": "stroke", "name": N, "definition": {...} | null}`` (null removes it)
    - ``{"kind": "stroke", "name": N, "set": {key: value | null}}`` (some of its keys)
    - ``{"kind": "canvas", "canvas": {...}}``
    - ``{"kind": "batch", "changes": [...]}`` (all of them, one step)
    """
    if not isinstance(change, dict):
        raise InputError("expected a change object", "change")
    kind = change.get("kind")
    items = data["items"]
    if kind == "add":
        new = _item_list(change.get("items"))
        at = change.get("at", len(items))
        if not isinstance(at, int) or not 0 <= at <= len(items):
            raise InputError(f"expected an index from 0 to {len(items)}", "change/at")
        items[at:at] = new
    elif kind == "replace":
        for key, item in _mapping(change.get("items")).items():
            items[_index(key, items)] = item
    elif kind == "delete":
        drop = {_index(i, items) for i in _list(change.get("indices"))}
        data["items"] = [it for i, it in enumerate(items) if i not in drop]
    elif kind == "order":
        data["items"] = reorder(items, [_index(i, items) for i in _list(change.get("indices"))],
                                change.get("to"))
    elif kind == "stroke":
        _stroke_change(data, change)
    elif kind == "canvas":
        data["canvas"] = _mapping(change.get("canvas"))
    elif kind == "batch":
        for sub in _list(change.get("changes")):
            apply_change(data, sub)
    else:
        raise InputError(f"unknown change kind {kind!r}", "change/kind")


def _stroke_change(data: dict, change: dict) -> None:
    name = change.get("name")
    if not isinstance(name, str) or not name.strip() or name.startswith("library:"):
        raise InputError("expected a stroke name (not library:…)", "change/name")
    strokes = data.setdefault("strokes", {})
    if "set" in change:  # some keys of an existing definition (null removes a key)
        if not isinstance(strokes.get(name), dict):
            raise InputError(f'no stroke definition "{name}" to change', "change/name")
        merged = {**strokes[name], **_mapping(change["set"])}
        strokes[name] = {k: v for k, v in merged.items() if v is not None}
        return
    definition = change.get("definition")
    if definition is None:
        strokes.pop(name, None)
    else:
        strokes[name] = _mapping(definition)


def reorder(items: list, chosen: list[int], to) -> list:
    """``items`` with the ``chosen`` indices moved to the front (top), the back,
    or one place forward/backward, keeping their relative order."""
    if to not in ORDERS:
        raise InputError(f"expected one of {', '.join(ORDERS)}", "change/to")
    picked = sorted(set(chosen))
    rest = [it for i, it in enumerate(items) if i not in set(picked)]
    moved = [items[i] for i in picked]
    if to == "front":
        return rest + moved
    if to == "back":
        return moved + rest
    out = list(items)
    order = picked if to == "backward" else picked[::-1]
    step = -1 if to == "backward" else 1
    for i in order:
        j = i + step
        if 0 <= j < len(out) and j not in picked:
            out[i], out[j] = out[j], out[i]
            picked[picked.index(i)] = j
    return out


def _index(value, items: list) -> int:
    i = int(value) if isinstance(value, str) and value.isdigit() else value
    if not isinstance(i, int) or isinstance(i, bool) or not 0 <= i < len(items):
        raise InputError(f"expected an item index below {len(items)}, got {value!r}", "change")
    return i


def _list(value) -> list:
    if not isinstance(value, list):
        raise InputError("expected a list", "change")
    return value


def _item_list(value) -> list:
    return [_mapping(v) for v in _list(value)]


def _mapping(value) -> dict:
    if not isinstance(value, dict):
        raise InputError("expected an object", "change")
    return value
