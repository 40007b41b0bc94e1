"""The per-thread cache of objects rebuilt from specs (a worker's Robots and Scenes).

A spec (:class:`~manip.robot.RobotSpec`, :class:`~manip.collision.SceneSpec`) is what travels to a
Dask worker in place of a live object; its ``build()`` asks :func:`built` for the object under the
spec's ``key`` (a hash of its content) and constructs it only the first time, so a worker thread
builds each robot once however many chunks it runs, and two specs of the same content share one
object. The cache is per thread: a Robot holds one ``pin.Data`` that every FK call writes, so two
threads of a worker (Dask runs several per worker by default, or a ``processes=False`` cluster's
workers) sharing one would compute each other's poses. This module knows nothing of what it stores:
the spec passes its own constructor in.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any, TypeVar

T = TypeVar("T")

#: at most this many objects are kept per thread (the oldest is dropped first)
MAX_BUILT = 8

_LOCAL = threading.local()  # .built: spec key -> the object built from it, in this thread


def built(key: str, build: Callable[[], T]) -> T:
    """The object kept under ``key`` in this thread, made by ``build()`` the first time (kept for the
    thread's life, at most :data:`MAX_BUILT` of them).

    Example:
        >>> built("example", lambda: [1, 2]) is built("example", lambda: [3])
        True
    """
    cache: dict[str, Any] | None = getattr(_LOCAL, "built", None)
    if cache is None:
        cache = _LOCAL.built = {}
    obj = cache.get(key)
    if obj is None:
        obj = build()
        if len(cache) >= MAX_BUILT:
            cache.pop(next(iter(cache)))
        cache[key] = obj
    return obj


__all__ = ["built", "MAX_BUILT"]
