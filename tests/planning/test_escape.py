"""Leaving a start or goal the spheres refuse (manip.planning.escape) and the certificate of that short
motion (manip.planning.certify.segment), against an independent dense check by plain Pinocchio + coal
(tests/support/recheck.py: the robot's geometry rebuilt from its URDF, the benchmark's boxes as coal
shapes, every joint at most 2e-4 rad apart between samples)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from manip.planning import PlanStatus, plan
from manip.planning.certify import CLEARANCES, certify_path
from manip.planning.certify.segment import certify_segment
from manip.planning.escape import leave
from manip.planning.planner import _planned_joints
from tests.support.recheck import BENCH_BOXES, bench_scene, colliding_samples, panda_problems

STEP = 2e-4  #: [rad or m] the dense re-check's largest joint step between samples
REFUSED = (17, 18, 28, 30, 34)  #: benchmark problems with a start or goal the spheres refuse


class _Segment:
    """qa -> qb as colliding_samples reads a trajectory (duration 1, straight)."""

    def __init__(self, qa, qb):
        self.qa, self.dq, self.duration = qa, qb - qa, 1.0

    def __call__(self, t):
        return (self.qa + np.asarray(t)[:, None] * self.dq,)


def _dense_hits(robot, qa, qb) -> tuple[int, int]:
    """(colliding samples, samples) of the segment qa -> qb by plain Pinocchio + coal."""
    obstacles = [("box", size, T) for _, size, T in BENCH_BOXES]
    vmax = max(float(np.abs(qb - qa).max()), 1e-9)
    return colliding_samples(
        robot.model, robot.urdf, robot.package_dirs, robot.srdf, obstacles, _Segment(qa, qb), 2 * STEP, vmax
    )


@pytest.fixture(scope="module")
def panda():
    return bench_scene()


@pytest.fixture(scope="module")
def problems(panda):
    return panda_problems(panda, 40, 2026)


def _refused_ends(panda, problems):
    """(q, planned joints) of the REFUSED problems' ends that collide on the spheres (free on the meshes)."""
    spheres = panda.sphere_checker()
    out = []
    for k in REFUSED:
        qa, qb = problems[k]
        joints = _planned_joints(panda.robot, None, qa, [qb])
        out += [(q, joints) for q in (qa, qb) if spheres.clearance(q) <= spheres.world.threshold]
    return out


def test_an_end_the_spheres_refuse_is_left_by_a_motion_free_on_the_meshes(panda, problems):
    """Each end that collides on the spheres (and not on the meshes) is left: to a configuration clear
    on the spheres by more than twice the edge inflation, moving the planned joints only, by a motion
    that the dense Pinocchio + coal check finds free at every sample; the same escape again (fixed
    directions: deterministic)."""
    spheres = panda.sphere_checker()
    ends = _refused_ends(panda, problems)
    assert len(ends) >= 4
    for q, joints in ends:
        assert not panda.in_collision(q)
        e = leave(panda, spheres, q, joints)
        assert e is not None and e is not q
        assert spheres.clearance(e) - spheres.world.threshold > 2 * spheres.delta
        others = np.setdiff1d(np.arange(len(q)), joints)
        np.testing.assert_array_equal(e[others], q[others])
        assert panda.robot.within_limits(e)
        hits, n = _dense_hits(panda.robot, q, e)
        assert hits == 0 and n > 100
        np.testing.assert_array_equal(leave(panda, spheres, q, joints), e)


def test_the_segment_certificate_refuses_what_collides_and_agrees_with_the_dense_check(panda, problems):
    """The benchmark's straight paths collide (panda_problems): certify_segment refuses each; short
    motions from the refused ends in fixed random directions: each it certifies is free at every
    sample of the dense check, and it certifies some."""
    spheres = panda.sphere_checker()
    for qa, qb in problems[:6]:
        assert not certify_segment(panda, qa, qb, spheres).certified
    rng = np.random.default_rng(7)
    certified = 0
    for q, joints in _refused_ends(panda, problems)[:3]:
        for _ in range(4):
            e = q.copy()
            u = rng.normal(size=len(joints))
            e[joints] = np.clip(
                q[joints] + 0.15 * u / np.linalg.norm(u), panda.robot.lower[joints], panda.robot.upper[joints]
            )
            cert = certify_segment(panda, q, e, spheres)
            if cert.certified:
                certified += 1
                assert _dense_hits(panda.robot, q, e)[0] == 0
    assert certified >= 2


def test_an_end_that_collides_or_sits_closer_than_the_floor_is_refused(panda, problems):
    """A configuration colliding on the meshes is not left (None); nor one closer to an obstacle than
    the certificate's floor (0.3 mm, found by bisection toward a collision), from which the general
    certificate (certify_path) certifies no motion either."""
    spheres = panda.sphere_checker()
    qa, qb = problems[0]
    joints = _planned_joints(panda.robot, None, qa, [qb])

    def at(s):
        return qa + s * (qb - qa)

    S = np.linspace(0.0, 1.0, 2001)  # the straight path collides: its first colliding sample, then bisection
    i = next(i for i, s in enumerate(S) if panda.in_collision(at(s)))
    lo, hi = S[i - 1], S[i]
    assert leave(panda, spheres, at(hi), joints) is None
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (lo, mid) if panda.in_collision(at(mid)) else (mid, hi)
        if panda.distance(at(lo)).distance < CLEARANCES[0]:
            break
    near = at(lo)
    assert not panda.in_collision(near) and 0 <= panda.distance(near).distance < CLEARANCES[0]
    assert leave(panda, spheres, near, joints) is None
    assert not certify_path(panda, np.stack([near, qa]), spheres).certified


def test_plans_from_ends_the_spheres_refuse_succeed_through_the_escape(panda, problems):
    """plan() on two such problems: on the spheres, the escape said in the reason, the polyline from the
    start itself to the goal itself, certified (retime=False: certify_path of the executed polyline)
    and free by the dense check on its first and last segments (the escapes)."""
    for k in (17, 34):
        qa, qb = problems[k]
        r = plan(panda.robot, panda, qa, qb, seed=k, max_checks=30_000, retime=False)
        assert r.status is PlanStatus.SUCCESS, r.reason
        assert r.checker == "spheres" and "left by a motion certified on the meshes" in r.checker_reason
        np.testing.assert_array_equal(r.path[0], qa)
        np.testing.assert_array_equal(r.path[-1], qb)
        for a, b in ((r.path[0], r.path[1]), (r.path[-2], r.path[-1])):
            assert _dense_hits(panda.robot, a, b)[0] == 0


def test_the_gradient_ranking_reads_coal_distances_correctly(panda, problems):
    """The near pairs' gradients (coal's witness points and the joints' Jacobians) match central finite
    differences of coal's distance (plain Pinocchio, step 1e-6 rad)."""
    from manip.planning import escape

    spheres = panda.sphere_checker()
    model, geom = panda.robot.model, panda.geometry_model
    data, gdata = model.createData(), pin.GeometryData(geom)
    for q, _ in _refused_ends(panda, problems)[:3]:
        near = escape._near_pairs(panda, spheres, q)
        assert near
        for k, d, g in near:

            def dist(x, k=k):
                pin.updateGeometryPlacements(model, data, geom, gdata, x)
                return pin.computeDistance(geom, gdata, k).min_distance

            assert d == pytest.approx(dist(q) - panda.margin, abs=1e-4)
            h = 1e-6
            fd = np.array([(dist(q + h * e) - dist(q - h * e)) / (2 * h) for e in np.eye(model.nq)])
            np.testing.assert_allclose(g, fd, atol=5e-3)
