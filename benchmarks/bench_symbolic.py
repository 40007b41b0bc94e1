"""Symbolic derivation benchmark: the times the symbolic tests used to assert (tests keep only a hang
guard). A fresh derivation each call; sympy's caches warm after the first, so the median is the
steady state and the first call is reported apart.

    python benchmarks/bench_symbolic.py

Targets (the tests' old bounds): a 3-DOF table's FK + Jacobian + equations of motion < 10 s; the
Puma's symbolic FK < 30 s; the Puma's det J in closed form < 60 s.
"""

from __future__ import annotations

import time

from _harness import print_rows, write

from manip import symbolic as sy
from manip.robot import robots_dir
from tests.support.tables import PUMA, THREE


def _three() -> None:
    table = sy.from_dict(THREE)
    sy.fk(table), sy.jacobian(table)
    sy.equations_of_motion(table, bodies="table")


def _puma_det() -> None:
    sy.det(sy.load(robots_dir() / "puma560.dh.yaml"))


def _timed(name: str, fn, n: int, target: float) -> dict:
    t0 = time.perf_counter()
    fn()
    first = time.perf_counter() - t0
    samples = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t0)
    samples.sort()
    stats = {"median": samples[len(samples) // 2], "p90": samples[int(0.9 * (len(samples) - 1))], "n": n}
    meets = stats["median"] < target and first < target
    return {"name": name, "manip": stats, "first_call_s": first, "target_s": target, "meets_target": meets}


def run() -> list[dict]:
    return [
        _timed("symbolic 3-DOF FK + Jacobian + equations of motion", _three, 3, 10.0),
        _timed("symbolic Puma FK (6 joints)", lambda: sy.fk(PUMA), 3, 30.0),
        _timed("symbolic Puma det J in closed form", _puma_det, 1, 60.0),
    ]


if __name__ == "__main__":
    rows = run()
    print_rows("symbolic derivations", rows)
    print(write("symbolic", rows))
