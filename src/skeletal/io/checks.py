"""Validators that collect problems instead of stopping at the first (DESIGN §3.1).

Every problem is a ``(pointer, message)`` pair: ``pointer`` is a JSON pointer
(RFC 6901) into the document, ``message`` says what was expected and what
arrived, e.g. ``expected a non-zero number, got "wide"``. A check that fails
records its problem and returns :data:`INVALID`, so callers go on checking
the rest of the document.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterable

import numpy as np

from skeletal.defaults import Choice
from skeletal.errors import InputError
from skeletal.limits import MAX_MAGNITUDE, MIN_SIZE
from skeletal.model.colour import parse_colour
from skeletal.suggest import did_you_mean


class _Invalid:
    """The result of a failed check (its problem is already recorded)."""

    def __repr__(self) -> str:
        return "INVALID"

    def __bool__(self) -> bool:
        return False


INVALID = _Invalid()


def invalid(*values) -> bool:
    """Whether any of ``values`` is :data:`INVALID`."""
    return any(v is INVALID for v in values)


class NonFinite:
    """A ``NaN``/``Infinity`` literal, or an integer literal too long to be a number of
    the document (past :data:`LONGEST_INTEGER` digits), read from JSON text and kept so
    that it is reported."""

    def __init__(self, text: str):
        self.text = text if len(text) <= 40 else f"{text[:20]}… ({len(text)} digits)"


#: Integer literals longer than this many characters are read as :class:`NonFinite`.
LONGEST_INTEGER = 40


def parse_int(text: str):
    """The JSON reader's integer hook: an ``int``, or :class:`NonFinite` for a literal of
    more than :data:`LONGEST_INTEGER` characters (Python refuses to convert past 4300
    digits, and no such number is within the magnitude bound)."""
    return int(text) if len(text) <= LONGEST_INTEGER else NonFinite(text)

    def __repr__(self) -> str:
        return self.text


class Problem(Exception):
    """Raised by a single check; :meth:`Problems.check` records it."""

    def __init__(self, pointer: str, message: str):
        super().__init__(f"{pointer}: {message}")
        self.pointer = pointer
        self.message = message


class Problems:
    """The problems found so far, in document order."""

    def __init__(self):
        self.items: list[tuple[str, str]] = []

    def add(self, pointer: str, message: str) -> _Invalid:
        self.items.append((pointer, message))
        return INVALID

    def check(self, fn: Callable, *args, **kwargs):
        """``fn(*args, **kwargs)``, or :data:`INVALID` with its :class:`Problem` recorded."""
        try:
            return fn(*args, **kwargs)
        except Problem as p:
            return self.add(p.pointer, p.message)

    def __len__(self) -> int:
        return len(self.items)


def child(pointer: str, key) -> str:
    """The pointer of ``key`` (an object key or array index) below ``pointer``."""
    text = str(key).replace("~", "~0").replace("/", "~1")
    return f"{pointer}/{text}"


def describe(value) -> str:
    """A short JSON-like rendering of ``value`` for messages."""
    if isinstance(value, NonFinite):
        return value.text
    if isinstance(value, int) and not isinstance(value, bool) and not bounded(value):
        digits = int(abs(value).bit_length() * math.log10(2)) + 1
        return f"{'a negative' if value < 0 else 'an'} integer of about {digits} digits"
    if isinstance(value, float) and not math.isfinite(value):
        return "NaN" if math.isnan(value) else ("Infinity" if value > 0 else "-Infinity")
    if isinstance(value, dict):
        return "an object"
    if isinstance(value, list | tuple) and len(value) > 4:
        return f"a list of {len(value)} items"
    try:
        text = json.dumps(value, default=repr, allow_nan=True, ensure_ascii=False)
    except (TypeError, ValueError):
        text = repr(value)
    return text if len(text) <= 40 else text[:37] + "…"


def quoted(options: Iterable[str]) -> str:
    return ", ".join(f'"{o}"' for o in options)


# -- single values ----------------------------------------------------------


def is_number(value) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def bounded(value) -> bool:
    """Whether the number ``value`` is finite and within ``±MAX_MAGNITUDE`` (integers
    of any size are compared exactly, never converted to an overflowing float)."""
    if isinstance(value, int):
        return -MAX_MAGNITUDE <= value <= MAX_MAGNITUDE
    return math.isfinite(value) and abs(value) <= MAX_MAGNITUDE


def number(value, pointer: str, expected: str = "a number",
           ok: Callable[[float], bool] = lambda v: True) -> float:
    """A finite number within ``±MAX_MAGNITUDE`` (DESIGN §9) for which ``ok`` holds;
    ``expected`` names what is wanted."""
    huge = isinstance(value, NonFinite) and value.text.lstrip("-")[:1].isdigit()
    if not huge and (not is_number(value) or isinstance(value, float)
                     and not math.isfinite(value)):  # ints are finite, of any size
        raise Problem(pointer, f"expected {expected}, got {describe(value)}")
    if huge or not bounded(value):
        raise Problem(pointer, f"expected {expected} of magnitude at most {MAX_MAGNITUDE:.0e}, "
                               f"got {describe(value)}")
    if not ok(float(value)):
        raise Problem(pointer, f"expected {expected}, got {describe(value)}")
    return float(value)


def finite(value, pointer: str) -> float:
    return number(value, pointer, "a finite number")


def positive(value, pointer: str) -> float:
    """A size: at least ``MIN_SIZE`` (so that ratios of sizes stay finite)."""
    v = number(value, pointer, "a positive number", lambda v: v > 0)
    if v < MIN_SIZE:
        raise Problem(pointer, f"expected a positive number of at least {MIN_SIZE:g}, got "
                               f"{describe(value)}")
    return v


def nonnegative(value, pointer: str) -> float:
    return number(value, pointer, "a number ≥ 0", lambda v: v >= 0)


def nonzero(value, pointer: str) -> float:
    """A signed size: at least ``MIN_SIZE`` in magnitude."""
    v = number(value, pointer, "a non-zero number", lambda v: v != 0)
    if abs(v) < MIN_SIZE:
        raise Problem(pointer, f"expected a non-zero number of magnitude at least {MIN_SIZE:g}, "
                               f"got {describe(value)}")
    return v


def unit_interval(value, pointer: str) -> float:
    return number(value, pointer, "a number from 0 to 1", lambda v: 0 <= v <= 1)


def integer(value, pointer: str, minimum: int | None = None) -> int:
    """An integer (not a boolean, not a float) of at least ``minimum`` and at most
    ``MAX_MAGNITUDE``."""
    ok = isinstance(value, int) and not isinstance(value, bool) and bounded(value)
    if ok and (minimum is None or value >= minimum):
        return int(value)
    what = "an integer" if minimum is None else f"an integer ≥ {minimum}"
    if isinstance(value, NonFinite) or (isinstance(value, int) and not bounded(value)):
        what += f" of magnitude at most {MAX_MAGNITUDE:.0e}"
    raise Problem(pointer, f"expected {what}, got {describe(value)}")


def boolean(value, pointer: str) -> bool:
    if not isinstance(value, bool):
        raise Problem(pointer, f"expected true or false, got {describe(value)}")
    return value


def string(value, pointer: str, expected: str = "a string") -> str:
    if not isinstance(value, str) or not value:
        raise Problem(pointer, f"expected {expected}, got {describe(value)}")
    return value


def choice(value, pointer: str, options: Iterable[str] | type[Choice]) -> str:
    """``value`` if it is one of ``options``; for a :class:`~skeletal.defaults.Choice`
    its member (aliases accepted, only the proper names listed in the problem)."""
    if isinstance(options, type) and issubclass(options, Choice):
        if isinstance(value, str) and value in options.accepted():
            return options(value)
        options = options.names()
    options = tuple(options)
    if value not in options:
        raise Problem(pointer, f"expected one of {quoted(options)}, got {describe(value)}"
                               f"{did_you_mean(value, options)}")
    return value


def colour(value, pointer: str) -> str | None:
    """A CSS colour string, or ``None`` for ``"none"``."""
    expected = 'expected a CSS colour or "none"'
    if not isinstance(value, str):
        raise Problem(pointer, f"{expected}, got {describe(value)}")
    if value.strip().lower() == "none":
        return None
    try:
        parse_colour(value)
    except InputError:
        raise Problem(pointer, f"{expected}, got {describe(value)}") from None
    return value


# -- structures ---------------------------------------------------------------


def obj(problems: Problems, value, pointer: str, required: Iterable[str] = (),
        optional: Iterable[str] = (), what: str = "an object") -> bool:
    """Whether ``value`` is an object; records missing and unknown keys."""
    if not isinstance(value, dict):
        problems.add(pointer, f"expected {what}, got {describe(value)}")
        return False
    required, optional = tuple(required), tuple(optional)
    for key in required:
        if key not in value:
            problems.add(pointer, f'missing required key "{key}"')
    allowed = required + optional
    for key in value:
        if key not in allowed:
            problems.add(child(pointer, key),
                         f"unknown key; expected one of {quoted(allowed)}"
                         f"{did_you_mean(key, allowed)}")
    return True


def array(problems: Problems, value, pointer: str, what: str = "a list") -> bool:
    if not isinstance(value, list):
        problems.add(pointer, f"expected {what}, got {describe(value)}")
        return False
    return True


def point(value, pointer: str) -> tuple[float, float]:
    """``[x, y]`` with finite numbers."""
    if not isinstance(value, list) or len(value) != 2:
        raise Problem(pointer, f"expected a point [x, y], got {describe(value)}")
    return (finite(value[0], child(pointer, 0)), finite(value[1], child(pointer, 1)))


def points(problems: Problems, value, pointer: str, minimum: int = 1):
    """An ``(n, 2)`` array of at least ``minimum`` finite points, or :data:`INVALID`."""
    if not array(problems, value, pointer, "a list of [x, y] points"):
        return INVALID
    plain = plain_points(value)
    if plain is not None and len(plain) >= minimum:
        return plain
    before = len(problems)
    pts = [problems.check(point, p, child(pointer, i)) for i, p in enumerate(value)]
    if len(pts) < minimum:
        problems.add(pointer, f"expected at least {minimum} point{'s' if minimum > 1 else ''}, "
                              f"got {len(pts)}")
    if len(problems) > before:
        return INVALID
    return np.array(pts, dtype=np.float64).reshape(-1, 2)


def plain_points(value: list) -> np.ndarray | None:
    """``value`` as an ``(n, 2)`` array when every item is ``[x, y]`` of plain numbers
    (``int``/``float``, not ``bool``) within ``±MAX_MAGNITUDE`` — what :func:`point`
    accepts, checked in one pass over the numbers; else ``None`` (the item-by-item
    check then names what is wrong)."""
    if not all(type(p) is list and len(p) == 2 and type(p[0]) in _PLAIN
               and type(p[1]) in _PLAIN for p in value):
        return None
    try:
        pts = np.array(value, dtype=np.float64).reshape(-1, 2)
    except OverflowError:  # an integer beyond any float
        return None
    return pts if bool(np.all(np.abs(pts) <= MAX_MAGNITUDE)) else None  # NaN fails too


_PLAIN = (int, float)


def pairs(problems: Problems, value, pointer: str, what: str, check_u: Callable | None = None,
          increasing: str = "u"):
    """A list of ``[u, value]`` pairs with strictly increasing ``u``, or :data:`INVALID`."""
    if not array(problems, value, pointer, f"a list of {what} pairs"):
        return INVALID
    before = len(problems)
    out: list[tuple[float, float]] = []
    for i, item in enumerate(value):
        where = child(pointer, i)
        if not isinstance(item, list) or len(item) != 2:
            problems.add(where, f"expected a pair {what}, got {describe(item)}")
            continue
        a = problems.check(check_u or finite, item[0], child(where, 0))
        b = problems.check(finite, item[1], child(where, 1))
        if invalid(a, b):
            continue
        if out and a <= out[-1][0]:
            problems.add(child(where, 0), f"expected {increasing} values in strictly increasing "
                                          f"order, got {a:g} after {out[-1][0]:g}")
        out.append((a, b))
    if not value:
        problems.add(pointer, f"expected at least one {what} pair, got an empty list")
    return INVALID if len(problems) > before else tuple(out)
