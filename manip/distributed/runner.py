"""Chunked batch work, in process or on a Dask cluster (the ``client=`` of the batch functions).

A job is a list of chunks, the live objects they share (a Robot, a Scene) and a module-level function
``fn(*objects, chunk)``. Without a client the chunks run here one after the other on the objects as
given. With a ``dask.distributed.Client`` (or a scheduler address, or ``"local"`` for a loopback
LocalCluster of this machine's cores) each object travels as its spec (``obj.spec()``: a DH table or
URDF text, see :class:`~manip.robot.RobotSpec`), is rebuilt once per worker thread
(:func:`manip.distributed.cache.built`) and the chunks are mapped over the workers. Either way the
results come back in chunk order, a tqdm bar advances per finished chunk, and the chunking and each
chunk's seed do not depend on the executor, so the results are equal. A worker lost mid-run has its
chunks run again elsewhere (Dask reschedules them; ``retries`` covers errors raised inside a task).

Dask is an optional dependency (the ``cluster`` extra), imported only when a client is given.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import re
import sys
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from tqdm import tqdm

from ..errors import ArgumentError, ArgumentTypeError, MissingDependency, ShapeError

#: the target duration of one chunk [s]: long enough that Dask's per-task overhead (~1 ms) is small,
#: short enough that a lost worker costs little and the bar moves
CHUNK_SECONDS = 1.0


def chunk_bounds(n: int, size: int) -> list[tuple[int, int]]:
    """[(start, stop)] splitting range(n) into pieces of ``size`` (the last one shorter)."""
    size = max(1, int(size))
    return [(a, min(a + size, n)) for a in range(0, n, size)]


SEED_RULE = "a seed: None or a whole number >= 0"  # manip._util.checks.SEED_INT_RULE (not imported: a sibling)


def chunk_seed(seed: int | None, k: int) -> int | None:
    """The seed of chunk k of a job seeded with ``seed`` (None stays None: fresh entropy; the callers
    checked it, ``manip._util.checks.seed``, which this layer does not import)."""
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int)):
        raise ShapeError("seed", SEED_RULE, value=seed)
    if seed is not None and seed < 0:
        raise ArgumentError(argument="seed", value=seed, expected=SEED_RULE)
    return None if seed is None else int(seed) * 1_000_003 + 7919 * k


def seeded_chunks(n: int, size: int, seed: int | None) -> list[tuple[int, int, int | None]]:
    """The one chunking rule of a seeded batch job, in process and on a cluster alike: [(start, stop,
    seed)] splitting range(n) into pieces of ``size`` (the last one shorter), chunk k seeded with
    :func:`chunk_seed` (seed, k).

    Example:
        >>> seeded_chunks(5, 2, 1)
        [(0, 2, 1000003), (2, 4, 1007922), (4, 5, 1015841)]
    """
    return [(a, b, chunk_seed(seed, k)) for k, (a, b) in enumerate(chunk_bounds(n, size))]


def _dask():
    try:
        import distributed
    except ImportError:  # pragma: no cover - an optional dependency
        raise MissingDependency(
            "running on a cluster needs Dask: pip install 'manip[cluster]' (dask[distributed])", package="distributed"
        ) from None
    return distributed


CLIENT_RULE = "a dask.distributed.Client, a scheduler address tcp://HOST:PORT, 'local' or None"
_ADDRESS = re.compile(r"tcp://(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9](?:[A-Za-z0-9.-]{0,252}[A-Za-z0-9])?):([0-9]{1,5})")
#: [s] how long :func:`connect` waits for a scheduler at an address to answer (Dask's own default is 30 s)
CONNECT_TIMEOUT = 5.0


def check_client(client: Any, name: str = "client") -> Any:
    """The one check of a ``client=`` argument, made by every batch function before any work and
    before Dask sees it: None (run here), ``"local"``, a ``dask.distributed.Client`` or a scheduler
    address ``tcp://HOST:PORT`` (port 1-65535), returned as given. Another string is an ArgumentError,
    another object an ArgumentTypeError. Dask is not imported: a Client can only exist once it is."""
    if client is None or (isinstance(client, str) and client == "local"):
        return client
    if isinstance(client, str):
        m = _ADDRESS.fullmatch(client)
        if m is None or not 1 <= int(m.group(2)) <= 65535:
            raise ArgumentError(argument=name, value=client, expected=CLIENT_RULE)
        return client
    cls = getattr(sys.modules.get("distributed"), "Client", None)
    if cls is None or not isinstance(client, cls):
        raise ArgumentTypeError(name, CLIENT_RULE, type(client).__name__, client)
    return client


@contextlib.contextmanager
def connect(client: Any) -> Iterator[Any]:
    """A Client for ``client`` (:func:`check_client`): a Client as given, a scheduler address
    (``tcp://host:8786``, refused naming it when no scheduler answers within :data:`CONNECT_TIMEOUT`),
    or ``"local"`` (a LocalCluster on 127.0.0.1 with one single-threaded worker process per core and
    no dashboard, closed afterwards)."""
    c, close = _open(client)
    try:
        yield c
    finally:
        close()


def _open(client: Any) -> tuple[Any, Callable[[], None]]:
    """(a Client, the function that closes what was opened for it) for ``client``, see :func:`connect`:
    called directly (not through contextlib), so that its errors name the public function called."""
    if check_client(client) is None:
        raise ArgumentTypeError("client", CLIENT_RULE.replace(" or None", ""), "NoneType", client)
    distributed = _dask()
    if isinstance(client, distributed.Client):
        return client, lambda: None
    if client == "local":
        cluster = local_cluster()
        c = distributed.Client(cluster)

        def close() -> None:
            c.close()
            cluster.close()

        return c, close
    try:
        c = distributed.Client(client, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError) as exc:  # no scheduler there (Dask's own message names no option)
        expected = f"a Dask scheduler answering within {CONNECT_TIMEOUT:g} s"
        raise ArgumentError(argument="client", value=client, expected=expected, got=type(exc).__name__) from None
    return c, c.close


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
        return distributed.LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            silence_logs=40,
            scheduler_kwargs=http,
        )


_SETUP: list[bool] = []


def worker_setup() -> None:
    """Once per process, before a chunk runs: undo Dask's default ``MALLOC_TRIM_THRESHOLD_=65536``
    for its worker processes, which has glibc hand every freed array above 64 KiB back to the OS and
    measured here to halve batch IK's speed (:func:`run` calls this before every chunk on a cluster)."""
    if _SETUP:
        return
    _SETUP.append(True)
    if os.environ.get("MALLOC_TRIM_THRESHOLD_") and sys.platform.startswith("linux"):
        try:
            ctypes.CDLL("libc.so.6").mallopt(-1, 256 * 2**20)  # M_TRIM_THRESHOLD = -1: trim above 256 MiB
        except (OSError, AttributeError):  # pragma: no cover - not glibc
            pass


def run(
    fn: Callable[..., Any],
    chunks: Sequence[Any],
    client: Any = None,
    desc: str = "",
    progress: bool | None = None,
    retries: int = 2,
    *,
    objects: Sequence[Any] = (),
) -> list[Any]:
    """``[fn(*objects, c) for c in chunks]``, in process (client None) or on a Dask cluster; see the module doc.

    Args:
        fn: a module-level function (a worker imports it by name) of the objects and one chunk.
        chunks: picklable pieces of the job, each run once (twice or more only when a worker is lost).
        client: a ``dask.distributed.Client``, a scheduler address or ``"local"``; None: in process.
        objects: the live objects every chunk shares (a Robot, a Scene; None entries stay None). In
            process ``fn`` gets them as they are. With a client each one's ``spec()`` (picklable, with
            a ``key`` and a ``build()`` that returns the object again) is made first, so a Robot
            without one (built from a bare ``pin.Model``) is refused with its RobotError before any
            cluster starts.
    """
    client = check_client(client)
    specs = None if client is None else tuple(None if o is None else o.spec() for o in objects)
    show = (len(chunks) > 1) if progress is None else progress
    bar = tqdm(total=len(chunks), desc=desc, unit="chunk", disable=None if show else True, leave=False)
    try:
        if specs is None:
            out = []
            for c in chunks:
                out.append(fn(*objects, c))
                bar.update(1)
            return out
        distributed = _dask()
        c, close = _open(client)
        try:
            futures = c.map(_remote, list(chunks), fn=fn, specs=specs, pure=False, retries=retries)
            for _ in distributed.as_completed(futures):
                bar.update(1)
            return c.gather(futures)
        finally:
            close()
    finally:
        bar.close()


def _remote(chunk: Any, fn: Callable[..., Any], specs: tuple[Any, ...]) -> Any:
    """One chunk on a worker: the process set up, the objects rebuilt from their specs (once per thread)."""
    worker_setup()
    return fn(*(None if s is None else s.build() for s in specs), chunk)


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
]
