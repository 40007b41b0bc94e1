"""Chunked batch work, in process or on a Dask cluster (the ``client=`` of the batch functions).

A job is a list of chunks and a module-level function ``fn(chunk)``: without a client the chunks run
here one after the other; with a ``dask.distributed.Client`` (or a scheduler address, or ``"local"``
for a loopback LocalCluster of this machine's cores) they are mapped over the cluster's workers.
Either way the results come back in chunk order, a tqdm bar advances per finished chunk, and the
chunking and each chunk's seed do not depend on the executor, so the results are equal. A worker lost
mid-run has its chunks run again elsewhere (Dask reschedules them; ``retries`` covers errors raised
inside a task).

Dask is an optional dependency (the ``cluster`` extra), imported only when a client is given.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from tqdm import tqdm

from ..errors import ArgumentTypeError, MissingDependency

#: the target duration of one chunk [s]: long enough that Dask's per-task overhead (~1 ms) is small,
#: short enough that a lost worker costs little and the bar moves
CHUNK_SECONDS = 1.0


def chunk_bounds(n: int, size: int) -> list[tuple[int, int]]:
    """[(start, stop)] splitting range(n) into pieces of ``size`` (the last one shorter)."""
    size = max(1, int(size))
    return [(a, min(a + size, n)) for a in range(0, n, size)]


def chunk_seed(seed: int | None, k: int) -> int | None:
    """The seed of chunk k of a job seeded with ``seed`` (None stays None: fresh entropy)."""
    return None if seed is None else int(seed) * 1_000_003 + 7919 * k


def _dask():
    try:
        import distributed
    except ImportError:  # pragma: no cover - an optional dependency
        raise MissingDependency(
            "running on a cluster needs Dask: pip install 'manip[cluster]' (dask[distributed])", package="distributed"
        ) from None
    return distributed


@contextlib.contextmanager
def connect(client: Any) -> Iterator[Any]:
    """A Client for ``client``: a Client as given, a scheduler address (``tcp://host:8786``), or
    ``"local"`` (a LocalCluster on 127.0.0.1 with one single-threaded worker process per core and no
    dashboard, closed afterwards)."""
    distributed = _dask()
    if isinstance(client, distributed.Client):
        yield client
        return
    if not isinstance(client, str):
        expected = "a dask.distributed.Client, a scheduler address or 'local'"
        raise ArgumentTypeError("client", expected, type(client).__name__)
    if client == "local":
        with local_cluster() as cluster, distributed.Client(cluster) as c:
            yield c
        return
    with distributed.Client(client) as c:
        yield c


def local_cluster(n_workers: int | None = None) -> Any:
    """A LocalCluster bound to 127.0.0.1 (scheduler, workers and no dashboard: Dask's default dashboard
    listens on 0.0.0.0:8787), one single-threaded worker process per core, started without Dask's
    default ``MALLOC_TRIM_THRESHOLD_=65536`` (see :func:`worker_setup`)."""
    distributed = _dask()
    import dask

    n = n_workers or max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1)
    environ = {"OMP_NUM_THREADS": 1, "MKL_NUM_THREADS": 1, "OPENBLAS_NUM_THREADS": 1}
    with dask.config.set({"distributed.nanny.pre-spawn-environ": environ}):
        # no dashboard; the scheduler's small HTTP server (health, metrics) on a free loopback port
        http = {"dashboard": False, "dashboard_address": "127.0.0.1:0"}
        return distributed.LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                                        dashboard_address=None, silence_logs=40, scheduler_kwargs=http)  # fmt: skip


_SETUP: list[bool] = []


def worker_setup() -> None:
    """Once per process, before a chunk runs: undo Dask's default ``MALLOC_TRIM_THRESHOLD_=65536``
    for its worker processes, which has glibc hand every freed array above 64 KiB back to the OS and
    measured here to halve batch IK's speed (the chunk functions call this on any cluster)."""
    if _SETUP:
        return
    _SETUP.append(True)
    if os.environ.get("MALLOC_TRIM_THRESHOLD_") and sys.platform.startswith("linux"):
        try:
            ctypes.CDLL("libc.so.6").mallopt(-1, 256 * 2**20)  # M_TRIM_THRESHOLD = -1: trim above 256 MiB
        except (OSError, AttributeError):  # pragma: no cover - not glibc
            pass


def run(fn: Callable[[Any], Any], chunks: Sequence[Any], client: Any = None, desc: str = "",
        progress: bool | None = None, retries: int = 2) -> list[Any]:  # fmt: skip
    """``[fn(c) for c in chunks]``, in process (client None) or on a Dask cluster; see the module doc."""
    show = (len(chunks) > 1) if progress is None else progress
    bar = tqdm(total=len(chunks), desc=desc, unit="chunk", disable=None if show else True, leave=False)
    try:
        if client is None:
            out = []
            for c in chunks:
                out.append(fn(c))
                bar.update(1)
            return out
        distributed = _dask()
        with connect(client) as c:
            futures = c.map(fn, list(chunks), pure=False, retries=retries)
            for _ in distributed.as_completed(futures):
                bar.update(1)
            return c.gather(futures)
    finally:
        bar.close()


__all__ = ["run", "connect", "local_cluster", "worker_setup", "chunk_bounds", "chunk_seed", "CHUNK_SECONDS"]
