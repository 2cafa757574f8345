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
from contextlib import contextmanager
from dataclasses import replace

from skeletal.animate.frames import FrameJob, render_frame
from skeletal.errors import InputError

#: Seconds to wait for a scheduler before giving up.
CONNECT_TIMEOUT = 3.0


def render_serial(jobs: list[FrameJob]) -> Iterator[tuple[FrameJob, bytes]]:
    """Every job's bytes, in order, in this process."""
    for job in jobs:
        yield job, render_frame(job)


@contextmanager
def dask_client(workers: int | None = None, scheduler: str | None = None):
    """A ``distributed.Client``: on a new local cluster of ``workers`` processes (one
    thread each), or connected to ``scheduler``; closed (and the local cluster shut
    down) on exit. An unreachable scheduler raises ``InputError`` at ``--scheduler``
    after :data:`CONNECT_TIMEOUT` seconds."""
    try:
        import dask
        from distributed import Client, LocalCluster
    except ImportError:
        raise InputError("needs Dask: pip install 'skeletal[cluster]'",
                         "--scheduler" if scheduler else "--workers") from None

    with dask.config.set({"distributed.comm.timeouts.connect": f"{CONNECT_TIMEOUT}s",
                          "distributed.worker.daemon": False}):
        if scheduler is not None:
            try:
                client = Client(scheduler, timeout=CONNECT_TIMEOUT, set_as_default=False)
            except (OSError, TimeoutError, ValueError) as e:
                raise InputError(f"cannot reach the Dask scheduler at {scheduler!r}: "
                                 f"{' '.join(str(e).split()) or type(e).__name__}",
                                 "--scheduler") from None
            try:
                yield client
            finally:
                client.close()
            return
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None, worker_dashboard_address=None,
                               silence_logs=50)
        client = Client(cluster, set_as_default=False)
        try:
            yield client
        finally:
            client.close()
            cluster.close()


def ordered_map(client, fn: Callable, items: list, shared=None) -> Iterator:
    """``fn(shared, item)`` for every item, computed by the workers of ``client`` and
    yielded in the order of ``items``; ``shared`` (e.g. a document) is sent to the
    workers once. ``fn`` must be importable by the workers (a module-level function).
    Any batch of independent pieces (frames, glyphs) can be spread this way."""
    if not items:
        return
    common = client.scatter(shared, broadcast=True)
    futures = [client.submit(fn, common, item, pure=False) for item in items]
    try:
        for future in futures:
            yield future.result()
    finally:
        client.cancel(futures)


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
