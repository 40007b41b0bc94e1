"""Sphere checker benchmark: the Panda among bench_planning's wall and table.

    python benchmarks/bench_spheres.py

* First use, apart: the sphere model (fitted, or read from its disk cache), the checker's world, and
  numba's first call (compiled, or loaded from numba's cache).
* One configuration checked by ``SphereChecker.free_batch`` in batches of 64 (amortised per
  configuration; target <= 1 us) beside ``Scene.in_collision`` (coal on the meshes) on the same
  random configurations, timed in turns; ``clearance_batch`` likewise. On a busy host a batch's
  longer samples are cut by time slicing more often than a single mesh check's, so the process's CPU
  time of both is reported too (``cpu_us``, ``cpu_ratio``).
* ``motion_free`` on edges of random length (N(0, 0.3 rad) per joint) from sphere-free
  configurations: time per edge and configurations checked per edge.
* How often the two agree: the share of mesh-free configurations the spheres call free (never the
  other way round: a sphere-free, mesh-colliding configuration is counted and must be 0).
"""

from __future__ import annotations

import time

import numpy as np
from _harness import print_rows, timeit, timeit_interleaved, write
from bench_planning import scene as planning_scene

from manip.collision import sphere_model
from manip.collision.fast import SphereChecker

BATCH = 64


def first_use(s) -> tuple[SphereChecker, dict]:
    t0 = time.perf_counter()
    model = sphere_model(s)
    t1 = time.perf_counter()
    checker = SphereChecker(s, model)
    t2 = time.perf_counter()
    q = s.robot.home()
    checker.free_batch(q[None])
    checker.clearance_batch(q[None])
    checker.motion_free(q, q)
    t3 = time.perf_counter()
    return checker, {
        "name": "first use (apart from every timing below)",
        "sphere_model_s": round(t1 - t0, 3),
        "world_s": round(t2 - t1, 3),
        "compile_or_load_s": round(t3 - t2, 3),
        "spheres": int(len(model.radius)),
    }


def cpu_times(checker, s, batches, Q, rounds: int = 5) -> dict:
    """Per configuration [us] of the process's CPU time, the two taken in turns (best round of each)."""
    best = {"spheres": np.inf, "coal": np.inf}
    for _ in range(rounds):
        t = time.process_time()
        for b in batches:
            checker.free_batch(b)
        best["spheres"] = min(best["spheres"], (time.process_time() - t) / (len(batches) * BATCH))
        t = time.process_time()
        for q in Q[:1000]:
            s.in_collision(q)
        best["coal"] = min(best["coal"], (time.process_time() - t) / 1000)
    return {k: round(1e6 * v, 3) for k, v in best.items()}


def run() -> list[dict]:
    s = planning_scene()
    checker, first = first_use(s)
    rng = np.random.default_rng(0)
    Q = s.robot.random_q(rng, 64 * BATCH)
    batches = [np.ascontiguousarray(Q[i : i + BATCH]) for i in range(0, len(Q), BATCH)]
    k = {"spheres": 0, "clearance": 0, "coal": 0}

    def nxt(key, items):
        k[key] = (k[key] + 1) % len(items)
        return items[k[key]]

    times = timeit_interleaved(
        {
            "spheres": lambda: checker.free_batch(nxt("spheres", batches)),
            "clearance": lambda: checker.clearance_batch(nxt("clearance", batches)),
            "coal": lambda: s.in_collision(nxt("coal", Q)),
        },
        {"spheres": 1400, "clearance": 1400, "coal": 20000},
        warmup=20,
        batch=1,  # one sample per call: a batch of 64 and one mesh check each fit a time slice of a busy host
    )
    cpu = cpu_times(checker, s, batches, Q)
    per = {key: {m: v / BATCH for m, v in times[key].items() if m != "n"} for key in ("spheres", "clearance")}
    free = checker.free_batch(Q)
    hit = s.in_collision_batch(Q)
    rows = [
        first,
        {
            "name": f"one configuration, Panda + 2 boxes ({s.n_checked_pairs} pairs), batches of {BATCH}",
            "manip": per["spheres"],
            "raw": times["coal"],
            "ratio": per["spheres"]["median"] / times["coal"]["median"],
            "clearance_us": round(1e6 * per["clearance"]["median"], 3),
            "cpu_us": cpu,  # process CPU time: what a busy host's time slicing does not inflate
            "cpu_ratio": round(cpu["spheres"] / cpu["coal"], 3),
            "target_us": 1.0,
        },
        {
            "name": f"agreement on {len(Q)} random configurations",
            "mesh_free": int((~hit).sum()),
            "sphere_free": int(free.sum()),
            "sphere_free_share_of_mesh_free": f"{100 * free.sum() / max(1, (~hit).sum()):.1f}%",
            "sphere_free_but_mesh_colliding": int((free & hit).sum()),
        },
    ]
    F = Q[free]
    edges = [(F[i], np.clip(F[i] + rng.normal(0, 0.3, s.robot.nq), s.robot.lower, s.robot.upper)) for i in range(200)]
    before = checker.checks
    certified = sum(checker.motion_free(a, b) for a, b in edges)
    checks = (checker.checks - before) / len(edges)
    j = {"i": 0}

    def edge():
        j["i"] = (j["i"] + 1) % len(edges)
        return checker.motion_free(*edges[j["i"]])

    rows.append(
        {
            "name": f"motion_free, {len(edges)} edges of N(0, 0.3 rad) per joint from free configurations",
            "manip": timeit(edge, n=2000, warmup=50),
            "certified": f"{certified}/{len(edges)}",
            "checks_per_edge_mean": round(checks, 1),
            "delta_m": checker.world.delta,
        }
    )
    return rows


if __name__ == "__main__":
    rows = run()
    print_rows("spheres", rows)
    print(write("spheres", rows))
