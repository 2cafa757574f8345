"""Optional compiled number reader (numba) for :mod:`skeletal.geometry.svgpath_tokens`:
the same check of every token against the SVG number grammar and the same
doubles (Clinger's fast path, else Python's ``float``), one loop over the
tokens instead of a byte matrix. Used for large path data when numba is
installed (``pip install skeletal[fast]``).
"""

from __future__ import annotations

import numba
import numpy as np

_POW10 = 10.0 ** np.arange(23)
_EXACT = 2 ** 53


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _read(b: np.ndarray, starts: np.ndarray, ends: np.ndarray, pow10: np.ndarray,
          out: np.ndarray, slow: np.ndarray) -> bool:  # pragma: no cover - compiled
    """Fill ``out`` (fast-path values) and ``slow`` (tokens left to ``float``); False if a
    token is not one number of the grammar."""
    for i in range(starts.shape[0]):
        j, e = starts[i], ends[i]
        neg = False
        if b[j] == 43 or b[j] == 45:  # "+", "-"
            neg = b[j] == 45
            j += 1
        m = np.int64(0)
        ndig = 0
        frac = 0
        dot = False
        while j < e:
            c = b[j]
            if 48 <= c <= 57:
                if ndig < 18:
                    m = m * 10 + (c - 48)
                ndig += 1
                if dot:
                    frac += 1
            elif c == 46:  # "."
                if dot:
                    return False
                dot = True
            else:
                break
            j += 1
        if ndig == 0:
            return False
        exp = 0
        nexp = 0
        if j < e:
            if b[j] != 101 and b[j] != 69:  # "e", "E"
                return False
            j += 1
            eneg = False
            if j < e and (b[j] == 43 or b[j] == 45):
                eneg = b[j] == 45
                j += 1
            while j < e and 48 <= b[j] <= 57:
                if nexp < 5:
                    exp = exp * 10 + (b[j] - 48)
                nexp += 1
                j += 1
            if nexp == 0 or j != e:
                return False
            if eneg:
                exp = -exp
        k = frac - exp  # value = m · 10^-k
        if ndig <= 18 and nexp <= 4 and -22 <= k <= 22 and m < 9007199254740992:
            v = float(m)
            v = v / pow10[k] if k > 0 else v * pow10[-k]
            out[i] = -v if neg else v
        else:
            slow[i] = True
    return True


def read_numbers(b: np.ndarray, starts: np.ndarray,
                 ends: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """``(values, slow)`` of the number tokens ``b[starts[i]:ends[i]]``: fast-path doubles
    and which tokens still need ``float``; ``None`` if a token is malformed."""
    out = np.zeros(len(starts))
    slow = np.zeros(len(starts), np.bool_)
    ok = _read(b, starts.astype(np.int64), ends.astype(np.int64), _POW10, out, slow)
    return (out, slow) if ok else None
