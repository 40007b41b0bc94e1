"""Reasons a user can act on (issue 29): plan's PlanResult tells apart a goal pose no IK solution
reaches, one that IK reaches but where every solution collides (the pairs named), a start in
collision (the pairs named) and a search that ran out of its budget; and ``group=`` plans an SRDF
group's joints alone. References: ik.solve without a scene, scene.collisions at its solution."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from manip import Robot, ik
from manip.collision import Scene
from manip.errors import MimicWarning, OptionError
from manip.planning import PlanStatus, plan


@pytest.fixture(scope="module")
def puma():
    return Robot.load("puma560")


def _box_at(scene, name, T, size=0.12):
    M = np.eye(4)
    M[:3, 3] = T[:3, 3]
    scene.add_box(name, [size] * 3, M)


def test_a_goal_pose_inside_a_box_says_every_solution_collides(puma):
    q_goal = np.array([0.3, -0.6, 0.4, 0.2, 0.5, 0.1])
    T = puma.fk(q_goal)
    scene = Scene(puma)
    _box_at(scene, "box", T)
    reached = ik.solve(puma, T)  # the reference: IK reaches the pose, and there it hits the box
    assert reached.success and any("box" in pair for pair in scene.collisions(reached.q))
    res = plan(puma, scene, puma.home(), T, max_checks=2000)
    assert res.status is PlanStatus.NO_FREE_GOAL and not res.success
    assert "unreachable" not in res.reason
    assert "every IK solution found collides" in res.reason and "box" in res.reason, res.reason


def test_an_unreachable_pose_says_so(puma):
    T = np.eye(4)
    T[:3, 3] = [5.0, 0.0, 0.5]
    res = plan(puma, Scene(puma), puma.home(), T, max_checks=2000)
    assert res.status is PlanStatus.NO_IK_SOLUTION and "unreachable" in res.reason


def test_a_start_in_collision_names_the_pairs(puma):
    scene = Scene(puma)
    start = puma.home()
    _box_at(scene, "block", puma.fk(start))
    pairs = scene.collisions(start)
    assert pairs
    res = plan(puma, scene, start, np.array([0.5, -0.3, 0.2, 0.0, 0.3, 0.0]), max_checks=2000)
    assert res.status is PlanStatus.START_IN_COLLISION
    assert "block" in res.reason and all(a in res.reason for a, _ in pairs)


def test_a_spent_budget_is_a_search_failure(puma):
    scene = Scene(puma)
    start, goal = np.array([-0.9, -0.5, 0.3, 0, 0.2, 0]), np.array([0.9, -0.5, 0.3, 0, 0.2, 0])
    _box_at(scene, "post", puma.fk(0.5 * (start + goal)), size=0.2)  # on the straight path's middle
    assert not scene.in_collision(start) and not scene.in_collision(goal) and not scene.path_free(start, goal)
    res = plan(puma, scene, start, goal, max_checks=1)
    assert res.status is PlanStatus.SEARCH_FAILED and "check" in res.reason, res.reason


@pytest.mark.slow  # the Panda and the compiled search's first use in the process (minutes under load)
def test_a_group_plans_its_joints_alone():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MimicWarning)
        panda = Robot.load("panda")
    arm = [panda.model.joints[panda.model.getJointId(j)].idx_q for j in panda.groups["arm"]]
    start, goal = panda.home(), panda.named_pose("default")
    res = plan(panda, Scene(panda), start, goal, group="arm", max_checks=5000, retime=False)
    assert res.success, res.reason
    assert list(res.joints) == arm
    others = np.setdiff1d(np.arange(panda.nq), arm)
    np.testing.assert_array_equal(res.path[:, others], np.tile(start[others], (len(res.path), 1)))
    np.testing.assert_allclose(res.path[-1, arm], goal[arm])
    with pytest.raises(OptionError) as info:
        plan(panda, Scene(panda), start, goal, group="legs")
    assert "arm" in str(info.value)
