"""Course notes, chapter 4 (inverse kinematics): the two-link arm, a cos + b sin = c, the Puma flip."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from manip import Robot, ik
from manip.dh import DHJoint, DHTable
from manip.errors import Unreachable


def fk2(l1, l2, t1, t2):
    return np.array([l1 * np.cos(t1) + l2 * np.cos(t1 + t2), l1 * np.sin(t1) + l2 * np.sin(t1 + t2)])


@pytest.mark.parametrize("l1, l2, x, y", [(1.0, 1.0, 1.0, 1.0), (2.0, 1.0, 1.5, -2.0), (0.7, 1.3, -0.4, 0.9)])
def test_two_link_both_elbows_with_the_notes_signs(l1, l2, x, y):
    down, up = ik.two_link(l1, l2, x, y)
    assert 0 < down[1] < np.pi  # the notes: (+) sign, elbow down, 0 < theta2 < 180
    assert -np.pi < up[1] < 0  # (-) sign, elbow up
    for t1, t2 in (down, up):
        np.testing.assert_allclose(fk2(l1, l2, t1, t2), [x, y], atol=1e-12)
    # the notes' cos theta1 and sin theta1 formulas, written out independently
    c2 = (x * x + y * y - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    s2 = np.sqrt(1 - c2 * c2)
    den = l1**2 + l2**2 + 2 * l1 * l2 * c2
    c1 = ((l1 + l2 * c2) * x + l2 * s2 * y) / den
    s1 = ((l1 + l2 * c2) * y - l2 * s2 * x) / den
    assert down[0] == pytest.approx(np.arctan2(s1, c1), abs=1e-12)
    assert down[1] == pytest.approx(np.arctan2(s2, c2), abs=1e-12)


def test_two_link_geometric_solution_of_the_notes():
    """theta1 = alpha -+ beta with alpha = atan2(y, x) and cos(beta) = (x^2 + y^2 + l1^2 - l2^2) / (2 l1 r)."""
    l1, l2, x, y = 1.2, 0.8, 0.9, 1.1
    r = np.hypot(x, y)
    alpha = np.arctan2(y, x)
    beta = np.arccos((x * x + y * y + l1 * l1 - l2 * l2) / (2 * l1 * r))
    down, up = ik.two_link(l1, l2, x, y)
    assert down[0] == pytest.approx(alpha - beta) and up[0] == pytest.approx(alpha + beta)


def test_two_link_boundary_and_out_of_reach():
    (sol,) = ik.two_link(1.0, 1.0, 2.0, 0.0)  # fully stretched: one solution
    np.testing.assert_allclose(sol, [0.0, 0.0], atol=1e-12)
    (sol,) = ik.two_link(1.0, 0.5, 0.0, 0.5)  # folded, on the inner circle
    np.testing.assert_allclose(fk2(1.0, 0.5, *sol), [0.0, 0.5], atol=1e-12)
    with pytest.raises(Unreachable) as info:
        ik.two_link(1.0, 1.0, 2.0, 1.0)
    assert info.value.distance == pytest.approx(np.sqrt(5)) and info.value.ring == (0.0, 2.0)
    assert "outside the reachable ring" in str(info.value)
    with pytest.raises(Unreachable) as info:
        ik.two_link(1.0, 0.5, 0.2, 0.0)  # inside the hole of the ring
    assert info.value.ring == (0.5, 1.5)


@given(a=st.floats(-5, 5), b=st.floats(-5, 5), theta=st.floats(-np.pi, np.pi))
def test_tangent_half_angle_solutions_satisfy_the_equation(a, b, theta):
    if np.hypot(a, b) < 1e-3:
        return
    c = a * np.cos(theta) + b * np.sin(theta)  # a solvable right-hand side, theta among the roots
    roots = ik.trig(a, b, c)
    assert 1 <= len(roots) <= 2
    for t in roots:
        assert a * np.cos(t) + b * np.sin(t) == pytest.approx(c, abs=1e-9 * max(1.0, np.hypot(a, b)))
    assert min(abs(np.remainder(t - theta + np.pi, 2 * np.pi) - np.pi) for t in roots) < 1e-6


def test_tangent_half_angle_special_cases():
    # a + c = 0: theta = pi is a root (u = tan(theta / 2) -> infinity), plus the linear one
    roots = ik.trig(1.0, 2.0, -1.0)
    assert np.pi in roots.tolist()
    assert len(roots) == 2
    for t in roots:
        assert np.cos(t) + 2 * np.sin(t) == pytest.approx(-1.0)
    assert len(ik.trig(1.0, 1.0, 1.5)) == 0  # |c| > sqrt(a^2 + b^2): no solution
    assert len(ik.trig(3.0, 4.0, 5.0)) == 1  # tangent: one double root
    np.testing.assert_allclose(ik.trig(1.0, 0.0, 0.0), [-np.pi / 2, np.pi / 2])


def test_puma_flip_identities():
    """theta4' = theta4 + 180, theta5' = -theta5, theta6' = theta6 + 180: the same hand pose."""
    puma = Robot.load("puma560").table
    rng = np.random.default_rng(1)
    for q in rng.uniform(-2, 2, size=(20, 6)):
        flipped = q + [0, 0, 0, np.pi, 0, np.pi]
        flipped[4] = -q[4]
        np.testing.assert_allclose(puma.fk(flipped), puma.fk(q), atol=1e-14)
        sols = ik.analytic(puma, puma.fk(q))
        # every solution's flipped partner is also returned
        for s in sols:
            partner = s.q + [0, 0, 0, np.pi, 0, np.pi]
            partner[4] = -s.q[4]
            assert any(_same_angles(partner, o.q) for o in sols)


def _same_angles(a, b, tol=1e-7):
    return np.abs(np.remainder(np.asarray(a) - b + np.pi, 2 * np.pi) - np.pi).max() < tol


def test_puma_has_up_to_eight_solutions_all_reproducing_the_pose():
    puma = Robot.load("puma560").table
    T = puma.fk(puma.configurations["qn"])
    sols = ik.analytic(puma, T)
    assert len(sols) == 8
    assert len({s.branch for s in sols}) == 8
    for s in sols:
        np.testing.assert_allclose(puma.fk(s.q), T, atol=1e-10)


def test_stanford_arm_example_of_the_notes():
    """The notes' H (Spong's Stanford example) with d2 = 0.154: find theta1, theta2, d3, theta4..6."""
    d2 = 0.154
    stanford = DHTable(
        (
            DHJoint("revolute", alpha=-np.pi / 2),
            DHJoint("revolute", alpha=np.pi / 2, d=d2),
            DHJoint("prismatic"),
            DHJoint("revolute", alpha=-np.pi / 2),
            DHJoint("revolute", alpha=np.pi / 2),
            DHJoint("revolute", d=0.263),
        )
    )
    H = np.array([[0, 1, 0, -0.154], [0, 0, 1, 0.763], [1, 0, 0, 0], [0, 0, 0, 1.0]])
    sols = ik.analytic(stanford, H)
    assert sols
    for s in sols:
        np.testing.assert_allclose(stanford.fk(s.q), H, atol=1e-12)
    # the notes' dx, dy, dz equations hold for each solution
    for s in sols:
        t1, t2, d3, t4, t5, _ = s.q
        c, sn = np.cos, np.sin
        d6 = 0.263
        dx = (
            c(t1) * sn(t2) * d3
            - sn(t1) * d2
            + d6 * (c(t1) * c(t2) * c(t4) * sn(t5) + c(t1) * c(t5) * sn(t2) - sn(t1) * sn(t4) * sn(t5))
        )
        dz = c(t2) * d3 + d6 * (c(t2) * c(t5) - c(t4) * sn(t2) * sn(t5))
        assert dx == pytest.approx(-0.154, abs=1e-12) and dz == pytest.approx(0.0, abs=1e-12)
