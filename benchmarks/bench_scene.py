"""Scene building benchmark: N mixed obstacles added one by one to the Panda's scene (issue 29: linear time).

    python benchmarks/bench_scene.py

For N = 500, 1,000, 2,000 and 4,000 obstacles (boxes, spheres, cylinders and capsules in turn, the
boxes and cylinders turned at random) on a grid in front of the robot (spaced 5 cm, none touching its
base or each other), each row times, apart:

* ``add``: the N ``Scene.add_box`` / ``add_sphere`` / ``add_cylinder`` / ``add_capsule`` calls, as a user
  makes them (each validates the obstacle, builds its coal shape and decides its rule against the
  links fixed to the world); the poses are the user's data, made before the clock starts;
* ``first query``: the first ``in_collision`` after them, which assembles the GeometryModel, the pairs
  and the broadphase once (:mod:`manip.collision.assemble`);
* ``total``: both, the figure of the issue ("2,000 obstacles well under a second");
* ``in_collision``: a query after that (median over random configurations);
* the raw calls beneath (N <= 2,000): the same GeometryModel built with Pinocchio's own calls
  (``addGeometryObject`` per obstacle, every robot-obstacle pair added, one GeometryData, the same
  broadphase): what a plain assembly costs. ``addGeometryObject`` copies the model's N x N pair mapping
  at each call (~N^3 in all), which the scene's assembly avoids.

Before issue 29 every add rebuilt the scene: 100 took 1.7 s, 400 28 s, 2,000 did not finish in 10 min;
on 2026-12-18 (quiet), 2,000 spheres took 0.61 s to add and 0.82 s for the first query. Each row builds
its scene ``REPEAT`` times and reports the median of each figure (wall time and the process's CPU time).

What does not grow linearly is Pinocchio's: the GeometryModel's N x N pair mapping (written and read
once, 16 MB for 2,000 obstacles, 64 MB for 4,000). Pinocchio's pair data (the GeometryData: ~6 KB and
~3 us a checked pair, 32,000 pairs for 2,000 obstacles on the Panda) is the largest linear part.
"""

from __future__ import annotations

import time

import coal
import numpy as np
import pinocchio as pin
from _harness import print_rows, timeit, write

from manip import Robot
from manip.collision import Scene
from manip.spatial import transform

SIZES = (500, 1000, 2000, 4000)
RAW_UP_TO = 2000  # the plain assembly is ~N^3: 4,000 would take a minute
REPEAT = 3


def centres(n: int) -> np.ndarray:
    """n obstacle centres on a 5 cm grid in front of the Panda (x >= 0.3 m: clear of its base)."""
    side = int(np.ceil(n ** (1 / 3)))
    g = np.stack(np.meshgrid(*[np.arange(side)] * 3, indexing="ij"), -1).reshape(-1, 3)[:n]
    return np.array([0.3, -0.5, 0.05]) + 0.05 * g


def poses(n: int, rng) -> list[np.ndarray]:
    """The obstacles' poses: at :func:`centres`, turned at random (a rotation from a unit quaternion)."""
    out = []
    for c, q in zip(centres(n), rng.normal(size=(n, 4))):
        R = pin.Quaternion(*(q / np.linalg.norm(q))).toRotationMatrix()
        out.append(transform(R, c))
    return out


def add_all(s: Scene, T: list[np.ndarray]) -> None:
    """The obstacles added one by one, the four kinds in turn (each at most 2 cm across: none touch)."""
    for k, pose in enumerate(T):
        kind = k % 4
        if kind == 0:
            s.add_box(f"ob{k}", [0.02, 0.015, 0.01], pose)
        elif kind == 1:
            s.add_sphere(f"ob{k}", 0.01, pose)
        elif kind == 2:
            s.add_cylinder(f"ob{k}", 0.006, 0.015, pose)
        else:
            s.add_capsule(f"ob{k}", 0.005, 0.008, pose)


def clocks() -> tuple[float, float]:
    return time.perf_counter(), time.process_time()


def since(t: tuple[float, float]) -> dict:
    w, c = clocks()
    return {"wall_s": w - t[0], "cpu_s": c - t[1]}


def raw(robot, T: list[np.ndarray]) -> dict:
    """The same GeometryModel assembled with Pinocchio directly: the floor under the assembly."""
    s = Scene(robot, samples=0)
    base = s.geometry_model
    t = clocks()
    g = pin.GeometryModel()
    for obj in base.geometryObjects:
        g.addGeometryObject(obj)
    n = base.ngeoms
    for k, pose in enumerate(T):
        g.addGeometryObject(pin.GeometryObject(f"s{k}", 0, 0, pin.SE3(pose), coal.Sphere(0.01)))
    for p in base.collisionPairs:
        g.addCollisionPair(p)
    for i in range(n):
        if base.geometryObjects[i].parentJoint != 0:
            for k in range(len(T)):
                g.addCollisionPair(pin.CollisionPair(i, n + k))
    gdata = g.createData()
    pin.BroadPhaseManager_DynamicAABBTreeCollisionManager(robot.model, g, gdata)
    return _rounded(since(t))


def build(robot, T: list[np.ndarray]) -> tuple[Scene, dict, dict]:
    """One scene of the obstacles ``T``: (scene, add's clocks, the first query's clocks)."""
    s = Scene(robot, samples=0)
    s.in_collision(robot.home())  # the robot's own part assembled: not counted
    t = clocks()
    add_all(s, T)
    add = since(t)
    t = clocks()
    s.in_collision(robot.home())
    return s, add, since(t)


def _median(rows: list[dict]) -> dict:
    return _rounded({k: float(np.median([r[k] for r in rows])) for k in rows[0]})


def _rounded(d: dict) -> dict:
    return {k: round(v, 4) for k, v in d.items()}


def row(robot, n: int, rng) -> dict:
    T = poses(n, rng)
    runs = []
    for _ in range(REPEAT):
        s = None  # the last scene freed first (4,000 obstacles hold ~0.5 GB, most of it Pinocchio's pair data)
        s, *clock = build(robot, T)
        runs.append(clock)
    add, first = _median([r[0] for r in runs]), _median([r[1] for r in runs])
    total = _median([{k: r[0][k] + r[1][k] for k in r[0]} for r in runs])
    Q = robot.random_q(rng, 200)
    i = {"k": 0}

    def query():
        i["k"] = (i["k"] + 1) % len(Q)
        return s.in_collision(Q[i["k"]])

    out = {
        "name": f"{n} mixed obstacles added one by one",
        "add": add,
        "add_us_each_cpu": round(1e6 * add["cpu_s"] / n, 1),
        "first_query": first,
        "total": total,
        "manip": timeit(query, n=400, warmup=20),
        "checked_pairs": s.n_checked_pairs,
    }
    if n <= RAW_UP_TO:
        out["raw_assembly"] = raw(robot, T)
    return out


def run() -> list[dict]:
    robot = Robot.load("panda")
    rng = np.random.default_rng(0)
    return [row(robot, n, rng) for n in SIZES]


if __name__ == "__main__":
    rows = run()
    print_rows("scene building", rows)
    print(write("scene", rows))
