"""A zero-length plan (start = goal) is a success: a constant trajectory, checked and certified like any
other (issue 27: it ended in "FAILED: retiming ... the waypoints do not move"); start and goal outside
the limits are refused naming the joint; plan's callers start from Robot.home() by default."""

from __future__ import annotations

import numpy as np
import pytest

from manip import Robot
from manip.collision import Scene
from manip.planning import PlanStatus, plan
from manip.planning.retime import HOLD_DURATION, retime
from manip.spatial import transform


@pytest.fixture(scope="module")
def puma():
    robot = Robot.load("puma560")
    scene = Scene(robot)
    scene.add_box("box", [0.2, 0.2, 0.2], transform(p=[0.9, 0.0, 0.3]))
    return robot, scene


@pytest.mark.parametrize("retimed", [True, False])
def test_start_equal_to_goal_is_a_successful_plan(puma, retimed):
    robot, scene = puma
    q = robot.home()
    r = plan(robot, scene, q, q.copy(), retime=retimed)
    assert r.success and r.status is PlanStatus.SUCCESS, r.reason
    assert np.array_equal(r.path, np.stack([q, q])) and r.path_length == 0.0 and np.array_equal(r.goal, q)
    if retimed:
        traj = r.trajectory
        assert traj.duration == HOLD_DURATION and r.dense_checks >= 2 and r.certify_checks > 0
        Q, QD, QDD = traj(np.linspace(-1.0, 2.0, 7))
        assert np.array_equal(Q, np.tile(q, (7, 1))) and not QD.any() and not QDD.any()
        assert r.velocity_ratio == 0.0 and r.torque_ratio <= 1.0  # holding against gravity, inside the limits


def test_a_start_in_collision_stays_refused_even_when_it_is_the_goal(puma):
    robot, scene = puma
    inside = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    blocked = Scene(robot)
    blocked.add_box("on the arm", [0.3, 0.3, 0.3], robot.fk(inside, "link3"))
    assert blocked.in_collision(inside)
    r = plan(robot, blocked, inside, inside)
    assert r.status is PlanStatus.START_IN_COLLISION and not r.success


def test_retime_holds_a_path_that_does_not_move(puma):
    robot, scene = puma
    q = robot.home()
    traj, info = retime(robot, scene, np.stack([q, q, q]), 0.02)
    assert traj.name == "hold" and info["hit"] is None and info["certificate"].certified


def test_start_and_goal_outside_the_limits_are_named(puma):
    robot, scene = puma
    panda = Robot.load("panda")
    r = plan(panda, Scene(panda), panda.neutral(), panda.home())  # the Panda's neutral joint 4 = 0 is outside
    assert r.status is PlanStatus.START_OUTSIDE_LIMITS
    assert "joint 'panda_joint4' q[3] = 0 not in [-3.0718, -0.0698]" in r.reason
    q = robot.home()
    far = q.copy()
    far[1] = 10.0
    r = plan(robot, scene, q, far)
    assert (
        r.status is PlanStatus.NO_FREE_GOAL
        and "outside the joint limits: joint" in r.reason
        and "q[1] = 10" in r.reason
    )


@pytest.mark.slow  # the page's viewer takes about 10 s to start
def test_the_panda_plans_from_home_by_default(tmp_path):
    """``manip plan panda`` without --start starts at Robot.home() (it always failed from neutral)."""
    from manip import cli

    (tmp_path / "scene.yaml").write_text("obstacles:\n  - {name: b, box: [0.1, 0.1, 0.1], xyz: [0.8, 0.8, 0.8]}\n")
    goal = Robot.load("panda").home()
    goal[0] += 0.3
    argv = ["plan", "panda", "--scene", str(tmp_path / "scene.yaml"), "--goal", *map(str, goal)]
    assert cli.main([*argv, "--out", str(tmp_path / "out")]) == 0
