"""Cubic-fitting benchmark: the rings of a bent stroke fitted back to lines and cubics.

The picture is ``bench_bend``'s ~3,000-vertex curved flesh (three wavy bands)
bent along 20 Béziers with 10 corners; its rings are fitted at ``0.9·0.05``,
the tolerance ``picture_to_svg`` uses by default. Prints, from one run, the
fit time of the numpy passes and of the compiled ones (numba; the default
when installed), all rings at once with ``fit_picture_rings`` as
``picture_to_svg`` does and ring by ring with ``fit_ring``, beside a plain
numpy pass over the same points (``np.diff`` and the edge lengths), the
segment counts, and what a new process pays once to load the compiled
fitter from numba's cache. Times are the best of several repeats (the
machine is shared; ratios matter more than absolute figures).

Beside them, from the same run, the compiled fitter as it was before its
speed-ups (commit ``BEFORE``, exported with ``git archive`` into a
directory under the system's temporary one, compiled there once and timed in
a subprocess, alternately with the current one): its whole call, its stages
and its segment count. Skipped with a message where git or that commit is
missing.

Run as ``python bench/bench_fit.py``.
"""

from __future__ import annotations

import contextlib
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from bench_bend import best, flesh_3000, path_20_beziers_10_corners

from skeletal.deform.apply import apply
from skeletal.geometry import fit
from skeletal.geometry.path import CUBIC
from skeletal.geometry.svgpath import parse_path
from skeletal.model import Application

#: Run in a new process: the cost of importing numba and of the first compiled fit.
_LOAD = """
import time
import numpy as np
t0 = time.perf_counter()
import numba
t1 = time.perf_counter()
from skeletal.geometry import fit
fit.JIT_MIN_NUMBERS = 1
th = np.linspace(0, 6, 50)
fit.fit_ring(np.c_[np.cos(th), np.sin(th)] * 50, False, 0.05)
t2 = time.perf_counter()
print(t1 - t0, t2 - t1)
"""


#: The commit whose compiled fitter the current one is compared with.
BEFORE = "c4614ce"

#: Run in a new process on either source tree: ``fit._fit`` of the saved rings, best
#: CPU seconds of the whole call and of each compiled stage (the fitter runs on the
#: calling thread: its CPU time is the wall time of a quiet machine, and on a loaded
#: one it leaves out the waits for a core), and the segment count.
_TIMED = """
import sys, time, types
import numpy as np
from skeletal.geometry import fit, fit_jit
from skeletal.geometry.fit_jit import fit_rings
fit_jit.time = types.SimpleNamespace(perf_counter=time.thread_time)
data = np.load(sys.argv[1])
rings = [data[f"r{i}"] for i in range(int(data["count"]))]
closed = [bool(c) for c in data["closed"]]
tol, repeats = float(data["tolerance"]), int(sys.argv[2])
fit.JIT_MIN_NUMBERS = 1
out = fit._fit(rings, closed, tol, 35.0)
whole = np.inf
for _ in range(repeats):
    t = time.thread_time()
    fit._fit(rings, closed, tol, 35.0)
    whole = min(whole, time.thread_time() - t)
stages = {}
for _ in range(repeats):
    s = {}
    fit_rings(rings, closed, tol, 35.0, s)
    for k, v in s.items():
        stages[k] = min(stages.get(k, np.inf), v)
print(whole, sum(sp.segment_count for sp in out),
      " ".join(f"{k}={v}" for k, v in stages.items()))
"""


def export_before() -> Path | None:
    """The ``src`` tree of commit ``BEFORE``, exported once into a temporary directory
    (kept, with its numba cache, for later runs), or ``None`` where git cannot."""
    root = Path(__file__).resolve().parent.parent
    where = Path(tempfile.gettempdir()) / f"skeletal-bench-fit-{BEFORE}"
    if (where / "src" / "skeletal").is_dir():
        return where / "src"
    try:
        tar = subprocess.run(["git", "-C", str(root), "archive", BEFORE, "src"],
                             capture_output=True, check=True).stdout
        where.mkdir(parents=True, exist_ok=True)
        subprocess.run(["tar", "-x", "-C", str(where)], input=tar, check=True)
    except (OSError, subprocess.CalledProcessError):
        return None
    return where / "src"


def timed_tree(src: str, data: str, repeats: int) -> tuple[float, int, dict[str, float]]:
    """``(whole seconds, segments, stage seconds)`` of the fitter in the tree ``src``."""
    env = dict(os.environ, PYTHONPATH=src)
    out = subprocess.run([sys.executable, "-c", _TIMED, data, str(repeats)],
                         capture_output=True, text=True, env=env, check=True).stdout.split()
    stages = {k: float(v) for k, v in (item.split("=") for item in out[2:])}
    return float(out[0]), int(out[1]), stages


def before_and_now(rings, tolerance: float, rounds: int = 3, repeats: int = 40):
    """The fitter of ``BEFORE`` and the current one timed alternately in new processes
    (best of ``rounds × repeats`` calls each), or ``None`` without git."""
    old = export_before()
    if old is None:
        return None
    now = str(Path(__file__).resolve().parent.parent / "src")
    with tempfile.TemporaryDirectory() as tmp:
        data = os.path.join(tmp, "rings.npz")
        np.savez(data, count=len(rings), closed=[c for _, c in rings], tolerance=tolerance,
                 **{f"r{i}": p for i, (p, _) in enumerate(rings)})
        timed_tree(str(old), data, 1)  # compiles the old tree once (numba cache)
        best_of: dict[str, tuple[float, int, dict[str, float]]] = {}
        for _ in range(rounds):
            for name, src in (("before", str(old)), ("now", now)):
                whole, segments, stages = timed_tree(src, data, repeats)
                if name in best_of:
                    w, _, s = best_of[name]
                    whole = min(whole, w)
                    stages = {k: min(v, s[k]) for k, v in stages.items()}
                best_of[name] = (whole, segments, stages)
    return best_of


def print_before_and_now(figures) -> None:
    """Ready-to-paste rows: the fitter before and now, whole call and stages, segments."""
    if figures is None:
        print(f"(fitter of {BEFORE} not compared: git or that commit is missing)")
        return
    (w0, n0, s0), (w1, n1, s1) = figures["before"], figures["now"]
    print(f"| compiled fitter, same run, CPU time | {BEFORE} (before) | now | before / now |")
    print("|---|---|---|---|")
    print(f"| whole call (`fit._fit`, all rings) | {w0 * 1e3:.2f} ms | {w1 * 1e3:.2f} ms "
          f"| {w0 / w1:.2f}× |")
    for name in s0:
        print(f"| stage: {name} | {s0[name] * 1e3:.2f} ms | {s1[name] * 1e3:.2f} ms "
              f"| {s0[name] / s1[name]:.2f}× |")
    rest0, rest1 = w0 - sum(s0.values()), w1 - sum(s1.values())
    print(f"| Python around the compiled call | {rest0 * 1e3:.2f} ms | {rest1 * 1e3:.2f} ms | |")
    print(f"| segments | {n0:,} | {n1:,} | |")


@contextlib.contextmanager
def fitter(compiled: bool):
    """Every fit in the block by the compiled fitter, or by the numpy passes."""
    old, loops = fit.JIT_MIN_NUMBERS, fit._compiled
    fit.JIT_MIN_NUMBERS = 1 if compiled else 2**62
    if not compiled:
        fit._compiled = lambda: None
    try:
        yield
    finally:
        fit.JIT_MIN_NUMBERS, fit._compiled = old, loops


def timed(compiled: bool, fn, repeats: int) -> float:
    """Best time of ``fn`` with the compiled fitter or the numpy passes."""
    with fitter(compiled):
        fn()
        return best(fn, repeats)


def load_cost() -> tuple[float, float]:
    """``(numba import, first compiled fit)`` in seconds, in a new process."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    out = subprocess.run([sys.executable, "-c", _LOAD], capture_output=True, text=True,
                         env=env, check=True).stdout.split()
    return float(out[0]), float(out[1])


def stage_times(rings, tolerance: float, repeats: int = 30) -> dict[str, float]:
    """Best seconds of each stage inside the compiled call (ring preparation, fitting and
    splitting, merging), over ``repeats`` calls."""
    from skeletal.geometry.fit_jit import fit_rings

    points, closed = [p for p, _ in rings], [c for _, c in rings]
    best_of: dict[str, float] = {}
    for _ in range(repeats):
        stages: dict[str, float] = {}
        fit_rings(points, closed, tolerance, 35.0, stages)
        for name, t in stages.items():
            best_of[name] = min(best_of.get(name, np.inf), t)
    return best_of


def work(pic, tolerance: float) -> tuple[int, int]:
    """``(fits, point-rounds)`` of the numpy passes: cubics fitted (sampled estimates
    included) and points through a least-squares solve, summed over solves."""
    from skeletal.geometry import fit_cubic

    counts = [0, 0]
    solve, fits = fit_cubic._least_squares, fit_cubic._solve

    def counted_solve(qx, *args):
        counts[1] += len(qx)
        return solve(qx, *args)

    def counted_fits(pts, a, *args):
        counts[0] += len(a)
        return fits(pts, a, *args)

    fit_cubic._least_squares, fit_cubic._solve = counted_solve, counted_fits
    try:
        with fitter(False):
            fit.fit_picture_rings(pic, tolerance)
    finally:
        fit_cubic._least_squares, fit_cubic._solve = solve, fits
    return counts[0], counts[1]


def main():
    path = parse_path(path_20_beziers_10_corners())[0]
    pic = apply(Application(flesh_3000(), path, width=24.0, joint="round"))
    tolerance = 0.9 * 0.05
    rings = [(pic.ring(r), bool(pic.ring_closed[r])) for r in range(pic.ring_count)]
    vertices = sum(len(p) for p, _ in rings)

    def baseline():
        for p, _ in rings:
            d = np.diff(p, axis=0)
            np.hypot(d[:, 0], d[:, 1])

    def all_rings():
        return fit.fit_picture_rings(pic, tolerance)

    def each_ring():
        return [fit.fit_ring(p, c, tolerance) for p, c in rings]

    print(f"load: {os.getloadavg()[0]:.1f} (1-minute average, {os.cpu_count()} cores)")
    t_base = best(baseline, 50)
    numpy_path, compiled = False, True
    rows = {
        "fit_picture_rings, numpy passes": timed(numpy_path, all_rings, 9),
        "fit_ring ring by ring, numpy passes": timed(numpy_path, each_ring, 9),
    }
    if fit._compiled() is not None:
        rows["fit_picture_rings, compiled (default)"] = timed(compiled, all_rings, 30)
        rows["fit_ring ring by ring, compiled"] = timed(compiled, each_ring, 30)
    fitted = all_rings()
    kinds = np.concatenate([sp.kinds for sp in fitted])
    cubics = int(np.count_nonzero(kinds == CUBIC))
    print(f"Fitting {len(rings)} rings, {vertices:,} vertices of a bent stroke, "
          f"tolerance {tolerance:g}:")
    print(f"  {'np.diff + edge lengths (baseline)':40s} {t_base * 1e3:8.3f} ms")
    for name, t in rows.items():
        print(f"  {name:40s} {t * 1e3:8.2f} ms  {t / t_base:7.0f}x baseline")
    print(f"  segments: {len(kinds):,} ({cubics:,} cubics, {len(kinds) - cubics:,} lines), "
          f"{vertices / len(kinds):.1f} vertices per segment")
    print("| | time | × baseline |")
    print("|---|---|---|")
    print(f"| np.diff + edge lengths (baseline) | {t_base * 1e3:.3f} ms | 1 |")
    for name, t in rows.items():
        print(f"| {name} | {t * 1e3:.2f} ms | {t / t_base:.0f} |")
    if fit._compiled() is not None:
        ratio = rows["fit_picture_rings, numpy passes"] / rows[
            "fit_picture_rings, compiled (default)"]
        print(f"| compiled vs numpy, all rings | | {ratio:.1f}× faster |")
        numba_import, first_fit = load_cost()
        print(f"| new process: import numba | {numba_import * 1e3:.0f} ms | |")
        print(f"| new process: first compiled fit (cache load) | {first_fit * 1e3:.0f} ms | |")
        stages = stage_times(rings, tolerance)
        whole = rows["fit_picture_rings, compiled (default)"]
        stages["Python around the call"] = max(whole - sum(stages.values()), 0.0)
        print("| compiled stage | best time | share |")
        print("|---|---|---|")
        for name, t in stages.items():
            print(f"| {name} | {t * 1e3:.2f} ms | {t / whole:.0%} |")
    fits, rounds = work(pic, tolerance)
    print(f"| work | {fits:,} cubic fits, {rounds:,} point-rounds of least squares "
          f"({rounds / vertices:.1f} per input vertex) | |")
    if fit._compiled() is not None:
        print_before_and_now(before_and_now(rings, tolerance))


if __name__ == "__main__":
    main()
