"""Sequences benchmark: Robot calls given q (and v, a) as a tuple or a list, against the same call
given arrays and the raw Pinocchio call on arrays (medians of 10,000 calls in groups of 10, in turns,
same process; Puma 560 and Panda). A tuple such as ``table.poses["qn"]`` once cost 38 us in ``fk``
(Pinocchio's bindings refuse anything but an array, slowly); it takes the fast path now.

    python benchmarks/bench_sequences.py

Target: a tuple or list call costs the array call plus its conversion to arrays (about 0.3-0.5 us
an argument of 6-9 numbers on a quiet machine), not a failed call into Pinocchio.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from _harness import print_rows, timeit_interleaved, write

from manip import Robot

N = 10000


def calls(robot):
    """(name, manip call on (q, v, a), raw call on arrays) for each q-taking hot call."""
    m, d, fid = robot.model, robot.data, robot.frame_id(None)
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    return [
        (
            "fk",
            lambda q, v, a: robot.fk(q),
            lambda q, v, a: (pin.forwardKinematics(m, d, q), pin.updateFramePlacement(m, d, fid)),
        ),
        ("jacobian", lambda q, v, a: robot.jacobian(q), lambda q, v, a: pin.computeFrameJacobian(m, d, q, fid, lwa)),
        ("mass_matrix", lambda q, v, a: robot.mass_matrix(q), lambda q, v, a: pin.crba(m, d, q)),
        ("gravity", lambda q, v, a: robot.gravity(q), lambda q, v, a: pin.computeGeneralizedGravity(m, d, q)),
        (
            "nonlinear_effects",
            lambda q, v, a: robot.nonlinear_effects(q, v),
            lambda q, v, a: pin.nonLinearEffects(m, d, q, v),
        ),
        (
            "inverse_dynamics",
            lambda q, v, a: robot.inverse_dynamics(q, v, a, None, False),
            lambda q, v, a: pin.rnea(m, d, q, v, a),
        ),
        (
            "forward_dynamics",
            lambda q, v, a: robot.forward_dynamics(q, v, a, False),
            lambda q, v, a: pin.aba(m, d, q, v, a),
        ),
    ]


def _variants(ours, raw, arrays) -> dict:
    """The call on tuples, on lists and on arrays, and the raw call on arrays."""
    tuples, lists = tuple(tuple(x.tolist()) for x in arrays), tuple(x.tolist() for x in arrays)
    return {
        "tuple": lambda: ours(*tuples),
        "list": lambda: ours(*lists),
        "manip": lambda: ours(*arrays),
        "raw": lambda: raw(*arrays),
    }


def run() -> list[dict]:
    rows = []
    for name in ("puma560", "panda"):
        robot = Robot.load(name)
        rng = np.random.default_rng(0)
        q, v, a = robot.random_q(rng), rng.uniform(-1, 1, robot.nv), rng.uniform(-1, 1, robot.nv)
        for call, ours, raw in calls(robot):
            fns = _variants(ours, raw, (q, v, a))
            t = timeit_interleaved(fns, dict.fromkeys(fns, N))
            raw_s = t["raw"]["median"]
            rows.append(
                {
                    "name": f"{call} {name} (tuple / list / array)",
                    **t,
                    "ratio": t["tuple"]["median"] / raw_s,
                    "list_ratio": round(t["list"]["median"] / raw_s, 2),
                    "array_ratio": round(t["manip"]["median"] / raw_s, 2),
                    "tuple_us": round(t["tuple"]["median"] * 1e6, 2),
                    "list_us": round(t["list"]["median"] * 1e6, 2),
                }
            )
    return rows


if __name__ == "__main__":
    rows = run()
    print_rows("q as a tuple or a list (median per call; ratio: tuple / raw on arrays)", rows)
    print(f"wrote {write('sequences', rows)}")
