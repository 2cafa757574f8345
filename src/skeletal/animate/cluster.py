"""Rendering frames serially or on a Dask cluster (DESIGN §7).

Both ways call :func:`~skeletal.animate.frames.render_frame` on the same
:class:`~skeletal.animate.frames.FrameJob` objects and hand the bytes back in
frame order, so the output does not depend on where frames were drawn. The
animation is sent to the cluster once (scattered), not with every frame.
A remote cluster's workers must have skeletal installed and see the files a
document names (images, SVG definitions) at the same paths.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import replace

from skeletal.animate.frames import FrameJob, render_frame
from skeletal.cluster import dask_client, ordered_map


def render_serial(jobs: list[FrameJob]) -> Iterator[tuple[FrameJob, bytes]]:
    """Every job's bytes, in order, in this process."""
    for job in jobs:
        yield job, render_frame(job)


def render_on(client, jobs: list[FrameJob]) -> Iterator[tuple[FrameJob, bytes]]:
    """Every job's bytes, in order, rendered by the workers of ``client``."""
    if not jobs:
        return
    light = [replace(job, animation=None) for job in jobs]  # the animation goes once
    results = ordered_map(client, _render_with, light, jobs[0].animation)
    yield from zip(jobs, results, strict=True)


def _render_with(animation, job: FrameJob) -> bytes:
    return render_frame(replace(job, animation=animation))


def render_frames(jobs: list[FrameJob], *, workers: int | None = None,
                  scheduler: str | None = None,
                  on_frame: Callable[[FrameJob, bytes], None] | None = None) -> None:
    """Render ``jobs`` (serially, or on Dask with ``workers`` / ``scheduler``) and hand
    each frame's bytes to ``on_frame`` in frame order."""
    def consume(results):
        for job, data in results:
            if on_frame is not None:
                on_frame(job, data)

    if workers is None and scheduler is None:
        consume(render_serial(jobs))
        return
    with dask_client(workers, scheduler) as client:
        consume(render_on(client, jobs))
