"""Planning benchmark: the Panda among a wall and a table.

    python benchmarks/bench_planning.py

* A collision check (``Scene.in_collision``) against the raw ``pin.computeCollisions`` call beneath
  it, with the same broadphase manager on the same GeometryModel (target <= 1.2x), and the plain
  GeometryModel call without a broadphase for comparison.
* 40 fixed random start/goal pairs (collision-free, fingers at 0.02 m) whose straight joint-space
  path collides, each planned with RRTConnect (seed k, 1 s budget) and retimed: success rate, median
  and p90 planning and retiming times, path length, collision checks, and every trajectory re-checked
  densely by plain Pinocchio + coal (tests/support/recheck.py; must find 0 colliding samples).
  Targets: >= 97.5% solved within 1 s each; median planning + retiming <= 250 ms.
"""

from __future__ import annotations

import time

import numpy as np
import pinocchio as pin
from _harness import print_rows, timeit_interleaved, write

from manip import Robot
from manip.collision import Scene
from manip.planning import plan
from manip.spatial import transform
from tests.support.recheck import colliding_samples, panda_problems

BOXES = [
    ("table", (1.0, 1.2, 0.04), transform(p=[0.5, 0.0, -0.03])),
    ("wall", (0.05, 0.8, 0.6), transform(p=[0.45, 0.0, 0.3])),
]
N_PROBLEMS = 40


def scene() -> Scene:
    s = Scene(Robot.load("panda"))
    for name, size, T in BOXES:
        s.add_box(name, size, T)
    return s


def problems(s: Scene, n: int = N_PROBLEMS, seed: int = 2026) -> list:
    return panda_problems(s, n, seed)


def run() -> list[dict]:
    s = scene()
    robot = s.robot
    Q = list(robot.random_q(np.random.default_rng(0), 100))
    model, geom = robot.model, s.geometry_model
    data, gdata = model.createData(), geom.createData()
    bp_data, bp = model.createData(), pin.BroadPhaseManager_NaiveCollisionManager(model, geom, geom.createData())
    k = {"manip": 0, "broadphase": 0, "plain": 0}

    def nxt(key):
        k[key] = (k[key] + 1) % len(Q)
        return Q[k[key]]

    times = timeit_interleaved(
        {
            "manip": lambda: s.in_collision(nxt("manip")),
            "broadphase": lambda: pin.computeCollisions(model, bp_data, bp, nxt("broadphase"), True),
            "plain": lambda: pin.computeCollisions(model, data, geom, gdata, nxt("plain"), True),
        },
        dict.fromkeys(k, 20000),
    )
    rows = [
        {
            "name": f"collision check, Panda + 2 boxes ({s.n_checked_pairs} pairs)",
            "manip": times["manip"],
            "raw": times["broadphase"],
            "ratio": times["manip"]["median"] / times["broadphase"]["median"],
            "raw_without_broadphase_us": round(1e6 * times["plain"]["median"], 2),
        }
    ]
    obstacles = [("box", size, T) for _, size, T in BOXES]
    results, failures, bad_samples = [], 0, 0
    for k, (qa, qb) in enumerate(problems(s)):
        t0 = time.perf_counter()
        r = plan(robot, s, qa, qb, seed=k, time_limit=1.0)
        wall = time.perf_counter() - t0
        if r.success:
            bad, _ = colliding_samples(
                robot.model,
                robot.urdf,
                robot.package_dirs,
                robot.srdf,
                obstacles,
                r.trajectory,
                s.resolution,
                float(robot.velocity_limit.max()),
            )
            bad_samples += bad
            failures += bad > 0
        results.append(
            (
                r.success and r.time_s <= 1.0,
                r.time_s,
                r.retime_s,
                wall,
                r.path_length,
                r.checks,
                r.dense_checks,
                r.repairs,
                r.trajectory.duration if r.success else np.nan,
            )
        )
    R = np.array(results, dtype=float)
    ok = R[:, 0] > 0

    def q(col, p):
        return float(np.percentile(R[ok, col], p))

    rows.append(
        {
            "name": f"plan Panda among a wall and a table, {len(R)} problems (RRTConnect, 1 s)",
            "success_rate": f"{100 * ok.mean():.1f}%",
            "plan_ms_median": round(1e3 * q(1, 50), 1),
            "plan_ms_p90": round(1e3 * q(1, 90), 1),
            "retime_ms_median": round(1e3 * q(2, 50), 1),
            "retime_ms_p90": round(1e3 * q(2, 90), 1),
            "total_ms_median": round(1e3 * q(3, 50), 1),
            "total_ms_p90": round(1e3 * q(3, 90), 1),
            "path_length_median": round(q(4, 50), 3),
            "checks_median": int(q(5, 50)),
            "dense_checks_median": int(q(6, 50)),
            "repaired": int((R[ok, 7] > 0).sum()),
            "duration_s_median": round(q(8, 50), 3),
            "recheck_failures": failures,
            "recheck_colliding_samples": bad_samples,
        }
    )
    return rows


if __name__ == "__main__":
    rows = run()
    print_rows("planning", rows)
    print(write("planning", rows))
