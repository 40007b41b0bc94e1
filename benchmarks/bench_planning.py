"""Planning benchmark: the Panda among a wall and a table (issue 28's targets).

    python benchmarks/bench_planning.py

* A collision check (``Scene.in_collision``) against the raw ``pin.computeCollisions`` call beneath
  it, with the same broadphase manager on the same GeometryModel (target <= 1.2x), the plain
  GeometryModel call without a broadphase, and the sphere checker's ``free_batch`` per configuration
  in batches of 64 (target <= 1 us; where the build has one).
* First use, reported apart and never inside a planning time: toppra's import, the sphere checker's
  build (the sphere fit, or its cache) and numba's compilation (or its on-disk cache), the first plan.
* 40 fixed random start/goal pairs (collision-free, fingers at 0.02 m) whose straight joint-space
  path collides, each planned with RRTConnect (seed k, 1 s budget), retimed under the velocity and
  torque limits and certified, in ONE process, three runs, per checker ("spheres" and "meshes" side by
  side where ``plan`` takes ``checker=``): success rate, median and p90 of search + simplification
  (``time_s``) and of the whole call (wall clock: goal states, search, simplify, retime, certify),
  the split (search, simplify, retime, certify), each the median over the three runs of that run's
  figure; every trajectory of the first run re-checked densely by plain Pinocchio + coal
  (tests/support/recheck.py: 0 colliding samples).
  Targets: search + simplification median <= 1 ms, p90 <= 3 ms; whole plan median <= 10 ms, p90 <= 25
  ms; >= 97.5 % solved; 0 colliding trajectories.
"""

from __future__ import annotations

import inspect
import time

import numpy as np
import pinocchio as pin
from _harness import print_rows, timeit_interleaved, write

from manip import Robot
from manip.collision import Scene
from manip.planning import plan
from manip.planning.retime import sphere_checker
from manip.trajectory.timeopt import load_toppra
from tests.support.recheck import BENCH_BOXES, colliding_samples, panda_problems

BOXES = BENCH_BOXES  # the table and the wall (tests/support/recheck.py)
N_PROBLEMS = 40
RUNS = 3


def scene() -> Scene:
    s = Scene(Robot.load("panda"))
    for name, size, T in BOXES:
        s.add_box(name, size, T)
    return s


def problems(s: Scene, n: int = N_PROBLEMS, seed: int = 2026) -> list:
    return panda_problems(s, n, seed)


def _collision_row(s: Scene) -> dict:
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
    row = {
        "name": f"collision check, Panda + 2 boxes ({s.n_checked_pairs} pairs)",
        "manip": times["manip"],
        "raw": times["broadphase"],
        "ratio": times["manip"]["median"] / times["broadphase"]["median"],
        "raw_without_broadphase_us": round(1e6 * times["plain"]["median"], 2),
    }
    spheres = sphere_checker(s)
    if spheres is not None:
        batch = np.array(Q[:64])
        t = timeit_interleaved({"batch": lambda: spheres.free_batch(batch)}, {"batch": 2000}, warmup=20, batch=1)
        row["spheres_batch64_us_per_config"] = round(1e6 * t["batch"]["median"] / 64, 3)
    return row


def _first_use(s: Scene, probs) -> dict:
    """The one-time costs of a process, each timed once before any planning time is taken."""
    out = {"toppra_import_s": round(load_toppra(), 3)}
    t0 = time.perf_counter()
    spheres = sphere_checker(s)
    out["sphere_checker_build_s"] = round(time.perf_counter() - t0, 3)  # the fit (or its cache) and the world
    if spheres is not None:
        t0 = time.perf_counter()
        spheres.clearance_batch(np.array(probs[0]))  # numba: compiled, or loaded from its on-disk cache
        spheres.free_batch(np.array(probs[0]))
        out["numba_first_call_s"] = round(time.perf_counter() - t0, 3)
    t0 = time.perf_counter()
    r = plan(s.robot, s, *probs[0], seed=0, time_limit=1.0)  # anything else a first plan loads or compiles
    out["first_plan_s"] = round(time.perf_counter() - t0, 3)
    out["first_plan_setup_s"] = round(float(r.setup_s), 3)
    return out


def _checkers() -> list[str | None]:
    """The checkers ``plan`` takes (``None``: a build whose plan has no ``checker=``, its own default)."""
    return ["spheres", "meshes"] if "checker" in inspect.signature(plan).parameters else [None]


def _run_once(s: Scene, probs, checker, recheck: bool) -> tuple[np.ndarray, list[int]]:
    """One run over the problems: [problems x 8] (solved, time_s, search_s, simplify_s, retime_s,
    certify_s, wall, repaired) and, when asked, the colliding samples of each success's re-check."""
    robot, rows, bad = s.robot, [], []
    obstacles = [("box", size, T) for _, size, T in BOXES]
    kw = {} if checker is None else {"checker": checker}
    for k, (qa, qb) in enumerate(probs):
        t0 = time.perf_counter()
        r = plan(robot, s, qa, qb, seed=k, time_limit=1.0, **kw)
        wall = time.perf_counter() - t0
        if r.success and recheck:
            n, _ = colliding_samples(
                robot.model,
                robot.urdf,
                robot.package_dirs,
                robot.srdf,
                obstacles,
                r.trajectory,
                s.resolution,
                float(robot.velocity_limit.max()),
            )
            bad.append(n)
        certify_s = getattr(r, "certify_s", np.nan)
        search_s = getattr(r, "search_s", r.time_s)
        simplify_s = getattr(r, "simplify_s", np.nan)
        wall -= r.setup_s  # a first-use cost met inside a later call is reported apart too
        rows.append(
            (r.success and r.time_s <= 1.0, r.time_s, search_s, simplify_s, r.retime_s, certify_s, wall, r.repairs > 0)
        )
    return np.array(rows, dtype=float), bad


def _summary(runs: list[np.ndarray]) -> dict:
    """Each figure per run (its median or p90 over the solved problems), then the median over the runs."""

    def fig(col, p):
        vals = [float(np.percentile(R[R[:, 0] > 0, col], p)) if (R[:, 0] > 0).any() else np.nan for R in runs]
        return round(1e3 * float(np.median(vals)), 3)

    solved = [float(R[:, 0].mean()) for R in runs]
    retime_only = [np.column_stack([R, R[:, 4] - np.nan_to_num(R[:, 5])]) for R in runs]
    out = {
        "success_rate": f"{100 * float(np.median(solved)):.1f}%",
        "search_simplify_ms_median": fig(1, 50),
        "search_simplify_ms_p90": fig(1, 90),
        "plan_ms_median": fig(6, 50),
        "plan_ms_p90": fig(6, 90),
        "search_ms_median": fig(2, 50),
        "simplify_ms_median": fig(3, 50),
        "retime_and_certify_ms_median": fig(4, 50),
        "certify_ms_median": fig(5, 50),
        "repaired": int(np.median([R[R[:, 0] > 0, 7].sum() for R in runs])),
    }
    vals = [float(np.median(R[R[:, 0] > 0, 8])) for R in retime_only if (R[:, 0] > 0).any()]
    out["retime_ms_median"] = round(1e3 * float(np.median(vals)), 3) if vals else np.nan
    return out


def run() -> list[dict]:
    s = scene()
    probs = problems(s)
    first = {"name": "first use (apart from every time below)", **_first_use(s, probs)}  # before anything warms
    rows = [_collision_row(s), first]
    for checker in _checkers():
        runs, bad = [], []
        for k in range(RUNS):
            R, b = _run_once(s, probs, checker, recheck=k == 0)
            runs.append(R)
            bad += b
        rows.append(
            {
                "name": f"plan Panda, wall + table, {len(probs)} problems, checker {checker or 'default'} "
                f"(RRTConnect, 1 s; median of {RUNS} runs)",
                **_summary(runs),
                "rechecked": len(bad),
                "recheck_failures": int(sum(n > 0 for n in bad)),
                "recheck_colliding_samples": int(sum(bad)),
            }
        )
    return rows


if __name__ == "__main__":
    rows = run()
    print_rows("planning", rows)
    print(write("planning", rows))
