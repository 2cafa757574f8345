"""Bend-kernel and end-to-end benchmark (figures for docs/performance.md).

Prints, from one run: bend-kernel throughput (numpy and, when numba is
installed, compiled, beside the compiled loop as it was before its per-segment table,
timed in turn) for 1,000,000 points on a 200-segment polyline beside a
plain numpy affine transform of the same points; the naive normal-offset
method; framing a moved path (flattening and ``bend.prepare``, as the editor's drag
does every step), compiled beside the numpy passes; and end-to-end ``apply`` + SVG
for a ~3,000-vertex curved flesh along a path of 20 Béziers and 10 corners. Times are
the best of several repeats (the machine is shared; ratios matter more than absolute figures).
"""

from __future__ import annotations

import contextlib
import functools
import time

import numpy as np

import skeletal.deform.bend as bend_module
import skeletal.geometry.bezier as bezier_module
import skeletal.geometry.flatten as flatten_module
from skeletal.deform.apply import apply
from skeletal.deform.bend import bend, naive, prepare
from skeletal.deform.mapping import bend_path
from skeletal.geometry.path import Subpath
from skeletal.geometry.svgpath import parse_path
from skeletal.model import Application, PathShape, Stroke, Style
from skeletal.render.svg import picture_to_svg


def best(fn, repeats=7):
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def interleaved(fns, rounds):
    """Best time of each of ``fns`` (name → callable), the calls taken in turn, ``rounds``
    times: on a shared machine every variant sees the same load."""
    times = dict.fromkeys(fns, float("inf"))
    for _ in range(rounds):
        for name, fn in fns.items():
            t = time.perf_counter()
            fn()
            times[name] = min(times[name], time.perf_counter() - t)
    return times


def kernel_figures(n=1_000_000):
    rng = np.random.default_rng(0)
    heading = np.cumsum(rng.uniform(-1.2, 1.2, 200))
    steps = 10 * np.column_stack([np.cos(heading), np.sin(heading)])
    path = np.vstack([[0, 0], np.cumsum(steps, axis=0)])
    bp = prepare(path, None, "round", 4.0)
    X = rng.uniform(0, bp.length, n)
    Y = rng.uniform(-4, 4, n)
    pts = np.column_stack([X, Y])
    m = np.array([[0.8, -0.6], [0.6, 0.8]])
    rows = {"affine (numpy baseline)": best(lambda: pts @ m.T + 1.0),
            "bend, numpy": best(lambda: bend(bp, X, Y), 3),
            "naive normals, numpy": best(lambda: naive(bp, X, Y), 3)}
    before = {}
    try:
        import numba
        from bend_kernel_before import bend_before

        from skeletal.deform.bend_jit import bend_jit

        threads = numba.get_num_threads()
        fns = {}
        for parallel, label in ((False, "1 thread"), (True, f"{threads} threads (prange)")):
            bend_jit(bp, X[:10], Y[:10], parallel=parallel)  # compile outside the timing
            bend_before(bp, X[:10], Y[:10], parallel)
            assert bend_jit(bp, X, Y, parallel=parallel).tobytes() == \
                bend_before(bp, X, Y, parallel).tobytes()
            fns[f"bend, compiled before, {label}"] = \
                functools.partial(bend_before, bp, X, Y, parallel)
            fns[f"bend, compiled, {label}"] = \
                functools.partial(bend_jit, bp, X, Y, parallel=parallel)
            before[f"bend, compiled, {label}"] = f"bend, compiled before, {label}"
        rows.update(interleaved(fns, 11))
    except ImportError:
        pass
    base = rows["affine (numpy baseline)"]
    print(f"Bend kernel, {n:,} points on a 200-segment polyline (round joints):")
    for name, t in rows.items():
        print(f"  {name:40s} {t * 1e3:8.1f} ms  {n / t / 1e6:8.1f} M points/s"
              f"  {t / base:6.1f}x affine")
    print("| kernel | M points/s | time, x affine (numpy baseline) | x compiled before |")
    print("|---|---|---|---|")
    for name, t in rows.items():
        ratio = f"{rows[before[name]] / t:.2f}" if name in before else ""
        print(f"| {name} | {n / t / 1e6:.1f} | {t / base:.2f} | {ratio} |")


def flesh_3000():
    """A ~3,000-vertex curved flesh: wavy bands and round dots (definition 0..100 × -10..10)."""
    x = np.linspace(0, 100, 500)
    shapes = []
    for k, y0 in enumerate((-6.0, 0.0, 6.0)):
        top = np.column_stack([x, y0 - 2 + 1.5 * np.sin(x / 4 + k)])
        bot = np.column_stack([x[::-1], y0 + 2 + 1.5 * np.sin(x[::-1] / 5 + k)])
        shapes.append(PathShape((Subpath.polyline(np.vstack([top, bot]), closed=True),),
                                Style(fill=["#c33", "#3a6", "#36c"][k])))
    return Stroke.create([[0, 0], [100, 0]], shapes, thickness=20.0)


def path_20_beziers_10_corners():
    parts, x = ["M0 0"], 0.0
    rng = np.random.default_rng(1)
    for i in range(20):
        x += 60
        y1, y2, y3 = rng.uniform(-60, 60, 3)
        parts.append(f"C {x - 40} {y1} {x - 20} {y2} {x} {y3}")
        if i % 2 == 1:  # a straight leg starting at a corner
            parts.append(f"L {x + 10} {y3 + rng.choice([-40, 40])}")
            x += 10
    return " ".join(parts)


@contextlib.contextmanager
def numpy_framing():
    """Flattening and framing through their numpy passes."""
    modules = (flatten_module, bezier_module, bend_module)
    saved = [m._compiled for m in modules]
    for m in modules:
        m._compiled = lambda: None
    try:
        yield
    finally:
        for m, fn in zip(modules, saved, strict=True):
            m._compiled = fn


def moved_paths(d, count=16):
    """``d`` parsed ``count`` times, its 7th curve's end node moved a little each time
    (a drag: one node changes, the other segments stay)."""
    sp = parse_path(d)[0]
    out = []
    for k in range(count):
        ctrl = sp.ctrl.copy()
        ctrl[6, 2] += (0.3 * k, -0.2 * k)
        ctrl[7, 0] += (0.3 * k, -0.2 * k)
        out.append(Subpath(sp.start, sp.kinds, ctrl, sp.closed))
    return out


def framing_figures():
    stroke = flesh_3000()
    apps = [Application(stroke, sp, width=24.0, joint="round")
            for sp in moved_paths(path_20_beziers_10_corners())]
    bp = bend_path(apps[0])

    def frame_all():
        for app in apps:
            bend_path(app)

    with numpy_framing():
        t_numpy = best(frame_all, 15) / len(apps)
    try:
        import numba  # noqa: F401
        frame_all()  # load the compiled loops outside the timing
        t_jit = best(frame_all, 15) / len(apps)
    except ImportError:
        t_jit = None
    print(f"Framing a moved path (20 Béziers + 10 corners, {len(bp.points):,} vertices; "
          "flatten + end directions + prepare):")
    print(f"  numpy passes (baseline)  {t_numpy * 1e3:8.3f} ms")
    if t_jit is not None:
        print(f"  compiled                 {t_jit * 1e3:8.3f} ms   ({t_numpy / t_jit:.1f}x)")
    print("| framing a moved path | ms | x numpy (baseline) |")
    print("|---|---|---|")
    print(f"| numpy passes (baseline) | {t_numpy * 1e3:.3f} | 1.00 |")
    if t_jit is not None:
        print(f"| compiled | {t_jit * 1e3:.3f} | {t_numpy / t_jit:.1f} |")


def end_to_end():
    stroke = flesh_3000()
    d = path_20_beziers_10_corners()
    sp = parse_path(d)[0]
    vertices = len(stroke.flesh(0.05).coords)

    def run():
        pic = apply(Application(stroke, sp, width=24.0, joint="round"))
        return picture_to_svg(pic)

    def run_straight():
        pic = apply(Application(stroke, sp, width=24.0, joint="round"))
        return picture_to_svg(pic, fit=False)

    run()
    t = best(run, 9)
    t_straight = best(run_straight, 9)
    t_apply = best(lambda: apply(Application(stroke, sp, width=24.0, joint="round")), 9)
    pic = apply(Application(stroke, sp, width=24.0, joint="round"))
    print(f"End to end: {vertices:,}-vertex flesh along 20 Béziers + 10 corners "
          f"({len(pic.coords):,} output vertices):")
    print(f"  apply           {t_apply * 1e3:8.2f} ms")
    print(f"  apply + SVG     {t_straight * 1e3:8.2f} ms   (--no-fit: straight segments)")
    print(f"  apply + SVG     {t * 1e3:8.2f} ms   (cubics fitted back; paper, DECstation 5000:"
          " ~500 ms)")


if __name__ == "__main__":
    kernel_figures()
    framing_figures()
    end_to_end()
