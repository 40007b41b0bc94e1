"""Search benchmark: which RRTConnect runs by default on the sphere checker (issue 28).

    python benchmarks/bench_search.py

On the planning benchmark's 40 Panda problems (bench_planning's scene and problems, seed k, a 1 s
budget, retime=False: search and simplification only), three searches:

* ``compiled``: plan(checker="spheres"): RRTConnect and shortcutting in numba, calling the sphere
  kernel directly (manip.planning.rrt);
* ``ompl_spheres``: OMPL's RRTConnect and PathSimplifier with validators calling the sphere checker
  (one Python callback per state and per motion: OMPL's bindings take no batch);
* ``meshes``: plan(checker="meshes"): OMPL on coal, as before the sphere checker.

For each: solved, median / p90 of search + simplification (``time_s``), checks, and the per-check
cost; beside them the Python per-call cost of ``SphereChecker.free`` and ``motion_free`` (what an OMPL
callback pays before the compiled check). First-use costs (sphere fitting, compilation) run before the
timings and are reported apart.
"""

from __future__ import annotations

import time

import numpy as np
from _harness import print_rows, timeit, write
from bench_planning import problems, scene

from manip.planning import plan
from manip.planning import planner as _planner


def _runs(s, probs, **kw) -> dict:
    robot, rows = s.robot, []
    for k, (qa, qb) in enumerate(probs):
        r = plan(robot, s, qa, qb, seed=k, time_limit=1.0, retime=False, **kw)
        rows.append((r.success, r.time_s, r.search_s, r.simplify_s, r.checks, r.path_length))
    R = np.array(rows, dtype=float)
    ok = R[:, 0] > 0
    t = R[ok, 1]
    return {
        "solved": f"{int(ok.sum())}/{len(R)}",
        "search_simplify_ms_median": round(1e3 * float(np.median(t)), 3),
        "search_simplify_ms_p90": round(1e3 * float(np.percentile(t, 90)), 3),
        "search_ms_median": round(1e3 * float(np.median(R[ok, 2])), 3),
        "simplify_ms_median": round(1e3 * float(np.median(R[ok, 3])), 3),
        "checks_median": int(np.median(R[ok, 4])),
        "us_per_check": round(1e6 * float(t.sum() / R[ok, 4].sum()), 3),
        "path_length_median": round(float(np.median(R[ok, 5])), 3),
    }


def run() -> list[dict]:
    s = scene()
    probs = problems(s)
    t0 = time.perf_counter()
    checker = s.sphere_checker()
    first_checker = time.perf_counter() - t0
    warm = plan(s.robot, s, *probs[0], seed=0, retime=False, max_checks=100_000)  # compiles (or loads) the search
    rng = np.random.default_rng(0)
    Q = [s.robot.random_q(rng) for _ in range(64)]
    i = [0]

    def one():
        i[0] = (i[0] + 1) % 63
        return Q[i[0]]

    rows = [
        {
            "name": "first use (not in the timings below)",
            "sphere_checker_s": round(first_checker, 3),
            "compiled_search_setup_s": round(warm.setup_s, 3),
        },
        {
            "name": "Python call of the sphere checker (an OMPL callback's floor)",
            "free_us": round(1e6 * timeit(lambda: checker.free(one()), 2000, 100)["median"], 2),
            "motion_free_us": round(1e6 * timeit(lambda: checker.motion_free(one(), one()), 500, 20)["median"], 2),
        },
    ]
    rows.append({"name": "compiled RRTConnect on the spheres (the default)", **_runs(s, probs)})
    compiled = _planner.COMPILED
    _planner.COMPILED = None  # RRTConnect by OMPL on the same checker
    try:
        rows.append({"name": "OMPL RRTConnect on the spheres", **_runs(s, probs)})
    finally:
        _planner.COMPILED = compiled
    rows.append({"name": "OMPL RRTConnect on the meshes (coal)", **_runs(s, probs, checker="meshes")})
    return rows


if __name__ == "__main__":
    rows = run()
    print_rows("search", rows)
    print(write("search", rows))
