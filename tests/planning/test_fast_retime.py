"""Retiming and certifying without the repeated work (issue 28: retiming and certification fast enough
not to dominate): the spline toppra times is scipy's, the curve it times hugs the polyline
(:func:`~manip.planning.retime.tight`) and a repaired curve is checked before it is timed, the
certificate's speed bound and per-pair cover are the closed forms they were, and a short motion's
certificate (plan's escapes) asks the spheres first with coal's verdict.

References: scipy's CubicSpline, the binomial Taylor coefficients of the speed bound, the per-pair
loop of the cover, coal alone, and the distance to the polyline measured on 4,000 samples."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from manip import Robot
from manip.collision import Scene
from manip.planning import certify as certify_package
from manip.planning import retime as retime_module
from manip.planning.certify import certify_path, speed_bounds
from manip.planning.certify import cover as cover_module
from manip.planning.retime import TIGHT_DISTANCE, retime, sphere_checker, tight
from manip.spatial import transform
from manip.trajectory import Trajectory
from manip.trajectory.timeopt import spline_path
from manip.trajectory.timeopt.core import spline_coefficients


def test_the_spline_is_scipys():
    rng = np.random.default_rng(0)
    for m in range(2, 14):
        for _ in range(10):
            s = np.cumsum(np.concatenate([[0.0], 0.05 + rng.random(m - 1)]))
            s /= s[-1]
            P = rng.normal(size=(m, 7))
            ref = CubicSpline(s, P, bc_type="not-a-knot" if m > 3 else "natural")
            got = spline_coefficients(s, P)
            assert np.allclose(got, np.moveaxis(ref.c[::-1], 0, 1), rtol=1e-11, atol=1e-11), m


def _distance_to_polyline(X: np.ndarray, W: np.ndarray) -> np.ndarray:
    best = np.full(len(X), np.inf)
    for a, b in zip(W[:-1], W[1:]):
        d = b - a
        f = np.clip((X - a) @ d / (d @ d), 0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(a + f[:, None] * d - X, axis=1))
    return best


def test_the_tight_curve_keeps_the_waypoints_and_stays_near_the_polyline():
    rng = np.random.default_rng(1)
    for _ in range(60):
        m = int(rng.integers(2, 8))
        W = np.cumsum(rng.normal(size=(m, 7)) * rng.uniform(0.05, 2.0, (m, 1)), axis=0)
        for d in (TIGHT_DISTANCE, 0.1, 0.025):
            P = tight(W, d)
            assert all(any(np.array_equal(w, p) for p in P) for w in W)  # every waypoint, in order
            assert np.isclose(  # every point on the polyline: the same length
                np.linalg.norm(np.diff(P, axis=0), axis=1).sum(), np.linalg.norm(np.diff(W, axis=0), axis=1).sum()
            )
            X = spline_path(P, 7)(np.linspace(0.0, 1.0, 4000))[0]
            assert _distance_to_polyline(X, W).max() <= 1.5 * d


def _binomial_speed_bounds(traj: Trajectory, parts_max: int = 256) -> np.ndarray:
    """speed_bounds' S by its closed form: a_r = sum_p binom(p - 1, r) p c_p tau0^(p - 1 - r)."""
    c, breaks = traj.coeffs, traj.breaks
    K, d1, n = c.shape
    h = np.diff(breaks)
    parts = np.clip(np.ceil(h / (breaks[-1] / parts_max)), 1, parts_max).astype(int)
    piece = np.repeat(np.arange(K), parts)
    width = h[piece] / parts[piece]
    tau0 = (np.arange(len(piece)) - np.repeat(np.cumsum(parts) - parts, parts)) * width
    S = np.zeros((len(piece), n))
    for r in range(d1 - 1):
        a = sum(math.comb(p - 1, r) * p * c[piece, p, :] * (tau0 ** (p - 1 - r))[:, None] for p in range(r + 1, d1))
        S += np.abs(a) * (width**r)[:, None]
    return S


def test_the_speed_bound_is_its_closed_form():
    rng = np.random.default_rng(2)
    for d1 in (1, 2, 4, 7):
        for K in (1, 5, 60):
            traj = Trajectory(np.concatenate([[0.0], np.cumsum(rng.random(K) + 0.01)]), rng.normal(size=(K, d1, 5)))
            S = speed_bounds(traj)[1]
            ref = _binomial_speed_bounds(traj)
            assert np.allclose(S, ref, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(ref).max()))


def test_the_vectorised_cover_filter_keeps_every_pair_the_loop_finds_uncovered():
    rng = np.random.default_rng(3)
    for _ in range(300):
        m, P = int(rng.integers(2, 12)), int(rng.integers(1, 8))
        c = np.sort(rng.uniform(0.0, 1.0, (m, P)), axis=0)
        d = rng.uniform(-0.05, 0.3, (m, P)) * rng.choice([0.1, 1.0])
        lo, hi = c[0] - rng.uniform(0, 0.05, P), c[-1] + rng.uniform(0, 0.05, P)
        looked = set(cover_module._maybe_uncovered(c, d, lo, hi).tolist())
        for k in range(P):
            if cover_module._uncovered(c[:, k], d[:, k], lo[k], hi[k]):
                assert k in looked


class _Box:
    """A stand-in scene whose obstacle is a box in joint space (the retiming's checks alone)."""

    def __init__(self, lo, hi):
        self.lo, self.hi, self.checks = np.array(lo), np.array(hi), 0

    def first_collision(self, P, resolution):
        from manip.collision.scene import PathHit, segment_steps

        for k, n in enumerate(segment_steps(P, resolution)):
            for i in range(n + 1):
                q = P[k] + i / n * (P[k + 1] - P[k])
                self.checks += 1
                if ((q > self.lo) & (q < self.hi)).all():
                    return PathHit(k, i / n, q, [("robot", "box")])
        return None


def test_a_repaired_curve_is_checked_before_it_is_timed(monkeypatch):
    robot = Robot.load("planar2")
    W = np.array([[-1.0, 0.0], [0.5, 0.0], [0.5, 1.5]])
    box = _Box([0.505, 0.02], [0.9, 1.2])  # just right of the second segment, near the corner
    assert box.first_collision(W, 0.01) is None  # the polyline is free
    timed = []
    real = retime_module.time_optimal
    monkeypatch.setattr(retime_module, "time_optimal", lambda *a, **k: timed.append(len(a[1])) or real(*a, **k))
    traj, info = retime(robot, box, W, 0.01, certified=False)
    assert info["repairs"] >= 2 and not info["segmentwise"] and info["hit"] is None
    assert len(timed) < info["repairs"] + 1  # the curves that collided were not timed
    t = np.linspace(0.0, traj.duration, 20001)
    assert box.first_collision(traj(t)[0], 0.01) is None


@pytest.fixture(scope="module")
def panda():
    from tests.support.recheck import bench_scene

    return bench_scene()


def test_a_short_motions_certificate_asks_the_spheres_first_with_coals_verdict(panda):
    spheres = sphere_checker(panda)
    if spheres is None:
        pytest.skip("no sphere checker in this build")
    robot, rng = panda.robot, np.random.default_rng(4)
    near, tried = 0, 0
    while tried < 12:
        q = robot.random_q(rng)
        q[7:] = 0.02
        if panda.in_collision(q):
            continue
        tried += 1
        step = rng.normal(size=robot.nq)
        step[7:] = 0.0
        P = np.stack([q, q + 0.3 * step / np.linalg.norm(step)])
        coal, fast = certify_path(panda, P), certify_path(panda, P, spheres)
        assert (fast.certified, fast.collides) == (coal.certified, coal.collides)
        assert fast.sphere_checks > 0
        near += fast.checks - fast.sphere_checks < coal.checks
    assert near >= 6  # coal checked less on most of them
    assert certify_package.sphere_bounds(None) == {}


def test_the_benchmarks_plans_retime_without_repairs(panda):
    """Three of the benchmark's problems: each curve timed once (no repair), certified, and free on an
    independent dense re-check (plain Pinocchio + coal)."""
    from manip.planning import plan
    from tests.support.recheck import BENCH_BOXES, colliding_samples, panda_problems

    robot, obstacles = panda.robot, [("box", size, T) for _, size, T in BENCH_BOXES]
    for k, (qa, qb) in enumerate(panda_problems(panda, 3, 2026)):
        r = plan(robot, panda, qa, qb, seed=k, max_checks=20_000, retime=False)
        assert r.success, r.reason
        traj, info = retime(robot, panda, r.path, panda.resolution)
        assert info["repairs"] == 0 and info["certificate"].certified and info["hit"] is None
        bad, n = colliding_samples(
            robot.model, robot.urdf, robot.package_dirs, robot.srdf, obstacles, traj, panda.resolution, 2.62
        )
        assert bad == 0 and n > 100


def test_a_box_near_a_corner_scene():
    """A real scene: the planar arm around a box at its elbow's corner is certified (coal's verdict)."""
    arm = Robot.load("planar2")
    s = Scene(arm)
    s.add_box("wall", [0.2, 0.6, 0.3], transform(p=[1.4, 0.0, 0.0]))
    W = np.array([[1.0, 0.0], [2.0, 0.3], [2.5, 0.0]])
    traj, info = retime(arm, s, W, s.resolution)
    assert info["certificate"].certified and info["hit"] is None


def test_the_covers_positions_are_the_trajectorys_own():
    """The certificate's samples (positions only) are the very floats ``traj(t)[0]`` gives."""
    from manip.trajectory import cubic

    rng = np.random.default_rng(5)
    P = rng.normal(size=(2, 9))
    trajs = [
        cubic(np.zeros(3), np.ones(3), 2.0),
        Trajectory(np.array([0.0, 1.0]), np.stack([P[:1], P[1:] - P[:1]], axis=1)),
        Trajectory(np.concatenate([[0.0], np.cumsum(rng.random(40) + 0.01)]), rng.normal(size=(40, 7, 9))),
    ]
    for traj in trajs:
        t = np.concatenate([np.sort(rng.uniform(0.0, traj.duration, 500)), traj.breaks])
        assert np.array_equal(traj.positions(t), traj(t)[0])
