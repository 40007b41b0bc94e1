"""A time-optimal motion on a coarse grid stays within its limits between the samples its own check
takes (course notes, chapter 7: the retimed trajectory a controller follows).

``plan`` sizes toppra's grid by the path (20 to 200 points), so a ConstAccel piece can be long: the
torque of a planar2 plan peaked 4.5e-5 above the three samples a piece that ``peak_ratios`` took,
and ``plan`` refused its own trajectory. The reference here is independent of that check: the
torques by ``robot.inverse_dynamics`` at 4,000 evenly spaced instants.
"""

from __future__ import annotations

import numpy as np
import pytest

from manip import Robot
from manip.trajectory import time_optimal

#: the planar2 path (OMPL's RRT around a wall, seed 1) whose retiming on 68 gridpoints peaked over
#: its torque limit between the three samples a piece that were checked
PLANAR2_PATH = [
    [-0.7, 0.0],
    [-0.3166545880445218, -0.591178000047604],
    [0.06669082391095638, -1.182356000095208],
    [0.4500362358664345, -1.7735340001428122],
    [1.1684105215099911, -2.0166344911975265],
    [1.1566549446569183, -1.3489814127750634],
    [0.9283274723284591, -0.6744907063875317],
    [0.7, 0.0],
]


def _peaks(robot, traj) -> tuple[float, float]:
    t = np.linspace(0.0, traj.duration, 4000)
    Q, QD, QDD = (traj.derivative(t, k) for k in range(3))
    tau = np.array([robot.inverse_dynamics(q, v, a, friction=False) for q, v, a in zip(Q, QD, QDD)])
    return float((np.abs(QD) / robot.velocity_limit).max()), float((np.abs(tau) / robot.effort_limit).max())


@pytest.mark.parametrize("gridpoints", [50, 68, 90])
def test_the_planar2_path_stays_within_its_torque_limits(gridpoints):
    robot = Robot.load("planar2")
    v, tau = _peaks(robot, time_optimal(robot, np.array(PLANAR2_PATH), torque=True, gridpoints=gridpoints))
    assert v <= 1.0 and 0.9 < tau <= 1.0


@pytest.mark.parametrize("name, gridpoints", [("planar2", 20), ("puma560", 20), ("puma560", 40)])
def test_the_torques_stay_within_the_limits_between_the_samples(name, gridpoints):
    robot = Robot.load(name)
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(4):
        W = np.array([robot.home() + rng.uniform(-0.8, 0.8, robot.nq) for _ in range(4)])
        W = np.clip(W, robot.lower, robot.upper)
        v, tau = _peaks(robot, time_optimal(robot, W, torque=True, gridpoints=gridpoints))
        worst = max(worst, tau)
        assert v <= 1.0
    assert 0.9 < worst <= 1.0  # at the limit (time-optimal), never past it
