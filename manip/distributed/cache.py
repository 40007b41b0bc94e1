"""The per-process cache of objects rebuilt from specs (a worker's Robots and Scenes).

A spec (:class:`~manip.robot.RobotSpec`, :class:`~manip.collision.SceneSpec`) is what travels to a
Dask worker in place of a live object; its ``build()`` asks :func:`built` for the object under the
spec's ``key`` (a hash of its content) and constructs it only the first time, so a worker builds each
robot once however many chunks it runs, and two specs of the same content share one object. This
module knows nothing of what it stores: the spec passes its own constructor in.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any, TypeVar

T = TypeVar("T")

#: at most this many objects are kept per process (the oldest is dropped first)
MAX_BUILT = 8

_BUILT: dict[str, Any] = {}  # spec key -> the object built from it, in this process
_LOCK = threading.Lock()  # a worker may run chunks on several threads


def built(key: str, build: Callable[[], T]) -> T:
    """The object kept under ``key`` in this process, made by ``build()`` the first time (kept for the
    process's life, at most :data:`MAX_BUILT` of them).

    Two threads asking for a new key at once may both build; the first one stored is kept and returned
    to both.

    Example:
        >>> built("example", lambda: [1, 2]) is built("example", lambda: [3])
        True
    """
    with _LOCK:
        obj = _BUILT.get(key)
    if obj is not None:
        return obj
    made = build()
    with _LOCK:
        if key not in _BUILT:
            if len(_BUILT) >= MAX_BUILT:
                _BUILT.pop(next(iter(_BUILT)))
            _BUILT[key] = made
        return _BUILT[key]


__all__ = ["built", "MAX_BUILT"]
