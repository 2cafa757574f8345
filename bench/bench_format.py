"""Number formatting benchmark: SVG path numbers and geometry JSON.

1,000,000 coordinates in -1000..1000 written with 3 decimals (the SVG
writer's rounding at tolerance 0.05) by the bulk formatter (its compiled
writer when numba is installed, and its numpy writer), by the same rule one
number at a time in Python, and, as the baseline of the same run,
one numpy pass over them (``np.rint(v * 1000)``). Geometry JSON: the same
coordinates as 500,000 points written by orjson from the array, and by
``json.dumps`` of lists.

Run as ``python bench/bench_format.py``.
"""

from __future__ import annotations

import json

import numpy as np
import orjson
from bench_bend import best

from skeletal.render import numbers
from skeletal.render.numbers import _format_python, format_numbers


def main(n=1_000_000):
    v = np.random.default_rng(0).uniform(-1000, 1000, n)
    pts = v.reshape(-1, 2)
    rows = {"np.rint(v * 1000) (baseline)": best(lambda: np.rint(v * 1000.0))}
    if numbers._compiled() is not None:
        format_numbers(v[:10], 3)  # load the compiled writer outside the timing
        rows["SVG numbers, compiled (format_numbers)"] = best(lambda: format_numbers(v, 3), 5)
    compiled, numbers._compiled = numbers._compiled, lambda: None  # numpy only
    rows["SVG numbers, numpy (format_numbers)"] = best(lambda: format_numbers(v, 3), 3)
    numbers._compiled = compiled
    rows.update({
        "SVG numbers, one at a time in Python": best(lambda: _format_python(v, 3, None, None),
                                                      1),
        "geometry JSON, orjson from the array": best(
            lambda: orjson.dumps({"points": pts}, option=orjson.OPT_SERIALIZE_NUMPY), 3),
        "geometry JSON, json.dumps of lists": best(lambda: json.dumps({"points": pts.tolist()}),
                                                   1),
    })
    base = rows["np.rint(v * 1000) (baseline)"]
    print(f"Formatting {n:,} numbers:")
    for name, t in rows.items():
        print(f"  {name:40s} {t * 1e3:8.1f} ms  {n / t / 1e6:7.1f} M numbers/s"
              f"  {t / base:6.1f}x baseline")


if __name__ == "__main__":
    main()
