"""SVG path data read command by command: the reference reader and error reporter.

:func:`skeletal.geometry.svgpath.parse_path` reads valid data in bulk and
hands everything else here, so that messages name the exact position.
Grammar and results are described there.
"""

from __future__ import annotations

import math
import re

import numpy as np
import numpy.typing as npt

from skeletal.errors import PathDataError
from skeletal.geometry.arcs import arc_segments
from skeletal.geometry.path import CUBIC, LINE, Subpath, line_ctrl

_ARITY = {"M": 2, "L": 2, "H": 1, "V": 1, "C": 6, "S": 4, "Q": 4, "T": 2, "A": 7, "Z": 0}
_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_SPACE = re.compile(r"[ \t\r\n\f]*")
_WORD = re.compile(r"[A-Za-z]{2,}")
_NUMBER_START = frozenset("+-.0123456789")


def parse_path_scanned(d: str, where: str = "path") -> tuple[Subpath, ...]:
    """The subpaths of SVG path data ``d``, read command by command: the same result,
    errors and positions as :func:`skeletal.geometry.svgpath.parse_path`, whose
    docstring states the contract (this reader is its fallback for data the bulk
    reader does not take)."""
    builder = _Builder(where)
    with np.errstate(over="ignore", invalid="ignore"):  # overflow is reported as an error
        for letter, pos, values in scan_runs(d, where):
            builder.run(letter, pos, values)
    return builder.finish()


def _error(where: str, pos: int, message: str) -> PathDataError:
    err = PathDataError(f"at character {pos}: {message}", where)
    err.position = pos
    return err


def _shown(d: str, i: int) -> str:
    if i >= len(d):
        return "end of data"
    word = _WORD.match(d, i)
    return repr(word.group() if word else d[i])


def scan_runs(d: str, where: str) -> list[tuple[str, int, np.ndarray]]:
    """Tokenise ``d`` into ``(letter, position, values (k, arity))`` runs, checking the grammar."""
    if not isinstance(d, str):
        raise PathDataError(f"expected path data as a string, got {type(d).__name__}", where)
    n = len(d)
    i = _space_end(d, 0)
    if i == n:
        got = "an empty string" if n == 0 else "only whitespace"
        raise _error(where, i, f"expected path data, got {got}")
    runs: list[tuple[str, int, np.ndarray]] = []
    while True:
        i = _space_end(d, i)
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
        i = _space_end(d, i)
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
            j = _space_end(d, i)
            if j < n and d[j] == ",":
                i = _space_end(d, j + 1)
                lead = "after ','"
            elif j < n and d[j] in _NUMBER_START:
                i = j
                lead = f"for {letter!r} (argument 1 of {arity})"
            else:
                i = j
                break
        runs.append((letter, pos, np.array(values).reshape(-1, arity)))


def _space_end(d: str, i: int) -> int:
    """The index after the whitespace starting at ``i`` (``_SPACE`` matches the empty string)."""
    m = _SPACE.match(d, i)
    assert m is not None
    return m.end()


def _separator(d: str, i: int) -> int:
    """Skip an optional comma-wsp between two arguments."""
    i = _space_end(d, i)
    if i < len(d) and d[i] == ",":
        i = _space_end(d, i + 1)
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


def _chain(origin: npt.ArrayLike, offsets: np.ndarray) -> np.ndarray:
    """Absolute positions of relative ``offsets`` added one after another to ``origin``."""
    start = np.asarray(origin, dtype=np.float64)
    chained: np.ndarray = np.cumsum(np.concatenate([start[None], offsets]), axis=0)[1:]
    return chained


def _lines(cur: np.ndarray, ends: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    starts = np.vstack([cur[None], ends[:-1]])
    return np.full(len(ends), LINE, np.int8), line_ctrl(starts, ends)
