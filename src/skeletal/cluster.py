"""Batches of independent pieces of work on a Dask cluster, handed back in order.

Used for the frames of an animation and the glyphs of a font: a local
cluster of worker processes (``--workers N``) or an existing cluster
(``--scheduler ADDRESS``, e.g. one started with ``dask scheduler`` and
``dask worker``). What every piece shares is sent to the workers once.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager

from skeletal.errors import InputError

#: Seconds to wait for a scheduler before giving up.
CONNECT_TIMEOUT = 3.0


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
