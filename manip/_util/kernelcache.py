"""numba's on-disk cache of a kernel module dropped when a module it compiles in has changed (private).

numba keys a function's cached machine code by its own file (time stamp and size) and its argument
types, not by the files of the compiled functions it calls, whose code it links in: after an edit of
``collision/_sphere_kernel.py`` alone, ``planning/_rrt_kernel.py`` would load a search that still
runs the old sphere check. :func:`drop_stale` keeps, beside the module's cache, a digest of the
modules it depends on and removes the module's cache files when the digest differs, so numba
compiles afresh. A cache folder that cannot be written is left as it is (numba then keeps its cache
in memory or elsewhere).
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path


def _digest(files: list[Path]) -> str:
    h = hashlib.sha256()
    for f in files:
        h.update(f.name.encode())
        h.update(f.read_bytes())
    return h.hexdigest()


def drop_stale(dispatcher, module_file: str, depends_on: list) -> bool:
    """Remove ``module_file``'s numba cache files when the source files of ``depends_on`` (compiled
    functions of other modules that it calls) changed since they were written; ``dispatcher`` is one of
    the module's ``@njit(cache=True)`` functions (it names the cache folder). Returns whether it
    removed them."""
    folder = getattr(getattr(dispatcher, "_cache", None), "_cache_path", None)
    if folder is None:  # pragma: no cover - caching off
        return False
    stem = Path(module_file).stem
    marker = Path(folder) / f"{stem}.depends"
    digest = _digest(sorted({Path(d.py_func.__code__.co_filename) for d in depends_on}))
    try:
        if marker.exists() and marker.read_text() == digest:
            return False
        for f in Path(folder).glob(f"{stem}.*.nb[ic]"):
            f.unlink(missing_ok=True)
        Path(folder).mkdir(parents=True, exist_ok=True)
        tmp = marker.with_name(f"{marker.name}.{os.getpid()}.tmp")
        tmp.write_text(digest)
        tmp.replace(marker)
    except OSError:  # a read-only install: nothing to keep current here
        return False
    return True
