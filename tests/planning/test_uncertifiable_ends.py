"""A start or goal closer to an obstacle than the certificate proves (0.3 mm beyond the margin,
manip.planning.certify.CLEARANCES[0]) is refused before the search, naming the pair: every trajectory
from or to it would be refused at its certificate (the benchmark's problem 24 spent 1.3 s on the
meshes to end so). The reference distance is plain Pinocchio + coal on the robot's URDF geometry
rebuilt apart from manip's scene (as tests/support/recheck.py builds it)."""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin
import pytest

from manip.planning import PlanStatus, plan
from manip.planning.certify import CLEARANCES
from manip.planning.escape import too_close
from manip.planning.planner import _certifiable
from tests.support.recheck import BENCH_BOXES, bench_scene, panda_problems

CLOSE = 24  #: the benchmark problem whose goal is 0.12 mm from the wall


@pytest.fixture(scope="module")
def panda():
    return bench_scene()


@pytest.fixture(scope="module")
def problem(panda):
    return panda_problems(panda, 40, 2026)[CLOSE]


@pytest.fixture(scope="module")
def plain(panda):
    """q -> the smallest distance [m] over the robot-box pairs, by plain Pinocchio + coal."""
    robot = panda.robot
    model = robot.model
    geom = pin.buildGeomFromUrdfString(model, robot.urdf, pin.GeometryType.COLLISION, None, robot.package_dirs)
    n = geom.ngeoms
    for k, (_, size, T) in enumerate(BENCH_BOXES):
        geom.addGeometryObject(pin.GeometryObject(f"box{k}", 0, 0, pin.SE3(np.array(T)), coal.Box(*size)))
        for i in range(n):
            if geom.geometryObjects[i].parentJoint != 0:
                geom.addCollisionPair(pin.CollisionPair(i, n + k))
    data, gdata = model.createData(), geom.createData()

    def distance(q):
        pin.computeDistances(model, data, geom, gdata, q)
        return min(r.min_distance for r in gdata.distanceResults)

    return distance


def test_the_reference_goal_is_closer_than_the_floor(panda, problem, plain):
    _, goal = problem
    assert 0.0 < plain(goal) - panda.margin < CLEARANCES[0]


def test_a_goal_closer_than_the_floor_is_refused_before_the_search(panda, problem):
    start, goal = problem
    r = plan(panda.robot, panda, start, goal, seed=0)
    assert r.status is PlanStatus.TRAJECTORY_NOT_CERTIFIED and not r.success
    assert r.reason.startswith("goal: ") and "wall" in r.reason and "0.3 mm" in r.reason, r.reason
    assert r.path is None and r.trajectory is None and r.checks >= 1  # the queries that found it, no search


def test_a_start_closer_than_the_floor_is_refused_before_the_search(panda, problem):
    start, goal = problem
    r = plan(panda.robot, panda, goal, start, seed=0, retime=False)
    assert r.status is PlanStatus.TRAJECTORY_NOT_CERTIFIED
    assert r.reason.startswith("start: ") and "wall" in r.reason, r.reason


def test_too_close_agrees_with_plain_coal_across_the_floor(panda, problem, plain):
    """Configurations from the goal (0.12 mm) outwards to about a millimetre, a few hundredths apart: refused exactly where
    the plain distance beyond the margin is under the floor (a band of 2e-5 m left for coal's
    tolerance)."""
    start, goal = problem
    spheres = panda.sphere_checker()
    Q = goal - np.linspace(0.0, 0.004, 41)[:, None] * (start - goal)  # away from the wall
    words = too_close(panda, spheres, Q)
    d = np.array([plain(q) for q in Q]) - panda.margin
    assert (d < CLEARANCES[0] - 2e-5).any() and (d > CLEARANCES[0] + 2e-5).any()  # both sides are tried
    for di, w in zip(d, words):
        if di < CLEARANCES[0] - 2e-5:
            assert w is not None and "wall" in w
        elif di > CLEARANCES[0] + 2e-5:
            assert w is None, (di, w)


def test_a_goal_set_keeps_the_goals_a_certificate_can_reach(panda, problem):
    start, goal = problem
    spheres = panda.sphere_checker()
    kept, refused = _certifiable(panda, spheres, start, [goal, start.copy()])
    assert refused is None and len(kept) == 1 and np.array_equal(kept[0], start)
    kept, refused = _certifiable(panda, None, start, [goal])  # without spheres: the certificate says so later
    assert refused is None and len(kept) == 1
