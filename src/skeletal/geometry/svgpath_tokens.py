"""SVG path data tokenised in bulk: numpy passes over the bytes instead of one command at a time.

:func:`tokenise` accepts only data that is plainly valid (ASCII, the SVG 1.1
number grammar, argument counts that fit every command, arc flags written
as single ``0``/``1`` tokens) and returns ``None`` for anything else, which
the command-by-command reader then reports with its position.

Numbers are converted without Python's ``float`` on the common path: the
digits give an integer mantissa ``m`` and a decimal exponent ``k``; when
``m < 2**53`` and ``|k| <= 22`` both ``m`` and ``10**|k|`` are exact doubles,
so one IEEE multiplication or division gives the correctly rounded value,
the same double as ``float(text)`` (Clinger's fast path). Other numbers
(more than 18 digits, larger exponents) go through ``float`` one by one.
The tokens are checked and converted by the compiled loop of
:mod:`skeletal.geometry.svgpath_jit` when :func:`skeletal.compiled.use_compiled`
says so (numba installed and loaded, or ``JIT_MIN_NUMBERS`` numbers: the same
doubles and the same verdicts).
"""

from __future__ import annotations

import functools
import re
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from skeletal.compiled import use_compiled

_OTHER, _DIGIT, _DOT, _SIGN, _EXP, _SPACE, _COMMA, _LETTER = range(8)
_CLASS = np.zeros(256, np.int8)
_CLASS[np.frombuffer(b"0123456789", np.uint8)] = _DIGIT
_CLASS[ord(".")] = _DOT
_CLASS[[ord("+"), ord("-")]] = _SIGN
_CLASS[[ord("e"), ord("E")]] = _EXP
_CLASS[np.frombuffer(b" \t\r\n\f", np.uint8)] = _SPACE
_CLASS[ord(",")] = _COMMA
_CLASS[np.frombuffer(b"MmLlHhVvCcSsQqTtAaZz", np.uint8)] = _LETTER
#: Arguments per command letter (by byte value); -1 for non-commands.
ARITY = np.full(256, -1, np.int64)
for _letters, _n in ((b"Mm", 2), (b"Ll", 2), (b"Hh", 1), (b"Vv", 1), (b"Cc", 6), (b"Ss", 4),
                     (b"Qq", 4), (b"Tt", 2), (b"Aa", 7), (b"Zz", 0)):
    ARITY[np.frombuffer(_letters, np.uint8)] = _n
_NUMBER_TEXT = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_NUMERIC = (_CLASS >= _DIGIT) & (_CLASS <= _EXP)
_POW10F = 10.0 ** np.arange(23)
_MAX_DIGITS = 18
_EXACT = 2 ** 53
#: Number tokens from which the compiled reader is used even before numba is loaded.
JIT_MIN_NUMBERS = 20_000
#: Longest number token read column by column (longer ones go through ``float``).
_WIDTH = 24


@dataclass(frozen=True)
class Tokens:
    """Valid path data as arrays: ``letters`` (command bytes, ``(c,)`` uint8), ``counts`` (numbers
    after each letter), ``first`` (index of its first number) and ``numbers`` ``(n,)`` float64."""

    letters: np.ndarray
    counts: np.ndarray
    first: np.ndarray
    numbers: np.ndarray


def tokenise(d: str) -> Tokens | None:
    """The tokens of path data ``d``, or ``None`` unless it is plainly valid (see module)."""
    try:
        b = np.frombuffer(d.encode("ascii"), np.uint8)
    except UnicodeEncodeError:
        return None
    cls = _CLASS[b]
    if not len(b) or np.any(cls == _OTHER):
        return None
    starts, ends = _number_tokens(b, cls)
    if not len(starts):  # valid data has at least the moveto's two numbers
        return None
    numbers = _values(d, b, starts, ends)
    if numbers is None:
        return None
    start = np.zeros(len(b), bool)
    start[starts] = True
    events = np.flatnonzero(start | (cls >= _COMMA))
    kind = np.where(start[events], _DIGIT, cls[events])
    if kind[0] != _LETTER or b[events[0]] not in (ord("M"), ord("m")):
        return None
    comma = np.flatnonzero(kind == _COMMA)
    if len(comma):
        if comma[-1] == len(kind) - 1:
            return None
        if np.any(kind[comma - 1] != _DIGIT) or np.any(kind[comma + 1] != _DIGIT):
            return None
    at = np.flatnonzero(kind == _LETTER)
    first = at - np.arange(len(at)) - np.searchsorted(comma, at)  # numbers before each letter
    counts = np.diff(np.append(first, len(starts)))
    letters = b[events[at]]
    arity = ARITY[letters]
    zero = arity == 0
    if np.any(counts[zero] != 0) or np.any(counts[~zero] == 0):
        return None
    if np.any(counts[~zero] % arity[~zero] != 0):
        return None
    if not _flags_ok(b, letters, counts, first, starts, ends):
        return None
    return Tokens(letters, counts, first, numbers)


def _number_tokens(b: np.ndarray, cls: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start and end index of every number token, split as the greedy SVG grammar splits them.

    A number starts after a non-number byte, at a sign not following an
    exponent letter, and at a dot once its stretch already has a dot or an
    exponent (``-.5.5e2.5`` is ``-.5 .5e2 .5``). Whether each token is a
    well-formed number is checked by :func:`_values`.
    """
    num = _NUMERIC[b]
    start = num.copy()
    start[1:] &= ~num[:-1] | ((cls[1:] == _SIGN) & (cls[:-1] != _EXP))
    marks = np.flatnonzero((cls == _DOT) | (cls == _EXP))
    if len(marks) > 1:
        # a dot starts a number when the previous dot/exponent lies in the same stretch
        stretch = np.cumsum(start, dtype=np.int32)[marks]
        again = np.flatnonzero((stretch[1:] == stretch[:-1]) & (cls[marks[1:]] == _DOT)) + 1
        start[marks[again]] = True
    last = num.copy()
    last[:-1] &= ~num[1:] | start[1:]
    return np.flatnonzero(start), np.flatnonzero(last) + 1


def _values(d: str, b: np.ndarray, starts: np.ndarray, ends: np.ndarray) -> np.ndarray | None:
    """The float64 value of every token (see module for exactness); ``None`` if one is malformed.

    Tokens are read as a ``(tokens, width)`` byte matrix: each must be one
    number of the SVG grammar (sign first or right after the exponent
    letter, at most one dot, not in the exponent, at most one exponent with
    digits after it, at least one mantissa digit).
    """
    compiled = _compiled() if use_compiled(len(starts), JIT_MIN_NUMBERS) else None
    if compiled is not None:
        read = compiled(b, starts, ends)
        if read is None:
            return None
        out, slow = read
        return out if _read_slow(d, starts, ends, np.flatnonzero(slow), out) else None
    length = ends - starts
    width = int(min(length.max(), _WIDTH))
    padded = np.append(b, np.zeros(width, np.uint8))
    mat = np.ascontiguousarray(sliding_window_view(padded, width)[starts].T)  # (width, tokens)
    cls = np.where(np.arange(width)[:, None] < length, _CLASS[mat], _OTHER)
    exp = cls == _EXP
    has_exp = exp.any()
    after_exp = np.cumsum(exp, axis=0, dtype=np.int8) > 0 if has_exp else np.zeros_like(exp)
    digit = cls == _DIGIT
    mant = digit & ~after_exp
    edig = digit & after_exp
    dot = cls == _DOT
    sign = cls == _SIGN
    ndig = mant.sum(axis=0)
    nexp = edig.sum(axis=0)
    long = length > width
    bad = ((dot.sum(axis=0) > 1) | np.any(sign[1:], axis=0) & ~has_exp | (ndig == 0))
    if has_exp:
        bad |= ((exp.sum(axis=0) > 1) | np.any(dot & after_exp, axis=0)
                | np.any(sign[1:] & ~exp[:-1], axis=0) | (exp.any(axis=0) & (nexp == 0)))
    if np.any(bad & ~long):
        return None
    fast = ~long & (ndig <= _MAX_DIGITS) & (nexp <= 4)
    mantissa = _horner(mat, mant)
    exponent = np.zeros(len(starts))
    if has_exp:
        exponent = _horner(mat, edig)
        exponent[np.any(sign & after_exp & (mat == ord("-")), axis=0)] *= -1
    frac = (mant & (np.cumsum(dot, axis=0, dtype=np.int8) > 0)).sum(axis=0)
    k = (frac - exponent).astype(np.int64)  # value = mantissa · 10^-k
    fast &= (np.abs(k) <= 22) & (mantissa < _EXACT)
    out = np.empty(len(starts))
    m = mantissa[fast]
    kf = k[fast]
    scale = _POW10F[np.abs(kf)]
    out[fast] = np.where(kf > 0, m / scale, m * scale)
    out[fast & (b[starts] == ord("-"))] *= -1.0
    return out if _read_slow(d, starts, ends, np.flatnonzero(~fast), out) else None


def _read_slow(d: str, starts: np.ndarray, ends: np.ndarray, which: np.ndarray,
               out: np.ndarray) -> bool:
    """Tokens ``which`` read by ``float`` into ``out``; False if one is malformed."""
    for i in which:
        text = d[starts[i]:ends[i]]
        if _NUMBER_TEXT.fullmatch(text) is None:
            return False
        out[i] = float(text)
    return True


@functools.cache
def _compiled() -> Callable[[np.ndarray, np.ndarray, np.ndarray],
                            tuple[np.ndarray, np.ndarray] | None] | None:
    try:
        from skeletal.geometry.svgpath_jit import read_numbers
    except ImportError:
        return None
    return read_numbers


def _horner(mat: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Per column, the integer (as float64) of the digits of ``mat`` under ``mask``, top down.

    Exact while it stays below 2**53 (every partial result is then an exact double).
    """
    out = np.zeros(mat.shape[1])
    for row, on in zip(mat, mask, strict=True):
        out = out * np.where(on, 10.0, 1.0) + np.where(on, row - 48.0, 0.0)
    return out


def _flags_ok(b: np.ndarray, letters: np.ndarray, counts: np.ndarray, first: np.ndarray,
              starts: np.ndarray, ends: np.ndarray) -> bool:
    """Arc flags must be single ``0``/``1`` tokens (``a1 1 0 01 5 5`` goes to the scanner)."""
    arcs = np.flatnonzero((letters == ord("A")) | (letters == ord("a")))
    if not len(arcs):
        return True
    reps = counts[arcs] // 7
    base = np.repeat(first[arcs], reps) + 7 * (np.arange(reps.sum())
                                                - np.repeat(np.cumsum(reps) - reps, reps))
    flags = np.concatenate([base + 3, base + 4])
    if np.any(ends[flags] - starts[flags] != 1):
        return False
    return bool(np.all((b[starts[flags]] == ord("0")) | (b[starts[flags]] == ord("1"))))
