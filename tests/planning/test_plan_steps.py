"""plan's steps one by one: every PlanStatus it can end with, its argument errors, the accelerations of
torque=False computed once per robot, and the one cap of path checks (manip.limits.MAX_PATH_CHECKS)."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

import manip.planning.planner as planner_module
import manip.planning.retime as retime_module
from manip import Robot
from manip.collision import Scene
from manip.collision.scene import PathHit
from manip.errors import ArgumentError, OptionError, RobotError, ShapeError, SizeLimitError
from manip.limits import MAX_PATH_CHECKS
from manip.planning import PlanResult, PlanStatus, acceleration_limits, dense_check, plan
from manip.planning.certify import Certificate, certify
from manip.planning.retime import MAX_REPAIRS, retime
from manip.robot.dynamics import max_inertia
from manip.spatial import transform
from manip.trajectory import Trajectory, time_optimal

START, GOAL = [-0.7, 0.0], [0.7, 0.0]  # planar2: the straight path between them hits the wall


@pytest.fixture(scope="module")
def wall():
    arm = Robot.load("planar2")
    scene = Scene(arm)
    scene.add_box("wall", [0.2, 0.6, 0.3], transform(p=[1.4, 0.0, 0.0]))
    return scene


class _Free(Scene):
    """A stand-in scene with no obstacle for OMPL's checks, whose ``first_collision`` answers by a rule:
    to reach the steps after the search (the polyline check, the retiming, the certification). A Scene
    (plan takes no other object), built around one: what it does not answer itself, the inner scene does."""

    def __init__(self, robot, hit_if=lambda P: False, resolution=0.02):  # noqa: D107 - no Scene.__init__ on purpose
        self.robot, self.hit_if, self.resolution, self.checks = robot, hit_if, resolution, 0
        self._free = Scene(robot)  # no obstacle, no checked pair: what the certificate reads

    def __getattr__(self, name):  # the certificate's queries (geometry_model, clearance_check, ...)
        return getattr(self.__dict__["_free"], name)

    def in_collision(self, q) -> bool:
        return False

    def path_free(self, qa, qb, resolution=None) -> bool:
        return True

    def first_collision(self, P, resolution=None):
        return PathHit(0, 0.5, np.array(P[0], dtype=float), [("link2", "box")]) if self.hit_if(P) else None

    def sphere_checker(self):  # no sphere checker before the rule: the dense check asks first_collision
        raise RobotError("_Free: a stand-in scene has no sphere checker")


def test_success_and_the_end_checks(wall):
    arm = wall.robot
    ok = plan(arm, wall, START, GOAL, seed=0)
    assert ok.success and ok.status is PlanStatus.SUCCESS and ok.reason == "planned"
    r = plan(arm, wall, START, GOAL, seed=0, retime=False)
    assert r.status is PlanStatus.SUCCESS and r.reason == "planned (not retimed)" and r.trajectory is None
    r = plan(arm, wall, [4.0, 0.0], GOAL)  # beyond theta1's +180 deg
    assert r.status is PlanStatus.START_OUTSIDE_LIMITS and not r.success and r.checks == 0
    assert r.reason == "start: outside the joint limits (joint 'theta1' q[0] = 4 not in [-3.14159, 3.14159])"
    inside = [0.0, 0.0]  # the arm stretched along x runs through the wall
    assert wall.in_collision(inside)
    r = plan(arm, wall, inside, GOAL)
    assert r.status is PlanStatus.START_IN_COLLISION and r.reason.startswith("start in collision: ")
    r = plan(arm, wall, START, inside)
    assert r.status is PlanStatus.NO_FREE_GOAL and "wall" in r.reason and r.checks == 0
    r = plan(arm, wall, START, [0.0, 4.0])
    assert r.status is PlanStatus.NO_FREE_GOAL
    assert r.reason.startswith("goal: no collision-free goal state (the goal configuration outside the joint limits: ")


def test_a_path_the_scene_refuses_after_the_search(wall):
    arm = wall.robot
    r = plan(
        arm, _Free(arm, hit_if=lambda P: True), START, GOAL, seed=0, checker="meshes"
    )  # coal's word on each segment
    assert r.status is PlanStatus.PATH_COLLIDES and not r.success and r.path is None and r.goal is not None
    assert r.reason == "the planner's path collides at waypoint segment 0: link2 and box"


def test_a_trajectory_that_the_dense_check_refuses(wall, monkeypatch):
    arm = wall.robot
    dense = _Free(arm, hit_if=lambda P: len(P) > 20)  # the waypoints pass, the dense samples do not
    # the retiming's check certifies first and asks the dense check only of what it cannot certify
    # (a real scene's certified trajectory is free at its samples): here the certificate (of the empty
    # inner scene) is made to fail without a hit, so that the stand-in's dense check decides
    monkeypatch.setattr(retime_module, "certify", lambda *a, **k: Certificate(False, "stand-in: not proven", 1))
    r = plan(arm, dense, START, GOAL, seed=0)
    assert r.status is PlanStatus.TRAJECTORY_COLLIDES and r.segmentwise and r.repairs == MAX_REPAIRS + 1
    assert r.reason == "retimed trajectory collides: link2 and box" and r.trajectory is not None


def test_retiming_failures_are_a_result(wall):
    arm = wall.robot
    r = plan(arm, _Free(arm), START, GOAL, seed=0, resolution=1e-9)  # a dense check over the cap
    assert r.status is PlanStatus.RETIME_FAILED and not r.success and r.path is not None
    assert r.reason.startswith("retiming: planning.plan: resolution = 1e-09: ") and f"{MAX_PATH_CHECKS:,}" in r.reason


def test_a_trajectory_over_the_velocity_limits(wall, monkeypatch):
    arm = wall.robot

    def too_fast(robot, scene, P, resolution, torque=True, acc=None, **kwargs):  # the certified path, twice as fast
        traj, info = retime(robot, scene, P, resolution, torque=torque, acc=acc, **kwargs)
        c = traj.coeffs * (2.0 ** np.arange(traj.coeffs.shape[1]))[None, :, None]
        fast = Trajectory(traj.breaks / 2.0, c)
        return fast, {**info, "certificate": certify(scene, fast)}

    monkeypatch.setattr(planner_module, "_retime", too_fast)
    r = plan(arm, wall, START, GOAL, seed=0)
    assert r.status is PlanStatus.TRAJECTORY_OVER_LIMITS and not r.success and r.velocity_ratio > 1.5
    assert r.reason.startswith("retimed trajectory exceeds a limit (velocity ")


def test_statuses_are_enum_members_and_success_follows_them():
    assert all(isinstance(s.value, str) for s in PlanStatus) and len({s.value for s in PlanStatus}) == len(PlanStatus)
    assert PlanStatus.SUCCESS != "success"  # compared with `is`, never with a string
    with pytest.raises(ArgumentError):
        PlanResult(True, "planned", PlanStatus.NO_FREE_GOAL)
    with pytest.raises(ArgumentError):
        PlanResult(False, "planned", PlanStatus.SUCCESS)


def test_out_of_range_options_are_argument_errors(wall):
    arm = wall.robot
    for kwargs in ({"resolution": -1.0}, {"resolution": 0.0}, {"time_limit": 0.0}, {"time_limit": 601.0}):
        with pytest.raises(ArgumentError) as exc:
            plan(arm, wall, START, GOAL, **kwargs)
        name, value = next(iter(kwargs.items()))
        assert not isinstance(exc.value, ShapeError) and exc.value.argument == name
        assert str(exc.value).startswith(f"planning.plan: {name} = {value!r}: expected ")
    with pytest.raises(ShapeError):  # not a number: a type, not a range
        plan(arm, wall, START, GOAL, resolution="fine")
    with pytest.raises(ShapeError):
        plan(arm, wall, START, GOAL, time_limit=math.nan)
    with pytest.raises(OptionError):
        plan(arm, wall, START, GOAL, planner="RRTConect")
    traj = time_optimal(arm, np.array([START, GOAL]), torque=True, gridpoints=50)
    with pytest.raises(ArgumentError, match=r"^planning\.dense_check: resolution = 0\.0: expected "):
        dense_check(arm, wall, traj, 0.0)
    with pytest.raises(ArgumentError, match=r"^planning\.retime\.retime: resolution = -0\.1: expected "):
        retime(arm, wall, np.array([START, GOAL]), -0.1)


def test_torque_false_computes_max_inertia_once_per_robot(monkeypatch):
    arm = Robot.load("planar2")  # a new Robot: nothing is known about it yet
    scene = Scene(arm)
    scene.add_box("wall", [0.2, 0.6, 0.3], transform(p=[1.4, 0.0, 0.0]))
    calls = []

    def counting(robot, samples=2000, seed=0):
        calls.append(samples)
        return max_inertia(robot, samples, seed)

    monkeypatch.setattr(planner_module, "max_inertia", counting)
    assert plan(arm, scene, START, GOAL, seed=0).success and calls == []  # torque=True bounds the torques
    a = plan(arm, scene, START, GOAL, seed=0, torque=False)
    b = plan(arm, scene, START, GOAL, seed=1, torque=False)
    assert a.success and b.success and calls == [200]  # the second plan reuses the first one's
    acc = acceleration_limits(arm)
    assert np.array_equal(acc, arm.effort_limit / max_inertia(arm, 200)[0]) and not acc.flags.writeable
    assert calls == [200]


def test_planning_imports_no_controller():
    """max_inertia comes from robot.dynamics: planning does not depend on control at all."""
    for path in Path(planner_module.__file__).parent.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                module = "." * node.level + (node.module or "")
                assert module not in ("..control", "manip.control") and not module.startswith(
                    ("..control.", "manip.control.")
                ), f"{path.name} imports {module}"


def test_one_cap_for_path_checks_and_dense_checks(wall):
    arm = wall.robot
    with pytest.raises(SizeLimitError) as exc:  # 1.4 rad at 1e-7 rad: 14 million checks
        wall.path_free(START, GOAL, resolution=1e-7)
    assert exc.value.argument == "resolution" and f"{MAX_PATH_CHECKS:,}" in str(exc.value)
    with pytest.raises(SizeLimitError):  # so fine that the count would overflow the integers: refused
        wall.first_collision(np.array([START, GOAL]), resolution=1e-300)
    traj = time_optimal(arm, np.array([START, GOAL]), torque=True, gridpoints=50)
    steps = traj.duration * float(arm.velocity_limit.max()) * 1.01
    with pytest.raises(SizeLimitError) as exc:
        dense_check(arm, wall, traj, steps / MAX_PATH_CHECKS)
    assert exc.value.argument == "resolution" and "samples of a" in str(exc.value)
