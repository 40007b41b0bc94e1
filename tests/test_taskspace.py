"""manip.taskspace: operational-space dynamics against the Robotics Toolbox and the definitions.

References: Corke's Toolbox ``inertia_x``, ``coriolis_x``, ``gravload_x`` on its Puma 560 (recorded
by tools/refresh_toolbox_reference.py, with the geometric Jacobian), and the identity
Lambda x_ddot + mu + p = F under tau = J^T F, with x_ddot by central differences of the task
velocity J(q(t)) v(t) along the motion that Pinocchio's ABA gives (not the code under test).
"""

import json
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from manip import Robot, kinematics, taskspace
from manip.errors import ArgumentError, FrameNotFound, ShapeError, SingularityWarning

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="module")
def puma():
    return Robot.load("puma560")


@pytest.fixture(scope="module")
def panda():
    return Robot.load("panda")


def test_puma560_reproduces_the_toolbox_operational_space_terms(puma):
    ref = json.loads((DATA / "puma560_toolbox.json").read_text())
    for case in ref["cases"]:
        q, qd = np.array(case["q"]), np.array(case["qd"])
        td = taskspace.task_dynamics(puma, q, qd)
        np.testing.assert_allclose(td.J, case["jacob0"], atol=1e-12)  # the same Jacobian: the same task
        scale = np.abs(case["inertia_x"]).max()
        np.testing.assert_allclose(td.Lambda, case["inertia_x"], rtol=1e-7, atol=1e-9 * scale)
        np.testing.assert_allclose(td.p, case["gravload_x"], rtol=1e-7, atol=1e-7)
        # the Toolbox's C_x is a matrix with mu = C_x x_dot (friction excluded in both)
        mu_ref = np.array(case["coriolis_x"]) @ (np.array(case["jacob0"]) @ qd)
        np.testing.assert_allclose(td.mu, mu_ref, rtol=1e-6, atol=1e-6 * np.abs(mu_ref).max())
        np.testing.assert_allclose(td.dJv, np.array(case["jacob0_dot"]) @ qd, atol=1e-9)


def _task_velocity(robot, fid, q, v, rows):
    pin.computeJointJacobians(robot.model, robot.data, q)
    pin.updateFramePlacements(robot.model, robot.data)
    J = pin.getFrameJacobian(robot.model, robot.data, fid, pin.LOCAL_WORLD_ALIGNED)
    return (J @ v)[rows]


@pytest.mark.parametrize(
    "name, task", [("puma560", None), ("panda", None), ("panda", "position"), ("puma560", [0, 1, 2, 5])]
)
def test_lambda_xdd_plus_mu_plus_p_is_the_task_force(name, task):
    robot = Robot.load(name)
    rng = np.random.default_rng(25)
    rows = kinematics.task_rows(task)
    fid = robot.frame_id()
    model, data = robot.model, robot.data
    for _ in range(5):
        q = robot.random_q(rng)
        v = rng.uniform(-1.0, 1.0, robot.nv)
        td = taskspace.task_dynamics(robot, q, v, task=task)
        assert td.damping == 0.0 and td.lost.shape == (0, len(rows))
        F = rng.uniform(-20.0, 20.0, len(rows))
        a = pin.aba(model, data, q, v, td.J.T @ F)  # no friction: the identity's dynamics

        def xdot(s, q=q, v=v, a=a):
            return _task_velocity(robot, fid, q + v * s + 0.5 * a * s * s, v + a * s, rows)

        def central(h):
            return (xdot(h) - xdot(-h)) / (2 * h)

        xdd = (4 * central(5e-5) - central(1e-4)) / 3  # Richardson: the h^2 term cancels (a reaches 1e3 rad/s^2)
        np.testing.assert_allclose(td.Lambda @ xdd + td.mu + td.p, F, atol=1e-5 * (1 + np.abs(F).max()))
        np.testing.assert_allclose(td.force(xdd), F, atol=1e-5 * (1 + np.abs(F).max()))


def test_the_inverse_and_the_null_space(panda):
    rng = np.random.default_rng(7)
    for _ in range(5):
        q = panda.random_q(rng)
        td = taskspace.task_dynamics(panda, q)
        M = panda.mass_matrix(q)  # CRBA: an independent M
        np.testing.assert_allclose(td.Minv @ M, np.eye(panda.nv), atol=1e-9)
        Lambda = np.linalg.inv(td.J @ np.linalg.solve(M, td.J.T))
        np.testing.assert_allclose(td.Lambda, Lambda, rtol=1e-8, atol=1e-8 * np.abs(Lambda).max())
        np.testing.assert_allclose(td.J @ td.J_bar, np.eye(6), atol=1e-8)
        tau0 = rng.uniform(-5, 5, panda.nv)
        # a null-space torque N^T tau0 gives no task acceleration: J M^-1 N^T tau0 = 0
        np.testing.assert_allclose(td.J @ np.linalg.solve(M, td.N.T @ tau0), 0.0, atol=1e-9)
        assert np.abs(td.N.T @ tau0).max() > 1e-3  # and it is not the zero torque (7-DOF arm, 6-D task)
        assert np.isclose(td.mu, 0).all() and np.isclose(td.dJv, 0).all()  # at rest


def test_task_mass_is_the_inverse_task_inertia_along_a_direction(panda, puma):
    rng = np.random.default_rng(3)
    for robot in (panda, puma):
        for _ in range(3):
            q = robot.random_q(rng)
            n = rng.normal(size=3)
            n /= np.linalg.norm(n)
            M = robot.mass_matrix(q)
            Jp = robot.jacobian(q)[:3]
            expected = 1.0 / (n @ Jp @ np.linalg.solve(M, Jp.T) @ n)
            assert taskspace.task_mass(robot, q, n) == pytest.approx(expected, rel=1e-9)
            # at a point 0.1 m along the tool's z axis: the velocity of that point is v + w x r
            T = robot.fk(q)
            r = T[:3, 2] * 0.1
            J = robot.jacobian(q)
            Jpt = J[:3] + np.array([np.cross(J[3:, k], r) for k in range(robot.nv)]).T
            expected = 1.0 / (n @ Jpt @ np.linalg.solve(M, Jpt.T) @ n)
            assert taskspace.task_mass(robot, q, n, point=T[:3, 3] + r) == pytest.approx(expected, rel=1e-9)


def test_a_singular_task_is_damped_with_a_warning_naming_the_direction(puma):
    q = np.array([0.2, 0.5, -1.0, 0.3, 0.0, 0.4])  # theta5 = 0: joints 4 and 6 align
    with pytest.warns(SingularityWarning, match=r"singular along .*damping = 0.0001"):
        td = taskspace.task_dynamics(puma, q)
    assert td.damping == taskspace.DEFAULT_DAMPING
    np.testing.assert_allclose(np.abs(td.lost), np.abs(kinematics.singular_directions(puma.jacobian(q), 1e-4)))
    assert np.isfinite(td.Lambda).all() and np.isfinite(td.p).all()
    # an explicit damping is used and reported; 0 at the singularity is refused
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert taskspace.task_dynamics(puma, q, damping=1e-3).damping == 1e-3
    with pytest.raises(ArgumentError, match=r"damping = 0.0.*singular along"):
        taskspace.task_dynamics(puma, q, damping=0.0)
    # and near it, undamped: Lambda grows without bound along the lost direction
    Lam = [taskspace.task_dynamics(puma, q + [0, 0, 0, 0, e, 0]).Lambda for e in (1e-1, 1e-2)]
    assert np.linalg.norm(Lam[1]) > 50 * np.linalg.norm(Lam[0])


def test_bad_input_is_named(puma):
    q = np.zeros(6)
    with pytest.raises(ShapeError, match=r"q = .*shape \(6,\)"):
        taskspace.task_dynamics(puma, np.zeros(5))
    with pytest.raises(ShapeError, match=r"v = "):
        taskspace.task_dynamics(puma, q, [np.nan] * 6)
    with pytest.raises(ArgumentError, match=r"damping = -1"):
        taskspace.task_dynamics(puma, q, damping=-1.0)
    with pytest.raises(ShapeError, match=r"damping = nan"):
        taskspace.task_dynamics(puma, q, damping=float("nan"))
    with pytest.raises(FrameNotFound):
        taskspace.task_dynamics(puma, q, frame="no_such_frame")
    with pytest.raises(ArgumentError, match=r"direction = .*unit vector"):
        taskspace.task_mass(puma, q, [0, 0, 2])
    with pytest.raises(ShapeError, match=r"direction = "):
        taskspace.task_mass(puma, q, [0, 0])
