"""Trajectory benchmark: a 6-joint quintic sampled at 1000 points (against the Toolbox's jtraj when
installed), a via-point spline through 10 points, and time_optimal at 1000 gridpoints against calling
toppra directly on the same problem.

    python benchmarks/bench_trajectory.py

Targets: quintic no slower than jtraj (~60 us); spline < 1 ms; time_optimal within 1.15x of toppra.
"""

from __future__ import annotations

import numpy as np
from _harness import print_rows, timeit, toolbox, write

from manip import Robot
from manip import trajectory as tr


def run() -> list[dict]:
    rows = []
    q0, q1 = np.zeros(6), np.array([0.5, -0.3, 1.0, 0.2, -0.8, 1.5])
    t = np.linspace(0.0, 2.0, 1000)

    def quintic_1000():
        return tr.quintic(q0, q1, 2.0)(t)

    row = {"name": "quintic 6 joints, 1000 samples", "manip": timeit(quintic_1000, 3000, 100)}
    rtb = toolbox()
    if rtb is not None:
        row["toolbox"] = timeit(lambda: rtb.jtraj(q0, q1, t), 3000, 100)
        row["speedup_vs_toolbox"] = row["toolbox"]["median"] / row["manip"]["median"]
    rows.append(row)
    rng = np.random.default_rng(0)
    P, times = rng.uniform(-1, 1, (10, 6)), np.linspace(0, 9, 10)
    rows.append(
        {"name": "via_points spline, 10 points", "manip": timeit(lambda: tr.via_points(P, times, "spline"), 2000, 50)}
    )
    rows.append({"name": "via_points heuristic, 10 points", "manip": timeit(lambda: tr.via_points(P, times), 2000, 50)})
    rows.append(_time_optimal_row())
    return rows


def _time_optimal_row() -> dict:
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    ur5 = Robot.load("ur5")
    W = ur5.random_q(np.random.default_rng(0), 5) * 0.3
    acc = np.full(6, 5.0)

    def direct():
        chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(W, axis=0), axis=1))])
        s = chord / chord[-1]
        path = ta.SplineInterpolator(s, W, bc_type="not-a-knot")  # the path manip builds (see _as_path)
        vl = np.column_stack([-ur5.velocity_limit, ur5.velocity_limit])
        al = np.column_stack([-acc, acc])
        grid = np.unique(np.concatenate([np.linspace(0, 1, 1000), s]))
        dc = constraint.DiscretizationType.Interpolation  # as manip does
        cons = [
            constraint.JointVelocityConstraint(vl),
            constraint.JointAccelerationConstraint(al, discretization_scheme=dc),
        ]
        return algo.TOPPRA(cons, path, gridpoints=grid, parametrizer="ParametrizeConstAccel").compute_trajectory(0, 0)

    ours, raw = _alternating(lambda: tr.time_optimal(ur5, W, acc=acc), direct, 31)
    return {
        "name": "time_optimal ur5, 1000 gridpoints",
        "manip": ours,
        "raw": raw,
        "ratio": ours["median"] / raw["median"],
    }


def _alternating(a, b, n: int) -> tuple[dict, dict]:
    """Median and p90 of a() and b(), called in turn n times (the host's drifts hit both alike)."""
    import time

    a(), b()
    ta_, tb_ = [], []
    for _ in range(n):
        t0 = time.perf_counter()
        a()
        t1 = time.perf_counter()
        b()
        ta_.append(t1 - t0)
        tb_.append(time.perf_counter() - t1)
    return tuple({"median": float(np.median(x)), "p90": float(np.percentile(x, 90)), "n": n} for x in (ta_, tb_))


if __name__ == "__main__":
    rows = run()
    print_rows("Trajectories", rows)
    print(f"wrote {write('trajectory', rows)}")
