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
"""

from __future__ import annotations

import math
import re
from typing import NamedTuple

import numpy as np

from skeletal.errors import PathDataError
from skeletal.geometry.path import CUBIC, LINE, Subpath, line_ctrl

#: Radial error of an arc's cubic pieces, relative to the arc's larger radius.
ARC_RELATIVE_ERROR = 1e-9

_ARITY = {"M": 2, "L": 2, "H": 1, "V": 1, "C": 6, "S": 4, "Q": 4, "T": 2, "A": 7, "Z": 0}
_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_SPACE = re.compile(r"[ \t\r\n\f]*")
_WORD = re.compile(r"[A-Za-z]{2,}")
_NUMBER_START = frozenset("+-.0123456789")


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
    builder = _Builder(where)
    with np.errstate(over="ignore", invalid="ignore"):  # overflow is reported as an error
        for letter, pos, values in _scan(d, where):
            builder.run(letter, pos, values)
    return builder.finish()


def command_runs(d: str, where: str = "path") -> list[tuple[str, np.ndarray]]:
    """The ``(letter, values (k, arity))`` runs of ``d`` as written (not made absolute),
    checking the grammar like :func:`parse_path`."""
    return [(letter, values) for letter, _, values in _scan(d, where)]

def _error(where: str, pos: int, message: str) -> PathDataError:
    err = PathDataError(f"at character {pos}: {message}", where)
    err.position = pos
    return err


def _shown(d: str, i: int) -> str:
    if i >= len(d):
        return "end of data"
    word = _WORD.match(d, i)
    return repr(word.group() if word else d[i])


def _scan(d: str, where: str) -> list[tuple[str, int, np.ndarray]]:
    """Tokenise ``d`` into ``(letter, position, values (k, arity))`` runs, checking the grammar."""
    if not isinstance(d, str):
        raise PathDataError(f"expected path data as a string, got {type(d).__name__}", where)
    n = len(d)
    i = _SPACE.match(d, 0).end()
    if i == n:
        got = "an empty string" if n == 0 else "only whitespace"
        raise _error(where, i, f"expected path data, got {got}")
    runs = []
    while True:
        i = _SPACE.match(d, i).end()
        if i == n:
            return runs
        letter = d[i]
        cmd = letter.upper()
        if not runs and cmd != "M":
            raise _error(where, i, f"expected 'M' or 'm' to begin path data, got {_shown(d, i)}")
        if cmd not in _ARITY:
            raise _error(where, i, f"expected a command letter, got {_shown(d, i)}")
        pos = i
        i += 1
        arity = _ARITY[cmd]
        if arity == 0:
            runs.append((letter, pos, np.zeros((1, 0))))
            continue
        values: list[float] = []
        i = _SPACE.match(d, i).end()
        lead = f"after {letter!r}"
        while True:
            for k in range(arity):
                if k > 0:
                    i = _separator(d, i)
                what = lead if k == 0 else f"for {letter!r} (argument {k + 1} of {arity})"
                if cmd == "A" and k in (3, 4):
                    if i < n and d[i] in "01":
                        values.append(float(d[i]))
                        i += 1
                        continue
                    raise _error(where, i, f"expected a flag (0 or 1) {what}, got {_shown(d, i)}")
                m = _NUMBER.match(d, i)
                if m is None:
                    raise _error(where, i, f"expected a number {what}, got {_shown(d, i)}")
                value = float(m.group())
                if not math.isfinite(value):
                    raise _error(where, i, f"number {m.group()!r} is out of range")
                values.append(value)
                i = m.end()
            j = _SPACE.match(d, i).end()
            if j < n and d[j] == ",":
                i = _SPACE.match(d, j + 1).end()
                lead = "after ','"
            elif j < n and d[j] in _NUMBER_START:
                i = j
                lead = f"for {letter!r} (argument 1 of {arity})"
            else:
                i = j
                break
        runs.append((letter, pos, np.array(values).reshape(-1, arity)))


def _separator(d: str, i: int) -> int:
    """Skip an optional comma-wsp between two arguments."""
    i = _SPACE.match(d, i).end()
    if i < len(d) and d[i] == ",":
        i = _SPACE.match(d, i + 1).end()
    return i


class _Builder:
    """Turns command runs into subpaths, keeping the current point and reflection state."""

    def __init__(self, where: str):
        self.where = where
        self.subpaths: list[Subpath] = []
        self.start: np.ndarray | None = None  # start of the open subpath
        self.anchor = np.zeros(2)  # where a drawing command after Z starts
        self.kinds: list[np.ndarray] = []
        self.ctrl: list[np.ndarray] = []
        self.cur = np.zeros(2)
        self.prev = ""  # "C" after C/S, "Q" after Q/T: enables reflection
        self.prev_ctrl = np.zeros(2)

    def finish(self) -> tuple[Subpath, ...]:
        self._close_current(False)
        return tuple(self.subpaths)

    def _close_current(self, closed: bool) -> None:
        if self.start is None:
            return
        kinds = np.concatenate(self.kinds) if self.kinds else np.zeros(0, np.int8)
        ctrl = np.concatenate(self.ctrl) if self.ctrl else np.zeros((0, 3, 2))
        self.subpaths.append(Subpath(self.start, kinds, ctrl, closed))
        self.start = None
        self.kinds, self.ctrl = [], []

    def _emit(self, kinds: np.ndarray, ctrl: np.ndarray, pos: int) -> None:
        if not np.all(np.isfinite(ctrl)):
            raise _error(self.where, pos, "coordinates are out of range")
        if len(kinds):
            self.kinds.append(kinds)
            self.ctrl.append(ctrl)

    def run(self, letter: str, pos: int, v: np.ndarray) -> None:
        cmd = letter.upper()
        rel = letter != cmd
        if cmd == "M":
            self._close_current(False)
            first = v[0] + self.cur if rel else v[0].copy()
            if not np.all(np.isfinite(first)):
                raise _error(self.where, pos, "coordinates are out of range")
            self.start = self.anchor = self.cur = first
            self.prev = ""
            if len(v) > 1:
                self.run("l" if rel else "L", pos, v[1:])
            return
        if cmd == "Z":
            if self.start is not None:
                if not np.array_equal(self.cur, self.start):
                    self._emit(np.array([LINE], np.int8),
                               line_ctrl(self.cur[None], self.start[None]), pos)
                self.cur = self.start
                self._close_current(True)
            self.prev = ""
            return
        if self.start is None:
            self.start = self.anchor.copy()
            self.cur = self.start
        cur = self.cur
        prev, self.prev = self.prev, ""
        if cmd in "HV":
            axis = 0 if cmd == "H" else 1
            coord = _chain(cur[axis], v[:, 0]) if rel else v[:, 0]
            ends = np.repeat(cur[None], len(v), axis=0)
            ends[:, axis] = coord
            kinds, ctrl = _lines(cur, ends)
        elif cmd == "L":
            ends = _chain(cur, v) if rel else v
            kinds, ctrl = _lines(cur, ends)
        elif cmd == "A":
            ends = _chain(cur, v[:, 5:7]) if rel else v[:, 5:7]
            bases = np.vstack([cur[None], ends[:-1]])
            kinds, ctrl = arc_segments(bases, ends, v[:, 0], v[:, 1], v[:, 2], v[:, 3] != 0,
                                       v[:, 4] != 0)
        else:
            arity = v.shape[1]
            ends = _chain(cur, v[:, arity - 2:]) if rel else v[:, arity - 2:]
            bases = np.vstack([cur[None], ends[:-1]])
            off = bases if rel else 0.0
            if cmd == "C":
                c1, c2 = v[:, 0:2] + off, v[:, 2:4] + off
            elif cmd == "S":
                c2 = v[:, 0:2] + off
                c1 = np.empty_like(c2)
                c1[0] = 2.0 * cur - self.prev_ctrl if prev == "C" else cur
                c1[1:] = 2.0 * bases[1:] - c2[:-1]
            else:
                if cmd == "Q":
                    q = v[:, 0:2] + off
                else:  # T: q_i = 2 b_i - q_{i-1}; offsets d_i = q_i - b_i alternate in sign
                    d0 = cur - self.prev_ctrl if prev == "Q" else np.zeros(2)
                    chord = ends - bases
                    sign = np.where(np.arange(len(v)) % 2 == 0, 1.0, -1.0)[:, None]
                    acc = np.vstack([np.zeros((1, 2)), np.cumsum(-sign[:-1] * chord[:-1], axis=0)])
                    q = bases + sign * (d0 + acc)
                self.prev_ctrl = q[-1].copy()
                self.prev = "Q"
                c1 = bases + (2.0 / 3.0) * (q - bases)
                c2 = ends + (2.0 / 3.0) * (q - ends)
            if cmd in "CS":
                self.prev_ctrl = c2[-1].copy()
                self.prev = "C"
            kinds = np.full(len(v), CUBIC, np.int8)
            ctrl = np.stack([c1, c2, ends], axis=1)
        self._emit(kinds, ctrl, pos)
        self.cur = np.array(ends[-1], dtype=np.float64)
        if not np.all(np.isfinite(self.cur)):
            raise _error(self.where, pos, "coordinates are out of range")


def _chain(origin, offsets: np.ndarray) -> np.ndarray:
    """Absolute positions of relative ``offsets`` added one after another to ``origin``."""
    origin = np.asarray(origin, dtype=np.float64)
    return np.cumsum(np.concatenate([origin[None], offsets]), axis=0)[1:]


def _lines(cur: np.ndarray, ends: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    starts = np.vstack([cur[None], ends[:-1]])
    return np.full(len(ends), LINE, np.int8), line_ctrl(starts, ends)


def arc_error(angle) -> np.ndarray:
    """Radial error, relative to the radius, of the standard cubic for a circular arc.

    The cubic with handles ``4/3 tan(angle/4)`` along the end tangents lies
    outside the circle by at most ``(2/27) sin⁶(angle/4) / cos²(angle/4)``
    (radii; e.g. 2.7e-4 for a quarter circle).
    """
    q = np.abs(np.asarray(angle, dtype=np.float64)) / 4.0
    return (2.0 / 27.0) * np.sin(q) ** 6 / np.cos(q) ** 2


def arc_piece_counts(sweep, relative_error: float = ARC_RELATIVE_ERROR) -> np.ndarray:
    """Fewest equal pieces of an arc of ``sweep`` radians with :func:`arc_error` ≤ the bound.

    Starts from the small-angle inverse ``angle ≈ 4 (27 e / 2)^(1/6)`` and
    corrects it against the exact formula. At least one piece.
    """
    sweep = np.abs(np.asarray(sweep, dtype=np.float64))
    step = 4.0 * (13.5 * relative_error) ** (1.0 / 6.0)
    n = np.maximum(np.ceil(sweep / step), 1.0)
    for _ in range(8):
        low = (n > 1) & (arc_error(sweep / np.maximum(n - 1, 1)) <= relative_error)
        high = arc_error(sweep / n) > relative_error
        if not (low.any() or high.any()):
            break
        n = n - low + high
    return n.astype(np.int64)


def arc_segments(p0, p1, rx, ry, rotation, large_arc, sweep) -> tuple[np.ndarray, np.ndarray]:
    """Segments ``(kinds, ctrl)`` of SVG elliptical arcs from ``p0`` to ``p1`` (``(k, 2)``).

    ``rx, ry`` radii (signs ignored), ``rotation`` in degrees, flags as booleans,
    all ``(k,)``. Arcs with identical endpoints yield nothing, a zero radius a
    LINE, others :func:`arc_piece_counts` CUBIC pieces in order; the last
    piece ends exactly at ``p1``.
    """
    p0 = np.asarray(p0, dtype=np.float64).reshape(-1, 2)
    p1 = np.asarray(p1, dtype=np.float64).reshape(-1, 2)
    rx, ry = np.abs(np.asarray(rx, dtype=np.float64)), np.abs(np.asarray(ry, dtype=np.float64))
    phi = np.radians(np.asarray(rotation, dtype=np.float64))
    large_arc, sweep = np.asarray(large_arc, bool), np.asarray(sweep, bool)
    same = np.all(p0 == p1, axis=1)
    line = ~same & ((rx == 0) | (ry == 0))
    arc = ~same & ~line
    e = _centre_form(p0[arc], p1[arc], rx[arc], ry[arc], phi[arc], large_arc[arc], sweep[arc])
    pieces = arc_piece_counts(e.dtheta)
    counts = np.zeros(len(p0), np.int64)
    counts[line] = 1
    counts[arc] = pieces
    offsets = np.cumsum(counts) - counts
    kinds = np.full(int(counts.sum()), CUBIC, np.int8)
    ctrl = np.empty((len(kinds), 3, 2))
    kinds[offsets[line]] = LINE
    ctrl[offsets[line]] = line_ctrl(p0[line], p1[line])
    which = np.repeat(np.arange(len(pieces)), pieces)
    j = np.arange(len(which)) - (np.cumsum(pieces) - pieces)[which]
    ctrl[offsets[arc][which] + j] = _arc_cubics(e, p0[arc], p1[arc], pieces)
    kinds[offsets[arc][e.flat]] = LINE
    return kinds, ctrl


class _CentreForm(NamedTuple):
    """Arcs in centre form (SVG F.6.5): rotation ``cos``/``sin``, radii ``rx``, ``ry``
    (scaled up where too small, F.6.6), centre ``cx``, ``cy``, start angle ``theta1``
    and signed sweep ``dtheta`` (radians; 0 for ``flat`` and ``bad`` arcs)."""

    cos: np.ndarray
    sin: np.ndarray
    rx: np.ndarray
    ry: np.ndarray
    cx: np.ndarray
    cy: np.ndarray
    theta1: np.ndarray
    dtheta: np.ndarray
    flat: np.ndarray  # a chord below the radii's precision: drawn as its chord
    bad: np.ndarray  # not finite: reported by the caller as out of range


def _centre_form(a0, a1, rxa, rya, phi, large_arc, sw) -> _CentreForm:
    cos, sin = np.cos(phi), np.sin(phi)
    # F.6.5 step 1: the half chord in the ellipse's axes
    hx, hy = (a0[:, 0] - a1[:, 0]) / 2.0, (a0[:, 1] - a1[:, 1]) / 2.0
    x1, y1 = cos * hx + sin * hy, -sin * hx + cos * hy
    # F.6.6: radii too small to reach are scaled up to a half ellipse (Λ = root²)
    root = np.hypot(x1 / rxa, y1 / rya)
    grow = np.maximum(root, 1.0)
    rxa, rya = rxa * grow, rya * grow
    a, b = x1 / rxa, y1 / rya  # the half chord in unit-circle coordinates
    # F.6.5 step 2: the centre. The radicand (rx²ry² - rx²y1² - ry²x1²)/(rx²y1² + ry²x1²)
    # is 1/Λ - 1; in this form every intermediate stays bounded by the radii.
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        coef = np.sqrt(np.maximum((1.0 - root) * (1.0 + root), 0.0)) / root
    coef *= np.where(large_arc != sw, 1.0, -1.0)
    cxp, cyp = coef * b * rxa, -coef * a * rya
    cx = cos * cxp - sin * cyp + (a0[:, 0] + a1[:, 0]) / 2.0
    cy = sin * cxp + cos * cyp + (a0[:, 1] + a1[:, 1]) / 2.0
    # F.6.5 steps 3-4: start angle and sweep
    ux, uy = a - coef * b, b + coef * a
    vx, vy = -a - coef * b, -b + coef * a
    theta1 = np.arctan2(uy, ux)
    dtheta = np.arctan2(ux * vy - uy * vx, ux * vx + uy * vy)
    dtheta = np.where(~sw & (dtheta > 0), dtheta - 2.0 * np.pi, dtheta)
    dtheta = np.where(sw & (dtheta < 0), dtheta + 2.0 * np.pi, dtheta)
    flat = (root == 0) & ~large_arc
    bad = ~(np.isfinite(dtheta) & np.isfinite(cx) & np.isfinite(cy)
            & np.isfinite(rxa) & np.isfinite(rya)) & ~flat
    dtheta[bad | flat] = 0.0
    return _CentreForm(cos, sin, rxa, rya, cx, cy, theta1, dtheta, flat, bad)


def _arc_cubics(e: _CentreForm, a0, a1, pieces) -> np.ndarray:
    """Control points ``(n, 3, 2)`` of the cubic pieces of every arc, in order; each arc
    ends exactly at its ``a1``."""
    which = np.repeat(np.arange(len(pieces)), pieces)
    first = np.cumsum(pieces) - pieces
    j = np.arange(len(which)) - first[which]
    step = (e.dtheta / pieces)[which]
    b0 = e.theta1[which] + step * j
    b1 = b0 + step
    k = (4.0 / 3.0) * np.tan(step / 4.0)
    c, s = e.cos[which], e.sin[which]
    rx_w, ry_w = e.rx[which], e.ry[which]

    def page(vx, vy):  # a unit-circle vector through the ellipse's axes and rotation
        ex, ey = vx * rx_w, vy * ry_w
        return np.stack([c * ex - s * ey, s * ex + c * ey], axis=-1)

    ends = page(np.cos(b1), np.sin(b1)) + np.stack([e.cx, e.cy], axis=-1)[which]
    ends[first + pieces - 1] = a1
    starts = np.roll(ends, 1, axis=0)
    starts[first] = a0
    # handles are offsets from the piece's own end points: no cancellation for huge radii
    c1 = starts + k[:, None] * page(-np.sin(b0), np.cos(b0))
    c2 = ends - k[:, None] * page(-np.sin(b1), np.cos(b1))
    pts = np.stack([c1, c2, ends], axis=1)
    pts[e.flat[which]] = line_ctrl(a0[e.flat], a1[e.flat])
    pts[e.bad[which]] = np.nan  # reported by the caller as out of range
    return pts
