"""One numba compile of each cached kernel across the pytest-xdist workers (private; tests/conftest.py).

On a cold cache two workers that reach the same ``@njit(cache=True)`` kernel both compile it (the
sphere checker, the search: minutes each), although the second could load what the first writes to
the on-disk cache. Here :meth:`numba.core.dispatcher.Dispatcher.compile` takes, for a dispatcher whose
cache is on disk, an exclusive ``flock`` named for its function (``module.qualname``) in a folder
the workers share: the second worker waits for the first one's compile and then loads it from the
cache (``compile`` looks there first). What is compiled, and how, is numba's own.

No deadlock: numba's in-process compiler lock is taken first (one thread of a process compiles at a
time, and the kernels that process holds are counted, so a nested or recursive compile of one it
holds does not wait for itself), and across processes a compile waits only for a function it calls,
never for one of its callers (the call graph has no cycle). A lock dies with its process.
"""

from __future__ import annotations

import fcntl
import functools
import hashlib
import os
import tempfile
from pathlib import Path

_HELD: dict[str, int] = {}  # key -> depth, in this process (under numba's compiler lock)


def _folder(root: Path) -> Path:
    """The lock folder of this checkout and numba cache: workers of one run share it, other runs do not."""
    tag = f"{root.resolve()}|{os.environ.get('NUMBA_CACHE_DIR', '')}"
    folder = (
        Path(tempfile.gettempdir()) / f"manip-compile-locks-{os.getuid()}" / hashlib.sha1(tag.encode()).hexdigest()[:16]
    )
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def install(root: Path) -> None:
    """Wrap numba's ``Dispatcher.compile`` (idempotent; nothing when numba is not installed)."""
    try:
        from numba.core import dispatcher
        from numba.core.caching import NullCache
        from numba.core.compiler_lock import global_compiler_lock
    except ImportError:  # pragma: no cover - numba is a dependency
        return
    original = dispatcher.Dispatcher.compile
    if getattr(original, "_manip_compile_lock", False):
        return
    folder = _folder(root)

    @functools.wraps(original)
    def compile(self, sig):
        if isinstance(getattr(self, "_cache", None), NullCache) or not hasattr(self, "py_func"):
            return original(self, sig)  # nothing on disk to share: compile as numba does
        key = f"{self.py_func.__module__}.{self.py_func.__qualname__}"
        with global_compiler_lock:
            if _HELD.get(key):
                _HELD[key] += 1
                try:
                    return original(self, sig)
                finally:
                    _HELD[key] -= 1
            path = folder / (hashlib.sha1(key.encode()).hexdigest()[:20] + ".lock")
            with open(path, "a") as fh:
                fcntl.flock(fh, fcntl.LOCK_EX)
                _HELD[key] = 1
                try:
                    return original(self, sig)
                finally:
                    _HELD[key] = 0
                    fcntl.flock(fh, fcntl.LOCK_UN)

    compile._manip_compile_lock = True  # type: ignore[attr-defined]
    dispatcher.Dispatcher.compile = compile  # type: ignore[method-assign]
