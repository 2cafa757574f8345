"""Optional compiled number writer (numba): the text of
:func:`skeletal.render.numbers.format_numbers`, one loop over the numbers writing
bytes into one buffer. Used for large calls when numba is installed
(``pip install skeletal[fast]``); the text is byte-for-byte the numpy writer's
(``tests/render/test_numbers.py``).

The loop takes the scaled integers ``k = rint(v·10^d)`` as doubles below
``2**53`` (checked by the caller) and writes at most ``ceil(log10 2**53) + 4``
bytes per number into a buffer sized for that.
"""

from __future__ import annotations

import numba
import numpy as np

#: Bytes a number can take: lead, sign, 16 digits, point, suffix.
MAX_BYTES = 20


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _write(scaled, unit, decimals, prefix, suffix, out):  # pragma: no cover - compiled
    pos = 0
    prev_frac = False
    digits = np.empty(20, np.uint8)
    n = scaled.shape[0]
    for i in range(n):
        k = np.int64(scaled[i])
        neg = k < 0
        a = -k if neg else k
        whole = a // unit
        frac = a - whole * unit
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
            while True:
                digits[m] = 48 + whole % 10
                whole //= 10
                m += 1
                if whole == 0:
                    break
            for j in range(m - 1, -1, -1):
                out[pos] = digits[j]
                pos += 1
        if has_frac:
            out[pos] = 46  # "."
            pos += 1
            nd = decimals
            while frac % 10 == 0:
                frac //= 10
                nd -= 1
            for j in range(nd - 1, -1, -1):
                out[pos + j] = 48 + frac % 10
                frac //= 10
            pos += nd
        if suffix.shape[0] and suffix[i] != 0:
            out[pos] = suffix[i]
            pos += 1
        prev_frac = has_frac
    return pos


_NONE = np.zeros(0, np.uint8)


def write_numbers(scaled: np.ndarray, decimals: int, prefix: np.ndarray | None,
                  suffix: np.ndarray | None) -> str:
    """The text of scaled integers ``scaled`` (doubles, ``|k| < 2**53``) with
    ``decimals``; ``prefix``/``suffix`` as in :func:`~skeletal.render.numbers.format_numbers`."""
    scaled = np.ascontiguousarray(scaled, np.float64)
    n = len(scaled)
    pre = _NONE if prefix is None else np.ascontiguousarray(prefix, np.uint8)
    suf = _NONE if suffix is None else np.ascontiguousarray(suffix, np.uint8)
    if (len(pre) not in (0, n)) or (len(suf) not in (0, n)):
        raise ValueError("prefix and suffix need one byte per number")
    out = np.empty(n * MAX_BYTES, np.uint8)
    end = _write(scaled, np.int64(10 ** decimals), decimals, pre, suf, out)
    return out[:end].tobytes().decode("ascii")
