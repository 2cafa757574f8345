"""CJK font benchmark: glyphs of hanzi-writer-data characters built serially and in
two processes, beside the engine's rendering alone (the baseline, same run).

Uses ``build/cjk/node_modules/hanzi-writer-data`` (``make cjk-font`` fetches it)
or else the 20 characters of ``tests/data/hanzi``; ``--count N`` characters
(default 400). Prints process CPU and wall times and the load average, since
the machine is shared. Run as ``python bench/bench_font.py``.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

from skeletal.font import parse_design
from skeletal.font.cjk import cjk_design, read_characters
from skeletal.font.glyphs import glyph_picture, static_glyphs

ROOT = Path(__file__).parent.parent
FULL = ROOT / "build" / "cjk" / "node_modules" / "hanzi-writer-data"
SMALL = ROOT / "tests" / "data" / "hanzi"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--count", type=int, default=400)
    args = parser.parse_args()
    data = FULL if FULL.is_dir() else SMALL
    names = sorted(p.stem for p in data.glob("*.json") if len(p.stem) == 1)
    step = max(1, len(names) // args.count)
    chars = "".join(names[::step][:args.count])
    design = parse_design(cjk_design(read_characters(data, chars)), check_glyphs=False)
    glyphs = [g for g in design.glyphs if g.items_json]
    print(f"{len(glyphs)} characters from {data}; load average {os.getloadavg()[0]:.1f}")
    t, c = time.perf_counter(), time.process_time()
    for g in glyphs:
        glyph_picture(design, g)
    base = time.perf_counter() - t, time.process_time() - c
    print(f"engine rendering only (baseline): {base[0]:.1f} s wall, {base[1]:.1f} s CPU, "
          f"{1000 * base[1] / len(glyphs):.1f} ms CPU per glyph")
    design = parse_design(cjk_design(read_characters(data, chars)), check_glyphs=False)
    t, c = time.perf_counter(), time.process_time()
    static_glyphs(design, workers=1)
    serial = time.perf_counter() - t, time.process_time() - c
    print(f"outlines, 1 process: {serial[0]:.1f} s wall, {serial[1]:.1f} s CPU, "
          f"{1000 * serial[1] / len(glyphs):.1f} ms CPU per glyph "
          f"({serial[1] / base[1]:.2f}x the rendering)")
    t = time.perf_counter()
    static_glyphs(design, workers=2)
    two = time.perf_counter() - t
    print(f"outlines, 2 processes: {two:.1f} s wall ({serial[0] / two:.2f}x faster than 1)")


if __name__ == "__main__":
    main()
