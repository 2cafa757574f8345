"""Fill numba's on-disk cache before a parallel test run, in one process per group.

Every pytest-xdist worker would otherwise compile the same loops itself on a clean
checkout (minutes of compiling, paid once per worker). ``python -m tests.warm_cache
GROUP`` runs a small workload that reaches one group's compiled loops through the
public API, so numba compiles and caches them; the groups run side by side, one per
core, and the workers then load the loops from the cache. Loops the workloads miss
are compiled by the first test that needs them, as before: this only saves time.

Groups: ``bend`` (path reading, flattening, framing, the bend kernel, refinement:
drawing applications) and ``write`` (the cubic fitter and the number writer: SVG and
geometry JSON of plain shapes; the image mesh's loops, which no other example adds).
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
GROUPS = ("bend", "write")
#: Seconds a group may take before the run goes on without it.
TIMEOUT = 900


def _wavy(y0: float, phase: float, n: int = 400) -> str:
    """Path data of a closed wavy band of ``2n`` vertices (definition units)."""
    x = np.linspace(0, 100, n)
    top = np.column_stack([x, y0 - 2 + 1.5 * np.sin(x / 4 + phase)])
    bottom = np.column_stack([x[::-1], y0 + 2 + 1.5 * np.sin(x[::-1] / 5 + phase)])
    pts = np.vstack([top, bottom])
    return "M" + " L".join(f"{px:.4f} {py:.4f}" for px, py in pts) + " Z"


def _bent_document() -> dict:
    flesh = [{"type": "path", "d": _wavy(y0, k), "fill": "#c33"}
             for k, y0 in enumerate((-6.0, 0.0, 6.0))]
    path = "M0 0 C 20 40 40 -40 60 0 L 70 40 C 90 -20 110 60 130 0 L 140 -40"
    items = [{"type": "application", "stroke": "bands", "path": path, "joint": joint,
              "width": 15} for joint in ("round", "mitre", "bevel")]
    return {"skeletal": 1, "canvas": {"width": 200, "height": 120},
            "strokes": {"bands": {"backbone": [[0, 0], [100, 0]], "thickness": 20,
                                  "flesh": flesh}},
            "items": items}


def _plain_document() -> dict:
    t = np.linspace(0, 2 * np.pi, 1500, endpoint=False)
    rng = np.random.default_rng(0)
    r = 40 + rng.normal(0, 0.05, t.size)
    circle = "M" + " L".join(f"{50 + a:.4f} {50 + b:.4f}"
                             for a, b in zip(r * np.cos(t), r * np.sin(t), strict=True)) + " Z"
    corners = "M0 0 L 30 0 L 30 30 L 0 30 Z"
    return {"skeletal": 1, "canvas": {"width": 120, "height": 120},
            "items": [{"type": "path", "d": circle, "fill": "#36c"},
                      {"type": "path", "d": _wavy(60, 1.0), "fill": "#3a6"},
                      {"type": "path", "d": corners, "fill": "none", "stroke": "#000"}]}


def warm(group: str) -> None:
    """Run the group's workload (numba must be importable)."""
    import numba  # noqa: F401  (loaded first: the compiled loops are used from then on)

    import skeletal
    from skeletal.api import render_bytes

    if group == "bend":
        from dataclasses import replace

        from skeletal.deform.apply import apply

        doc = skeletal.load(_bent_document())
        doc.picture()
        for item in doc.items:  # flesh mapped directly to cubics, refinement per round
            apply(replace(item, curves=True))
        from skeletal.deform.bend import prepare
        from skeletal.deform.bend_jit import bend_jit

        bp = prepare(np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]]), None, "mitre", 4.0)
        bend_jit(bp, np.linspace(-1, 21, 9), np.zeros(9), parallel=True)  # the threaded twin
    elif group == "write":
        picture = skeletal.load(_plain_document()).picture()
        render_bytes(picture, ".svg")
        render_bytes(picture, ".json")
        skeletal.load(ROOT / "examples" / "image_flesh.json").picture()  # the image mesh
    else:
        raise SystemExit(f"unknown group {group!r}: one of {', '.join(GROUPS)}")


def warm_all() -> float:
    """Run every group in its own process, side by side; the seconds it took."""
    start = time.perf_counter()
    procs = [subprocess.Popen([sys.executable, "-m", "tests.warm_cache", group], cwd=ROOT,
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
             for group in GROUPS]
    for group, proc in zip(GROUPS, procs, strict=True):
        try:
            _, err = proc.communicate(timeout=TIMEOUT)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()
            print(f"warm_cache: group {group} took over {TIMEOUT} s", file=sys.stderr)
            continue
        if proc.returncode:
            print(f"warm_cache: group {group} failed:\n{err.decode()[-2000:]}", file=sys.stderr)
    return time.perf_counter() - start


if __name__ == "__main__":
    warm(sys.argv[1])
