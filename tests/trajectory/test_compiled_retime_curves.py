"""The compiled TOPP-RA against toppra's own (time_optimal with COMPILED = False: toppra's Python loop
and seidel solver, its constraints' RNEA by Pinocchio) on the curves plan retimes: the Panda's
polylines through tight()'s points, on the grid sized by the path (retime.grid_size), under its
velocity and torque limits: the same duration to rounding, the same motion, and within the limits at
9 points a piece by Pinocchio's own RNEA."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import manip.trajectory.timeopt as timeopt
from manip import Robot
from manip.planning.retime import TIGHT_DISTANCE, grid_size, tight
from manip.trajectory import time_optimal


def _pinocchio_torque_ratio(robot, traj) -> float:
    model, data = robot.model, robot.model.createData()
    b, c = traj.breaks, traj.coeffs
    worst = 0.0
    for k in range(len(c)):
        tau = np.linspace(0.0, b[k + 1] - b[k], 9)
        p = np.arange(c.shape[1])
        T = tau[:, None] ** p
        q, qd = T @ c[k], (T[:, :-1] * p[1:]) @ c[k, 1:]
        qdd = (T[:, :-2] * (p[2:] * (p[2:] - 1))) @ c[k, 2:]
        for i in range(len(tau)):
            worst = max(worst, float((np.abs(pin.rnea(model, data, q[i], qd[i], qdd[i])) / robot.effort_limit).max()))
    return worst


def test_the_compiled_passes_time_plans_curves_as_toppra_does(monkeypatch):
    robot = Robot.load("panda")
    rng = np.random.default_rng(28)
    for _ in range(4):
        W = np.array(list(robot.random_q(rng, int(rng.integers(3, 6)))))
        path = tight(W, TIGHT_DISTANCE)
        grid = grid_size(path, 200)
        monkeypatch.setattr(timeopt, "COMPILED", True)
        fast = time_optimal(robot, path, torque=True, gridpoints=grid)
        monkeypatch.setattr(timeopt, "COMPILED", False)
        ref = time_optimal(robot, path, torque=True, gridpoints=grid)
        assert fast.duration == pytest.approx(ref.duration, rel=1e-9)
        t = np.linspace(0.0, ref.duration, 201)
        assert np.abs(fast(t)[0] - ref(t)[0]).max() < 1e-7
        assert np.abs(fast(t)[1] / robot.velocity_limit).max() <= 1.0
        assert _pinocchio_torque_ratio(robot, fast) <= 1.0
