"""Chunked batch work, in process or on a Dask cluster (the ``client=`` of the batch functions;
:mod:`.runner`), and the per-thread cache of objects rebuilt from specs on the workers (:mod:`.cache`)."""

from .cache import MAX_BUILT, built
from .runner import (
    CHUNK_SECONDS,
    CONNECT_TIMEOUT,
    check_client,
    chunk_bounds,
    chunk_seed,
    connect,
    local_cluster,
    run,
    seeded_chunks,
    worker_setup,
)

__all__ = [
    "run",
    "connect",
    "check_client",
    "CONNECT_TIMEOUT",
    "local_cluster",
    "worker_setup",
    "chunk_bounds",
    "chunk_seed",
    "seeded_chunks",
    "CHUNK_SECONDS",
    "built",
    "MAX_BUILT",
]
