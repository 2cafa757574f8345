"""Tile-mode benchmark: library strokes along a long curve (about 20 backbones), in
stretch mode (the baseline, one copy) and in tile mode (hundreds of copies bent in
one kernel call).

Prints, from one run, the best of three wall times and the output vertices per
second of each, so the cost of tiling is read against the baseline measured on the
same (shared, noisy) machine.
"""

from __future__ import annotations

import os
import time

from skeletal import Application, apply, library

PATH = "M 0 0 C 2000 -1500 6000 1500 8000 0"
REPEAT = 3


def best(app: Application) -> tuple[float, int]:
    times, n = [], 0
    for _ in range(REPEAT):
        t0 = time.perf_counter()
        n = len(apply(app).coords)
        times.append(time.perf_counter() - t0)
    return min(times), n


def main() -> None:
    load = ", ".join(f"{v:.1f}" for v in os.getloadavg())
    print(f"{os.cpu_count()} cores, load average {load}; path about 8,700 units, width 20")
    apply(Application(library.load("rope"), "M 0 0 L 10 0"))  # load the kernel once
    for name in ("chain", "rope", "brick-border"):
        stroke = library.load(name)
        for mode in ("stretch", "tile"):
            t, n = best(Application(stroke, PATH, width=20, mode=mode))
            label = "baseline" if mode == "stretch" else "        "
            print(f"{name:13s} {mode:7s} {label} {1000 * t:7.0f} ms  {n:8,d} vertices  "
                  f"{n / t / 1e6:5.2f} M vertices/s")


if __name__ == "__main__":
    main()
