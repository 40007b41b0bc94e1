"""Point-cloud benchmark: adding 100,000 points to a scene, and the checks on the cloud.

    python benchmarks/bench_pointcloud.py

* First use, apart: numba's first call of the cells' kernel (compiled, or loaded from its cache).
* ``Scene.add_point_cloud`` of 100,000 points (radius = resolution = 1 cm, the defaults), each time on
  a fresh scene of the Panda with the cloud cache emptied (the scene's own construction not timed):
  a scan-like surface (the faces of a 1 m box), a depth image (a 400 x 250 camera looking at a table
  and a box, ``points_from_depth``) and the worst case, 100,000 points uniform in a 1 m cube (each
  point its own 20-odd cells). Wall time (median, p90) and the process's CPU time (median), the
  octree's cells.
* ``Scene.in_collision`` on the depth-image cloud beside the scene with no obstacle, and the sphere
  checker's ``free_batch`` (batches of 64, per configuration) on it, with its world's build time.
"""

from __future__ import annotations

import time
import warnings

import numpy as np
from _harness import print_rows, timeit, write

from manip import Robot
from manip.collision import Scene, pointcloud

N = 100_000


def clouds(rng) -> dict[str, np.ndarray]:
    P = rng.uniform(-0.5, 0.5, (N, 3))
    face = rng.integers(0, 3, N)
    P[np.arange(N), face] = np.sign(P[np.arange(N), face]) * 0.5
    surface = P + [1.2, 0.0, 0.5]
    volume = rng.uniform(-0.5, 0.5, (N, 3)) + [1.2, 0.0, 0.5]
    return {"surface of a 1 m box": surface, "depth image 400 x 250": depth_cloud(), "uniform in a 1 m cube": volume}


def depth_cloud() -> np.ndarray:
    """A camera 1.5 m above the floor looking down at a table top (z = 0.4) with a box on it."""
    H, W = 250, 400
    K = np.array([[300.0, 0, W / 2], [0, 300.0, H / 2], [0, 0, 1]])
    v, u = np.mgrid[0:H, 0:W]
    depth = np.full((H, W), 1.5 - 0.4)
    depth[(abs(u - W / 2) < 60) & (abs(v - H / 2) < 40)] = 1.5 - 0.7  # the box's top
    T = np.eye(4)
    T[:3, :3] = [[0, -1, 0], [-1, 0, 0], [0, 0, -1]]  # looking down (camera z = world -z)
    T[:3, 3] = [0.6, 0.0, 1.5]
    return pointcloud.points_from_depth(depth, K, T)


def add_times(robot, P, rounds: int = 7) -> dict:
    wall, cpu, cells = [], [], 0
    for _ in range(rounds):
        scene = Scene(robot, samples=0)
        pointcloud.clear_cache()
        t0, c0 = time.perf_counter(), time.process_time()
        ob = scene.add_point_cloud("cloud", P)
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
        cells = len(pointcloud.spheres(ob.points, *ob.size)[0])
    wall.sort()
    return {
        "manip": {"median": wall[len(wall) // 2], "p90": wall[int(0.9 * (len(wall) - 1))], "n": rounds},
        "cpu_s_median": round(sorted(cpu)[len(cpu) // 2], 3),
        "points": len(P),
        "cells": cells,
    }


def run() -> list[dict]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        robot = Robot.load("panda")
    rng = np.random.default_rng(0)
    t0 = time.perf_counter()
    pointcloud.cells(np.zeros((1, 3)), 0.01, 0.01)
    rows: list[dict] = [
        {"name": "first use (apart): the cells' kernel", "compile_or_load_s": round(time.perf_counter() - t0, 3)}
    ]
    sets = clouds(rng)
    for name, P in sets.items():
        rows.append({"name": f"add_point_cloud, {len(P):,} points: {name}", **add_times(robot, P)})
    scene, bare = Scene(robot, samples=0), Scene(robot, samples=0)
    scene.add_point_cloud("cloud", sets["depth image 400 x 250"])
    Q = robot.random_q(rng, 1000)
    i = {"k": 0}

    def check(s):
        i["k"] = (i["k"] + 1) % len(Q)
        return s.in_collision(Q[i["k"]])

    rows.append({"name": "in_collision, depth-image cloud", "manip": timeit(lambda: check(scene), n=2000, warmup=50)})
    rows.append({"name": "in_collision, no obstacle", "manip": timeit(lambda: check(bare), n=2000, warmup=50)})
    t0 = time.perf_counter()
    checker = scene.sphere_checker()
    checker.free_batch(Q[:1])
    world = time.perf_counter() - t0
    batches = [np.ascontiguousarray(Q[k : k + 64]) for k in range(0, 960, 64)]
    j = {"k": 0}

    def batch():
        j["k"] = (j["k"] + 1) % len(batches)
        return checker.free_batch(batches[j["k"]])

    t = timeit(batch, n=300, warmup=10)
    rows.append(
        {
            "name": "sphere free_batch per configuration, depth-image cloud",
            "manip": {k: (v / 64 if k != "n" else v) for k, v in t.items()},
            "world_s": round(world, 3),
            "free": f"{int(checker.free_batch(Q).sum())}/{len(Q)}",
        }
    )
    return rows


if __name__ == "__main__":
    rows = run()
    print_rows("point clouds", rows)
    print(write("pointcloud", rows))
