"""plan(constraints=...): an orientation constraint kept at every sample of the certified trajectory,
checked by plain Pinocchio FK (tests/support/constrained.py); refusals at the start and the goal named."""

from __future__ import annotations

import math

import numpy as np
import pytest

from manip.errors import ManipError
from manip.planning import PlanStatus, plan
from manip.planning import constraints as C
from tests.support.constrained import UPRIGHT, upright_configurations, worst_tilt_deg
from tests.support.recheck import bench_scene


@pytest.fixture(scope="module")
def scene():
    return bench_scene()


def _pairs(scene, n, seed):
    Q = upright_configurations(scene, 2 * n, seed)
    return list(zip(Q[::2], Q[1::2]))


@pytest.mark.slow  # three constrained plans: about 10 s quiet, 30 s under load (the 30 run in the benchmark)
def test_a_few_held_out_problems_keep_the_cup_upright_at_every_sample(scene):
    con = C.from_spec(UPRIGHT)
    solved = 0
    for k, (a, b) in enumerate(_pairs(scene, 3, seed=77)):
        r = plan(scene.robot, scene, a, b, constraints=[con], time_limit=30.0, seed=k)
        assert r.status in (PlanStatus.SUCCESS, PlanStatus.SEARCH_FAILED), r.reason
        if r.success:
            solved += 1
            assert worst_tilt_deg(scene.robot, r.trajectory) <= 10.0 + 1e-9
            assert np.abs(r.trajectory(np.array([0.0]))[0][0] - a).max() < 1e-9
    assert solved >= 2


def test_a_start_or_goal_outside_the_constraint_is_named(scene):
    robot = scene.robot
    ((a, b),) = _pairs(scene, 1, seed=5)
    tilted = a.copy()
    middle = (robot.lower[5] + robot.upper[5]) / 2
    tilted[5] += 0.6 if a[5] < middle else -0.6  # the wrist's pitch: the hand's z leaves the 10 degree cone
    assert robot.within_limits(tilted) and not scene.in_collision(tilted)
    con = C.from_spec(UPRIGHT)
    assert C.violations(robot, (con,), tilted)
    r = plan(robot, scene, tilted, b, constraints=[con])
    assert r.status is PlanStatus.CONSTRAINT_UNSATISFIABLE and "at start" in r.reason and "within 10 deg" in r.reason
    r = plan(robot, scene, a, tilted, constraints=[con])
    assert r.status is PlanStatus.CONSTRAINT_UNSATISFIABLE and "at goal" in r.reason


def test_a_position_constraint_keeps_the_origin_in_its_box(scene):
    robot = scene.robot
    ((a, b),) = _pairs(scene, 1, seed=11)
    pa, pb = robot.fk(a)[:3, 3], robot.fk(b)[:3, 3]
    center, size = (pa + pb) / 2, np.abs(pa - pb) + 0.3
    box = C.PositionConstraint(center=center, size=size)
    r = plan(robot, scene, a, b, constraints=[box], time_limit=30.0)
    assert r.success, r.reason
    for q in r.trajectory(np.linspace(0.0, r.trajectory.duration, 1001))[0]:
        assert (np.abs(robot.fk(q)[:3, 3] - center) <= size / 2 + 1e-9).all()


def test_the_certificate_refuses_a_trajectory_that_leaves_the_cone_between_samples(scene):
    """A straight joint motion from upright through a 40 degree tilt and back: its two ends satisfy
    the cone, its middle does not; the certificate finds it."""
    from manip.trajectory import time_optimal

    robot = scene.robot
    a = upright_configurations(scene, 1, seed=3)[0]
    mid = a.copy()
    mid[5] += math.radians(40)
    traj = time_optimal(robot, np.array([a, mid, a]), torque=True, gridpoints=200)
    con = C.from_spec(UPRIGHT)
    cert = C.certify(robot, traj, (con,))
    assert not cert.certified and "violates" in cert.reason
    still = time_optimal(robot, np.array([a, a + 1e-3]), torque=True, gridpoints=50)
    assert C.certify(robot, still, (con,)).certified


def test_constraints_from_the_scene_file_form_are_checked():
    con = C.from_spec({"kind": "orientation", "tolerance_deg": 15})
    assert math.isclose(con.tolerance, math.radians(15))
    for bad in (
        {"kind": "nope"},
        {"kind": "orientation", "tolerance_deg": 0},
        {"kind": "position", "size": [1, 0, 1]},
        {"kind": "orientation", "colour": 1},
    ):
        with pytest.raises(ManipError):
            C.from_spec(bad)
