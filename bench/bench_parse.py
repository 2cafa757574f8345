"""Path-data parsing benchmark: the compiled reader, the bulk numpy reader and the
command-by-command reader.

Two path strings of 600,000 coordinates each (one long absolute ``C`` run, as
generated output writes it, and Inkscape-style relative ``c`` commands, each
command written out), and the size the pipeline reads: one of
``bench_pipeline``'s 1,000-vertex flesh bands (``M`` then ``L x y`` per vertex,
16 kB). Prints, from one run, ``parse_path`` with its compiled reader
(``geometry/svgpath_jit.read_path``, used whenever numba is loaded), the bulk
numpy reader with compiled and with numpy number conversion, the
command-by-command reader (``parse_path_scanned``) and a baseline of Python
reading the same numbers with ``float`` from a whitespace-split string (no
grammar, no geometry). Times are the best of a few repeats; the last lines are
Markdown rows for ``docs/performance.md``.

Run as ``python bench/bench_parse.py``.
"""

from __future__ import annotations

import os
from contextlib import contextmanager

import numpy as np
from bench_bend import best

from skeletal.geometry import svgpath, svgpath_tokens
from skeletal.geometry.svgpath import parse_path
from skeletal.geometry.svgpath_scan import parse_path_scanned


def sample_paths(n=600_000):
    rng = np.random.default_rng(0)
    v = rng.uniform(-500, 500, n)
    absolute = f"M{v[0]:.3f} {v[1]:.3f}C" + " ".join(f"{x:.3f}" for x in v[2:n - (n - 2) % 6])
    rel = v.reshape(-1, 6) / 10
    relative = "m0,0 " + " ".join(
        f"c {a:.2f},{b:.2f} {c:.2f},{d:.2f} {e:.2f},{f:.2f}" for a, b, c, d, e, f in rel) + " z"
    band = rng.uniform(-50, 50, (1000, 2)) + [[700, 0]]
    pipeline = "M" + " L".join(f"{x:.4f} {y:.4f}" for x, y in band) + " Z"
    return {"absolute C run": absolute, "relative c commands": relative,
            "one flesh band of bench_pipeline": pipeline}


@contextmanager
def without(*modules):
    """The modules' compiled loops switched off inside the block."""
    saved = [m._compiled for m in modules]
    for m in modules:
        m._compiled = lambda: None
    try:
        yield
    finally:
        for m, c in zip(modules, saved, strict=True):
            m._compiled = c


def timings(d: str, numbers: str) -> list[tuple[str, float]]:
    """``(reader, seconds per call)`` rows for path data ``d``, baseline first."""
    k = max(1, 2_000_000 // len(d))  # calls per timing: small data is read many times
    each = lambda fn: lambda: [fn() for _ in range(k)]  # noqa: E731
    rows = [("float() over split numbers (baseline)",
             best(each(lambda: [float(x) for x in numbers.split()]), 3) / k)]
    read = each(lambda: parse_path(d))
    if svgpath._compiled() is not None:
        parse_path(d)  # load the compiled loops outside the timing
        rows.append(("parse_path, compiled reader (numba loaded)", best(read, 5) / k))
        with without(svgpath):
            parse_path(d)
            rows.append(("bulk numpy reader, compiled numbers", best(read, 3) / k))
    with without(svgpath, svgpath_tokens):
        rows.append(("bulk numpy reader (no numba)", best(read, 3) / k))
    rows.append(("parse_path_scanned (command by command)",
                 best(each(lambda: parse_path_scanned(d)), 1) / k))
    return rows


def main():
    print(f"load: {os.getloadavg()[0]:.1f} (1-minute average, {os.cpu_count()} cores)")
    table = []
    for name, d in sample_paths().items():
        numbers = " ".join(d.replace(",", " ").translate(
            str.maketrans("MmCcLzZ", "       ")).split())
        count = len(numbers.split())
        rows = timings(d, numbers)
        base = rows[0][1]
        print(f"Path data, {name}: {count:,} coordinates, {len(d) / 1e3:,.0f} kB")
        for label, t in rows:
            print(f"  {label:44s} {t * 1e3:9.3f} ms  {count / t / 1e6:6.2f} M coords/s"
                  f"  {t / base:5.2f}x baseline")
            table.append(f"| {name} | {label} | {t * 1e3:.3f} ms | {count / t / 1e6:.1f} M/s "
                         f"| {t / base:.2f} |")
    print("| path data | reader | time | coordinates/s | × float() baseline |")
    print("|---|---|---|---|---|")
    print("\n".join(table))


if __name__ == "__main__":
    main()
