"""Cartesian path benchmark (issue 29): the Panda's tool along a straight line of 100 steps.

    python benchmarks/bench_cartesian.py

The tool moves 0.3 m in 100 steps of 3 mm (and turns 0.5 rad about its z by slerp) past the bench's
table and wall (tests/support/recheck.BENCH_BOXES): each step IK seeded from the previous one, the
jump check, each step and each segment between steps collision-checked
(:func:`manip.planning.cartesian`). Reported: the walk alone (``retime=False``) and the whole call
(walk, retiming, dense check, certificate), median and p90 over 20 calls, after a first call whose
time (the sphere checker's build, numba's compilation or cache, toppra's import) is reported apart.
"""

from __future__ import annotations

import time

import numpy as np
import pinocchio as pin
from _harness import write

from manip import Robot
from manip.collision import Scene
from manip.planning import cartesian
from tests.support.recheck import BENCH_BOXES

READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785, 0.02, 0.02])
RUNS = 20


def main() -> None:
    panda = Robot.load("panda")
    scene = Scene(panda)
    for name, size, T in BENCH_BOXES:
        scene.add_box(name, size, T)
    T0 = panda.fk(READY)
    goal = T0.copy()
    goal[:3, :3] = T0[:3, :3] @ pin.exp3(np.array([0.0, 0.0, 0.5]))
    goal[:3, 3] += [-0.1, 0.2, 0.2]
    t0 = time.perf_counter()
    first = cartesian(panda, scene, READY, goal, step=0.003)
    first_s = time.perf_counter() - t0
    rows = []
    for label, retime in (("walk (retime=False)", False), ("walk + retime + certificate", True)):
        times, results = [], []
        for _ in range(RUNS):
            t0 = time.perf_counter()
            results.append(cartesian(panda, scene, READY, goal, step=0.003, retime=retime))
            times.append(time.perf_counter() - t0)
        r = results[-1]
        rows.append(
            {
                "name": label,
                "steps": r.steps,
                "fraction": r.fraction,
                "certified": r.certified,
                "median_s": float(np.median(times)),
                "p90_s": float(np.percentile(times, 90)),
            }
        )
    print(
        f"first call (setup included, apart): {first_s:.3f} s, steps {first.steps}, "
        f"fraction {first.fraction}, {first.reason}"
    )
    for row in rows:
        print(
            f"{row['name']:<30} steps {row['steps']}  fraction {row['fraction']:.3f}  certified {row['certified']}  "
            f"median {row['median_s'] * 1e3:8.2f} ms  p90 {row['p90_s'] * 1e3:8.2f} ms"
        )
    print("results:", write("bench_cartesian", rows, {"first_call_s": first_s}))


if __name__ == "__main__":
    main()
