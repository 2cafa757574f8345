"""Node-by-node interpolation of SVG path data (DESIGN §7).

Two path data strings interpolate when they have the same commands in the
same order (letters compared as written, so ``L`` and ``l`` differ; implicit
repetitions count as repeated commands) and the same arc flags; every number
is then interpolated linearly. The result is path data again, written with
``repr`` precision so that interpolation at ``u = 0`` and ``u = 1`` gives
back the end points' numbers exactly.
"""

from __future__ import annotations

import numpy as np

from skeletal.errors import PathDataError
from skeletal.geometry.svgpath import command_runs

_FLAGS = (3, 4)  # arc flags among an 'A' command's seven numbers


def commands(d: str, where: str = "path") -> tuple[str, ...]:
    """The command letters of ``d``, one per command (implicit repetitions expanded),
    with arc flags written after an arc's letter: the structure that must match."""
    out = []
    for letter, values in command_runs(d, where):
        for row in values:
            if letter in "Aa":
                out.append(f"{letter}{int(row[3])}{int(row[4])}")
            else:
                out.append(letter)
    return tuple(out)


def structure_difference(a: str, b: str) -> str | None:
    """Why ``a`` and ``b`` cannot be interpolated node by node, or ``None`` if they can."""
    ca, cb = commands(a), commands(b)
    if len(ca) != len(cb):
        return f"expected {len(ca)} path commands as in the first key, got {len(cb)}"
    for i, (x, y) in enumerate(zip(ca, cb, strict=True)):
        if x != y:
            what = "arc flags" if x[0] == y[0] else "command"
            return f"expected the same commands as the first key; {what} {i + 1} is " \
                   f"{y!r} instead of {x!r}"
    return None


def tween_path(a: str, b: str, u: float) -> str:
    """Path data between ``a`` (``u = 0``) and ``b`` (``u = 1``), node by node.

    Raises :class:`PathDataError` if the commands differ.
    """
    why = structure_difference(a, b)
    if why is not None:
        raise PathDataError(why, "path")
    parts = []
    for (letter, va), (_, vb) in zip(command_runs(a), command_runs(b), strict=True):
        values = (1.0 - u) * va + u * vb
        if letter in "Aa":
            values[:, _FLAGS] = va[:, _FLAGS]
        if u == 1.0:
            values = np.asarray(vb, dtype=np.float64)
        parts.append(letter + " ".join(repr(float(v)) for v in values.ravel()))
    return " ".join(parts)
