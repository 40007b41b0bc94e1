"""BLAS threads benchmark: batch IK (2000 random reachable Puma 560 targets, the compiled kernel)
with numpy's BLAS at its default threads as shipped (the seed ranking's small float32 products
bounded to one thread, manip/_util/blas.py), the same with that bound removed (as before issue 27),
and with OPENBLAS_NUM_THREADS=1 for the whole process; each quiet and beside two busy processes
(pure-Python loops). Each configuration runs in a fresh child process on every core (this
benchmark does not pin itself to one, unlike the others: the thread pool is what it measures),
after a warm-up batch; the figure is the median of 3 batches.

    python benchmarks/bench_blas_threads.py

Target: as shipped, within 1.5x of OPENBLAS_NUM_THREADS=1, quiet and under load.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
CHILD = r"""
import os, sys, json, time, contextlib
os.sched_setaffinity(0, range(os.cpu_count()))
sys.path.insert(0, {root!r})
import numpy as np
from manip import Robot, ik
if {unbounded!r}:
    from manip.ik.numerical import batch, seeds
    batch.single_threaded = seeds.single_threaded = contextlib.nullcontext
robot = Robot.load("puma560")
rng = np.random.default_rng(0)
Ts = np.array([robot.fk(q) for q in robot.random_q(rng, {n})])
ik.solve_batch(robot, Ts, progress=False)  # warm-up: numba's machine code, the seed library
times = []
for _ in range(3):
    t0 = time.perf_counter()
    ik.solve_batch(robot, Ts, progress=False)
    times.append(time.perf_counter() - t0)
print(json.dumps({{"targets_per_s": {n} / sorted(times)[1]}}))
"""
CONFIGS = {
    "as shipped (default BLAS threads, ranking bounded)": ({}, False),
    "before issue 27 (default BLAS threads, unbounded)": ({}, True),
    "OPENBLAS_NUM_THREADS=1": ({"OPENBLAS_NUM_THREADS": "1"}, False),
}


def _env(extra: dict) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")}
    return {**env, **extra}


def _burners(n: int) -> list[subprocess.Popen]:
    code = "import os\nos.sched_setaffinity(0, range(os.cpu_count()))\nwhile True: pass"
    return [subprocess.Popen([sys.executable, "-c", code]) for _ in range(n)]


def measure(extra: dict, unbounded: bool, busy: int, n: int = 2000) -> float:
    """targets/s of one configuration in a child, beside ``busy`` busy processes."""
    burners = _burners(busy)
    try:
        code = CHILD.format(root=str(HERE.parent), unbounded=unbounded, n=n)
        out = subprocess.run([sys.executable, "-c", code], env=_env(extra), capture_output=True, text=True, check=True)
    finally:
        for p in burners:
            p.kill()
            p.wait()
    return json.loads(out.stdout.strip().splitlines()[-1])["targets_per_s"]


def run() -> list[dict]:
    rows = []
    for busy in (0, 2):
        for name, (extra, unbounded) in CONFIGS.items():
            rate = measure(extra, unbounded, busy)
            rows.append({"name": f"solve_batch puma560 2000, {name}, {busy} busy", "targets_per_s": round(rate)})
    return rows


if __name__ == "__main__":
    sys.path.insert(0, str(HERE))
    from _harness import print_rows, write  # after the children's code: its pinning is not theirs

    rows = run()
    print_rows("Batch IK and BLAS threads (median of 3 batches, targets/s)", rows)
    print(f"wrote {write('blas_threads', rows)}")
