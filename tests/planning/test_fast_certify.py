"""The dense check and the certificate asked of a sphere checker first (issue 28): a lower bound of
the mesh clearance certifies what coal's "free at clearance m" certifies, coal decides only where the
bound is not clear, and the verdict stays coal's: the same certified / collides as coal alone, every
certified trajectory free on an independent dense re-check (plain Pinocchio + coal), a sweep through
a sheet and a pass closer than the certificate's floor still refused.

The lower bounds tried: the scene's own sphere checker, coal's exact distances less 3 cm (a loose but
valid bound: gaps for coal to fill), and zero everywhere (never clear: coal alone)."""

from __future__ import annotations

import numpy as np
import pytest

from manip import Robot
from manip.collision import Scene
from manip.errors import ShapeError
from manip.planning import plan
from manip.planning.certify import CLEARANCES, certify
from manip.planning.retime import GRID_MIN, dense_check, grid_size, retime, sphere_checker
from manip.spatial import transform
from manip.trajectory import cubic, time_optimal
from manip.trajectory.timeopt import BatchDynamics
from tests.support.recheck import BENCH_BOXES, colliding_samples, panda_problems

BOXES = BENCH_BOXES  # benchmarks/bench_planning.py's scene (tests/support/recheck.py)
SHEET = (0.002, 0.6, 0.3)  # planar2: a 2 mm wall at x = 1.4 m that its straight path sweeps through


def _distances(scene):
    """Coal's exact minimum distance over the checked pairs, per row (an independent lower bound)."""
    return lambda Q: np.array([scene.distance(q).distance for q in Q])


def _bounds(scene) -> dict:
    exact = _distances(scene)
    out = {"loose (coal - 3 cm)": lambda Q: exact(Q) - 0.03, "never clear": lambda Q: np.zeros(len(Q))}
    spheres = sphere_checker(scene)
    if spheres is not None:
        out["spheres"] = spheres.clearance_batch
    return out


@pytest.fixture(scope="module")
def panda():
    s = Scene(Robot.load("panda"))
    for name, size, T in BOXES:
        s.add_box(name, size, T)
    return s


@pytest.fixture(scope="module")
def panda_trajectories(panda):
    """Three planned-and-retimed paths (free) and two straight motions into the wall (colliding)."""
    robot, out = panda.robot, []
    problems = panda_problems(panda, 5, 2026)
    for k, (qa, qb) in enumerate(problems[:3]):
        r = plan(robot, panda, qa, qb, seed=k, max_checks=20_000, retime=False)
        if r.success:
            out.append(time_optimal(robot, r.path, torque=True, gridpoints=60))
    out += [time_optimal(robot, np.stack([qa, qb]), torque=True, gridpoints=30) for qa, qb in problems[3:]]
    return out


def test_the_certificate_is_coals_whatever_the_lower_bound(panda, panda_trajectories):
    robot = panda.robot
    obstacles = [("box", size, T) for _, size, T in BOXES]
    assert len(panda_trajectories) >= 4
    certified = 0
    for traj in panda_trajectories:
        coal_only = certify(panda, traj)
        for name, bound in _bounds(panda).items():
            fast = certify(panda, traj, clearance=bound)
            assert (fast.certified, fast.collides) == (coal_only.certified, coal_only.collides), name
            assert fast.sphere_checks > 0 and fast.checks >= fast.sphere_checks
            if name == "never clear":
                assert fast.checks - fast.sphere_checks >= coal_only.checks * 0.5  # coal does the work
            if fast.collides:
                assert panda.in_collision(fast.hit.q)
        if coal_only.certified:
            certified += 1
            bad, n = colliding_samples(
                robot.model, robot.urdf, robot.package_dirs, robot.srdf, obstacles, traj, panda.resolution, 2.62
            )
            assert bad == 0 and n > 100
    assert 1 <= certified < len(panda_trajectories)  # free ones and colliding ones were tried


def test_the_dense_check_clears_by_spheres_and_reports_coals_hit(panda, panda_trajectories):
    spheres = sphere_checker(panda)
    if spheres is None:
        pytest.skip("no sphere checker in this build")
    robot = panda.robot
    for traj in panda_trajectories:
        plain, n_plain = dense_check(robot, panda, traj, panda.resolution)
        fast, n_fast = dense_check(robot, panda, traj, panda.resolution, spheres)
        assert (plain is None) == (fast is None)
        if plain is not None:
            assert (plain.segment, plain.s, plain.pairs) == (fast.segment, fast.s, fast.pairs)
            assert np.array_equal(plain.q, fast.q)
        assert n_fast >= 2 and n_plain >= 2


def _sheet(arm, offset=0.0):
    s = Scene(arm)
    s.add_box("sheet", SHEET, transform(p=[1.4 + offset, 0.0, 0.0]))
    return s


def test_a_sweep_through_a_sheet_and_a_graze_are_still_refused():
    arm = Robot.load("planar2")
    s = _sheet(arm)
    through = cubic(np.array([-0.7, 0.0]), np.array([0.7, 0.0]), 1.0)
    for name, bound in _bounds(s).items():
        cert = certify(s, through, clearance=bound)
        assert not cert.certified and cert.collides, name
        assert cert.hit.pairs == [("link2", "sheet")] and s.in_collision(cert.hit.q)
    # a graze: the sheet moved out until the arm's closest pass along a swing is 0.1 mm from it
    swing = cubic(np.array([-0.5, 0.0]), np.array([0.5, 0.0]), 1.0)
    far = _sheet(arm, 1.0)
    Q = swing(np.linspace(0.0, 1.0, 4001))[0]
    d = min(far.distance(q).distance for q in Q)
    graze = _sheet(arm, 1.0 - d + 1e-4)
    closest = min(graze.distance(q).distance for q in Q)
    assert 0.0 < closest < CLEARANCES[0]
    coal_only = certify(graze, swing)
    assert not coal_only.certified
    for name, bound in _bounds(graze).items():
        cert = certify(graze, swing, clearance=bound)
        verdict = (cert.collides, cert.reason.split()[0])
        assert not cert.certified and verdict == (coal_only.collides, coal_only.reason.split()[0]), name


def test_retime_reports_the_checker_and_the_certifying_seconds():
    arm = Robot.load("planar2")
    s = Scene(arm)
    s.add_box("wall", [0.2, 0.6, 0.3], transform(p=[1.4, 0.0, 0.0]))
    W = np.array([[1.0, 0.0], [2.0, 0.3], [2.5, 0.0]])
    for checker in ("spheres", "meshes"):
        traj, info = retime(arm, s, W, s.resolution, checker=checker)
        assert info["certificate"].certified and info["hit"] is None
        assert 0.0 < info["certify_s"] and 0.0 < info["toppra_s"]
        assert info["checker"] == ("meshes" if checker == "meshes" or sphere_checker(s) is None else "spheres")
        assert (info["certificate"].sphere_checks > 0) is (info["checker"] == "spheres")
    with pytest.raises(Exception, match="checker"):
        retime(arm, s, W, s.resolution, checker="voxels")


def test_the_grid_is_sized_by_the_path():
    short = np.array([[0.0, 0.0], [0.01, 0.0]])
    long = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 3.0]])
    assert grid_size(short, 200) == GRID_MIN
    assert grid_size(long, 200) > grid_size(long[:2], 200) > GRID_MIN
    assert grid_size(long * 100, 200) == 200  # at most the cap
    with pytest.raises(Exception, match="gridpoints"):
        grid_size(long, 0)


def test_batched_inverse_dynamics_is_the_robots():
    robot = Robot.load("panda")
    rng = np.random.default_rng(3)
    Q = np.array([robot.random_q(rng) for _ in range(40)])
    V, A = rng.normal(size=Q.shape), rng.normal(size=Q.shape)
    rows = np.array([robot.inverse_dynamics(q, v, a, friction=False) for q, v, a in zip(Q, V, A)])
    assert np.array_equal(BatchDynamics(robot)(Q, V, A), rows)
    V[5, 2] = np.nan
    with pytest.raises(ShapeError):
        BatchDynamics(robot)(Q, V, A)


def test_a_motionless_trajectory_is_certified_only_where_it_is_clear():
    from manip.planning.retime import hold

    arm = Robot.load("planar2")
    s = _sheet(arm, -0.4)  # at x = 1.0 m: the arm at q = 0 passes through it
    inside, outside = hold(np.array([0.0, 0.0])), hold(np.array([2.0, 0.0]))
    assert s.in_collision(inside(0.0)[0]) and not s.in_collision(outside(0.0)[0])
    for name, bound in _bounds(s).items():
        bad, good = certify(s, inside, clearance=bound), certify(s, outside, clearance=bound)
        assert not bad.certified and bad.collides, name
        assert good.certified, name
