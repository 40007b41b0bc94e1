"""A hang guard for tests whose failure mode is never returning (an exploding symbolic derivation, a
validator that walks a hostile input): no wall-clock assertion (speed lives in benchmarks/), only a
generous bound past which the call counts as hung."""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

import pytest


def within(seconds: float, fn: Callable[[], Any]) -> Any:
    """``fn()``'s result (or its exception, re-raised), failing the test if it has not returned after
    ``seconds``: the call then runs on in a daemon thread, which the interpreter drops at exit."""
    out: dict[str, Any] = {}

    def run() -> None:
        try:
            out["value"] = fn()
        except BaseException as e:  # re-raised in the caller's thread
            out["error"] = e

    worker = threading.Thread(target=run, daemon=True)
    worker.start()
    worker.join(seconds)
    if worker.is_alive():
        pytest.fail(f"still running after {seconds:g} s: hung")
    if "error" in out:
        raise out["error"]
    return out["value"]
