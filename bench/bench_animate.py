"""Animation benchmark: frames of the owl model (gallery Fig. 20, animated) rendered
serially (the baseline), then on local Dask clusters of 1 and 2 worker processes.

The job — 96 PNG frames at scale 2 (24 fps over the 4 s timeline, 1240×600) —
is large enough for two workers to gain on two free cores: about 10 s of
frames against a few milliseconds of scheduling per frame. For each cluster
the bench reports, separately, the time to start it (worker processes
importing numpy, skia and the compiled kernel; measured until every worker
has drawn one warm-up frame) and the time for the frames alone, and checks
the bytes equal the serial ones. The last line is a ready-to-paste row for
``docs/performance.md``; the load average is printed because the machine may
be shared. ``--fps`` and ``--scale`` change the job.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

from skeletal.animate.cluster import render_on, render_serial
from skeletal.animate.frames import frame_jobs, load_animation
from skeletal.cluster import dask_client

DOC = Path(__file__).resolve().parents[1] / "examples/gallery/animations/fig20_owl_model.json"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--fps", type=float, default=24.0)
    parser.add_argument("--scale", type=float, default=2.0)
    args = parser.parse_args()
    animation = load_animation(DOC)
    jobs = frame_jobs(animation, fps=args.fps, scale=args.scale)
    load = ", ".join(f"{v:.1f}" for v in os.getloadavg())
    print(f"{len(jobs)} frames of {DOC.name} at scale {args.scale:g}, {os.cpu_count()} cores, "
          f"load average {load}")
    list(render_serial(jobs[:1]))  # load the compiled kernel once, as each worker does
    t0 = time.perf_counter()
    serial = [data for _, data in render_serial(jobs)]
    t_serial = time.perf_counter() - t0
    print(f"serial (baseline): {t_serial:6.2f} s  ({1000 * t_serial / len(jobs):.0f} ms/frame)")
    row = [f"load {os.getloadavg()[0]:.1f}", f"{t_serial:.2f} s"]
    for workers in (1, 2):
        t0 = time.perf_counter()
        with dask_client(workers=workers) as client:
            client.run(_warm, args.scale)  # every worker draws one frame before timing
            t_start = time.perf_counter() - t0
            t1 = time.perf_counter()
            frames = [data for _, data in render_on(client, jobs)]
            t_frames = time.perf_counter() - t1
        assert frames == serial, "frames differ from the serial run"
        plural = "s" if workers > 1 else " "
        print(f"dask, {workers} worker{plural}: cluster start {t_start:6.2f} s, frames "
              f"{t_frames:6.2f} s ({1000 * t_frames / len(jobs):.0f} ms/frame); speed-up "
              f"over serial {t_serial / t_frames:.2f}×")
        row += [f"{t_start:.1f} s", f"{t_frames:.2f} s ({t_serial / t_frames:.2f}×)"]
    print("| " + " | ".join(row) + " |")


def _warm(scale: float) -> None:
    list(render_serial(frame_jobs(load_animation(DOC), fps=1, scale=scale)[:1]))


if __name__ == "__main__":
    main()
