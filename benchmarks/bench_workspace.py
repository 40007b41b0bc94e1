"""Reachability-map benchmark: the Panda at 0.05 m and 50 orientations, in process and on a
LocalCluster of 1 and of 2 workers (this machine's 2 cores).

    python benchmarks/bench_workspace.py [RESOLUTION]

Reports the wall time, the voxels solved and the cost per voxel and per IK target, the speed-up of
2 workers over 1 (target >= 1.7x) and whether the three maps are equal (they must be: the chunks and
their seeds do not depend on the executor). The workers are warmed up first (each builds the Panda
and its IK seed library once and loads the compiled IK kernel, as a long run would), so the figures are
those of the solving.
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np
from _harness import print_rows, write

from manip import Robot
from manip.distributed import runner as _parallel
from manip.workspace import reachability_map

ORIENTATIONS = 50


def _equal(a, b) -> bool:
    return all(
        np.array_equal(getattr(a, k), getattr(b, k), equal_nan=True)
        for k in ("reachability", "branches", "manipulability")
    )


def _unpin() -> None:
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, set(range(os.cpu_count() or 1)))


def _warm_up(spec) -> None:
    """On a worker: build the robot from its spec (the worker's cache, as a chunk does) and solve one
    batch large enough for the compiled IK kernel, so that numba and the seed library are loaded."""
    from manip import ik

    _parallel.worker_setup()
    robot = spec.build()
    Q = robot.random_q(np.random.default_rng(0), 2000)
    ik.solve_batch(robot, np.array([robot.fk(q) for q in Q]), progress=False)


def run(resolution: float = 0.05) -> list[dict]:
    import distributed

    panda = Robot.load("panda")
    pinned = os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else None
    t = time.perf_counter()
    here = reachability_map(panda, resolution=resolution, orientations=ORIENTATIONS, progress=False)
    t_here = time.perf_counter() - t
    voxels = len(here.reachability)
    rows = [
        {
            "name": f"Panda map {resolution:g} m x {ORIENTATIONS} orientations, in process (1 core)",
            "wall_s": round(t_here, 2),
            "voxels": voxels,
            "reachable_m3": round(here.reachable_volume, 3),
            "dexterous_m3": round(here.dexterous_volume, 3),
            "us_per_voxel": round(1e6 * t_here / voxels, 1),
        }
    ]
    times = {}
    for n in (1, 2):
        if pinned is not None:  # the harness pins this process to one core; the workers get them all
            os.sched_setaffinity(0, set(range(os.cpu_count() or 1)))
        try:
            with _parallel.local_cluster(n) as cluster, distributed.Client(cluster) as client:
                client.run(_unpin)  # a worker re-imports this script, and _harness pins it to core 0 again
                client.run(_warm_up, panda.spec())  # every worker: the Panda, its seed library, the IK kernel
                t = time.perf_counter()
                there = reachability_map(
                    panda, resolution=resolution, orientations=ORIENTATIONS, client=client, progress=False
                )
                times[n] = time.perf_counter() - t
        finally:
            if pinned is not None:
                os.sched_setaffinity(0, pinned)
        rows.append(
            {
                "name": f"Panda map on a LocalCluster of {n} worker(s)",
                "wall_s": round(times[n], 2),
                "equal_to_in_process": _equal(here, there),
            }
        )
    rows.append({"name": "speed-up of 2 workers over 1", "ratio": round(times[1] / times[2], 2)})
    return rows


if __name__ == "__main__":
    rows = run(float(sys.argv[1]) if len(sys.argv) > 1 else 0.05)
    print_rows("reachability maps", rows)
    print(write("workspace", rows))
