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
from tests.support.recheck import BENCH_BOXES, Polyline, bench_scene, colliding_samples, panda_problems

STEP = 2e-4  #: [rad or m] the dense re-check's largest joint step between samples
REFUSED = (17, 18, 28, 30, 34)  #: benchmark problems with a start or goal the spheres refuse


def _dense_hits(robot, qa, qb) -> tuple[int, int]:
    """(colliding samples, samples) of the segment qa -> qb by plain Pinocchio + coal."""
    obstacles = [("box", size, T) for _, size, T in BENCH_BOXES]
    vmax = max(float(np.abs(qb - qa).max()), 1e-9)
    return colliding_samples(
        robot.model, robot.urdf, robot.package_dirs, robot.srdf, obstacles, Polyline(np.stack([qa, qb])), 2 * STEP, vmax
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
    left = []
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
        left.append(e)
    for (q, joints), e in reversed(list(zip(ends, left))):  # again, other queries made between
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
        assert near and any(g is not None for _, _, g in near)
        for k, d, g in near:
            if g is None:  # farther than ESCAPE_HANDOVER: no gradient asked
                assert d >= escape.ESCAPE_HANDOVER
                continue

            def dist(x, k=k):
                pin.updateGeometryPlacements(model, data, geom, gdata, x)
                return pin.computeDistance(geom, gdata, k).min_distance

            assert d == pytest.approx(dist(q) - panda.margin, abs=1e-4)
            h = 1e-6
            fd = np.array([(dist(q + h * e) - dist(q - h * e)) / (2 * h) for e in np.eye(model.nq)])
            np.testing.assert_allclose(g, fd, atol=5e-3)


def test_the_local_bound_holds_for_every_vertex_along_escape_motions(panda, problems):
    """The segment certificate's local bound (4) (certify.segment._local_rates: min(L, w0 + w1 s) per
    unit of s): along 1.2 rad motions from the refused ends, every vertex of each robot mesh and every
    corner of its bounding box (the bound holds for every point of the box) moves, between
    consecutive samples 1/400 apart and from s = 0, by at most the bound's integral; for a self pair,
    each geometry's vertices in the frame of the deepest joint moving both, the two displacements summed
    (plain Pinocchio forward kinematics; the meshes' own vertices)."""
    from manip.planning.certify.bounds import pair_rates
    from manip.planning.certify.segment import _local_rates

    model, geom = panda.robot.model, panda.geometry_model
    data = model.createData()
    P = pair_rates(panda)[0]
    pairs = np.arange(len(geom.collisionPairs))
    verts = [_points(o.geometry) for o in geom.geometryObjects]
    S = np.linspace(0.0, 1.0, 401)
    rng = np.random.default_rng(3)
    tested = 0
    for q, joints in _refused_ends(panda, problems)[:4]:
        e = q.copy()
        u = rng.normal(size=len(joints))
        e[joints] = np.clip(
            q[joints] + 1.2 * u / np.linalg.norm(u), panda.robot.lower[joints], panda.robot.upper[joints]
        )
        dq = np.abs(e - q)
        w0, w1 = _local_rates(panda, q, dq, pairs)
        L = P @ dq
        # world placements of every joint and geometry at each sample
        oMi, oMg = [], []
        for s in S:
            pin.forwardKinematics(model, data, q + s * (e - q))
            oMi.append([data.oMi[j].copy() for j in range(model.njoints)])
            oMg.append([data.oMi[o.parentJoint] * o.placement for o in geom.geometryObjects])
        for k, p in enumerate(geom.collisionPairs):
            a, b = p.first, p.second
            ja, jb = geom.geometryObjects[a].parentJoint, geom.geometryObjects[b].parentJoint
            common = max(set(model.supports[ja]) & set(model.supports[jb]))
            moved = np.zeros(len(S) - 1)
            for g in (a, b):
                if verts[g] is None or geom.geometryObjects[g].parentJoint == 0:
                    continue
                X = []  # [samples x vertices x 3]: g's vertices in the common joint's frame
                for i in range(len(S)):
                    M = oMi[i][common].inverse() * oMg[i][g]
                    X.append(verts[g] @ M.rotation.T + M.translation)
                moved += np.linalg.norm(np.diff(np.array(X), axis=0), axis=2).max(axis=1)
            bound = np.array([_integral(w0[k], w1[k], L[k], s0, s1) for s0, s1 in zip(S[:-1], S[1:])])
            assert (moved <= bound * (1 + 1e-6) + 1e-12).all(), (k, (moved / np.maximum(bound, 1e-15)).max())
            tested += 1
    assert tested > 100


def _integral(w0: float, w1: float, L: float, s0: float, s1: float) -> float:
    """The integral of min(L, w0 + w1 s) over [s0, s1], by the closed form of each piece (oracle)."""
    x = s0 if w1 <= 0 else min(max((L - w0) / w1, s0), s1)  # where the line meets the cap
    lin = w0 * (x - s0) + 0.5 * w1 * (x * x - s0 * s0) if w0 + w1 * s0 < L else 0.0
    if w1 <= 0:
        return min(w0, L) * (s1 - s0)
    if w0 + w1 * s0 >= L:
        return L * (s1 - s0)
    return lin + L * (s1 - x)


def _points(shape):
    """A robot mesh's vertices and the corners of its bounding box (coal's), in its own frame."""
    if not hasattr(shape, "vertices"):
        return None
    shape.computeLocalAABB()
    lo, hi = np.asarray(shape.aabb_local.min_), np.asarray(shape.aabb_local.max_)
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    return np.vstack([np.asarray(shape.vertices()), corners])


def test_the_lever_arms_of_the_local_bound_hold_along_the_motion(panda, problems):
    """certify.segment._levers: at every sample of 1.2 rad motions from the refused ends, no vertex
    of a robot mesh nor corner of its bounding box is farther from a revolute joint's axis (joints that
    move it; plain Pinocchio forward kinematics) than rho + s E."""
    from manip.planning.certify.segment import _levers

    model, geom = panda.robot.model, panda.geometry_model
    data = model.createData()
    points = [_points(o.geometry) for o in geom.geometryObjects]
    robot_geoms = [g for g, o in enumerate(geom.geometryObjects) if o.parentJoint != 0 and points[g] is not None]
    rng = np.random.default_rng(5)
    checked = 0
    for q, joints in _refused_ends(panda, problems)[:4]:
        e = q.copy()
        u = rng.normal(size=len(joints))
        e[joints] = np.clip(
            q[joints] + 1.2 * u / np.linalg.norm(u), panda.robot.lower[joints], panda.robot.upper[joints]
        )
        rho, E = _levers(panda, q, np.abs(e - q), robot_geoms)
        for s in np.linspace(0.0, 1.0, 41):
            pin.forwardKinematics(model, data, q + s * (e - q))
            for g in robot_geoms:
                o = geom.geometryObjects[g]
                M = data.oMi[o.parentJoint] * o.placement
                X = points[g] @ M.rotation.T + M.translation
                for jid in list(model.supports[o.parentJoint])[1:]:
                    if model.joints[jid].shortname() != "JointModelRZ":  # the Panda's revolute joints
                        continue
                    axis = data.oMi[jid].rotation @ np.eye(3)[2]
                    r = X - data.oMi[jid].translation
                    far = np.linalg.norm(r - np.outer(r @ axis, axis), axis=1).max()
                    k = model.joints[jid].idx_q
                    assert far <= rho[g, k] + s * E[g, k] + 1e-9, (g, jid, s, far, rho[g, k], E[g, k])
                    checked += 1
    assert checked > 1000


def test_the_pair_distance_is_a_lower_bound_of_the_meshes_distance(panda):
    """certify.segment.PairDistance (the convex hulls' distance first, the meshes' below the floor): at
    random configurations, never above plain Pinocchio + coal's distance of the pair's meshes (less the
    margin), and within 5 mm of it for most pairs (the hulls are close to the Panda's links)."""
    from manip.planning.certify.segment import pair_distance

    model, geom = panda.robot.model, panda.geometry_model
    data, gdata = model.createData(), pin.GeometryData(geom)
    rng = np.random.default_rng(11)
    close = total = 0
    for q in panda.robot.random_q(rng, 12):
        pin.computeDistances(model, data, geom, gdata, q)
        for k in range(len(geom.collisionPairs)):
            exact = gdata.distanceResults[k].min_distance - panda.margin
            d = pair_distance(panda, k)(q)
            assert d <= exact + 1e-9, (k, d, exact)
            close += exact - d < 5e-3
            total += 1
    assert close >= 0.8 * total
