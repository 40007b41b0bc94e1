"""Course notes, chapter 3 (Denavit-Hartenberg): the worked examples, through manip and Pinocchio."""

import numpy as np
import pytest

from manip import Robot
from manip.dh import DHJoint, DHTable, dh_matrix

c, s = np.cos, np.sin


def two_link(a1, a2):
    """The notes' table: link i has a_i, alpha_i = 0, d_i = 0, theta_i variable."""
    return DHTable((DHJoint("revolute", a=a1), DHJoint("revolute", a=a2)))


@pytest.mark.parametrize("q", [(0.0, 0.0), (0.3, -1.2), (2.5, 0.7), (-1.0, 3.0)])
def test_two_link_T02_is_the_notes_matrix(q):
    a1, a2 = 0.7, 0.4
    t1, t2 = q
    expected = np.array(
        [
            [c(t1 + t2), -s(t1 + t2), 0, a1 * c(t1) + a2 * c(t1 + t2)],
            [s(t1 + t2), c(t1 + t2), 0, a1 * s(t1) + a2 * s(t1 + t2)],
            [0, 0, 1, 0],
            [0, 0, 0, 1],
        ]
    )
    table = two_link(a1, a2)
    np.testing.assert_allclose(table.fk(q), expected, atol=1e-15)
    robot = Robot.from_dh(table)
    np.testing.assert_allclose(robot.fk(q), expected, atol=1e-15)
    np.testing.assert_allclose(robot.fk(q, "link2"), expected, atol=1e-15)  # link2 is DH frame 2
    # the notes' general link matrix, entry by entry, is dh_matrix
    A1 = np.array([[c(t1), -s(t1), 0, a1 * c(t1)], [s(t1), c(t1), 0, a1 * s(t1)], [0, 0, 1, 0], [0, 0, 0, 1]])
    np.testing.assert_allclose(dh_matrix(a1, 0.0, 0.0, t1), A1, atol=1e-15)


@pytest.mark.parametrize("q", [(0.2, 0.5), (-1.3, 2.0)])
def test_point_0_10_0_of_frame_2_in_frame_0(q):
    """P0 = 0T2 [0, 10, 0, 1] = [-10 s12 + a1 c1 + a2 c12, 10 c12 + a1 s1 + a2 s12, 0, 1]."""
    a1, a2 = 3.0, 2.0
    t1, t2 = q
    p = Robot.from_dh(two_link(a1, a2)).fk(q) @ [0.0, 10.0, 0.0, 1.0]
    expected = [
        -10 * s(t1 + t2) + a1 * c(t1) + a2 * c(t1 + t2),
        10 * c(t1 + t2) + a1 * s(t1) + a2 * s(t1 + t2),
        0.0,
        1.0,
    ]
    np.testing.assert_allclose(p, expected, atol=1e-13)


def test_spherical_rrp_table_of_the_notes():
    """Ex. 1: (a, alpha, d, theta) = (0, -90, d1, t1), (0, 90, d2, t2), (0, 0, d3, 0); d3 variable."""
    robot = Robot.load("spherical")
    t = robot.table
    assert [j.type for j in t.joints] == ["revolute", "revolute", "prismatic"]
    assert np.degrees([j.alpha for j in t.joints]).tolist() == pytest.approx([-90, 90, 0])
    assert [j.a for j in t.joints] == [0, 0, 0]
    d1, d2 = t.joints[0].d, t.joints[1].d
    for t1, t2, d3 in [(0.3, 0.4, 0.5), (-1.0, 1.2, 0.9), (2.0, -0.5, 0.3)]:
        # 0T3 = 0T1 1T2 2T3 written out
        p = np.array([c(t1) * s(t2) * d3 - s(t1) * d2, s(t1) * s(t2) * d3 + c(t1) * d2, d1 + c(t2) * d3])
        np.testing.assert_allclose(robot.fk([t1, t2, d3])[:3, 3], p, atol=1e-14)
        z3 = [c(t1) * s(t2), s(t1) * s(t2), c(t2)]  # the prismatic axis points along the arm
        np.testing.assert_allclose(robot.fk([t1, t2, d3])[:3, 2], z3, atol=1e-14)


def test_puma560_zero_position_all_x_axes_parallel():
    """'All x axes are parallel which gives zero-position manipulator.'"""
    robot = Robot.load("puma560")
    q = np.zeros(6)
    poses = robot.poses(q)
    for i in range(7):
        np.testing.assert_allclose(poses[f"link{i}"][:3, 0], [1.0, 0.0, 0.0], atol=1e-15)
    # the literature's table
    t = robot.table
    assert [j.a for j in t.joints] == [0, 0.4318, 0.0203, 0, 0, 0]
    assert [j.d for j in t.joints] == [0.67183, 0, 0.15005, 0.4318, 0, 0]
    assert np.degrees([j.alpha for j in t.joints]).round(9).tolist() == [90, 0, -90, 90, -90, 0]
    # and the wrist centre at zero: a2 + a3 forward, d3 sideways, d1 + d4 up
    np.testing.assert_allclose(poses["link4"][:3, 3], [0.4318 + 0.0203, -0.15005, 0.67183 + 0.4318], atol=1e-15)


def test_notes_symbolic_puma_is_the_literature_arm_with_a3_zero():
    """The notes' table (d1, a2, -d2, d4, d6; a3 = 0) puts the shoulder offset on joint 2; the literature
    puts it on joint 3 (d3). With a3 = 0 both give the same FK, because z1 || z2 (alpha2 = 0)."""
    from dataclasses import replace

    d1, a2, d2, d4 = 0.67183, 0.4318, -0.15005, 0.4318  # the notes' symbols, in the bundled arm's sizes
    deg = np.radians
    notes = DHTable(
        (
            DHJoint("revolute", alpha=deg(90), d=d1),
            DHJoint("revolute", a=a2, d=-d2),  # the notes' row 2: a2, -d2
            DHJoint("revolute", alpha=deg(-90)),
            DHJoint("revolute", alpha=deg(90), d=d4),
            DHJoint("revolute", alpha=deg(-90)),
            DHJoint("revolute"),  # d6 = 0: no tool offset in the bundled model
        )
    )
    bundled = Robot.load("puma560").table
    assert bundled.joints[2].a == 0.0203 and bundled.joints[2].d == 0.15005
    joints = list(bundled.joints)
    joints[2] = replace(joints[2], a=0.0)  # the bundled arm with a3 set to 0: offset on joint 3
    literature = replace(bundled, joints=tuple(joints))
    rng = np.random.default_rng(0)
    for q in rng.uniform(-np.pi, np.pi, size=(200, 6)):
        np.testing.assert_allclose(notes.fk(q), literature.fk(q), atol=1e-14)
    # with a3 = 0.0203 the two differ
    assert not np.allclose(notes.fk(np.full(6, 0.5)), bundled.fk(np.full(6, 0.5)), atol=1e-3)
