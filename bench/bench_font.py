"""CJK font benchmark: where the time of a glyph goes, and glyphs on two Dask workers.

Uses ``build/cjk/node_modules/hanzi-writer-data`` (``make cjk-font`` fetches it)
or else the 20 characters of ``tests/data/hanzi`` (``--data DIR`` for another
copy); ``--count N`` characters
spread over the data (default 400). Prints, from one run, CPU per glyph for:
checking the glyph items (the document parser), the engine's rendering alone
(the baseline), and the whole outline (rendering, overlap union, fit, grid);
then the outlines serially and on a local Dask cluster of two workers, with
the cluster's start reported apart from the glyphs' time (the outlines are
checked to be the same). The load average is printed since the machine may
be shared; the last lines are ready-to-paste rows for ``docs/performance.md``.
Run as ``python bench/bench_font.py``.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

from skeletal.cluster import dask_client
from skeletal.font import parse_design
from skeletal.font.cjk import cjk_design, read_characters
from skeletal.font.glyphs import GlyphJob, glyph_picture, glyphs_on, static_glyphs

ROOT = Path(__file__).parent.parent
FULL = ROOT / "build" / "cjk" / "node_modules" / "hanzi-writer-data"
SMALL = ROOT / "tests" / "data" / "hanzi"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--count", type=int, default=400)
    parser.add_argument("--data", type=Path, help="a hanzi-writer-data folder")
    args = parser.parse_args()
    data = args.data or (FULL if FULL.is_dir() else SMALL)
    names = sorted(p.stem for p in data.glob("*.json") if len(p.stem) == 1)
    step = max(1, len(names) // args.count)
    raw = cjk_design(read_characters(data, "".join(names[::step][:args.count])))
    design = parse_design(raw, check_glyphs=False)
    glyphs = [g for g in design.glyphs if g.items_json]
    n = len(glyphs)
    print(f"{n} characters from {data}; load average {os.getloadavg()[0]:.1f}")
    static_glyphs(parse_design(cjk_design(read_characters(SMALL, "永")), check_glyphs=False))

    c = time.process_time()
    parse_design(raw)  # every glyph's items checked
    check = time.process_time() - c
    c = time.process_time()
    for g in glyphs:
        glyph_picture(design, g)
    render = time.process_time() - c
    design = parse_design(raw, check_glyphs=False)
    t, c = time.perf_counter(), time.process_time()
    serial = static_glyphs(design)
    wall, cpu = time.perf_counter() - t, time.process_time() - c
    print(f"checking glyph items: {1000 * check / n:.1f} ms CPU per glyph "
          f"({check / render:.1%} of the rendering)")
    print(f"engine rendering only (baseline): {1000 * render / n:.1f} ms CPU per glyph")
    print(f"whole outline, 1 process: {1000 * cpu / n:.1f} ms CPU per glyph "
          f"({cpu / render:.2f}x the rendering), {wall:.1f} s wall")

    t = time.perf_counter()
    with dask_client(workers=2) as client:
        client.run(_warm)
        start = time.perf_counter() - t
        t = time.perf_counter()
        parallel = glyphs_on(client, design, GlyphJob(design.default.name))
        two = time.perf_counter() - t
    assert parallel.keys() == serial.keys() and all(
        np.array_equal(a.ctrl, b.ctrl) for k in serial for a, b in zip(serial[k], parallel[k],
                                                                       strict=True))
    print(f"outlines on 2 Dask workers: cluster start {start:.1f} s, glyphs {two:.1f} s wall "
          f"({wall / two:.2f}x faster than 1 process)")
    load = f"{os.getloadavg()[0]:.1f}"
    print(f"| {n} glyphs, load {load} | {1000 * check / n:.1f} ms | {1000 * render / n:.1f} ms | "
          f"{1000 * cpu / n:.1f} ms ({cpu / render:.2f}×) |")
    print(f"| {n} glyphs, load {load} | {wall:.1f} s | {start:.1f} s | {two:.1f} s "
          f"({wall / two:.2f}×) |")


def _warm() -> None:
    static_glyphs(parse_design(cjk_design(read_characters(SMALL, "永")), check_glyphs=False))


if __name__ == "__main__":
    main()
