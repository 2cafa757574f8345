"""Optional compiled path-data readers (numba, ``pip install skeletal[fast]``).

:func:`read_path` reads whole path data in two loops: one over the bytes, checking
the command-by-command reader's grammar and converting numbers, one over the
commands, building every segment with that reader's arithmetic in its order
(the same doubles, bit for bit; ``tests/geometry/test_svgpath_bulk.py``). Numbers
go by Clinger's fast path: an integer mantissa below 2**53 and a power of ten up
to 22 are exact doubles, so one IEEE multiplication or division gives the
correctly rounded value, the double ``float`` gives; others are read by ``float``.
Data it does not take (invalid, out of range, packed beyond a few bytes of
output per byte) returns ``None`` for the other readers, which report errors.

:func:`read_numbers` is the number loop alone, for the tokens of
:mod:`skeletal.geometry.svgpath_tokens`. Calls between compiled functions cost
about as much as reading a number here, so each loop is one function, calling
another at most once per subpath or run of curves.
"""

from __future__ import annotations

import numba
import numpy as np

from skeletal.geometry.arcs import arc_pieces
from skeletal.geometry.path import CUBIC, LINE, Subpath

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


# -- whole path data: tokens, then segments ----------------------------------------------

#: Outcomes of the loops: read; not plainly valid (the other readers decide and report);
#: out of room in the output arrays (left to the other readers too).
OK, OTHER, ROOM = 0, 1, 2
#: Placeholder kind of an arc, replaced by its cubic pieces after the loop.
ARC = -1
_ARITY = np.full(256, -1, np.int64)
for _c, _n in zip(b"MLHVCSQTAZ", (2, 2, 1, 1, 6, 4, 4, 2, 7, 0), strict=True):
    _ARITY[_c] = _n
_SPACE = np.zeros(256, np.bool_)
_SPACE[np.frombuffer(b" \t\n\r\f", np.uint8)] = True
_PREV_C, _PREV_Q = 1, 2  # the command kind before a run, for S and T reflections


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _tokens(b: np.ndarray, pow10: np.ndarray, nums: np.ndarray, cmds: np.ndarray,
            slow: np.ndarray) -> tuple[int, int, int, int]:  # pragma: no cover - compiled
    """``(status, numbers, commands, slow numbers)`` of path data ``b`` (ASCII bytes): ``cmds``
    rows ``(letter, first number, numbers)``, ``nums``, and ``slow`` rows ``(start, end,
    index)`` of numbers off the fast path (see module), left to ``float``."""
    n = b.shape[0]
    nn = nc = ns = arity = k = up = 0
    need = comma = False  # an argument must come next; a comma may
    i = 0
    while True:
        while i < n and _SPACE[b[i]]:
            i += 1
        if nc == 0 and (i == n or (b[i] != 77 and b[i] != 109)):  # begin with a moveto
            return OTHER, 0, 0, 0
        if i == n:
            cmds[nc - 1, 2] = nn - cmds[nc - 1, 1]
            return (OTHER if need else OK), nn, nc, ns
        c = b[i]
        if c == 44:  # ","
            if not comma:
                return OTHER, 0, 0, 0
            need, comma = True, False
            i += 1
            continue
        if not (need or (arity and (48 <= c <= 57 or c == 43 or c == 45 or c == 46))):
            up = c - 32 if 97 <= c <= 122 else c
            arity = _ARITY[up]
            if arity < 0 or nc == cmds.shape[0]:
                return (OTHER if arity < 0 else ROOM), 0, 0, 0
            if nc:
                cmds[nc - 1, 2] = nn - cmds[nc - 1, 1]
            cmds[nc, 0], cmds[nc, 1] = c, nn
            nc += 1
            need, comma, k, i = arity > 0, False, 0, i + 1
            continue
        if nn == nums.shape[0]:
            return ROOM, 0, 0, 0
        if up == 65 and (k == 3 or k == 4):  # an arc flag: "0" or "1"
            if c != 48 and c != 49:
                return OTHER, 0, 0, 0
            nums[nn], i = c - 48.0, i + 1
        else:
            start, neg = i, c == 45
            i += c == 43 or c == 45
            m, digits, sig, frac, dot = 0, 0, 0, 0, False
            while i < n:
                c = b[i]
                if 48 <= c <= 57:
                    digits, frac = digits + 1, frac + dot
                    if sig or c != 48:  # leading zeros add nothing
                        sig += 1
                        m = m * 10 + (c - 48) if sig <= 18 else m
                elif c == 46 and not dot and (digits or (i + 1 < n and 48 <= b[i + 1] <= 57)):
                    dot = True
                else:
                    break
                i += 1
            if not digits:
                return OTHER, 0, 0, 0
            e, j = 0, i + 1  # an exponent only with digits after "e" (and its sign)
            j += j < n and (b[j] == 43 or b[j] == 45)
            if i < n and (b[i] == 101 or b[i] == 69) and j < n and 48 <= b[j] <= 57:
                while j < n and 48 <= b[j] <= 57:
                    e = min(e * 10 + (b[j] - 48), 100_000)
                    j += 1
                e, i = (-e if b[i + 1] == 45 else e), j
            e10 = frac - e  # value = m · 10^-e10
            if sig <= 18 and m < 9007199254740992 and -22 <= e10 <= 22:
                v = m / pow10[e10] if e10 > 0 else m * pow10[-e10]
                nums[nn] = -v if neg else v
            elif ns == slow.shape[0]:
                return ROOM, 0, 0, 0
            else:
                slow[ns, 0], slow[ns, 1], slow[ns, 2] = start, i, nn
                nums[nn] = 0.0
                ns += 1
        nn += 1
        k = 0 if k + 1 == arity else k + 1
        need, comma = k != 0, True


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _build(cmds: np.ndarray, nums: np.ndarray, kinds: np.ndarray, ctrl: np.ndarray,
           subs: np.ndarray, starts: np.ndarray, arcs: np.ndarray) -> tuple[int, int, int]:
    # pragma: no cover - compiled
    """Segments ``kinds``/``ctrl`` (arcs as ``ARC`` placeholders with ``arcs`` rows ``(x0, y0,
    x1, y1, rx, ry, rotation, large, sweep)``) and subpaths ``subs`` rows ``(first segment,
    closed)`` starting at ``starts``, of the commands ``cmds`` (room for all is given).
    The arithmetic is the command-by-command reader's, in its order. Returns the counts."""
    cx = cy = sx = sy = ax = ay = px = py = 0.0
    prev = nseg = nsub = narc = 0
    is_open = False
    c = 0
    while c < cmds.shape[0]:
        letter, first, count = cmds[c, 0], cmds[c, 1], cmds[c, 2]
        up = letter & 0xDF
        rel = letter != up
        if up == 90:  # Z: a line back to the start unless there already
            if is_open:
                if not (cx == sx and cy == sy):
                    nseg = _line(kinds, ctrl, nseg, cx, cy, sx, sy)
                cx, cy = sx, sy
                subs[nsub - 1, 1] = 1
                is_open = False
            prev, c = 0, c + 1
            continue
        if up != 77 and not is_open:  # drawing after Z starts at the moveto point
            sx, sy = cx, cy = ax, ay
            nsub = _open(subs, starts, nsub, nseg, sx, sy)
            is_open = True
        if up != 77 and up != 76 and up != 72 and up != 86:
            c, nseg, narc, cx, cy, px, py, prev = _curves(
                cmds, c, nums, kinds, ctrl, arcs, nseg, narc, cx, cy, px, py, prev)
            continue
        step = 1 if up == 72 or up == 86 else 2
        for a in range(first, first + count, step):
            v = nums[a]
            w = nums[a + 1] if step == 2 else 0.0
            if up == 77 and a == first:  # the moveto itself (extra pairs are lines)
                sx, sy = (cx + v, cy + w) if rel else (v, w)
                ax, ay = cx, cy = sx, sy
                nsub = _open(subs, starts, nsub, nseg, sx, sy)
                is_open = True
                continue
            if up == 72:
                ex, ey = (cx + v if rel else v), cy
            elif up == 86:
                ex, ey = cx, (cy + v if rel else v)
            else:
                ex, ey = (cx + v, cy + w) if rel else (v, w)
            dx, dy = ex - cx, ey - cy
            kinds[nseg] = LINE
            ctrl[nseg, 0, 0], ctrl[nseg, 0, 1] = cx + dx / 3.0, cy + dy / 3.0
            ctrl[nseg, 1, 0], ctrl[nseg, 1, 1] = cx + 2.0 * dx / 3.0, cy + 2.0 * dy / 3.0
            ctrl[nseg, 2, 0], ctrl[nseg, 2, 1] = ex, ey
            nseg += 1
            cx, cy = ex, ey
        prev, c = 0, c + 1
    return nseg, nsub, narc


@numba.njit(cache=True, nogil=True, inline="always")
def _open(subs: np.ndarray, starts: np.ndarray, nsub: int, nseg: int, x: float,
          y: float) -> int:  # pragma: no cover - compiled
    """Start subpath ``nsub`` (open, at its first segment ``nseg``) at ``(x, y)``."""
    subs[nsub, 0], subs[nsub, 1] = nseg, 0
    starts[nsub, 0], starts[nsub, 1] = x, y
    return nsub + 1


@numba.njit(cache=True, nogil=True, inline="always")
def _line(kinds: np.ndarray, ctrl: np.ndarray, s: int, x0: float, y0: float, x1: float,
          y1: float) -> int:  # pragma: no cover - compiled
    """Segment ``s``: a straight line as an exact cubic (:func:`~skeletal.geometry.path.line_ctrl`'s
    arithmetic)."""
    dx, dy = x1 - x0, y1 - y0
    kinds[s] = LINE
    ctrl[s, 0, 0], ctrl[s, 0, 1] = x0 + dx / 3.0, y0 + dy / 3.0
    ctrl[s, 1, 0], ctrl[s, 1, 1] = x0 + 2.0 * dx / 3.0, y0 + 2.0 * dy / 3.0
    ctrl[s, 2, 0], ctrl[s, 2, 1] = x1, y1
    return s + 1


@numba.njit("(int64[:, ::1], int64, float64[::1], int8[::1], float64[:, :, ::1], "
           "float64[:, ::1], int64, int64, float64, float64, float64, float64, int64)",
           cache=True, nogil=True, error_model="numpy")
def _curves(cmds: np.ndarray, c: int, nums: np.ndarray, kinds: np.ndarray, ctrl: np.ndarray,
            arcs: np.ndarray, nseg: int, narc: int, cx: float, cy: float, px: float, py: float,
            prev: int) -> tuple[int, int, int, float, float, float, float, int]:  # pragma: no cover
    """The ``C S Q T A`` commands from ``cmds[c]`` on (until another kind): from the current
    point ``(cx, cy)``, ``(px, py)`` the control point a reflection mirrors and ``prev`` the
    kind of command before; returns the next command and the new state. A ``T`` run is
    solved as the command-by-command reader solves it: ``q_g = b_g + s_g (d_0 + Σ_{j<g} -s_j
    (e_j - b_j))``, ``s_g = ±1`` alternating, ``d_0`` the reflection offset before the run."""
    while c < cmds.shape[0]:
        letter, first = cmds[c, 0], cmds[c, 1]
        up = letter & 0xDF
        arity = _ARITY[up]
        if up != 67 and up != 83 and up != 81 and up != 84 and up != 65:
            break
        rel = letter != up
        d0x, d0y = (cx - px, cy - py) if up == 84 and prev == _PREV_Q else (0.0, 0.0)
        accx = accy = 0.0
        for g in range(cmds[c, 2] // arity):
            a = first + g * arity
            bx, by = cx, cy
            ox, oy = (bx, by) if rel else (0.0, 0.0)
            ex, ey = nums[a + arity - 2], nums[a + arity - 1]
            ex, ey = (bx + ex, by + ey) if rel else (ex, ey)
            c1x = c1y = c2x = c2y = 0.0
            if up == 65:  # A: a placeholder, its pieces made after the loop
                arcs[narc, 0], arcs[narc, 1], arcs[narc, 2], arcs[narc, 3] = bx, by, ex, ey
                arcs[narc, 4:9] = nums[a:a + 5]
                narc, prev = narc + 1, 0
            elif up == 67 or up == 83:  # C, S
                if up == 67:
                    c1x, c1y = nums[a] + ox, nums[a + 1] + oy
                else:
                    c1x, c1y = (bx, by) if g == 0 and prev != _PREV_C else (2.0 * bx - px,
                                                                            2.0 * by - py)
                c2x, c2y = nums[a + arity - 4] + ox, nums[a + arity - 3] + oy
                px, py, prev = c2x, c2y, _PREV_C
            else:  # Q, T: the quadratic's control point, raised to a cubic
                if up == 81:
                    qx, qy = nums[a] + ox, nums[a + 1] + oy
                else:
                    sign = 1.0 if g % 2 == 0 else -1.0
                    qx, qy = bx + sign * (d0x + accx), by + sign * (d0y + accy)
                    yx, yy = -sign * (ex - bx), -sign * (ey - by)
                    accx, accy = (yx, yy) if g == 0 else (accx + yx, accy + yy)
                c1x, c1y = bx + (2.0 / 3.0) * (qx - bx), by + (2.0 / 3.0) * (qy - by)
                c2x, c2y = ex + (2.0 / 3.0) * (qx - ex), ey + (2.0 / 3.0) * (qy - ey)
                px, py, prev = qx, qy, _PREV_Q
            kinds[nseg] = ARC if up == 65 else CUBIC
            ctrl[nseg, 0, 0], ctrl[nseg, 0, 1], ctrl[nseg, 1, 0] = c1x, c1y, c2x
            ctrl[nseg, 1, 1], ctrl[nseg, 2, 0], ctrl[nseg, 2, 1] = c2y, ex, ey
            nseg += 1
            cx, cy = ex, ey
        c += 1
    return c, nseg, narc, cx, cy, px, py, prev


def read_path(d: str) -> tuple[Subpath, ...] | None:
    """The subpaths of plainly valid path data ``d`` read by the compiled loops (the same
    doubles as the command-by-command reader); ``None`` for anything else (invalid data,
    numbers out of range, coordinates that overflow), left to the other readers."""
    try:
        b = np.frombuffer(d.encode("ascii"), np.uint8)
    except UnicodeEncodeError:
        return None
    read = _read_tokens(d, b)
    if read is None:
        return None
    cmds, nums = read
    # a segment per number or command at most (each takes one, or is a "Z"), a subpath
    # per command, an arc per seven numbers
    room = len(nums) + len(cmds)
    kinds, ctrl = np.empty(room, np.int8), np.empty((room, 3, 2))
    subs, starts = np.empty((len(cmds), 2), np.int64), np.empty((len(cmds), 2))
    arcs = np.empty((len(nums) // 7, 9))
    nseg, nsub, narc = _build(cmds, nums, kinds, ctrl, subs, starts, arcs)
    kinds, ctrl, starts, arcs = kinds[:nseg], ctrl[:nseg], starts[:nsub], arcs[:narc]
    first = subs[:nsub, 0]
    if narc:
        kinds, ctrl, first = _with_arc_pieces(kinds, ctrl, first, arcs)
    if not (np.isfinite(ctrl).all() and np.isfinite(starts).all()):
        return None
    bounds = first.tolist() + [len(kinds)]
    closed = subs[:nsub, 1].tolist()
    return tuple(Subpath(starts[k], kinds[bounds[k]:bounds[k + 1]], ctrl[bounds[k]:bounds[k + 1]],
                         bool(closed[k])) for k in range(nsub))


def _read_tokens(d: str, b: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """``(cmds, nums)`` of :func:`_tokens`, numbers off the fast path read by ``float``;
    ``None`` unless plainly valid with finite numbers. Room for the usual density of
    numbers, commands and slow numbers first, then for the densest but one (a number a
    byte, a command every second byte, which numbers need: at most 26 bytes of arrays
    per byte of data); denser data (``zzzz…``) is left to the other readers."""
    n = len(b)
    for room in ((n // 2, n // 4, n // 16), (n, n // 2, n // 4)):
        nums = np.empty(room[0] + 8)
        cmds = np.empty((room[1] + 8, 3), np.int64)
        slow = np.empty((room[2] + 8, 3), np.int64)
        status, nn, nc, ns = _tokens(b, _POW10, nums, cmds, slow)
        if status != ROOM:
            break
    if status != OK:
        return None
    nums = nums[:nn]
    if ns:
        nums[slow[:ns, 2]] = [float(d[s:e]) for s, e, _ in slow[:ns].tolist()]
        if not np.isfinite(nums).all():
            return None
    return cmds[:nc], nums


def _with_arc_pieces(kinds: np.ndarray, ctrl: np.ndarray, first: np.ndarray,
                     arcs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Segments with every arc placeholder replaced by the arc's pieces
    (:func:`skeletal.geometry.arcs.arc_pieces`, none for identical endpoints), and the
    subpaths' first segments moved accordingly."""
    with np.errstate(all="ignore"):  # overflow is refused by the caller's finiteness check
        akinds, actrl, acount = arc_pieces(arcs[:, 0:2], arcs[:, 2:4], arcs[:, 4], arcs[:, 5],
                                           arcs[:, 6], arcs[:, 7] != 0, arcs[:, 8] != 0)
    at = np.flatnonzero(kinds == ARC)
    count = np.ones(len(kinds), np.int64)
    count[at] = acount
    offsets = np.cumsum(count) - count
    keep = np.flatnonzero(kinds != ARC)
    out_kinds = np.empty(int(count.sum()), np.int8)
    out_ctrl = np.empty((len(out_kinds), 3, 2))
    out_kinds[offsets[keep]] = kinds[keep]
    out_ctrl[offsets[keep]] = ctrl[keep]
    slots = np.repeat(offsets[at], acount) + (np.arange(len(akinds))
                                              - np.repeat(np.cumsum(acount) - acount, acount))
    out_kinds[slots] = akinds
    out_ctrl[slots] = actrl
    moved = np.append(offsets, len(out_kinds))[first]
    return out_kinds, out_ctrl, moved
