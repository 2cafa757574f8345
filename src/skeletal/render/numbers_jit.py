"""Optional compiled number writer (numba): the text of
:func:`skeletal.render.numbers.format_numbers`, one loop over the numbers writing
bytes into one buffer. Used as :func:`skeletal.compiled.use_compiled` says when
numba is installed (``pip install skeletal[fast]``); the text is byte-for-byte the numpy writer's
(``tests/render/test_numbers.py``).

The loop scales and rounds each value itself (``k = rint(v·10^d)``, the
product and rounding of the numpy writer), gives up if one reaches ``2**53``,
and writes at most ``ceil(log10 2**53) + 4`` bytes per number into a buffer
sized for that.
"""

from __future__ import annotations

import numba
import numpy as np

from skeletal.compiled import read_only

#: Bytes a number can take: lead, sign, 16 digits, point, suffix.
MAX_BYTES = 20


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _write(values, scale, unit, decimals, prefix, suffix, out):  # pragma: no cover - compiled
    """Write ``rint(values · scale)`` (``scale = 10^decimals``, the product and rounding of
    ``np.round``) with ``decimals``; -1 if one is not below 2**53 in magnitude."""
    pos = 0
    prev_frac = False
    inv = 1.0 / scale
    ten = np.uint64(10)
    digits = np.empty(20, np.uint8)
    n = values.shape[0]
    for i in range(n):
        x = np.rint(values[i] * scale) if decimals else np.rint(values[i])
        if not abs(x) < 9007199254740992.0:  # also NaN
            return -1
        k = np.int64(x)
        neg = k < 0
        a = -k if neg else k
        whole = np.int64(a * inv)
        frac = a - whole * unit
        if frac < 0:
            whole, frac = whole - 1, frac + unit
        elif frac >= unit:
            whole, frac = whole + 1, frac - unit
        has_frac = frac > 0
        lead = 0
        if i > 0 and not (neg or (whole == 0 and has_frac and prev_frac)):
            lead = 32  # " "
        if i > 0 and suffix.shape[0] and suffix[i - 1] != 0:
            lead = 0
        if prefix.shape[0] and prefix[i] != 0:
            lead = prefix[i]
        if lead:
            out[pos] = lead
            pos += 1
        if neg:
            out[pos] = 45  # "-"
            pos += 1
        if whole > 0 or not has_frac:
            m = 0
            u = np.uint64(whole)
            while True:  # unsigned: division by 10 is a multiplication
                digits[m] = 48 + u % ten
                u //= ten
                m += 1
                if u == 0:
                    break
            for j in range(m - 1, -1, -1):
                out[pos] = digits[j]
                pos += 1
        if has_frac:
            out[pos] = 46  # "."
            pos += 1
            nd = decimals
            u = np.uint64(frac)
            while u % ten == 0:
                u //= ten
                nd -= 1
            for j in range(nd - 1, -1, -1):
                out[pos + j] = 48 + u % ten
                u //= ten
            pos += nd
        if suffix.shape[0] and suffix[i] != 0:
            out[pos] = suffix[i]
            pos += 1
        prev_frac = has_frac
    return pos


_NONE = np.zeros(0, np.uint8)


def write_numbers(values: np.ndarray, decimals: int, prefix: np.ndarray | None,
                  suffix: np.ndarray | None) -> str | None:
    """The text of ``values`` with ``decimals`` (rules of
    :func:`~skeletal.render.numbers.format_numbers`, ``prefix``/``suffix`` as there), or
    ``None`` if a scaled value reaches 2**53 (the caller's Python formatting takes those)."""
    values = read_only(values, np.float64)
    n = len(values)
    pre = _NONE if prefix is None else np.ascontiguousarray(prefix, np.uint8)
    suf = _NONE if suffix is None else np.ascontiguousarray(suffix, np.uint8)
    if (len(pre) not in (0, n)) or (len(suf) not in (0, n)):
        raise ValueError("prefix and suffix need one byte per number")
    out = np.empty(n * MAX_BYTES, np.uint8)
    end = _write(values, 10.0 ** decimals, np.int64(10 ** decimals), decimals, pre, suf, out)
    return None if end < 0 else out[:end].tobytes().decode("ascii")
