"""IK benchmark (issue: inverse kinematics): verified success and speed on 10,000 random reachable
targets (FK of random configurations within the limits) for the Puma 560, UR5 and Panda.

    python benchmarks/bench_ik.py [--n 10000]

Targets: verified success >= 99.9% (1e-9 m, 1e-9 rad, inside limits); single-target median
<= 0.15 ms; batch >= 50,000 targets/s on one core (the median of three whole batches, through the
compiled kernel); ik.analytic's eight PUMA 560 solutions <= 150 us. When
roboticstoolbox-python is importable, its ik_LM runs on the same Puma targets and is verified by
the same check.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from _harness import print_rows, timeit, toolbox, write

from manip import Robot, ik


def run(n: int = 10000) -> list[dict]:
    rows = []
    for name in ("puma560", "ur5", "panda"):
        robot = Robot.load(name)
        rng = np.random.default_rng(2024)
        Ts = np.array([robot.fk(q) for q in robot.random_q(rng, n)])
        ik.solve(robot, Ts[0])  # builds the seed library outside the timing
        times, ok = np.empty(n), 0
        for k, T in enumerate(Ts):
            t0 = time.perf_counter()
            res = ik.solve(robot, T)
            times[k] = time.perf_counter() - t0
            pos, rot, inside = ik.verify(robot, res.q, T)
            ok += bool(res.success and pos <= 1e-9 and rot <= 1e-9 and inside)
            assert not res.success or (pos <= 1e-9 and rot <= 1e-9 and inside), "a false success"
        runs = []
        for _ in range(3):  # the median of three whole batches
            t0 = time.perf_counter()
            batch = ik.solve_batch(robot, Ts, progress=False)
            runs.append(time.perf_counter() - t0)
        dt = float(np.median(runs))
        rows.append(
            {
                "name": f"ik.solve {name}",
                "single_success": ok / n,
                "single_median_ms": round(float(np.median(times)) * 1e3, 4),
                "single_p90_ms": round(float(np.percentile(times, 90)) * 1e3, 4),
                "batch_success": batch.success_rate,
                "batch_targets_per_s": round(n / dt),
                "batch_mean_iterations": round(float(batch.iterations.mean()), 2),
                "targets": n,
            }
        )
    puma = Robot.load("puma560")
    T = puma.fk(puma.table.configurations["qn"])
    t = timeit(lambda: ik.analytic(puma.table, T), n=2000, warmup=50)
    rows.append({"name": "ik.analytic puma560 (8 solutions)", "manip": t})
    Ts = np.array([puma.fk(q) for q in puma.random_q(np.random.default_rng(7), 10000)])
    ik.analytic_batch(puma.table, Ts[:100])
    laps = []
    for _ in range(3):
        t0 = time.perf_counter()
        batch = ik.analytic_batch(puma.table, Ts)
        laps.append(time.perf_counter() - t0)
    rows.append(
        {
            "name": "ik.analytic_batch puma560, 10,000 targets (8 branches each, verified)",
            "us_per_target": round(1e6 * float(np.median(laps)) / len(Ts), 2),
            "solutions_per_target": round(float(batch.count(within_limits=False).mean()), 3),
        }
    )
    rtb = toolbox()
    if rtb is not None:
        rows.append(_toolbox_row(rtb, puma, min(n, 2000)))
    return rows


def _toolbox_row(rtb, puma, n):
    """The Toolbox's ik_LM on its own Puma 560, targets from its own FK, verified by the same check
    (1e-9 m, 1e-9 rad, inside the limits) against that FK."""
    import pinocchio as pin

    rp = rtb.models.DH.Puma560()
    rng = np.random.default_rng(2024)
    lo, hi = puma.lower, puma.upper
    ok, times = 0, []
    for q in rng.uniform(lo, hi, size=(n, 6)):
        T = np.asarray(rp.fkine(q).A)
        t0 = time.perf_counter()
        sol = rp.ik_LM(T, tol=1e-12)
        times.append(time.perf_counter() - t0)
        qt = np.asarray(sol[0], dtype=float)
        F = np.asarray(rp.fkine(qt).A)
        pos = np.linalg.norm(F[:3, 3] - T[:3, 3])
        rot = np.linalg.norm(pin.log3(F[:3, :3] @ T[:3, :3].T))
        ok += bool(pos <= 1e-9 and rot <= 1e-9 and np.all(qt >= lo) and np.all(qt <= hi))
    return {
        "name": "toolbox ik_LM puma560 (own model)",
        "single_success": ok / n,
        "single_median_ms": round(float(np.median(times)) * 1e3, 4),
    }


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=10000)
    rows = run(parser.parse_args().n)
    print_rows("IK", rows)
    print(f"wrote {write('ik', rows)}")
