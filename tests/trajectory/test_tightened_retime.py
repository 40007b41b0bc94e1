"""time_optimal verifies its result against the true limits and re-solves with a limit tightened by
the overshoot; where the tightened problem is infeasible (a torque limit cut below what holds the
path against gravity) it slows the last parametrization it found instead of failing. The path is one
the planner produced on the benchmark's Panda problems (tests/data/panda_retime_tightened.csv) where
retiming used to fail ("no parametrization under the limits, gridpoint 41 of 142 with 134 requested")."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from manip import Robot
from manip.trajectory import time_optimal, timeopt

PATH = np.loadtxt(Path(__file__).parent.parent / "data" / "panda_retime_tightened.csv", delimiter=",")


@pytest.mark.parametrize("compiled", [True, False])
def test_an_infeasible_tightening_slows_the_found_motion(monkeypatch, compiled):
    monkeypatch.setattr(timeopt, "COMPILED", compiled)
    robot = Robot.load("panda")
    traj = time_optimal(robot, PATH, torque=True, gridpoints=134)
    t = np.linspace(0.0, traj.duration, 4001)
    q, qd, qdd = traj(t)
    assert np.allclose(q[0], PATH[0]) and np.allclose(q[-1], PATH[-1])
    vel = np.abs(qd).max(axis=0) / robot.velocity_limit
    tau = np.array([robot.inverse_dynamics(a, b, c) for a, b, c in zip(q, qd, qdd)])  # dense, independent
    assert vel.max() <= 1.0 + 1e-6
    assert (np.abs(tau).max(axis=0) / robot.effort_limit).max() <= 1.0 + 1e-3
