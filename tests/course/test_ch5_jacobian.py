"""Course notes, chapter 5 (Jacobians, singularities, statics): the worked examples."""

import numpy as np
import pytest

from manip import Robot, kinematics

c, s = np.cos, np.sin


def notes_J(l1, l2, t1, t2):
    return np.array(
        [
            [-l1 * s(t1) - l2 * s(t1 + t2), -l2 * s(t1 + t2)],
            [l1 * c(t1) + l2 * c(t1 + t2), l2 * c(t1 + t2)],
        ]
    )


@pytest.fixture(scope="module")
def arm():
    return Robot.load("planar2")  # l1 = l2 = 1 m


@pytest.mark.parametrize("q", [(0.3, 0.5), (-1.0, 2.0), (2.2, -0.7), (0.0, np.pi / 3)])
def test_two_link_jacobian_and_its_determinant(arm, q):
    J = arm.jacobian(q)
    np.testing.assert_allclose(J[:2], notes_J(1.0, 1.0, *q), atol=1e-14)
    np.testing.assert_allclose(J[5], [1.0, 1.0], atol=1e-15)  # phi = theta1 + theta2
    assert np.linalg.det(J[:2]) == pytest.approx(1.0 * 1.0 * np.sin(q[1]), abs=1e-14)
    assert kinematics.manipulability(J[:2]) == pytest.approx(abs(np.sin(q[1])), abs=1e-14)
    assert not kinematics.is_singular(arm, q, task="planar-position")


@pytest.mark.parametrize("t2", [0.0, np.pi, -np.pi])
def test_two_link_singular_stretched_and_folded(arm, t2):
    q = (0.4, t2)
    assert kinematics.is_singular(arm, q, task="planar-position")
    (lost,) = kinematics.singular_directions(arm.jacobian(q)[:2])
    np.testing.assert_allclose(abs(lost @ [c(0.4), s(0.4)]), 1.0, atol=1e-12)  # along the arm
    assert kinematics.condition_number(arm.jacobian(q)[:2]) > 1e12


def test_inverse_jacobian_rates_of_the_notes(arm):
    """xdot = 1 m/s, ydot = 0: theta1dot = c12 / (l1 s2), theta2dot = -c1 / (l2 s2) - c12 / (l1 s2)."""
    t1, t2 = 0.3, 1.1
    qd = kinematics.resolved_rate(arm, (t1, t2), [1.0, 0.0], task="planar-position")
    expected = np.linalg.solve(notes_J(1, 1, t1, t2), [1.0, 0.0])
    np.testing.assert_allclose(qd, expected, atol=1e-12)
    assert qd[0] == pytest.approx(c(t1 + t2) / s(t2))
    assert qd[1] == pytest.approx(-c(t1) / s(t2) - c(t1 + t2) / s(t2))
    # near the singularity the damped rates stay bounded where J^-1 would blow up
    near = kinematics.resolved_rate(arm, (t1, 1e-6), [1.0, 0.0], task="planar-position")
    assert np.abs(near).max() < 50


def test_statics_example(arm):
    """l1 = l2 = 1, theta1 = 0, theta2 = 60 deg, F = [0, 1] N: tau = [1.5, 0.5] N m."""
    tau = kinematics.static_torques(arm, np.radians([0, 60]), [0.0, 1.0, 0.0])
    np.testing.assert_allclose(tau, [1.5, 0.5], atol=1e-14)
    np.testing.assert_allclose(notes_J(1, 1, 0, np.radians(60)).T @ [0, 1], [1.5, 0.5], atol=1e-14)
    # at the singular pose theta1 = 90, theta2 = 0, the same force (along the arm) needs no torque
    tau = kinematics.static_torques(arm, np.radians([90, 0]), [0.0, 1000.0, 0.0])
    np.testing.assert_allclose(tau, [0.0, 0.0], atol=1e-10)


def spherical_J(t1, t2, d2, d3):
    """The notes' Jacobian by partial derivatives of x, y, z."""
    return np.array(
        [
            [-s(t1) * s(t2) * d3 - c(t1) * d2, c(t1) * c(t2) * d3, c(t1) * s(t2)],
            [c(t1) * s(t2) * d3 - s(t1) * d2, s(t1) * c(t2) * d3, s(t1) * s(t2)],
            [0.0, -s(t2) * d3, c(t2)],
        ]
    )


@pytest.mark.parametrize("q", [(0.3, 0.4, 0.5), (-1.2, 1.0, 0.8), (2.0, -0.6, 0.35)])
def test_spherical_rrp_jacobian_and_statics(q):
    robot = Robot.load("spherical")
    d2 = robot.table.joints[1].d
    t1, t2, d3 = q
    Jn = spherical_J(t1, t2, d2, d3)
    np.testing.assert_allclose(robot.jacobian(q)[:3], Jn, atol=1e-14)
    np.testing.assert_allclose(kinematics.analytic_jacobian(robot, q, "ZYX")[:3], Jn, atol=1e-14)
    F = 7.0
    tau = kinematics.static_torques(robot, q, [0.0, 0.0, F])
    np.testing.assert_allclose(tau, [0.0, -s(t2) * d3 * F, F * c(t2)], atol=1e-13)
