"""plan() on the sphere checker: the compiled RRTConnect and its shortcutting (manip.planning.rrt), OMPL's
planners on both checkers, the meshes' behaviour kept, and every path re-checked by plain Pinocchio + coal
(tests/support/recheck.py): the trajectory densely, the polyline at 2e-3 rad between its waypoints."""

from __future__ import annotations

import numpy as np
import pytest

from manip import Robot
from manip.collision import Scene
from manip.errors import OptionError, RobotError
from manip.planning import PlanStatus, plan
from manip.spatial import transform
from tests.support.recheck import BENCH_BOXES, colliding_samples, panda_problems

BOXES = BENCH_BOXES  # benchmarks/bench_planning.py's scene (tests/support/recheck.py)
START, GOAL = [-0.7, 0.0], [0.7, 0.0]  # planar2: the straight path between them hits the wall
#: what main's plan (OMPL RRTConnect on coal, before the sphere checker) returned for the planar2 wall,
#: seed 0, retime=False, max_checks=2000: checker="meshes" must give it again
MESHES_PATH = [
    [-0.7, 0.0],
    [0.20737996246033508, -1.300004516426056],
    [0.6610699436905025, -1.9500067746390841],
    [1.6134373579783972, -1.661823282200161],
    [0.7, 0.0],
]
MESHES_CHECKS = 4100


@pytest.fixture(scope="module")
def panda():
    s = Scene(Robot.load("panda"))
    for name, size, T in BOXES:
        s.add_box(name, size, T)
    return s


@pytest.fixture(scope="module")
def wall():
    arm = Robot.load("planar2")
    scene = Scene(arm)
    scene.add_box("wall", [0.2, 0.6, 0.3], transform(p=[1.4, 0.0, 0.0]))
    return scene


class _Polyline:
    """A polyline P [m x nq] as colliding_samples reads a trajectory: waypoint i at time i, straight
    between (so that a time step of h moves every joint by at most h times the largest segment)."""

    def __init__(self, P):
        self.P, self.duration = np.asarray(P, dtype=float), float(len(P) - 1)

    def __call__(self, t):
        k = np.minimum(np.floor(t).astype(int), len(self.P) - 2)
        f = (t - k)[:, None]
        return (self.P[k] + f * (self.P[k + 1] - self.P[k]),)


def _recheck(robot, P=None, traj=None, step=2e-3):
    """Colliding samples of the trajectory (at half the scene's resolution) or of the polyline P (every
    joint at most ``step`` apart), by plain Pinocchio + coal."""
    obstacles = [("box", size, T) for _, size, T in BOXES]
    if traj is not None:
        return colliding_samples(
            robot.model,
            robot.urdf,
            robot.package_dirs,
            robot.srdf,
            obstacles,
            traj,
            0.02,
            float(robot.velocity_limit.max()),
        )
    vmax = float(np.abs(np.diff(P, axis=0)).max())
    return colliding_samples(
        robot.model, robot.urdf, robot.package_dirs, robot.srdf, obstacles, _Polyline(P), 2 * step, vmax
    )


def _on_spheres(panda, n):
    """The first n of the benchmark's problems whose start and goal the (conservative) spheres call free:
    the others plan on the meshes (tested apart)."""
    checker = panda.sphere_checker()
    return [(qa, qb) for qa, qb in panda_problems(panda, 40, 2026) if checker.free(qa) and checker.free(qb)][:n]


@pytest.fixture(scope="module")
def solved(panda):
    """Plans of seven of the benchmark's problems on the spheres (a check budget: the same plans under any
    load): some solved within it (the stand-in sphere model of the kernel branch leaves narrow passages;
    all 40 problems, with a time budget, are benchmarks/bench_planning.py's)."""
    out = []
    for k, (qa, qb) in enumerate(_on_spheres(panda, 7)):
        out.append((qa, qb, plan(panda.robot, panda, qa, qb, seed=k, max_checks=30_000)))
    return out


def test_panda_problems_on_the_spheres_are_free_on_the_meshes(panda, solved):
    """Solved on the spheres by the compiled RRTConnect; the trajectory and the polyline (at 2e-3 rad)
    free by plain Pinocchio + coal; the split of times filled."""
    robot = panda.robot
    assert sum(r.success for _, _, r in solved) >= 2, [r.reason for _, _, r in solved]
    for qa, qb, r in solved:
        assert r.checker == "spheres" and r.checker_reason == "" and r.planner == "RRTConnect"
        if not r.success:
            assert r.status is PlanStatus.SEARCH_FAILED, r.reason
            continue
        assert r.time_s == pytest.approx(r.search_s + r.simplify_s) and r.search_s > 0 and r.simplify_s > 0
        assert 0.0 <= r.certify_s <= r.retime_s
        assert np.array_equal(r.path[0], qa) and np.array_equal(r.path[-1], qb)
        bad, n = _recheck(robot, P=r.path)
        assert bad == 0 and n > 100
        bad, n = _recheck(robot, traj=r.trajectory)
        assert bad == 0 and n > 100


def test_the_same_seed_gives_the_same_path(panda, solved):
    robot = panda.robot
    k, (qa, qb, first) = next((k, s) for k, s in enumerate(solved) if s[2].success)
    a = plan(robot, panda, qa, qb, seed=k, retime=False, max_checks=30_000)
    c = plan(robot, panda, qa, qb, seed=k, retime=False, time_limit=60.0, max_checks=30_000)  # the clock ends nothing
    assert a.success and c.success
    assert np.array_equal(a.path, first.path) and np.array_equal(a.path, c.path) and a.checks == c.checks
    other = plan(robot, panda, qa, qb, seed=k + 100, retime=False, max_checks=30_000)
    assert not other.success or len(other.path) != len(a.path) or not np.array_equal(other.path, a.path)


def test_a_check_budget_ends_the_compiled_search(wall):
    tiny = [plan(wall.robot, wall, START, GOAL, seed=0, retime=False, max_checks=3) for _ in range(2)]
    assert [r.status for r in tiny] == [PlanStatus.SEARCH_FAILED] * 2
    assert "check budget 3 collision checks" in tiny[0].reason and tiny[0].checks == tiny[1].checks
    assert tiny[0].checker == "spheres"


@pytest.mark.parametrize("checker", ["spheres", "meshes"])
@pytest.mark.parametrize("planner", ["RRTConnect", "RRT", "KPIECE1"])
def test_ompl_planners_by_name_on_both_checkers(wall, planner, checker):
    r = plan(wall.robot, wall, START, GOAL, planner=planner, checker=checker, seed=1, max_checks=50_000)
    assert r.success, r.reason
    assert r.planner == planner and r.checker == checker
    assert wall.first_collision(r.path, 2e-3) is None


def test_the_meshes_plan_as_before(wall, monkeypatch):
    """checker="meshes": OMPL on coal, the path and the checks of main's code before the spheres; the
    sphere checker never asked for."""

    def refused(*args, **kwargs):
        raise AssertionError("the meshes' plan asked for the sphere checker")

    monkeypatch.setattr(Scene, "sphere_checker", refused)
    r = plan(wall.robot, wall, START, GOAL, seed=0, retime=False, max_checks=2000, checker="meshes")
    assert r.success and r.checker == "meshes" and r.checker_reason == ""
    assert np.array_equal(r.path, MESHES_PATH) and r.checks == MESHES_CHECKS


def test_spheres_unavailable_fall_back_to_the_meshes(wall, monkeypatch):
    def unavailable(self, *args, **kwargs):
        raise RobotError(
            "SphereChecker: joint 3 is not revolute, prismatic or continuous (no sphere model)", robot="planar2"
        )

    monkeypatch.setattr(Scene, "sphere_checker", unavailable)
    r = plan(wall.robot, wall, START, GOAL, seed=0, retime=False, max_checks=2000)
    assert r.success and r.checker == "meshes"
    assert (
        r.checker_reason.startswith("spheres unavailable, planned on the meshes: ")
        and "no sphere model" in r.checker_reason
    )
    assert np.array_equal(r.path, MESHES_PATH)


@pytest.mark.parametrize("bad", ["voxels", "", None, 3, "Spheres"])
def test_a_bad_checker_is_refused_by_name(wall, bad):
    with pytest.raises(OptionError, match="checker") as info:
        plan(wall.robot, wall, START, GOAL, checker=bad)
    assert "spheres" in str(info.value) and "meshes" in str(info.value)
