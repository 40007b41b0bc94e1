"""Constrained planning problems for the Panda among the bench boxes (tests/support/recheck.BENCH_BOXES),
and an independent check of a trajectory against an orientation constraint with plain Pinocchio FK."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

#: "keep a cup upright": the hand's z (the Panda's tool points down) within 10 degrees of world -z
UPRIGHT = {"kind": "orientation", "tolerance_deg": 10.0, "axis": [0.0, 0.0, 1.0], "world_axis": [0.0, 0.0, -1.0]}


def upright_configurations(scene, n: int, seed: int, tolerance_deg: float = 5.0) -> list[np.ndarray]:
    """n collision-free Panda configurations (fingers at 0.02 m) whose hand z is within
    ``tolerance_deg`` of world -z: random configurations with the wrist turned by Gauss-Newton on the
    angle alone (plain Pinocchio; not the planner's projection), rejected if they collide."""
    robot, rng, out = scene.robot, np.random.default_rng(seed), []
    model, data = robot.model, robot.model.createData()
    fid = model.getFrameId(robot.ee)
    while len(out) < n:
        q = robot.random_q(rng)
        q[7:] = 0.02
        for _ in range(50):
            pin.computeJointJacobians(model, data, q)
            pin.updateFramePlacements(model, data)
            a = data.oMf[fid].rotation[:, 2]
            angle = math.acos(max(-1.0, min(1.0, -a[2])))
            if angle <= math.radians(tolerance_deg):
                break
            axis = np.cross(a, [0.0, 0.0, -1.0])
            axis /= max(np.linalg.norm(axis), 1e-12)
            J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[3:, :7]
            g = axis @ J
            q[:7] = np.clip(
                q[:7] + g * (angle - math.radians(tolerance_deg) / 2) / (g @ g),
                robot.lower[:7] + 0.02,
                robot.upper[:7] - 0.02,
            )
        else:
            continue
        if angle <= math.radians(tolerance_deg) and not scene.in_collision(q):
            out.append(q.copy())
    return out


def worst_tilt_deg(robot, traj, n: int = 2000) -> float:
    """The largest angle [deg] between the hand's z and world -z over n + 1 samples of ``traj`` (plain FK)."""
    model, data = robot.model, robot.model.createData()
    fid = model.getFrameId(robot.ee)
    worst = 0.0
    for q in traj(np.linspace(0.0, traj.duration, n + 1))[0]:
        pin.framesForwardKinematics(model, data, q)
        worst = max(worst, math.degrees(math.acos(max(-1.0, min(1.0, -data.oMf[fid].rotation[2, 2])))))
    return worst
