"""manip.kinematics: Jacobian analysis against independent computations."""

import numpy as np
import pytest

from manip import Robot, kinematics, spatial
from manip.errors import ArgumentError, ManipError, OptionError, ShapeError


@pytest.fixture(scope="module")
def puma():
    return Robot.load("puma560")


def test_manipulability_is_sqrt_det_JJT(puma):
    rng = np.random.default_rng(0)
    for q in puma.random_q(rng, 10):
        J = puma.jacobian(q)
        assert kinematics.manipulability(J) == pytest.approx(np.sqrt(np.linalg.det(J @ J.T)), rel=1e-9)
        s = np.linalg.svd(J, compute_uv=False)
        assert kinematics.condition_number(J) == pytest.approx(s[0] / s[-1])


def test_puma_wrist_singularity(puma):
    q = np.array([0.2, 0.5, -1.0, 0.3, 0.0, 0.4])  # theta5 = 0: axes 4 and 6 align
    assert kinematics.is_singular(puma, q)
    lost = kinematics.singular_directions(puma.jacobian(q))
    assert lost.shape == (1, 6)
    assert not kinematics.is_singular(puma, q + [0, 0, 0, 0, 0.5, 0])


@pytest.mark.parametrize("seq", ["ZYX", "xyz", "ZYZ"])
def test_analytic_jacobian_against_finite_differences(puma, seq):
    q = np.array([0.2, 0.5, -1.0, 0.3, 0.7, 0.4])
    Ja = kinematics.analytic_jacobian(puma, q, seq)
    h = 1e-6
    for k in range(6):
        dq = np.zeros(6)
        dq[k] = h
        a_p = spatial.rot_to_euler(puma.fk(q + dq)[:3, :3], seq)
        a_m = spatial.rot_to_euler(puma.fk(q - dq)[:3, :3], seq)
        np.testing.assert_allclose(Ja[3:, k], (a_p - a_m) / (2 * h), atol=1e-6)


def test_analytic_jacobian_degenerate(puma):
    q = np.zeros(6)  # tool z up: Z-Y-Z beta = 0
    with pytest.raises(ManipError, match="degenerate"):
        kinematics.analytic_jacobian(puma, q, "ZYZ")


@pytest.mark.parametrize("name", ["puma560", "panda"])
def test_jacobian_derivative_against_finite_differences(name):
    robot = Robot.load(name)
    rng = np.random.default_rng(3)
    q = robot.random_q(rng)
    v = rng.uniform(-1, 1, robot.nv)
    h = 1e-6
    for ref in ("world", "local"):
        fd = (robot.jacobian(q + h * v, reference=ref) - robot.jacobian(q - h * v, reference=ref)) / (2 * h)
        np.testing.assert_allclose(kinematics.jacobian_derivative(robot, q, v, reference=ref), fd, atol=1e-6)


def test_resolved_rate_is_exact_away_from_singularities(puma):
    q = np.array([0.2, 0.5, -1.0, 0.3, 0.7, 0.4])
    twist = np.array([0.1, -0.2, 0.05, 0.3, 0.0, -0.1])
    qd = kinematics.resolved_rate(puma, q, twist)
    np.testing.assert_allclose(puma.jacobian(q) @ qd, twist, atol=1e-12)
    # at the wrist singularity: bounded, and still a least-squares improvement
    qs = q.copy()
    qs[4] = 1e-9
    qd = kinematics.resolved_rate(puma, qs, twist)
    assert np.isfinite(qd).all() and np.abs(qd).max() < 1e3


def test_bad_input(puma):
    with pytest.raises(ShapeError, match="wrench"):
        kinematics.static_torques(puma, np.zeros(6), [1, 2])
    with pytest.raises(OptionError, match="task"):
        kinematics.is_singular(puma, np.zeros(6), task="xy")
    with pytest.raises(ArgumentError, match="task"):
        kinematics.task_rows([0, 7])
    with pytest.raises(ShapeError, match="twist"):
        kinematics.resolved_rate(puma, np.zeros(6), [0.1, 0.2])
    with pytest.raises(ShapeError, match="J"):
        kinematics.manipulability([1.0, 2.0])
    with pytest.raises(OptionError):
        kinematics.jacobian_derivative(puma, np.zeros(6), np.zeros(6), reference="world_aligned")


def test_one_task_vocabulary_and_the_old_spellings_warn(puma):
    """TASKS is the one vocabulary (ik, kinematics, control, workspace); rows= still works for one
    release, with its own words: its "planar" is (vx, vy), "planar-position" in the vocabulary."""
    assert kinematics.task_rows("planar") == [0, 1, 5] and kinematics.task_rows("planar-position") == [0, 1]
    assert kinematics.task_rows(None) == kinematics.task_rows("pose") == [0, 1, 2, 3, 4, 5]
    assert kinematics.task_rows([True, True, False, False, False, True]) == [0, 1, 5]
    arm = Robot.load("planar2")
    with pytest.warns(DeprecationWarning, match="task="):
        old = kinematics.resolved_rate(arm, [0.3, 1.0], [1.0, 0.0], rows="planar")
    np.testing.assert_array_equal(old, kinematics.resolved_rate(arm, [0.3, 1.0], [1.0, 0.0], task="planar-position"))
    with pytest.warns(DeprecationWarning):
        assert kinematics.is_singular(puma, np.zeros(6), rows="full") == kinematics.is_singular(puma, np.zeros(6))
