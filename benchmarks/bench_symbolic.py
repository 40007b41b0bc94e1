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

THREE = {
    "gravity": [0, 0, "-g"],
    "joints": [
        {
            "type": "revolute",
            "alpha": "alpha1",
            "d": "d1",
            "mass": "m1",
            "com": [0, "c1y", 0],
            "inertia": {"ixx": "i1", "iyy": "i1", "izz": "i1"},
        },
        {
            "type": "revolute",
            "a": "a2",
            "mass": "m2",
            "com": ["-a2/2", 0, 0],
            "inertia": {"ixx": "j2", "iyy": "k2", "izz": "k2"},
        },
        {"type": "prismatic", "theta": "phi3", "a": "a3", "mass": "m3", "com": [0, 0, "c3z"]},
    ],
}
PUMA = {
    "units": {"angle": "deg"},
    "joints": [
        {"type": "revolute", "alpha": 90, "d": "d1"},
        {"type": "revolute", "a": "a2", "d": "-d2"},
        {"type": "revolute", "alpha": -90},
        {"type": "revolute", "alpha": 90, "d": "d4"},
        {"type": "revolute", "alpha": -90},
        {"type": "revolute", "d": "d6"},
    ],
}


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
