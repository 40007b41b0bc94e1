"""The retiming's check of a timed trajectory with the certificate first (issue 28: certification
fast enough not to dominate): a certified trajectory is free at every instant, so the collision check
of its dense samples is not made; when the certificate fails the dense check is made and the verdict
is the one of the dense check first (its first colliding sample, else the certificate's), a sample
outside the joint limits is still a hit; a sweep between the dense samples is refused, and what is
certified is free on an independent dense re-check (plain Pinocchio + coal). Also
:meth:`Trajectory.positions` against an evaluation of its own."""

from __future__ import annotations

import numpy as np
import pytest

from manip import Robot
from manip.collision import Scene
from manip.errors import ShapeError
from manip.planning import plan
from manip.planning import retime as retime_module
from manip.planning.certify import certify, sphere_bounds
from manip.planning.certify import core as certify_core
from manip.planning.retime import dense_check, sphere_checker
from manip.spatial import transform
from manip.trajectory import Trajectory, cubic, time_optimal
from tests.support.recheck import BENCH_BOXES, colliding_samples, panda_problems

#: planar2: a 2 mm sheet in the plane y = 0 at x = 1.6-1.8 m, which the stretched arm (along x at q = 0)
#: is in collision with for |q_0| < 0.032 rad only: narrower than the dense samples' 0.099 rad at the
#: speed limit and the coarsest resolution
SHEET = (0.2, 0.002, 0.3)


def _info(spheres):
    return {"dense_checks": 0, "certify_checks": 0, "certify_s": 0.0, "spheres": spheres}


def _old_order(robot, scene, traj, resolution, spheres):
    """The check as it was: the dense check first, the certificate only of a free trajectory."""
    hit, n = dense_check(robot, scene, traj, resolution, spheres)
    if hit is not None:
        return hit, None
    cert = certify(scene, traj, **sphere_bounds(spheres))
    return cert.hit, cert


@pytest.fixture(scope="module")
def panda():
    s = Scene(Robot.load("panda"))
    for name, size, T in BENCH_BOXES:
        s.add_box(name, size, T)
    return s


@pytest.fixture(scope="module")
def panda_trajectories(panda):
    """Two planned-and-retimed paths, two straight motions into the wall, one beyond a joint limit."""
    robot, out = panda.robot, []
    for k, (qa, qb) in enumerate(panda_problems(panda, 2, 2026)):
        r = plan(robot, panda, qa, qb, seed=k, max_checks=20_000, retime=False)
        assert r.success
        out.append(time_optimal(robot, r.path, torque=True, gridpoints=60))
    for qa, qb in panda_problems(panda, 2, 7):  # straight paths that collide (at the scene's resolution)
        out.append(time_optimal(robot, np.array([qa, qb]), torque=True, gridpoints=40))
    qa = panda_problems(panda, 1, 2026)[0][0]  # free; its flange turned to 0.05 rad past its lower limit
    qb = qa.copy()
    qb[6] = robot.lower[6] - 0.05
    out.append(cubic(qa, qb, 2.0))
    return out


@pytest.mark.parametrize("checker", ["spheres", "meshes"])
def test_the_verdict_is_the_one_of_the_dense_check_first(panda, panda_trajectories, checker):
    robot = panda.robot
    spheres = sphere_checker(panda) if checker == "spheres" else None
    kinds = set()
    for traj in panda_trajectories:
        ref_hit, ref_cert = _old_order(robot, panda, traj, panda.resolution, spheres)
        info = _info(spheres)
        hit = retime_module._check(robot, panda, traj, panda.resolution, True, info)
        assert (hit is None) is (ref_hit is None)
        if hit is not None:
            assert (hit.segment, hit.s, hit.pairs) == (ref_hit.segment, ref_hit.s, ref_hit.pairs)
            assert np.array_equal(hit.q, ref_hit.q)
        cert = info["certificate"]
        assert (cert is None) is (ref_cert is None)
        if cert is not None:
            assert (cert.certified, cert.collides, cert.reason) == (
                ref_cert.certified,
                ref_cert.collides,
                ref_cert.reason,
            )
        if hit is None:  # certified: every dense sample counted, none checked for collisions
            kinds.add("certified")
            n = len(retime_module._dense_times(robot, panda, traj, panda.resolution))
            assert cert.certified and info["dense_checks"] == n and info["certify_checks"] == cert.checks > 0
        elif hit.pairs == [("joint limits", "")]:
            kinds.add("limits")
            assert info["certify_checks"] == 0  # the dense check alone, as before
        else:
            kinds.add("collides")
            assert panda.in_collision(hit.q)
    assert kinds == {"certified", "limits", "collides"}


def _sheet(arm):
    s = Scene(arm)
    s.add_box("sheet", SHEET, transform(p=[1.7, 0.0, 0.0]))
    return s


@pytest.mark.parametrize("checker", ["spheres", "meshes"])
def test_a_sweep_through_a_sheet_between_the_dense_samples_is_refused(checker):
    arm = Robot.load("planar2")
    s = _sheet(arm)
    spheres = sphere_checker(s) if checker == "spheres" else None
    if checker == "spheres":
        assert spheres is not None
    res = 0.1  # the coarsest resolution: samples 0.1 rad apart
    found = 0
    v = float(arm.velocity_limit[0])  # at the speed limit: the samples as far apart as they can be
    for start in np.linspace(-0.75, -0.65, 21):
        through = Trajectory(np.array([0.0, 1.4 / v]), np.array([[[start, 0.0], [v, 0.0]]]), name="swing")
        Q = through.positions(retime_module._dense_times(arm, s, through, res))
        if any(s.in_collision(q) for q in Q):
            continue  # a sample lands in the sheet: not the case tested here
        found += 1
        fine = through.positions(np.linspace(0.0, through.duration, 4001))
        assert any(s.in_collision(q) for q in fine)  # it does cross the sheet, between the samples
        info = _info(spheres)
        hit = retime_module._check(arm, s, through, res, True, info)
        cert = info["certificate"]
        assert hit is not None and cert is not None and not cert.certified and cert.collides
        assert hit.pairs == [("link2", "sheet")] and s.in_collision(hit.q)
    assert found >= 3


def test_what_is_certified_is_free_on_a_dense_recheck(panda):
    robot = panda.robot
    obstacles = [("box", size, T) for _, size, T in BENCH_BOXES]
    certified = 0
    for k, (qa, qb) in enumerate(panda_problems(panda, 4, 11)):
        r = plan(robot, panda, qa, qb, seed=k, time_limit=1.0)
        if not r.success:
            continue
        certified += 1
        n, total = colliding_samples(
            robot.model,
            robot.urdf,
            robot.package_dirs,
            robot.srdf,
            obstacles,
            r.trajectory,
            panda.resolution,
            float(robot.velocity_limit.max()),
        )
        assert n == 0 and total > 100
        assert r.dense_checks > 0 and r.certify_checks > 0
    assert certified >= 3


def test_positions_against_an_evaluation_of_their_own():
    rng = np.random.default_rng(3)
    K, d1, n = 12, 6, 4
    breaks = np.concatenate([[0.0], np.cumsum(rng.random(K) + 0.1)])
    coeffs = rng.normal(size=(K, d1, n))
    traj = Trajectory(breaks, coeffs)
    t = np.concatenate([rng.uniform(-1.0, breaks[-1] + 1.0, 300), breaks])
    Q = traj.positions(t)
    for i, ti in enumerate(t):
        tc = min(max(ti, 0.0), breaks[-1])
        k = min(max(np.searchsorted(breaks, tc, side="right") - 1, 0), K - 1)
        tau = tc - breaks[k]
        ref = sum(coeffs[k, p] * tau**p for p in range(d1))
        np.testing.assert_allclose(Q[i], ref, rtol=1e-12, atol=1e-9)
    one = Trajectory(breaks[:2], coeffs[:1])
    np.testing.assert_array_equal(one.positions(t), one(t)[0])
    for bad in (np.array([[0.1, 0.2]]), np.array([0.1, np.nan]), 0.3):
        with pytest.raises(ShapeError, match="t"):
            traj.positions(bad)


class _Checker:
    """A stand-in checker: counts how often its pair_index is read."""

    def __init__(self, geom):
        self.geometry_model, self.reads = geom, 0
        self.pair_clearance_batch = self.clearance_batch = lambda Q: np.zeros(len(Q))

    @property
    def pair_index(self):
        self.reads += 1
        return np.arange(len(self.geometry_model.collisionPairs))


def test_the_pair_index_is_read_once_per_geometry(panda):
    c = _Checker(panda.geometry_model)
    first = sphere_bounds(c)["pair_clearance"][1]
    again = sphere_bounds(c)["pair_clearance"][1]
    assert c.reads == 1 and np.array_equal(first, again) and not again.flags.writeable
    other = Scene(Robot.load("planar2"))
    c.geometry_model = other.geometry_model  # another model: read again
    third = certify_core.sphere_bounds(c)["pair_clearance"][1]
    assert c.reads == 2 and len(third) == len(other.geometry_model.collisionPairs)


def test_the_limits_bound_holds_at_every_instant():
    """_inside_limits: True only for trajectories inside the limits at every instant (checked at
    20,001 samples each); a trajectory that leaves them is never passed, one that only nears them
    may be sent to the samples (False says nothing)."""
    robot = Robot.load("panda")
    rng = np.random.default_rng(8)
    lo, hi = robot.lower, robot.upper
    passed = failed = 0
    for k in range(60):
        W = lo + (hi - lo) * rng.uniform(0.2 if k % 2 else -0.05, 0.8 if k % 2 else 1.05, size=(4, robot.nq))
        traj = time_optimal(robot, np.clip(W, lo - 0.05, hi + 0.05), torque=False, acc=np.full(robot.nv, 10.0))
        Q = traj.positions(np.linspace(0.0, traj.duration, 20_001))
        inside = bool(robot.within_limits(Q).all())
        if retime_module._inside_limits(robot, traj):
            passed += 1
            assert inside
        elif not inside:
            failed += 1
    assert passed >= 5 and failed >= 5
