"""SVG path data (the ``d`` attribute, SVG 1.1 grammar) to subpaths of lines and cubics.

Commands ``M L H V C S Q T A Z`` (and relative forms), implicit repetition
(extra pairs after a moveto are linetos), compact numbers (``-.5.5``,
``1e-3``) and arc flags without separators (``a1 1 0 00 1 1``) are accepted.
Quadratics become exact cubics. Elliptical arcs follow the SVG implementation
notes (F.6): endpoint to centre parametrisation, out-of-range radii scaled up,
a zero radius gives a straight line, identical endpoints omit the arc; each
arc is split into equal-angle cubic pieces whose radial error is below
``1e-9`` times its larger radius: the standard cubic for a circular arc of
angle ``a`` deviates from the circle by at most ``(2/27) sin⁶(a/4) / cos²(a/4)``
radii, so a sweep ``Δθ`` takes the fewest ``n`` with that bound at ``Δθ/n``
below ``1e-9`` (17 pieces for a half ellipse; see :func:`arc_piece_counts`).

Valid data is read in bulk (:mod:`skeletal.geometry.svgpath_tokens`: one
tokenising pass of numpy operations over the bytes, then every command's
points built at once); anything else is read command by command
(:mod:`skeletal.geometry.svgpath_scan`), which names the position of the
problem. Both give the same doubles: relative coordinates are summed in
the same order, one subpath after another.
"""

from __future__ import annotations

import functools
from collections.abc import Callable

import numpy as np

from skeletal.compiled import use_compiled
from skeletal.geometry.arcs import (  # noqa: F401  (re-exported)
    ARC_RELATIVE_ERROR,
    arc_error,
    arc_piece_counts,
    arc_pieces,
    arc_segments,
)
from skeletal.geometry.path import CUBIC, LINE, Subpath, line_ctrl
from skeletal.geometry.svgpath_scan import parse_path_scanned, scan_runs
from skeletal.geometry.svgpath_tokens import ARITY, Tokens, tokenise

_UPPER = np.arange(256, dtype=np.uint8)
_UPPER[ord("a"):ord("z") + 1] -= 32
# the argument columns holding each command's end point (x, y); H and V hold one
_END = {ord(c): cols for c, cols in (("M", (0, 1)), ("L", (0, 1)), ("T", (0, 1)),
                                      ("C", (4, 5)), ("S", (2, 3)), ("Q", (2, 3)),
                                      ("A", (5, 6)), ("H", (0, -1)), ("V", (-1, 0)))}
_M, _Z, _H, _V = (ord(c) for c in "MZHV")
#: Bytes of path data from which the compiled reader is used even before numba is loaded
#: (:func:`skeletal.compiled.use_compiled`).
JIT_MIN_BYTES = 200_000


def parse_path(d: str, where: str = "path") -> tuple[Subpath, ...]:
    """The subpaths of SVG path data ``d``, in path coordinates.

    ``Z`` closes a subpath (``closed=True``; a closing LINE is added when the
    last point differs from the start) and moves the current point back to
    the subpath start; a drawing command after it starts a new subpath there.
    A subpath that is only a moveto has zero segments. A repeated ``Z`` adds
    nothing.

    Raises :class:`PathDataError` (prefixed with ``where``) for empty data,
    data not starting with a moveto, malformed or non-finite numbers, naming
    the position (``at character N``: ``d[N]``, counting from 0) and what was
    expected there; the error's ``position`` attribute holds ``N``.
    """
    if isinstance(d, str) and use_compiled(len(d), JIT_MIN_BYTES):
        read = _compiled()
        subpaths = read(d) if read is not None else None
        if subpaths is not None:
            return subpaths
    tokens = tokenise(d) if isinstance(d, str) else None
    if tokens is not None and np.all(np.isfinite(tokens.numbers)):
        with np.errstate(over="ignore", invalid="ignore"):
            subpaths = _build(tokens)
        if subpaths is not None:
            return subpaths
    return parse_path_scanned(d, where)


@functools.cache
def _compiled() -> Callable[[str], tuple[Subpath, ...] | None] | None:
    try:
        from skeletal.geometry.svgpath_jit import read_path
    except ImportError:
        return None
    return read_path


def command_runs(d: str, where: str = "path") -> list[tuple[str, np.ndarray]]:
    """The ``(letter, values (k, arity))`` runs of ``d`` as written (not made absolute),
    checking the grammar like :func:`parse_path`."""
    return [(letter, values) for letter, _, values in scan_runs(d, where)]


def _build(tok: Tokens) -> tuple[Subpath, ...] | None:
    """Subpaths of valid tokens; ``None`` when a coordinate overflows (the scanner reports it)."""
    letter, rel, args, run = _commands(tok)
    end, prev = _positions(letter, rel, args)
    if not (np.all(np.isfinite(end))):
        return None
    kinds, ctrl, offsets = _segments(letter, rel, args, run, end, prev)
    if not np.all(np.isfinite(ctrl)):
        return None
    return _subpaths(letter, end, prev, kinds, ctrl, offsets)


def _commands(tok: Tokens) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """One row per command instance (repetitions split, extra moveto pairs as linetos):
    upper-case letter, relative flag, arguments ``(n, 7)`` and the run it came from."""
    arity = ARITY[tok.letters]
    reps = np.where(arity == 0, 1, tok.counts // np.maximum(arity, 1))
    run = np.repeat(np.arange(len(reps)), reps)
    k = np.arange(len(run)) - np.repeat(np.cumsum(reps) - reps, reps)
    raw = tok.letters[run]
    letter = _UPPER[raw]
    rel = raw != letter
    first = tok.first[run] + k * arity[run]
    letter = np.where((letter == _M) & (k > 0), ord("L"), letter).astype(np.uint8)
    cols = np.arange(7)
    idx = first[:, None] + cols
    take = cols < arity[run][:, None]
    args = np.where(take, tok.numbers[np.minimum(idx, max(len(tok.numbers) - 1, 0))]
                    if len(tok.numbers) else 0.0, 0.0)
    return letter, rel, args, run


def _positions(letter: np.ndarray, rel: np.ndarray,
               args: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """End point of every instance and the current point before it ``(n, 2)`` each.

    Each axis is a chain: an absolute coordinate restarts it, a relative one
    adds to it (summed left to right, as the command-by-command reader does),
    H/V keep the other axis, and Z returns to the subpath's moveto point.
    """
    n = len(letter)
    value = np.zeros((n, 2))
    absolute = np.zeros((n, 2), bool)
    keep = np.zeros((n, 2), bool)
    for code, (cx, cy) in _END.items():
        sel = letter == code
        if not sel.any():
            continue
        for axis, col in enumerate((cx, cy)):
            if col < 0:
                keep[sel, axis] = True
            else:
                value[sel, axis] = args[sel, col]
                absolute[sel, axis] = ~rel[sel]
    z = letter == _Z
    absolute[z] = True
    moveto = np.maximum.accumulate(np.where(letter == _M, np.arange(n), 0))
    end = np.empty((n, 2))
    for axis in range(2):
        end[:, axis] = _chain(value[:, axis], absolute[:, axis], keep[:, axis], z, moveto)
    prev = np.vstack([np.zeros((1, 2)), end[:-1]])
    return end, prev


def _chain(value: np.ndarray, absolute: np.ndarray, keep: np.ndarray, z: np.ndarray,
           moveto: np.ndarray) -> np.ndarray:
    """One axis of the current point after every instance (see :func:`_positions`)."""
    out = np.where(absolute, value, 0.0)
    delta = np.where(absolute | keep, 0.0, value)
    restart = np.flatnonzero(absolute)
    bounds = np.append(restart, len(value))
    # the stretch before the first restart chains from the origin
    head = bounds[0]
    if head > 0:
        out[:head] = _run_sum(0.0, delta[:head], keep[:head])
    gaps = np.flatnonzero((np.diff(bounds) > 1) | z[restart])
    for a, b in zip(bounds[gaps].tolist(), bounds[gaps + 1].tolist(), strict=True):
        if z[a]:
            out[a] = out[moveto[a]]
        if b - a > 1:
            out[a + 1:b] = _run_sum(out[a], delta[a + 1:b], keep[a + 1:b])
    return out


def _run_sum(origin: float, delta: np.ndarray, keep: np.ndarray) -> np.ndarray:
    """``origin`` plus the running sum of ``delta`` (``keep`` rows add nothing, keep the sign)."""
    s = np.cumsum(np.concatenate([[origin], delta]))[1:]
    if keep.any():
        last = np.maximum.accumulate(np.where(~keep, np.arange(len(delta)) + 1, 0))
        s[keep] = np.concatenate([[origin], s])[last[keep]]
    return s


def _segments(letter: np.ndarray, rel: np.ndarray, args: np.ndarray, run: np.ndarray,
              end: np.ndarray, prev: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Segments ``(kinds, ctrl)`` of all instances and each instance's first segment index."""
    n = len(letter)
    off = np.where(rel[:, None], prev, 0.0)
    c1 = np.zeros((n, 2))
    c2 = np.zeros((n, 2))
    is_c, is_s = letter == ord("C"), letter == ord("S")
    c1[is_c] = args[is_c, 0:2] + off[is_c]
    c2[is_c] = args[is_c, 2:4] + off[is_c]
    c2[is_s] = args[is_s, 0:2] + off[is_s]
    prev_cs = np.zeros(n, bool)
    prev_cs[1:] = is_c[:-1] | is_s[:-1]
    s_idx = np.flatnonzero(is_s)
    refl = prev_cs[s_idx]
    c1[s_idx] = np.where(refl[:, None], 2.0 * prev[s_idx] - c2[np.maximum(s_idx - 1, 0)],
                         prev[s_idx])
    quad = _quadratic_controls(letter, rel, args, run, end, prev, off)
    for code, q in quad:
        sel = letter == code
        c1[sel] = prev[sel] + (2.0 / 3.0) * (q - prev[sel])
        c2[sel] = end[sel] + (2.0 / 3.0) * (q - end[sel])
    z = letter == _Z
    effective_z = z & ~np.concatenate([[False], z[:-1]])
    is_line = (letter == ord("L")) | (letter == ord("H")) | (letter == ord("V")) | (
        effective_z & np.any(prev != end, axis=1))
    arcs = np.flatnonzero(letter == ord("A"))
    count = (is_line | is_c | is_s | (letter == ord("Q")) | (letter == ord("T"))).astype(np.int64)
    if len(arcs):
        a = args[arcs]
        akinds, actrl, acount = arc_pieces(prev[arcs], end[arcs], a[:, 0], a[:, 1], a[:, 2],
                                           a[:, 3] != 0, a[:, 4] != 0)
        count[arcs] = acount
    offsets = np.concatenate([[0], np.cumsum(count)])
    kinds = np.full(offsets[-1], CUBIC, np.int8)
    ctrl = np.empty((offsets[-1], 3, 2))
    single = np.flatnonzero((count == 1) & (letter != ord("A")))
    at = offsets[single]
    lines = is_line[single]
    kinds[at[lines]] = LINE
    ctrl[at[lines]] = line_ctrl(prev[single[lines]], end[single[lines]])
    curves = single[~lines]
    ctrl[at[~lines]] = np.stack([c1[curves], c2[curves], end[curves]], axis=1)
    if len(arcs):
        slots = np.repeat(offsets[arcs], acount) + (
            np.arange(acount.sum()) - np.repeat(np.cumsum(acount) - acount, acount))
        kinds[slots] = akinds
        ctrl[slots] = actrl
    return kinds, ctrl, offsets


def _quadratic_controls(letter: np.ndarray, rel: np.ndarray, args: np.ndarray,
                        run: np.ndarray, end: np.ndarray, prev: np.ndarray,
                        off: np.ndarray) -> list[tuple[int, np.ndarray]]:
    """The quadratic control point of every Q and T instance, as ``[(code, (k, 2))]``."""
    out = []
    is_q, is_t = letter == ord("Q"), letter == ord("T")
    q_all = np.zeros((len(letter), 2))
    q_all[is_q] = args[is_q, 0:2] + off[is_q]
    if is_t.any():
        # T runs as the command-by-command reader solves them: offsets alternate in sign
        t_idx = np.flatnonzero(is_t)
        bounds = np.flatnonzero(np.diff(run[t_idx]) != 0) + 1
        for part in np.split(t_idx, bounds):
            i0 = part[0]
            before = i0 - 1
            d0 = prev[i0] - q_all[before] if letter[before] in (ord("Q"), ord("T")) else 0.0
            chord = end[part] - prev[part]
            sign = np.where(np.arange(len(part)) % 2 == 0, 1.0, -1.0)[:, None]
            acc = np.vstack([np.zeros((1, 2)), np.cumsum(-sign[:-1] * chord[:-1], axis=0)])
            q_all[part] = prev[part] + sign * (d0 + acc)
    out.append((ord("Q"), q_all[is_q]))
    out.append((ord("T"), q_all[is_t]))
    return out


def _subpaths(letter: np.ndarray, end: np.ndarray, prev: np.ndarray, kinds: np.ndarray,
              ctrl: np.ndarray, offsets: np.ndarray) -> tuple[Subpath, ...]:
    """Cut the segments into subpaths: at every moveto and at a drawing command after ``Z``."""
    n = len(letter)
    z = letter == _Z
    after_z = np.concatenate([[False], z[:-1]])
    opens = (letter == _M) | (~z & after_z)
    effective_z = z & ~after_z
    starts = np.flatnonzero(opens)
    stops = np.append(starts[1:], n)
    closed_count = np.concatenate([[0], np.cumsum(effective_z)])
    out = []
    for a, b in zip(starts.tolist(), stops.tolist(), strict=True):
        origin = end[a] if letter[a] == _M else prev[a]
        s0, s1 = offsets[a], offsets[b]
        out.append(Subpath(origin, kinds[s0:s1], ctrl[s0:s1],
                           bool(closed_count[b] - closed_count[a])))
    return tuple(out)
