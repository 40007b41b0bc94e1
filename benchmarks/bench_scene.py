"""Scene building benchmark: N obstacles added one by one to the Panda's scene (issue 29: linear time).

    python benchmarks/bench_scene.py

For N = 100, 1,000 and 2,000 spheres on a grid in front of the robot (spaced 5 cm, none touching its
base), each row times, apart:

* ``add``: the N ``Scene.add_sphere`` calls (each validates the obstacle and builds its coal shape);
* ``first query``: the first ``in_collision`` after them, which assembles the GeometryModel, the pairs
  and the broadphase once (:mod:`manip.collision.assemble`);
* ``in_collision``: a query after that (median over random configurations);
* the raw calls beneath: the same GeometryModel built with Pinocchio's own calls (``addGeometryObject``
  per obstacle, every robot-obstacle pair added, one GeometryData, the same broadphase): what a plain
  assembly costs. ``addGeometryObject`` copies the model's N x N pair mapping at each call (~N^3 in
  all), which the scene's assembly avoids (:mod:`manip.collision.assemble`).

Before issue 29 every add rebuilt the scene: 100 took 1.7 s, 400 28 s, 2,000 did not finish in 10 min.
Each configuration of the row is timed once (a scene is built once per row); the figures are wall
time and the process's CPU time.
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

SIZES = (100, 1000, 2000)


def centres(n: int) -> np.ndarray:
    """n sphere centres on a 5 cm grid in front of the Panda (x >= 0.3 m: clear of its base)."""
    side = int(np.ceil(n ** (1 / 3)))
    g = np.stack(np.meshgrid(*[np.arange(side)] * 3, indexing="ij"), -1).reshape(-1, 3)[:n]
    return np.array([0.3, -0.5, 0.05]) + 0.05 * g


def clocks() -> tuple[float, float]:
    return time.perf_counter(), time.process_time()


def since(t: tuple[float, float]) -> dict:
    w, c = clocks()
    return {"wall_s": round(w - t[0], 4), "cpu_s": round(c - t[1], 4)}


def raw(robot, C: np.ndarray) -> dict:
    """The same GeometryModel assembled with Pinocchio directly: the floor under the assembly."""
    s = Scene(robot, samples=0)
    base = s.geometry_model
    t = clocks()
    g = pin.GeometryModel()
    for obj in base.geometryObjects:
        g.addGeometryObject(obj)
    n = base.ngeoms
    for k, c in enumerate(C):
        g.addGeometryObject(pin.GeometryObject(f"s{k}", 0, 0, pin.SE3(np.eye(3), c), coal.Sphere(0.01)))
    for p in base.collisionPairs:
        g.addCollisionPair(p)
    for i in range(n):
        if base.geometryObjects[i].parentJoint != 0:
            for k in range(len(C)):
                g.addCollisionPair(pin.CollisionPair(i, n + k))
    gdata = g.createData()
    pin.BroadPhaseManager_DynamicAABBTreeCollisionManager(robot.model, g, gdata)
    return since(t)


def row(robot, n: int, rng) -> dict:
    C = centres(n)
    s = Scene(robot, samples=0)
    s.in_collision(robot.home())  # the robot's own part assembled: not counted
    t = clocks()
    for k, c in enumerate(C):
        s.add_sphere(f"s{k}", 0.01, transform(p=c))
    add = since(t)
    q = robot.home()
    t = clocks()
    s.in_collision(q)
    first = since(t)
    Q = robot.random_q(rng, 200)
    i = {"k": 0}

    def query():
        i["k"] = (i["k"] + 1) % len(Q)
        return s.in_collision(Q[i["k"]])

    return {
        "name": f"{n} obstacles added one by one",
        "add": add,
        "first_query": first,
        "manip": timeit(query, n=400, warmup=20),
        "raw_assembly": raw(robot, C),
        "checked_pairs": s.n_checked_pairs,
    }


def run() -> list[dict]:
    robot = Robot.load("panda")
    rng = np.random.default_rng(0)
    return [row(robot, n, rng) for n in SIZES]


if __name__ == "__main__":
    rows = run()
    print_rows("scene building", rows)
    print(write("scene", rows))
