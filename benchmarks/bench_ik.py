"""IK benchmark (issue: inverse kinematics): verified success and speed on 10,000 random reachable
targets (FK of random configurations within the limits) for the Puma 560, UR5 and Panda.

    python benchmarks/bench_ik.py [--n 10000] [--only scene]

Targets: verified success >= 99.9% (1e-9 m, 1e-9 rad, inside limits); single-target median
<= 0.15 ms; batch >= 50,000 targets/s on one core (the median of three whole batches, through the
compiled kernel); ik.analytic's eight PUMA 560 solutions <= 150 us; collision-free batch IK
(``solve_batch(..., scene=)``, the Panda among benchmarks/bench_planning.py's boxes) >= 30,000
verified, collision-free targets/s (issue 28; ``--only scene`` runs that row alone). When
roboticstoolbox-python is importable, its ik_LM runs on the same Puma targets and is verified by
the same check.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from _harness import print_rows, timeit, toolbox, write

from manip import Robot, ik
from manip.ik.numerical import batch as _batch


def scene_row(n: int = 10000) -> dict:
    """``ik.solve_batch(..., scene=)`` on the Panda among the planning benchmark's boxes: n targets, the
    poses of random collision-free configurations (fingers included), the median of three whole
    batches. Outside the timing: the sphere checker's first use (built, compiled or loaded from the
    cache), a warm-up batch, and the check of every success on plain Pinocchio + coal (reaches its
    target within 1e-9, inside the limits, collision-free with contact-enabled requests). Beside it,
    the same batch with the sphere checker switched off (coal alone), and the CPU time of the batch
    with its split (:func:`_split`)."""
    from bench_planning import scene

    from tests.support.meshref import MeshReference

    s = scene()
    robot, rng = s.robot, np.random.default_rng(2028)
    Q = robot.random_q(rng, 2 * n)
    Q = Q[~MeshReference(s).colliding(Q)][:n]
    Ts = np.array([robot.fk(q) for q in Q])
    t0 = time.perf_counter()
    checker = _batch._sphere_checker(s)
    first_use = time.perf_counter() - t0
    if checker is not None:
        checker.free_batch(Q[:64])
    ik.solve_batch(robot, Ts[:2000], scene=s, progress=False)  # the kernels loaded, the seed library built
    row = {"name": f"ik.solve_batch(scene=) panda + 2 boxes, {n} collision-free targets"}
    runs = []
    for _ in range(3):  # the same batch without a scene, for scale
        t0 = time.perf_counter()
        ik.solve_batch(robot, Ts, progress=False)
        runs.append(time.perf_counter() - t0)
    row["no_scene_targets_per_s"] = round(n / float(np.median(runs)))
    for label, off in (("spheres", False), ("coal_only", True)):
        runs, make = [], _batch._sphere_checker
        if off:
            _batch._sphere_checker = lambda scene: None
        try:
            for _ in range(3):
                t0 = time.perf_counter()
                b = ik.solve_batch(robot, Ts, scene=s, progress=False)
                runs.append(time.perf_counter() - t0)
        finally:
            _batch._sphere_checker = make
        ok = _verified_free(s, b, Ts)
        row[f"{label}_targets_per_s"] = round(n / float(np.median(runs)))
        row[f"{label}_verified_free_per_s"] = round(int(ok.sum()) / float(np.median(runs)))
        row[f"{label}_success"] = round(float(ok.mean()), 5)
        assert ok.sum() == b.success.sum(), "a success in collision or off its target"
    row["checker"] = "spheres" if checker is not None else "none (coal only)"
    row["checker_first_use_s"] = round(first_use, 3)
    row.update(_split(robot, Ts, s))
    return row


def _split(robot, Ts, s) -> dict:
    """CPU time (this process, ``time.process_time``: comparable under load) of one whole batch with
    the scene, and its shares: the IK (the compiled kernel's LM, the seed ranking), the verification
    (the stacked FK of every answer), the sphere checker (``free_batch``), coal (``in_collision_batch``)
    and the rest (the targets' check, the first seeds, the bookkeeping)."""
    from manip.ik.numerical import grid as _grid
    from manip.ik.numerical import kernel as _kernel

    spent = {"ik": 0.0, "verify": 0.0, "spheres": 0.0, "coal": 0.0}

    def timed(f, key):
        def g(*a, **k):
            t0 = time.process_time()
            try:
                return f(*a, **k)
            finally:
                spent[key] += time.process_time() - t0

        return g

    checker = _batch._sphere_checker(s)  # the scene's own (kept by it), which solve_batch uses
    assert checker is not None, "the Panda has a sphere checker"
    saved = (_kernel.solve_all, _grid.nearest, _batch.nearest_seeds, _batch._verify_all)
    _kernel.solve_all, _grid.nearest = timed(saved[0], "ik"), timed(saved[1], "ik")
    _batch.nearest_seeds, _batch._verify_all = timed(saved[2], "ik"), timed(saved[3], "verify")
    s.in_collision_batch = timed(s.in_collision_batch, "coal")
    checker.free_batch = timed(checker.free_batch, "spheres")
    runs = []
    try:
        for _ in range(3):  # the run of median CPU time, with its shares
            spent.update(dict.fromkeys(spent, 0.0))
            t0 = time.process_time()
            ik.solve_batch(robot, Ts, scene=s, progress=False)
            runs.append((time.process_time() - t0, dict(spent)))
    finally:
        _kernel.solve_all, _grid.nearest, _batch.nearest_seeds, _batch._verify_all = saved
        del s.in_collision_batch, checker.free_batch  # the instances' own methods again
    total, shares = sorted(runs, key=lambda r: r[0])[1]
    out = {"cpu_targets_per_s": round(len(Ts) / total)}
    out.update({f"cpu_share_{k}": round(v / total, 3) for k, v in shares.items()})
    out["cpu_share_rest"] = round(1 - sum(shares.values()) / total, 3)
    return out


def _verified_free(s, b, Ts) -> np.ndarray:
    """[N] bool: b's successes that reach their targets (1e-9 m, 1e-9 rad, inside the limits) and are
    free on plain Pinocchio + coal."""
    from tests.support.meshref import MeshReference

    ok = b.success.copy()
    for i in np.flatnonzero(ok):
        pos, rot, inside = ik.verify(s.robot, b.q[i], Ts[i])
        ok[i] = pos <= 1e-9 and rot <= 1e-9 and inside
    ok[ok] = ~MeshReference(s).colliding(b.q[ok])
    return ok


def run(n: int = 10000, only: str | None = None) -> list[dict]:
    if only == "scene":
        return [scene_row(n)]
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
    rows.append(scene_row(n))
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
    parser.add_argument("--only", choices=["scene"], default=None, help="run the collision-free batch IK row alone")
    args = parser.parse_args()
    rows = run(args.n, args.only)
    print_rows("IK", rows)
    print(f"wrote {write('ik' if args.only is None else 'ik_' + args.only, rows)}")
