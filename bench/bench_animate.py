"""Animation benchmark: frames of the owl model (gallery Fig. 20, animated) rendered
serially, then on local Dask clusters of 1 and 2 worker processes.

Prints, from one run: the serial time per frame (the baseline), and for each
cluster the wall time for the same frames with and without starting the
cluster, and the speed-up over serial. Frames are PNG at scale 1; the
bytes are checked to equal the serial ones. The machine's cores are shared,
so the 2-worker speed-up is bounded by 2 and by the other work on the box.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

from skeletal.animate.cluster import render_on, render_serial
from skeletal.animate.frames import frame_jobs, load_animation
from skeletal.cluster import dask_client

DOC = Path(__file__).resolve().parents[1] / "examples/gallery/animations/fig20_owl_model.json"
FPS = 6  # 24 frames over the 4 s timeline


def main() -> None:
    animation = load_animation(DOC)
    jobs = frame_jobs(animation, fps=FPS)
    list(render_serial(jobs[:1]))  # load the compiled kernel once, as a worker does
    t0 = time.perf_counter()
    serial = [data for _, data in render_serial(jobs)]
    t_serial = time.perf_counter() - t0
    load = ", ".join(f"{v:.1f}" for v in os.getloadavg())
    print(f"{len(jobs)} frames of {DOC.name}, {os.cpu_count()} cores, load average {load}")
    print(f"serial (baseline): {t_serial:6.2f} s  ({1000 * t_serial / len(jobs):.0f} ms/frame)")
    for workers in (1, 2):
        t0 = time.perf_counter()
        with dask_client(workers=workers) as client:
            client.run(_warm)  # every worker loads the kernel before timing
            t1 = time.perf_counter()
            frames = [data for _, data in render_on(client, jobs)]
            t_frames = time.perf_counter() - t1
        t_all = time.perf_counter() - t0
        assert frames == serial, "frames differ from the serial run"
        print(f"dask, {workers} worker{'s' if workers > 1 else ' '}: {t_frames:6.2f} s frames, "
              f"{t_all:6.2f} s with cluster start; speed-up {t_serial / t_frames:.2f}× "
              f"({t_serial / t_all:.2f}× with start)")


def _warm() -> None:
    list(render_serial(frame_jobs(load_animation(DOC), fps=FPS)[:1]))


if __name__ == "__main__":
    main()
