"""Number formatting benchmark: SVG path numbers and geometry JSON.

Coordinates in -1000..1000 written with 3 decimals (the SVG writer's rounding
at tolerance 0.05), at two sizes: 25,000 numbers (what ``bench_pipeline``'s
SVG writes, in three calls of about 8,400) and 1,000,000. Written by the bulk
formatter (its compiled writer, used whenever numba is loaded, and its numpy
writer), by the same rule one number at a time in Python, and, as the baseline
of the same run, one numpy pass over them (``np.rint(v * 1000)``). Geometry
JSON: the same coordinates as points written by orjson from the array, and by
``json.dumps`` of lists. Times are CPU times (less disturbed by other load than
wall times), best of a few repeats; the last lines are Markdown rows for
``docs/performance.md``.

Run as ``python bench/bench_format.py``.
"""

from __future__ import annotations

import json
import os
import time

import numpy as np
import orjson

from skeletal.render import numbers
from skeletal.render.numbers import _format_python, format_numbers


def cpu(fn, repeats=5, calls=1) -> float:
    """Best CPU time of ``calls`` calls of ``fn``, per call."""
    out = float("inf")
    for _ in range(repeats):
        t = time.thread_time()
        for _ in range(calls):
            fn()
        out = min(out, (time.thread_time() - t) / calls)
    return out


def rows_for(v: np.ndarray) -> dict[str, float]:
    n = len(v)
    calls = max(1, 200_000 // n)
    pts = v.reshape(-1, 2)
    rows = {"np.rint(v * 1000) (baseline)": cpu(lambda: np.rint(v * 1000.0), 7, calls)}
    if numbers._compiled() is not None:
        format_numbers(v[:10], 3)  # load the compiled writer outside the timing
        rows["SVG numbers, compiled (format_numbers)"] = cpu(lambda: format_numbers(v, 3), 7,
                                                             calls)
    compiled, numbers._compiled = numbers._compiled, lambda: None  # numpy only
    rows["SVG numbers, numpy (format_numbers)"] = cpu(lambda: format_numbers(v, 3), 3, calls)
    numbers._compiled = compiled
    rows["SVG numbers, one at a time in Python"] = cpu(
        lambda: _format_python(v, 3, None, None), 1, max(1, calls // 10))
    rows["geometry JSON, orjson from the array"] = cpu(
        lambda: orjson.dumps({"points": pts}, option=orjson.OPT_SERIALIZE_NUMPY), 5, calls)
    rows["geometry JSON, json.dumps of lists"] = cpu(
        lambda: json.dumps({"points": pts.tolist()}), 1, max(1, calls // 10))
    return rows


def main():
    print(f"load: {os.getloadavg()[0]:.1f} (1-minute average, {os.cpu_count()} cores)")
    table = []
    for n in (25_000, 1_000_000):
        v = np.random.default_rng(0).uniform(-1000, 1000, n)
        rows = rows_for(v)
        base = rows["np.rint(v * 1000) (baseline)"]
        print(f"Formatting {n:,} numbers (CPU time):")
        for name, t in rows.items():
            print(f"  {name:40s} {t * 1e3:9.3f} ms  {n / t / 1e6:7.1f} M numbers/s"
                  f"  {t / base:6.1f}x baseline")
            table.append(f"| {n:,} | {name} | {t * 1e3:.3f} ms | {n / t / 1e6:.1f} M/s "
                         f"| {t / base:.1f} |")
    print("| numbers | writer | CPU time | numbers/s | × baseline |")
    print("|---|---|---|---|---|")
    print("\n".join(table))


if __name__ == "__main__":
    main()
