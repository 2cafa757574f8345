"""Numbers for SVG path data, formatted in bulk: scaled integers and one byte matrix.

A value ``v`` written with ``d`` fixed decimals is ``k = rint(v·10^d)`` (the
same product and rounding ``np.round(v, d)`` uses), printed as the digits of
``|k|`` with the decimal point ``d`` from the right, trailing fraction zeros
and a leading ``0`` dropped (``0.500`` → ``.5``, ``-0.0`` → ``0``). Numbers
are separated by a space only where the next one needs it (not before
``-``, nor before ``.`` after a number that has a point). All numbers of a
call are assembled as rows of one ``uint8`` matrix (0 bytes for characters
not written) and compressed once, without Python string operations per number.

Calls are written by the compiled loop of :mod:`skeletal.render.numbers_jit`
(the same text) when :func:`skeletal.compiled.use_compiled` says so: numba
installed and already loaded, or ``JIT_MIN_NUMBERS`` numbers or more.

Where ``|k| ≥ 2**53`` (coordinates beyond about 9e15 / 10^d) the digits of a
double are no longer those of ``k``, and such calls use Python's ``format``.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from skeletal.compiled import use_compiled

#: Numbers per call from which the compiled writer is used even before numba is loaded.
JIT_MIN_NUMBERS = 20_000
_EXACT = 2.0 ** 53
_SPACE, _DOT, _MINUS = ord(" "), ord("."), ord("-")


def decimals_for(tolerance: float) -> int:
    """Fewest fixed decimals keeping rounding within ``tolerance/10`` (Euclidean, both
    coordinates rounded: at most ``√2/2·10^-d``), between 0 and 12."""
    return int(min(12, max(0, math.ceil(math.log10(5.0 * math.sqrt(2) / tolerance)))))


def format_numbers(values, decimals: int, prefix: np.ndarray | None = None,
                   suffix: np.ndarray | None = None) -> str:
    """``values`` written with ``decimals`` as one string (rules in the module docstring).

    ``prefix`` and ``suffix`` (``uint8`` per number, 0 for none) put a byte
    before or after a number, e.g. a command letter, which then replaces
    the separating space; a number after a suffix byte needs no space.
    """
    v = np.asarray(values, dtype=np.float64).ravel()
    n = len(v)
    if n == 0:
        return ""
    compiled = _compiled() if use_compiled(n, JIT_MIN_NUMBERS) else None
    if compiled is not None:
        text = compiled(v, decimals, prefix, suffix)
        return _format_python(v, decimals, prefix, suffix) if text is None else text
    scaled = np.rint(v * 10.0 ** decimals) if decimals else np.rint(v)
    if not np.all(np.abs(scaled) < _EXACT):
        return _format_python(v, decimals, prefix, suffix)
    return _format_numpy(scaled, decimals, prefix, suffix)


@functools.cache
def _compiled():
    try:
        from skeletal.render.numbers_jit import write_numbers
    except ImportError:
        return None
    return write_numbers


def _format_numpy(scaled: np.ndarray, decimals: int, prefix: np.ndarray | None,
                  suffix: np.ndarray | None) -> str:
    """:func:`format_numbers` of the scaled integers ``scaled`` (``|k| < 2**53``), in numpy."""
    n = len(scaled)
    negative = scaled < 0
    a = np.abs(scaled)
    width = max(len(str(int(a.max()))), decimals + 1)  # digit columns
    ints = width - decimals
    # one row per number: lead, sign, integer digits, point, fraction digits, tail;
    # a 0 byte is a character not written
    mat = np.empty((n, width + 4), np.uint8)
    digits = _digits(a, width)
    unit = 10.0 ** decimals
    whole, frac = _split(a, unit)
    has_frac = frac > 0
    # integer digits as many as ``whole`` has (none for 0 < |v| < 1, one "0" for zero)
    for j in range(ints - 1):
        mat[:, 2 + j] = np.where(whole >= 10.0 ** (ints - 1 - j), digits[:, j], 0)
    mat[:, 1 + ints] = np.where((whole > 0) | ~has_frac, digits[:, ints - 1], 0)
    mat[:, 2 + ints] = np.where(has_frac, _DOT, 0)
    # fraction digits up to the last non-zero one
    zeros = np.ones(n, bool)
    for i in range(decimals - 1, -1, -1):
        col = digits[:, ints + i]
        zeros &= col == ord("0")
        mat[:, 3 + ints + i] = np.where(zeros, 0, col)
    starts_dot = (whole == 0) & has_frac & ~negative
    need_space = np.zeros(n, bool)
    need_space[1:] = ~(negative[1:] | (starts_dot[1:] & has_frac[:-1]))
    lead = np.where(need_space, _SPACE, 0).astype(np.uint8)
    if suffix is not None:
        lead[1:][np.asarray(suffix[:-1]) != 0] = 0
    if prefix is not None:
        p = np.asarray(prefix, np.uint8)
        lead = np.where(p != 0, p, lead)
    mat[:, 0] = lead
    mat[:, 1] = np.where(negative, _MINUS, 0)
    mat[:, -1] = 0 if suffix is None else np.asarray(suffix, np.uint8)
    flat = mat.ravel()
    return np.compress(flat != 0, flat).tobytes().decode("ascii")


def _split(a: np.ndarray, unit: float) -> tuple[np.ndarray, np.ndarray]:
    """``(a // unit, a % unit)`` for non-negative integer-valued doubles below 2**53, exactly."""
    q = np.floor(a / unit)
    r = a - q * unit
    low, high = r < 0, r >= unit
    q = q - low + high
    r = r + unit * low - unit * high
    return q, r


_QUADS = (np.arange(10_000)[:, None] // np.array([1000, 100, 10, 1]) % 10
          + ord("0")).astype(np.uint8).view(np.uint32)  # "0000" … "9999" as 4 bytes


def _digits(a: np.ndarray, width: int) -> np.ndarray:
    """ASCII digits ``(n, width)`` of non-negative integer-valued doubles ``a < 2**53``.

    Four digits at a time, through a table of the 10⁴ four-digit strings.
    """
    quads = -(-width // 4)
    out = np.empty((len(a), quads), np.uint32)
    rest = a
    for q in range(quads - 1, -1, -1):
        rest, r = _split(rest, 1e4)
        out[:, q] = _QUADS[r.astype(np.int32), 0]
    return out.view(np.uint8)[:, 4 * quads - width:]


def strip_number(s: str) -> str:
    """Drop trailing zeros and a leading zero: ``0.500`` → ``.5``, ``-0.0`` → ``0``."""
    if "e" in s or "E" in s:
        return s
    if "." in s:
        s = s.rstrip("0").rstrip(".")
    if s in ("-0", ""):
        return "0"
    if s.startswith("0."):
        return s[1:]
    if s.startswith("-0."):
        return "-" + s[2:]
    return s


def _format_python(v, decimals, prefix, suffix) -> str:
    """The same text through Python's ``format``, one number at a time (huge values)."""
    rounded = (np.round(v, decimals) + 0.0).tolist()
    out: list[str] = []
    prev = ""
    after_suffix = False
    for i, x in enumerate(rounded):
        s = strip_number(f"{x:.{decimals}f}")
        p = 0 if prefix is None else int(prefix[i])
        if p:
            out.append(chr(p))
        elif out and not after_suffix and not (s[0] == "-" or (s[0] == "." and "." in prev)):
            out.append(" ")
        out.append(s)
        t = 0 if suffix is None else int(suffix[i])
        if t:
            out.append(chr(t))
        after_suffix = bool(t)
        prev = s
    return "".join(out)
