"""Task-space dynamics benchmark: taskspace.task_dynamics (Lambda, mu, p, J_bar, N of the end effector)
against the raw Pinocchio calls it is built from (computeMinverse, the frame Jacobian and its time
variation, gravity and nonlinear effects), on the Panda and the Puma 560 (medians, in turns, same
process), and the Toolbox's inertia_x + coriolis_x + gravload_x on the Puma when it is installed.

    python benchmarks/bench_taskspace.py

Target: task_dynamics <= 1.5x the raw calls (issue 25).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from _harness import print_rows, timeit_interleaved, toolbox, write

from manip import Robot, taskspace

N = 5000


def raw_calls(robot, q, v):
    """The Pinocchio calls task_dynamics needs, with no Python around them."""
    m, d = robot.model, robot.data
    fid, lwa = robot.frame_id(), pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    def raw():
        pin.computeMinverse(m, d, q)
        pin.computeJointJacobiansTimeVariation(m, d, q, v)
        pin.updateFramePlacements(m, d)
        pin.getFrameJacobian(m, d, fid, lwa)
        pin.getFrameJacobianTimeVariation(m, d, fid, lwa)
        pin.computeGeneralizedGravity(m, d, q)
        pin.nonLinearEffects(m, d, q, v)

    return raw


def run() -> list[dict]:
    rows = []
    rtb = toolbox()
    for name in ("panda", "puma560"):
        robot = Robot.load(name)
        rng = np.random.default_rng(1)
        q, v = robot.random_q(rng), rng.uniform(-1, 1, robot.nv)
        fns = {
            "manip": lambda robot=robot, q=q, v=v: taskspace.task_dynamics(robot, q, v),
            "raw": raw_calls(robot, q, v),
        }
        n = {"manip": N, "raw": N}
        if rtb is not None and name == "puma560":
            p = rtb.models.DH.Puma560()
            fns["toolbox"] = lambda p=p, q=q, v=v: (
                p.inertia_x(q, representation=None),
                p.coriolis_x(q, v, representation=None),
                p.gravload_x(q, representation=None),
            )
            n["toolbox"] = 200
        t = timeit_interleaved(fns, n)
        row = {"name": f"task_dynamics {name}", **t, "ratio": t["manip"]["median"] / t["raw"]["median"]}
        if "toolbox" in t:
            row["speedup_vs_toolbox"] = t["toolbox"]["median"] / t["manip"]["median"]
        rows.append(row)
    return rows


if __name__ == "__main__":
    rows = run()
    print_rows("Task-space dynamics (median per call)", rows)
    print(f"wrote {write('taskspace', rows)}")
