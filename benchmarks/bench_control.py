"""Task-space and force control benchmark: one control step of OperationalSpace, HybridForcePosition
and CartesianImpedance on the Panda (and the Puma 560), against the raw Pinocchio calls a step needs
(forwardKinematics with v, computeJointJacobians, updateFramePlacement(...).homogeneous, getFrameJacobian,
getFrameClassicalAcceleration(...).vector, crba, rnea(q, v, 0): the calls the compiled step of
manip.control.fast makes, with no Python arithmetic around them), medians of 5,000 calls timed in
turns, same process. OperationalSpace and HybridForcePosition run Pinocchio plus one compiled kernel
call; CartesianImpedance still takes the numpy path.

    python benchmarks/bench_control.py

Target: one OperationalSpace / HybridForcePosition step on the Panda <= 30 us median (issue 25).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from _harness import print_rows, timeit_interleaved, write

from manip import Robot, control

N = 5000
Q = {
    "panda": np.array([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785, 0.02, 0.02]),
    "puma560": np.array([0.0, 0.6, -0.3, 0.0, 0.5, 0.0]),
}


def raw_calls(robot, q, v):
    m, d = robot.model, robot.data
    fid, lwa, zero = robot.frame_id(), pin.ReferenceFrame.LOCAL_WORLD_ALIGNED, np.zeros(robot.nv)

    def raw():
        pin.forwardKinematics(m, d, q, v, zero)
        pin.computeJointJacobians(m, d)
        _ = pin.updateFramePlacement(m, d, fid).homogeneous
        pin.getFrameJacobian(m, d, fid, lwa)
        _ = pin.getFrameClassicalAcceleration(m, d, fid, lwa).vector
        pin.crba(m, d, q)
        pin.rnea(m, d, q, v, zero)

    return raw


def run() -> list[dict]:
    rows = []
    for name in ("panda", "puma560"):
        robot = Robot.load(name)
        q = Q[name]
        v = np.random.default_rng(1).uniform(-0.5, 0.5, robot.nv)
        T0 = robot.fk(q)
        T1 = T0.copy()
        T1[1, 3] += 0.3
        line = control.pose_line(T0, T1, 4.0, v_max=0.1)
        posture = q if robot.nv > 6 else None
        wrench = np.array([0.0, 0.0, 10.0, 0.0, 0.0, 0.0])  # the table pushing up on the tool (tool = world axes here)
        ctrls = {
            "OperationalSpace": (control.OperationalSpace(robot, line, kp=400.0, posture=posture), False),
            "HybridForcePosition": (
                control.HybridForcePosition(
                    robot,
                    line,
                    [0, 0, 1, 0, 0, 0],
                    [0, 0, -10.0, 0, 0, 0],
                    kp=400.0,
                    force_kp=1.0,
                    force_ki=5.0,
                    force_kd=200.0,
                    posture=posture,
                ),
                True,
            ),  # fmt: skip
            "CartesianImpedance": (control.CartesianImpedance(robot, line, stiffness=2000.0, posture=posture), False),
        }
        fns = {"raw": raw_calls(robot, q, v)}
        for label, (c, reads) in ctrls.items():
            args = (1.0, q, v, wrench) if reads else (1.0, q, v)
            fns[label] = lambda c=c, args=args: c(*args)
        t = timeit_interleaved(fns, {k: N for k in fns})
        for label in ctrls:
            rows.append(
                {
                    "name": f"{label} step {name}",
                    "manip": t[label],
                    "raw": t["raw"],
                    "ratio": t[label]["median"] / t["raw"]["median"],
                }
            )
    return rows


if __name__ == "__main__":
    rows = run()
    print_rows("Control step (median per call; raw: the Pinocchio calls alone)", rows)
    print(f"wrote {write('control', rows)}")
