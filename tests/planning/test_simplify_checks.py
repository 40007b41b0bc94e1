"""The compiled search's simplification within a check budget, and the ends the spheres do not clear
(manip.planning.rrt, manip.planning.planner._on_spheres): the simplified path no longer than the path
found, every edge certified by the sphere checker's motion bound, the same seed giving the same path,
and starts or goals that collide on the (conservative) spheres, or sit closer to an obstacle on them
than the edge inflation, left by a short certified motion; the paths re-checked by plain Pinocchio +
coal (tests/support/recheck.py)."""

from __future__ import annotations

import numpy as np
import pytest

from manip.planning import PlanStatus, plan, rrt
from manip.planning.certify import certify_path
from tests.support.recheck import BENCH_BOXES, Polyline, bench_scene, colliding_samples, panda_problems

NEAR_START = 1  #: a benchmark problem whose start is 3.5 mm from the wall on the spheres (< delta, 1 cm)
SPHERE_GOAL = 34  #: a benchmark problem whose goal is free on the meshes, colliding on the spheres


@pytest.fixture(scope="module")
def panda():
    return bench_scene()


@pytest.fixture(scope="module")
def problems(panda):
    return panda_problems(panda, 40, 2026)


def _solve(panda, qa, qb, seed, simplify):
    checker = panda.sphere_checker()
    joints = np.arange(7)
    lo, hi = panda.robot.lower[joints], panda.robot.upper[joints]
    return rrt.solve(checker.world, qa, joints, lo, hi, qb[joints][None], None, 200_000, seed, simplify)


def _full(q, W):
    P = np.repeat(q[None, :], len(W), axis=0)
    P[:, :7] = W
    return P


def _length(P):
    return float(np.linalg.norm(np.diff(P, axis=0), axis=1).sum())


def _coal_hits(robot, P, step=2e-3):
    """Colliding samples of the polyline P (every joint at most ``step`` apart) by plain Pinocchio + coal."""
    obstacles = [("box", size, T) for _, size, T in BENCH_BOXES]
    vmax = float(np.abs(np.diff(P, axis=0)).max())
    args = (robot.model, robot.urdf, robot.package_dirs, robot.srdf, obstacles, Polyline(P), 2 * step, vmax)
    return colliding_samples(*args)[0]


def _certified(checker, P):
    """Every edge of P certified by the sphere checker (the first and last at the finer inflation of an
    end near an obstacle, as the search checks them)."""
    gaps = checker.clearance_batch(P[[0, -1]]) - checker.world.threshold
    for k in range(len(P) - 1):
        if checker.motion_free(P[k], P[k + 1]):
            continue
        ends = [(P[0], P[k + 1], gaps[0])] if k == 0 else []
        ends += [(P[-1], P[k], gaps[1])] if k == len(P) - 2 else []
        if not any(rrt.fine_motion_free(checker.world, a, b, g) for a, b, g in ends):
            return False
    return True


def test_simplified_paths_are_shorter_certified_and_within_the_budget(panda, problems):
    """Six problems with sphere-free ends: the simplified path is no longer than the one found, every
    edge is certified on the spheres, its ends are the start and the goal, and the simplification
    spent at most its budget plus one edge (each check starts below it)."""
    checker = panda.sphere_checker()
    cases = [(qa, qb) for qa, qb in problems if checker.free(qa) and checker.free(qb)][:6]
    for seed, (qa, qb) in enumerate(cases):
        _, W0, _, _, n0 = _solve(panda, qa, qb, seed, False)
        _, W1, _, _, n1 = _solve(panda, qa, qb, seed, True)
        assert W0 is not None and W1 is not None
        P0, P1 = _full(qa, W0), _full(qa, W1)
        assert _length(P1) <= _length(P0) + 1e-9
        np.testing.assert_array_equal(P1[0], qa)
        np.testing.assert_array_equal(P1[-1], qb)
        assert _certified(checker, P1)
        edge = max(np.abs(np.diff(P0, axis=0)).max(), 1.0) * 1000  # a generous bound on one edge's samples
        assert n1 - n0 <= rrt.SIMPLIFY_CHECKS + edge


def test_a_tiny_budget_still_gives_a_certified_path(panda, problems, monkeypatch):
    """A budget of 30 checks: the simplification stops early, the path still certified edge by edge."""
    monkeypatch.setattr(rrt, "SIMPLIFY_CHECKS", 30)
    checker = panda.sphere_checker()
    qa, qb = next((qa, qb) for qa, qb in problems if checker.free(qa) and checker.free(qb))
    _, W0, _, _, n0 = _solve(panda, qa, qb, 3, False)
    _, W1, _, _, n1 = _solve(panda, qa, qb, 3, True)
    assert _length(_full(qa, W1)) <= _length(_full(qa, W0)) + 1e-9
    assert _certified(checker, _full(qa, W1))


def test_the_same_seed_gives_the_same_simplified_path(panda, problems):
    qa, qb = problems[0]
    a, b = _solve(panda, qa, qb, 11, True), _solve(panda, qa, qb, 11, True)
    np.testing.assert_array_equal(a[1], b[1])
    assert a[4] == b[4]
    r1 = plan(panda.robot, panda, qa, qb, seed=5, retime=False, max_checks=50_000)
    r2 = plan(panda.robot, panda, qa, qb, seed=5, retime=False, max_checks=50_000)
    assert r1.success and r2.success
    np.testing.assert_array_equal(r1.path, r2.path)
    assert r1.checks == r2.checks


def test_a_start_near_an_obstacle_on_the_spheres_is_left(panda, problems):
    """Problem 1's start is 3.5 mm from the wall on the spheres: no 1 cm-inflated motion leaves it
    (the search failed there in 1 s). Now planned on the spheres, the path free by plain coal."""
    checker = panda.sphere_checker()
    qa, qb = problems[NEAR_START]
    assert 0 < checker.clearance(qa) - checker.world.threshold < checker.delta
    r = plan(panda.robot, panda, qa, qb, seed=0, retime=False, max_checks=200_000)
    assert r.success and r.checker == "spheres", r.reason
    assert _certified(checker, r.path)
    assert _coal_hits(panda.robot, r.path) == 0


def test_a_goal_colliding_on_the_spheres_is_left_on_the_meshes(panda, problems):
    """Problem 34's goal is free on the meshes, not on the spheres: its last motion is certified on the
    meshes (certify_path), the rest planned on the spheres; the executed trajectory certified as ever."""
    checker = panda.sphere_checker()
    qa, qb = problems[SPHERE_GOAL]
    assert not checker.free(qb) and not panda.in_collision(qb)
    r = plan(panda.robot, panda, qa, qb, seed=0, retime=False, max_checks=200_000)
    assert r.success and r.checker == "spheres", r.reason
    assert "goal" in r.checker_reason and "meshes" in r.checker_reason
    np.testing.assert_array_equal(r.path[-1], qb)
    assert not checker.motion_free(r.path[-2], r.path[-1])  # the spheres cannot certify the last motion
    assert certify_path(panda, r.path[-2:]).certified
    assert _certified(checker, r.path[:-1])
    assert _coal_hits(panda.robot, r.path) == 0
    timed = plan(panda.robot, panda, qa, qb, seed=0, max_checks=200_000)
    assert timed.status in (PlanStatus.SUCCESS, PlanStatus.TRAJECTORY_OVER_LIMITS), (
        timed.reason
    )  # (the limits are the retiming's)
