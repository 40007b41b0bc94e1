"""Robot.home(): the start pose inside the limits (issue 27: the Panda's neutral pose has its fourth joint at
0, outside [-176, -4] deg, so `manip plan panda` without --start always failed)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from manip import Robot


@pytest.mark.parametrize("name", ["panda", "ur5", "puma560", "stanford"])
def test_home_is_inside_the_limits_and_neutral_where_neutral_is(name):
    robot = Robot.load(name)
    q, q0 = robot.home(), pin.neutral(robot.model)
    lo, hi = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
    assert np.all((q >= lo) & (q <= hi))
    inside = (q0 >= lo) & (q0 <= hi)
    np.testing.assert_array_equal(q[inside], q0[inside])


def test_panda_fourth_joint_starts_at_the_middle_of_its_range():
    robot = Robot.load("panda")
    j = robot.joint_names.index("panda_joint4")
    # the URDF's limits of panda_joint4 (franka_description): [-3.0718, -0.0698] rad
    assert robot.home()[j] == pytest.approx(0.5 * (-3.0718 - 0.0698), abs=1e-6)
