"""Course notes, chapter 6 (dynamics): the two-link arm, the cart-pendulum, the rod, and the PUMA 560."""

import json
from pathlib import Path

import numpy as np
import pytest

from manip import Robot
from manip.dh import DHJoint, DHTable

DATA = Path(__file__).resolve().parent.parent / "data"
c, s = np.cos, np.sin


def test_two_link_point_masses_equal_the_notes_closed_form():
    m1, m2, l1, l2 = 1.3, 0.7, 0.9, 0.6
    arm = Robot.from_dh(
        DHTable((DHJoint("revolute", a=l1, mass=m1, com=(0, 0, 0)), DHJoint("revolute", a=l2, mass=m2, com=(0, 0, 0))))
    )
    rng = np.random.default_rng(0)
    for t1, t2 in rng.uniform(-np.pi, np.pi, size=(50, 2)):
        M = arm.mass_matrix([t1, t2])
        # the notes: m11 = m1 l1^2 + m2 (l1^2 + l2^2 + 2 l1 l2 c2), m12 = m2 (l1 l2 c2 + l2^2), m22 = m2 l2^2
        m11 = m1 * l1**2 + m2 * (l1**2 + l2**2 + 2 * l1 * l2 * c(t2))
        m12 = m2 * (l1 * l2 * c(t2) + l2**2)
        np.testing.assert_allclose(M, [[m11, m12], [m12, m2 * l2**2]], atol=1e-13)
        # and M = m1 J1^T J1 + m2 J2^T J2 with the point masses' position Jacobians
        J1 = np.array([[-l1 * s(t1), 0.0], [l1 * c(t1), 0.0]])
        J2 = np.array(
            [[-l1 * s(t1) - l2 * s(t1 + t2), -l2 * s(t1 + t2)], [l1 * c(t1) + l2 * c(t1 + t2), l2 * c(t1 + t2)]]
        )
        np.testing.assert_allclose(M, m1 * J1.T @ J1 + m2 * J2.T @ J2, atol=1e-13)


def cart_pendulum(M_cart, m, l):
    """The notes' Ex. 1: a cart (prismatic x) carrying a pendulum (theta from the downward vertical)."""
    base = np.array([[0.0, 0, 1, 0], [0, 1, 0, 0], [-1, 0, 0, 0], [0, 0, 0, 1]])  # z0 along the rail (world x)
    return DHTable(
        (
            DHJoint("prismatic", alpha=np.pi / 2, mass=M_cart, com=(0, 0, 0), limits=(-5, 5)),  # x1 points down
            DHJoint("revolute", a=l, mass=m, com=(0, 0, 0)),
        ),
        base=base,
        gravity=(0, 0, -9.81),
    )


def test_cart_pendulum_mass_matrix_and_lagrange_equations():
    M_cart, m, l, g = 2.0, 0.5, 0.8, 9.81
    robot = Robot.from_dh(cart_pendulum(M_cart, m, l))
    rng = np.random.default_rng(1)
    for x, th, xd, thd, xdd, thdd in rng.uniform(-2, 2, size=(30, 6)):
        q, v, a = [x, th], [xd, thd], [xdd, thdd]
        # the mass sits at (x + l sin(theta), -l cos(theta)): P = -m g l cos(theta)
        p = robot.fk(q, "link2")[:3, 3]
        np.testing.assert_allclose([p[0], p[2]], [x + l * s(th), -l * c(th)], atol=1e-14)
        np.testing.assert_allclose(
            robot.mass_matrix(q), [[M_cart + m, m * l * c(th)], [m * l * c(th), m * l**2]], atol=1e-13
        )
        # (M + m) xdd + m l cos(th) thdd - m l thd^2 sin(th) = F;  m l^2 thdd + m l cos(th) xdd + m g l sin(th) = 0
        F = (M_cart + m) * xdd + m * l * c(th) * thdd - m * l * thd**2 * s(th)
        T = m * l**2 * thdd + m * l * c(th) * xdd + m * g * l * s(th)
        np.testing.assert_allclose(robot.inverse_dynamics(q, v, a), [F, T], atol=1e-12)
        assert robot.potential_energy(q) == pytest.approx(-m * g * l * c(th), abs=1e-12)


def test_uniform_rod_about_its_end_is_m_l2_over_3():
    m, l = 2.0, 1.5
    rod = DHTable(
        (DHJoint("revolute", a=l, mass=m, com=(-l / 2, 0, 0), inertia=np.diag([0.0, m * l**2 / 12, m * l**2 / 12])),)
    )
    robot = Robot.from_dh(rod)
    assert robot.mass_matrix([0.3])[0, 0] == pytest.approx(m * l**2 / 3)
    # K = m l^2 thd^2 / 6, four times the energy of a rod turning about its centre
    assert robot.kinetic_energy([0.3], [2.0]) == pytest.approx(m * l**2 * 4.0 / 6)


def _puma_oracle(table, q):
    """M and g of a DH table from the DH product: sum of m J_v^T J_v + J_w^T R I R^T J_w over links."""
    frames = table.frames(q)  # base, 1..n, tool
    n = table.n
    M = np.zeros((n, n))
    g = np.zeros(n)
    grav = np.array(table.gravity)
    for i, joint in enumerate(table.joints, start=1):
        T_i = frames[i]
        p_c = T_i[:3, :3] @ np.array(joint.com or (0, 0, 0)) + T_i[:3, 3]
        Jv, Jw = np.zeros((3, n)), np.zeros((3, n))
        for j in range(i):  # joints 1..i move link i; joint j turns about z_{j-1}
            z, o = frames[j][:3, 2], frames[j][:3, 3]
            Jv[:, j], Jw[:, j] = np.cross(z, p_c - o), z
        I = T_i[:3, :3] @ np.array(joint.inertia or np.zeros((3, 3))) @ T_i[:3, :3].T
        M += (joint.mass or 0.0) * Jv.T @ Jv + Jw.T @ I @ Jw
        g -= (joint.mass or 0.0) * Jv.T @ grav
    arm = [j.motor.gear**2 * j.motor.inertia if j.motor else 0.0 for j in table.joints]
    return M + np.diag(arm), g


def test_puma560_gravity_and_mass_matrix_against_an_independent_oracle():
    puma = Robot.load("puma560")
    M0, g0 = _puma_oracle(puma.table, np.zeros(6))
    np.testing.assert_allclose(puma.gravity(np.zeros(6)), g0, atol=1e-12)
    assert g0[0] == 0.0 and g0[1] > 30  # joint 1 vertical: no gravity torque; the shoulder carries the arm
    q = np.radians([10, 45, -120, 30, 60, -20])  # the stated pose
    M, g = _puma_oracle(puma.table, q)
    np.testing.assert_allclose(puma.mass_matrix(q), M, atol=1e-12)
    np.testing.assert_allclose(puma.gravity(q), g, atol=1e-12)


def test_puma560_reproduces_the_toolbox():
    """rne (friction and rotor inertia included), inertia, gravload, coriolis and accel of Corke's
    rtb.models.DH.Puma560, recorded by tools/refresh_toolbox_reference.py."""
    ref = json.loads((DATA / "puma560_toolbox.json").read_text())
    puma = Robot.load("puma560")
    for case in ref["cases"]:
        q, qd, qdd, tau = (np.array(case[k]) for k in ("q", "qd", "qdd", "tau"))
        np.testing.assert_allclose(puma.inverse_dynamics(q, qd, qdd), case["rne"], rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(puma.mass_matrix(q), case["inertia"], rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(puma.gravity(q), case["gravload"], rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(puma.coriolis(q, qd) @ qd, np.array(case["coriolis"]) @ qd, atol=1e-9)
        np.testing.assert_allclose(puma.forward_dynamics(q, qd, tau), case["accel"], rtol=1e-8, atol=1e-8)
