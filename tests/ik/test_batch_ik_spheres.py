"""Collision-free batch IK on the sphere checker (issue 28): ``ik.solve_batch(..., scene=)`` checks each
solution on the scene's sphere checker first and on coal only where the spheres do not clear it, and
retries a solution in collision by the target's further attempts in the compiled kernel.

Every success is checked on plain Pinocchio + coal (tests/support/meshref.py, contact-enabled requests)
and by Pinocchio's FK against its target as given; the answers equal the coal-only path's (the
sphere checker switched off) bit for bit, since a conservative checker changes which configurations
reach coal, never a verdict.
"""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest

from manip import Robot, ik
from manip.collision import Scene
from manip.ik.numerical import batch as _batch
from tests.support.meshref import MeshReference
from tests.support.recheck import BENCH_BOXES

FIELDS = ("q", "success", "position_error", "rotation_error", "iterations")
BOXES = BENCH_BOXES  # benchmarks/bench_planning.py's scene (tests/support/recheck.py)


@pytest.fixture(scope="module")
def panda_scene() -> Scene:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the Panda's mimic fingers
        s = Scene(Robot.load("panda"))
    for name, size, T in BOXES:
        s.add_box(name, size, T)
    return s


def _targets(s: Scene, n: int, seed: int) -> np.ndarray:
    """n targets: poses of random configurations, most collision-free (on the reference), a tenth in
    collision (their own configuration is no answer; another may be), every twentieth out of reach."""
    robot = s.robot
    Q = robot.random_q(np.random.default_rng(seed), 3 * n)
    colliding = MeshReference(s).colliding(Q)
    Q = np.concatenate([Q[~colliding][: n - n // 10], Q[colliding][: n // 10]])
    Ts = np.array([robot.fk(q) for q in Q])
    Ts[::20, 0, 3] += 2.0
    return Ts


def _check_successes(s: Scene, result, Ts) -> None:
    """Every success reaches its target (Pinocchio FK, 1e-9 m and rad, inside the limits) and is free
    on plain Pinocchio + coal; every failure is reported as one."""
    robot = s.robot
    model, data = robot.model, robot.model.createData()
    fid = robot.frame_id()  # the end effector, as solve_batch takes it by default
    ok = np.flatnonzero(result.success)
    for i in ok:
        pin.framesForwardKinematics(model, data, result.q[i])
        M = data.oMf[fid]
        assert np.linalg.norm(M.translation - Ts[i][:3, 3]) <= 1e-9
        assert np.linalg.norm(pin.log3(M.rotation @ Ts[i][:3, :3].T)) <= 1e-9
        assert np.all(result.q[i] >= robot.lower - 1e-9) and np.all(result.q[i] <= robot.upper + 1e-9)
    assert not MeshReference(s).colliding(result.q[ok]).any(), "a success in collision"


def _coal_only(monkeypatch, fn):
    with monkeypatch.context() as m:
        m.setattr(_batch, "_sphere_checker", lambda scene: None)
        return fn()


@pytest.mark.parametrize("n", [2500, 300], ids=["kernel", "numpy"])
def test_every_success_is_free_and_on_target_and_equals_coal_only(panda_scene, monkeypatch, n):
    """Both paths (the compiled kernel from KERNEL_TARGETS targets, stacked numpy below): every success
    verified independently; the answers and the success count equal the coal-only path's; on the
    kernel's path the spheres sent fewer configurations to coal (scene.checks), on the numpy path (a
    small batch) the spheres are not used (their first use in a process would dwarf it)."""
    s = panda_scene
    Ts = _targets(s, n, 11)
    assert (n >= _batch.KERNEL_TARGETS) == (n == 2500)
    s.checks = 0
    got = ik.solve_batch(s.robot, Ts, scene=s, seed=3, progress=False)
    with_spheres, s.checks = s.checks, 0
    ref = _coal_only(monkeypatch, lambda: ik.solve_batch(s.robot, Ts, scene=s, seed=3, progress=False))
    coal_only = s.checks
    _check_successes(s, got, Ts)
    assert all(np.array_equal(getattr(got, f), getattr(ref, f)) for f in FIELDS)
    assert 0.8 * n < got.success.sum() < n  # the targets out of reach are no success
    assert not got.success[::20].any()
    assert (with_spheres < coal_only) if n >= _batch.KERNEL_TARGETS else (with_spheres == coal_only)


def test_the_kernel_retries_lose_no_target_the_plain_batch_solves_free(panda_scene):
    """A target whose answer without a scene is collision-free keeps a success with the scene (the
    retries only replace solutions in collision), and at least 98% of the reachable targets posed by a
    collision-free configuration (a collision-free answer exists) are solved with the scene (main's
    scalar retries solved 2,135 of these 2,138, the kernel's 2,134)."""
    s = panda_scene
    Ts = _targets(s, 2500, 12)
    plain = ik.solve_batch(s.robot, Ts, seed=5, progress=False)
    got = ik.solve_batch(s.robot, Ts, scene=s, seed=5, progress=False)
    free_plain = plain.success & ~MeshReference(s).colliding(plain.q)
    assert got.success[free_plain].all()
    assert np.array_equal(got.q[free_plain], plain.q[free_plain])
    posed_free = np.zeros(len(Ts), dtype=bool)
    posed_free[: len(Ts) - len(Ts) // 10] = True
    posed_free[::20] = False  # out of reach
    assert got.success[posed_free].sum() >= 0.98 * posed_free.sum()
    _check_successes(s, got, Ts)


@pytest.mark.slow  # Tiago's sphere fit on first use (~1 min under load, then cached on disk), its meshes on coal
def test_through_a_chain_view(monkeypatch):
    """Tiago (wheels, a torso, continuous joints: IK on a ChainView of the arm): the view's solutions
    are checked on the whole robot's sphere checker (embedded), every success free on the reference
    and on target, the answers equal to the coal-only path's."""
    from manip.ik.numerical import view as _view

    robot = Robot.load("tiago")
    s = Scene(robot, samples=30)  # the "always in collision" rule on a few samples (its cost grows with them)
    v = _view.view(robot, None)
    Q = np.array([v.embed(x, None) for x in v.robot.random_q(np.random.default_rng(4), 40)])
    Q = Q[~MeshReference(s).colliding(Q)][:12]  # posed by collision-free configurations
    Ts = np.array([robot.fk(q) for q in Q])
    monkeypatch.setattr(_batch, "KERNEL_TARGETS", 1)  # the kernel's path and the spheres for 12 targets
    seen = []
    make = _batch._sphere_checker
    monkeypatch.setattr(_batch, "_sphere_checker", lambda scene: seen.append(type(scene).__name__) or make(scene))
    got = ik.solve_batch(robot, Ts, scene=s, seed=1, progress=False)
    assert seen and all(name == "_SceneOfView" for name in seen)
    ref = _coal_only(monkeypatch, lambda: ik.solve_batch(robot, Ts, scene=s, seed=1, progress=False))
    assert all(np.array_equal(getattr(got, f), getattr(ref, f)) for f in FIELDS)
    assert got.success.sum() >= 9
    _check_successes(s, got, Ts)
