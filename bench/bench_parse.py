"""Path-data parsing benchmark: bulk reader vs the command-by-command reader.

Two path strings of 600,000 coordinates each: one long absolute ``C`` run
(generated output) and Inkscape-style relative ``c`` commands, each command
written out. Prints, from one run, the bulk reader (``parse_path``; with its compiled
number reader when numba is installed, and with its numpy one), the
command-by-command reader (``parse_path_scanned``) and a baseline of Python
reading the same numbers with ``float`` from a whitespace-split string (no
grammar, no geometry). Times are the best of a few repeats.

Run as ``python bench/bench_parse.py``.
"""

from __future__ import annotations

import numpy as np
from bench_bend import best

from skeletal.geometry import svgpath_tokens
from skeletal.geometry.svgpath import parse_path
from skeletal.geometry.svgpath_scan import parse_path_scanned


def sample_paths(n=600_000):
    rng = np.random.default_rng(0)
    v = rng.uniform(-500, 500, n)
    absolute = f"M{v[0]:.3f} {v[1]:.3f}C" + " ".join(f"{x:.3f}" for x in v[2:n - (n - 2) % 6])
    rel = v.reshape(-1, 6) / 10
    relative = "m0,0 " + " ".join(
        f"c {a:.2f},{b:.2f} {c:.2f},{d:.2f} {e:.2f},{f:.2f}" for a, b, c, d, e, f in rel) + " z"
    return {"absolute C run": absolute, "relative c commands": relative}


def main():
    for name, d in sample_paths().items():
        numbers = " ".join(d.replace(",", " ").translate(str.maketrans("MmCcz", "     ")).split())
        count = len(numbers.split())
        t_float = best(lambda numbers=numbers: [float(x) for x in numbers.split()], 3)
        rows = [("float() over split numbers (baseline)", t_float)]
        if svgpath_tokens._compiled() is not None:
            one = np.ones(1, np.int64)  # load the compiled reader outside the timing
            svgpath_tokens._compiled()(np.frombuffer(b"1", np.uint8), one - 1, one)
            rows.append(("parse_path (bulk, compiled numbers)", best(lambda d=d: parse_path(d), 5)))
        compiled, svgpath_tokens._compiled = svgpath_tokens._compiled, lambda: None  # numpy only
        rows.append(("parse_path (bulk, numpy)", best(lambda d=d: parse_path(d), 3)))
        svgpath_tokens._compiled = compiled
        rows.append(("parse_path_scanned (command by command)",
                     best(lambda d=d: parse_path_scanned(d), 1)))
        print(f"Path data, {name}: {count:,} coordinates, {len(d) / 1e6:.1f} MB")
        for label, t in rows:
            print(f"  {label:40s} {t * 1e3:8.1f} ms  {count / t / 1e6:6.2f} M coords/s"
                  f"  {t / t_float:5.2f}x baseline")


if __name__ == "__main__":
    main()
