"""Bounded BLAS threads for products too small for a thread pool (private).

numpy hands a float32 product such as the IK seed ranking's [16 x 13] @ [13 x 4096] to OpenBLAS,
which splits it across every core. Such a product takes tens of microseconds; beside other busy
processes each split waits for a core to come free, and the batch IK that ranks 2000 targets by 125
of them once fell from 50,000 to 4,500 targets/s (1,000-1,500 beside two busy processes).
:func:`single_threaded` runs a block with BLAS on the calling thread alone (threadpoolctl); entering
and leaving costs about 20-50 us (two calls into OpenBLAS), so it wraps a whole batch, never one
small product.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from threadpoolctl import ThreadpoolController

_lock = threading.Lock()
_state: dict[str, Any] = {"controller": None, "depth": 0, "limiter": None}


@contextmanager
def single_threaded() -> Iterator[None]:
    """Run the block with BLAS limited to one thread, restoring the previous limits after it. Nested
    and concurrent blocks (a Dask worker's threads) share one limit: the first to enter sets it, the
    last to leave restores the limits as they were before the first, whichever thread that is."""
    with _lock:
        if _state["depth"] == 0:
            if _state["controller"] is None:  # finds the loaded BLAS libraries once (a few ms)
                _state["controller"] = ThreadpoolController()
            _take_control()
            _state["limiter"] = _state["controller"].limit(limits=1, user_api="blas")
        _state["depth"] += 1
    try:
        yield
    finally:
        with _lock:
            _state["depth"] -= 1
            if _state["depth"] == 0:
                _take_control()
                _state["limiter"].restore_original_limits()
                _state["limiter"] = None
                _take_control()  # and hand it back: any thread may set limits again


def _take_control() -> None:
    """Let this thread set the limits: OpenBLAS without OpenMP has one process-wide thread pool, and
    threadpoolctl lets only one thread at a time (the first that set a limit) change it, silently
    ignoring the others; the block's last thread out may not be its first in."""
    for lib in _state["controller"].lib_controllers:
        clear = getattr(type(lib), "clear_controlling_thread", None)
        if clear is not None:
            clear(force=True)


__all__ = ["single_threaded"]
