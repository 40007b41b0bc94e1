"""tests/support/compile_lock: two processes that reach one cached numba kernel together compile it
once; the other loads it from the on-disk cache (what the xdist workers of `make test` do)."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

KERNEL = """
from numba import njit

@njit(cache=True)
def inner(x):
    s = 0.0
    for i in range(x.shape[0]):
        s += x[i] ** 2 + (x[i] * 3.0) % 7.0
    return s

@njit(cache=True)
def outer(x):
    return inner(x) + inner(x[::-1])
"""

RUN = """
import sys, time
from pathlib import Path
sys.path[:0] = [{root!r}, {here!r}]
from tests.support import compile_lock
compile_lock.install(Path({here!r}))
import numpy as np, toykernel
time.sleep({delay})
toykernel.outer(np.ones(3))
print(sum(toykernel.outer.stats.cache_misses.values()), sum(toykernel.outer.stats.cache_hits.values()))
"""


def test_two_processes_compile_a_cached_kernel_once(tmp_path):
    (tmp_path / "toykernel.py").write_text(KERNEL)
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), PYTHONPATH=str(ROOT))
    children = [
        subprocess.Popen(
            [sys.executable, "-c", textwrap.dedent(RUN.format(root=str(ROOT), here=str(tmp_path), delay=d))],
            stdout=subprocess.PIPE,
            text=True,
            env=env,
        )
        for d in (0.0, 0.2)
    ]
    counts = [tuple(int(n) for n in c.communicate(timeout=300)[0].split()) for c in children]
    assert sorted(counts) == [(0, 1), (1, 0)], counts  # one compiled (a miss), the other loaded it (a hit)
