"""Planning around obstacles: every planned trajectory re-checked densely with plain Pinocchio + coal."""

from __future__ import annotations

import numpy as np
import pytest

from manip import Robot, ik
from manip.collision import Scene
from manip.errors import OptionError, ShapeError, Unreachable
from manip.planning import PlanStatus, plan, planners
from manip.planning.retime import dense_check, retime
from manip.spatial import transform
from tests.support.recheck import colliding_samples, panda_problems

BOXES = [
    ("box", (1.0, 1.2, 0.04), transform(p=[0.5, 0.0, -0.03])),
    ("box", (0.05, 0.8, 0.6), transform(p=[0.45, 0.0, 0.3])),
]


@pytest.fixture(scope="module")
def panda_scene():
    robot = Robot.load("panda")
    s = Scene(robot, samples=200)
    s.add_box("table", *BOXES[0][1:])
    s.add_box("wall", *BOXES[1][1:])
    return s


_problems = panda_problems


def _recheck(scene, traj, obstacles, self_collision=True):
    r = scene.robot
    bad, n = colliding_samples(
        r.model,
        r.urdf,
        r.package_dirs,
        r.srdf,
        obstacles,
        traj,
        scene.resolution,
        float(r.velocity_limit.max()),
        self_collision,
    )
    return bad, n


def test_panda_plans_are_collision_free_when_rechecked_densely(panda_scene):
    s = panda_scene
    for k, (qa, qb) in enumerate(_problems(s, 3, 1)):
        res = plan(s.robot, s, qa, qb, seed=k)
        assert res.success, res.reason
        traj = res.trajectory
        assert np.allclose(traj(0.0)[0], qa) and np.allclose(traj(traj.duration)[0], qb)
        assert res.velocity_ratio <= 1.001 and res.torque_ratio <= 1.001
        assert (res.path[:, 7:] == 0.02).all()  # the fingers stay put
        bad, n = _recheck(s, traj, BOXES)
        assert bad == 0 and n > 100


def test_same_seed_same_plan(panda_scene):
    qa, qb = _problems(panda_scene, 1, 5)[0]
    a = plan(panda_scene.robot, panda_scene, qa, qb, seed=3, retime=False)
    b = plan(panda_scene.robot, panda_scene, qa, qb, seed=3, retime=False)
    assert a.success and np.array_equal(a.path, b.path)


@pytest.mark.parametrize("planner", ["BITstar", "PRM", "KPIECE1", "AORRTC"])
def test_other_ompl_planners_by_name(panda_scene, planner):
    qa, qb = _problems(panda_scene, 1, 1)[0]
    res = plan(panda_scene.robot, panda_scene, qa, qb, planner=planner, time_limit=0.5, seed=1)
    assert res.success and res.planner == planner, res.reason
    assert _recheck(panda_scene, res.trajectory, BOXES)[0] == 0


def test_a_dh_robot_plan_rechecked_and_se3_poses_accepted():
    import pinocchio as pin

    robot = Robot.load("planar2")
    s = Scene(robot)
    s.add_box("wall", [0.2, 0.6, 0.3], pin.SE3(np.eye(3), np.array([1.4, 0.0, 0.0])))
    start, goal = np.radians([-40.0, 0.0]), np.radians([40.0, 0.0])
    assert not s.path_free(start, goal)
    res = plan(robot, s, start, goal, seed=0)
    assert res.success, res.reason
    obstacles = [("box", (0.2, 0.6, 0.3), s.obstacles["wall"].T)]
    assert _recheck(s, res.trajectory, obstacles)[0] == 0


def test_unsolvable_problems_say_why(panda_scene):
    s, robot = panda_scene, panda_scene.robot
    qa, qb = _problems(s, 1, 2)[0]
    inside = robot.neutral()
    inside[1], inside[3] = 1.2, -0.5  # leaning into the wall
    assert s.in_collision(inside)
    r = plan(robot, s, inside, qb)
    assert r.reason.startswith("start in collision") and r.status is PlanStatus.START_IN_COLLISION
    r = plan(robot, s, qa, inside)
    assert not r.success and r.reason.startswith("goal: no collision-free goal state") and "wall" in r.reason
    assert r.status is PlanStatus.NO_FREE_GOAL
    far = transform(p=[3.0, 0.0, 0.5])
    r = plan(robot, s, qa, far)
    assert not r.success and "unreachable" in r.reason and r.status is PlanStatus.NO_IK_SOLUTION
    r = plan(robot, s, qa, qb, time_limit=1e-7)
    assert not r.success and r.reason.startswith("time limit") and r.trajectory is None
    assert r.status is PlanStatus.SEARCH_FAILED
    with pytest.raises(OptionError):
        plan(robot, s, qa, qb, planner="LazyRRT-typo")
    with pytest.raises(ShapeError):
        plan(robot, s, qa[:3], qb)
    assert "RRTConnect" in planners() and "BITstar" in planners()


def _puma_blocked(seed):
    """(robot, scene, T, in-limit branches, start): a target that several branches reach within the
    limits, a box around the elbow of one of them, and a free start."""
    robot = Robot.load("puma560")
    rng = np.random.default_rng(seed)
    while True:
        s = Scene(robot)
        T = robot.fk(robot.random_q(rng))
        sols = [x for x in ik.analytic(robot.table, T) if x.within_limits]
        if len(sols) < 3:
            continue
        s.add_box("block", [0.3, 0.3, 0.3], transform(p=robot.fk(sols[0].q, "link3")[:3, 3]))
        start = robot.random_q(rng)
        free = [x for x in sols if not s.in_collision(x.q)]
        if free and len(free) < len(sols) and not s.in_collision(start):
            return robot, s, T, sols, start


def test_pose_goal_on_the_puma_uses_collision_free_branches():
    robot, s, T, sols, start = _puma_blocked(3)
    res = plan(robot, s, start, T, seed=0)
    assert res.success and res.status is PlanStatus.SUCCESS, res.reason
    assert np.abs(robot.fk(res.goal) - T).max() < 1e-8 and not s.in_collision(res.goal)
    bad, _ = _recheck(s, res.trajectory, [("box", (0.3, 0.3, 0.3), s.obstacles["block"].T)], self_collision=False)
    assert bad == 0


class _JointBox:
    """A stand-in scene whose obstacle is a box in joint space (to test the retiming repair alone)."""

    def __init__(self, lo, hi, resolution=0.01):
        self.lo, self.hi, self.resolution = np.array(lo), np.array(hi), resolution

    def first_collision(self, P, resolution):
        from manip.collision.scene import PathHit, segment_steps

        for k, n in enumerate(segment_steps(P, resolution)):
            for i in range(n + 1):
                q = P[k] + i / n * (P[k + 1] - P[k])
                if ((q > self.lo) & (q < self.hi)).all():
                    return PathHit(k, i / n, q, [("robot", "box")])
        return None


def test_retiming_repairs_a_spline_that_cuts_into_an_obstacle():
    robot = Robot.load("planar2")
    W = np.array([[-1.0, 0.0], [0.5, 0.0], [0.5, 1.5]])
    box = _JointBox([0.52, 0.1], [0.9, 1.2])  # just right of the second segment
    assert box.first_collision(W, 0.01) is None  # the polyline is free
    from manip.trajectory import time_optimal

    plain = time_optimal(robot, W, torque=True, gridpoints=200)
    assert dense_check(robot, box, plain, 0.01)[0] is not None  # the smooth curve swings into the box
    traj, info = retime(robot, box, W, 0.01, certified=False)  # a joint-space box: no geometry to certify
    assert info["repairs"] >= 1 and info["hit"] is None or info["segmentwise"]
    assert dense_check(robot, box, traj, 0.01)[0] is None


def test_ik_with_a_scene_and_choose_on_the_puma_branches():
    robot, s, T, _, _ = _puma_blocked(4)
    sols = ik.analytic(robot.table, T)
    assert len(sols) == 8  # the notes' eight branches, some outside the limits
    blocked = [k for k, x in enumerate(sols) if x.within_limits and s.in_collision(x.q)]
    assert blocked
    q_now = np.zeros(6)
    c = ik.choose(sols, q_now, rule="closest", scene=s)
    free = [k for k, x in enumerate(sols) if x.within_limits and k not in blocked]
    assert free
    expected = min(free, key=lambda k: np.linalg.norm(sols[k].q - q_now))
    assert c.index == expected and set(blocked) <= set(c.removed)
    c = ik.choose(sols, q_now, rule="smallest_joints", scene=s)
    w = np.arange(6, 0, -1)
    assert c.index == min(free, key=lambda k: (w * np.abs(sols[k].q - q_now)).sum())
    with pytest.raises(Unreachable):
        ik.choose([sols[k] for k in blocked], q_now, scene=s)
    with pytest.raises(OptionError):
        ik.choose(sols, q_now, rule="nearest")
    # numerical IK: a solution in collision is no success
    free_q = ik.solve(robot, T, q0=sols[blocked[0]].q, scene=s)
    assert free_q.success and not s.in_collision(free_q.q) and np.abs(robot.fk(free_q.q) - T).max() < 1e-8
    batch = ik.solve_batch(robot, np.array([T, T]), q0=sols[blocked[0]].q, scene=s)
    assert batch.success.all() and not s.in_collision_batch(batch.q).any()
