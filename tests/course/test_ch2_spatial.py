"""Course notes, chapter 2 (spatial descriptions): the worked examples, to the printed digits."""

import numpy as np
import pytest

from manip import spatial as sp
from manip.spatial.frames import FrameGraph

d = np.radians


def printed(x, digits):
    """Round as the notes print, and clear -0.0."""
    return np.round(np.asarray(x, dtype=float), digits) + 0.0


def test_example_2_1_rotated_frame_maps_a_vector():
    R = sp.rotz(d(30))
    np.testing.assert_array_equal(printed(R, 3), [[0.866, -0.500, 0.000], [0.500, 0.866, 0.000], [0.000, 0.000, 1.000]])
    np.testing.assert_array_equal(printed(R @ [0.0, 2.0, 0.0], 3), [-1.000, 1.732, 0.000])


@pytest.mark.parametrize("example", ["2.2 mapping", "2.4 operator"])
def test_examples_2_2_and_2_4_rotate_and_translate(example):
    # The same T read as a mapping of B P (Ex. 2.2) or as an operator on A P1 (Ex. 2.4).
    T = sp.transform(sp.rotz(d(30)), [10.0, 5.0, 0.0])
    np.testing.assert_array_equal(
        printed(T, 3),
        [[0.866, -0.5, 0.0, 10.0], [0.5, 0.866, 0.0, 5.0], [0.0, 0.0, 1.0, 0.0], [0, 0, 0, 1]],
    )
    np.testing.assert_array_equal(printed(sp.apply(T, [3.0, 7.0, 0.0]), 3), [9.098, 12.562, 0.000])


def test_example_2_3_rotational_operator():
    np.testing.assert_array_equal(printed(sp.rotz(d(30)) @ [0.0, 2.0, 0.0], 3), [-1.000, 1.732, 0.0])


def test_example_2_5_inverse_transform():
    T_A_B = sp.transform(sp.rotz(d(30)), [4.0, 3.0, 0.0])
    np.testing.assert_array_equal(printed(T_A_B, 3)[:2], [[0.866, -0.5, 0, 4.0], [0.5, 0.866, 0, 3.0]])
    T_B_A = sp.inv(T_A_B)
    # Independent: the general 4x4 inverse, and the notes' closed form written out.
    np.testing.assert_allclose(T_B_A, np.linalg.inv(T_A_B), atol=1e-15)
    R = T_A_B[:3, :3]
    np.testing.assert_allclose(T_B_A[:3, 3], -R.T @ [4.0, 3.0, 0.0], atol=1e-15)
    np.testing.assert_array_equal(printed(T_B_A[:3, 3], 3), [-4.964, -0.598, 0.0])


def test_example_2_7_rotations_do_not_commute():
    zx = sp.rotz(d(30)) @ sp.rotx(d(30))
    xz = sp.rotx(d(30)) @ sp.rotz(d(30))
    np.testing.assert_array_equal(printed(zx, 2), [[0.87, -0.43, 0.25], [0.50, 0.75, -0.43], [0.00, 0.50, 0.87]])
    np.testing.assert_array_equal(printed(xz, 2), [[0.87, -0.50, 0.00], [0.43, 0.75, -0.50], [0.25, 0.43, 0.87]])
    assert not np.allclose(zx, xz)


def test_example_2_8_rotation_about_an_arbitrary_axis():
    R = sp.axis_angle([0.7070, 0.7070, 0.0], d(30))
    T = sp.transform(R)
    np.testing.assert_array_equal(
        printed(T, 3),
        [[0.933, 0.067, 0.354, 0.0], [0.067, 0.933, -0.354, 0.0], [-0.354, 0.354, 0.866, 0.0], [0, 0, 0, 1]],
    )
    k, theta = sp.to_axis_angle(R)
    np.testing.assert_allclose(k, [np.sqrt(0.5), np.sqrt(0.5), 0.0], atol=1e-12)
    assert theta == pytest.approx(d(30), abs=1e-12)


def test_example_2_8_matches_the_notes_formula():
    """R_K(theta) of eq. 2.80, written out entry by entry."""
    kx, ky, kz = np.array([1.0, 2.0, -0.5]) / np.linalg.norm([1.0, 2.0, -0.5])
    t = 1.1
    c, s, v = np.cos(t), np.sin(t), 1 - np.cos(t)
    RK = np.array(
        [
            [kx * kx * v + c, kx * ky * v - kz * s, kx * kz * v + ky * s],
            [kx * ky * v + kz * s, ky * ky * v + c, ky * kz * v - kx * s],
            [kx * kz * v - ky * s, ky * kz * v + kx * s, kz * kz * v + c],
        ]
    )
    np.testing.assert_allclose(sp.axis_angle([1.0, 2.0, -0.5], t), RK, atol=1e-15)
    # and the notes' inverse, away from theta = 0 and pi
    theta = np.arccos((np.trace(RK) - 1) / 2)
    K = np.array([RK[2, 1] - RK[1, 2], RK[0, 2] - RK[2, 0], RK[1, 0] - RK[0, 1]]) / (2 * np.sin(theta))
    k2, t2 = sp.to_axis_angle(RK)
    np.testing.assert_allclose(k2, K, atol=1e-12)
    assert t2 == pytest.approx(theta, abs=1e-12)


def test_example_2_6_bolt_relative_to_hand_through_the_frame_graph():
    """Fig. 2.16: ^T T_G = (^B T_T)^-1 ^B T_S ^S T_G."""
    T_B_T = sp.transform(sp.euler_to_rot("ZYX", d([90, 10, 0])), [0.5, 0.1, 0.4])
    T_B_S = sp.transform(sp.rotz(d(-20)), [0.6, -0.2, 0.0])
    T_S_G = sp.transform(sp.rotx(d(180)), [0.05, 0.1, 0.2])
    g = FrameGraph()
    g.add("B", "T", T_B_T)
    g.add("B", "S", T_B_S)
    g.add("S", "G", T_S_G)
    expected = np.linalg.inv(T_B_T) @ T_B_S @ T_S_G
    np.testing.assert_allclose(g.transform("T", "G"), expected, atol=1e-14)
    assert g.path("T", "G") == ["T", "B", "S", "G"]
    # the other way round is the inverse
    np.testing.assert_allclose(g.transform("G", "T"), np.linalg.inv(expected), atol=1e-14)


def test_xyz_fixed_and_zyx_euler_closed_forms_of_the_notes():
    a, b, g = 0.4, -0.7, 1.2
    ca, sa, cb, sb, cg, sg = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(g), np.sin(g)
    R = np.array(
        [
            [ca * cb, ca * sb * sg - sa * cg, ca * sb * cg + sa * sg],
            [sa * cb, sa * sb * sg + ca * cg, sa * sb * cg - ca * sg],
            [-sb, cb * sg, cb * cg],
        ]
    )
    np.testing.assert_allclose(sp.euler_to_rot("xyz", [g, b, a]), R, atol=1e-15)
    np.testing.assert_allclose(sp.euler_to_rot("ZYX", [a, b, g]), R, atol=1e-15)
    # the notes' inverse solution
    beta = np.arctan2(-R[2, 0], np.hypot(R[0, 0], R[1, 0]))
    alpha = np.arctan2(R[1, 0] / np.cos(beta), R[0, 0] / np.cos(beta))
    gamma = np.arctan2(R[2, 1] / np.cos(beta), R[2, 2] / np.cos(beta))
    np.testing.assert_allclose(sp.rot_to_euler(R, "ZYX"), [alpha, beta, gamma], atol=1e-12)
    np.testing.assert_allclose(sp.rot_to_euler(R, "xyz"), [gamma, beta, alpha], atol=1e-12)


def test_zyz_euler_closed_form_of_the_notes():
    a, b, g = 0.4, 0.9, -2.1
    ca, sa, cb, sb, cg, sg = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(g), np.sin(g)
    R = np.array(
        [
            [ca * cb * cg - sa * sg, -ca * cb * sg - sa * cg, ca * sb],
            [sa * cb * cg + ca * sg, -sa * cb * sg + ca * cg, sa * sb],
            [-sb * cg, sb * sg, cb],
        ]
    )
    np.testing.assert_allclose(sp.euler_to_rot("ZYZ", [a, b, g]), R, atol=1e-15)
    beta = np.arctan2(np.hypot(R[2, 0], R[2, 1]), R[2, 2])
    alpha = np.arctan2(R[1, 2] / np.sin(beta), R[0, 2] / np.sin(beta))
    gamma = np.arctan2(R[2, 1] / np.sin(beta), -R[2, 0] / np.sin(beta))
    np.testing.assert_allclose(sp.rot_to_euler(R, "ZYZ"), [alpha, beta, gamma], atol=1e-12)


def test_degenerate_zyx_picks_alpha_zero_as_the_notes_do():
    # beta = +90 deg: the notes take alpha = 0, gamma = Atan2(r12, r22)
    R = sp.euler_to_rot("ZYX", [0.3, np.pi / 2, 0.5])
    with pytest.warns(sp.GimbalLockWarning, match="ZYX"):
        angles = sp.rot_to_euler(R, "ZYX")
    assert angles[0] == 0.0
    assert angles[1] == pytest.approx(np.pi / 2, abs=1e-12)
    assert angles[2] == pytest.approx(np.arctan2(R[0, 1], R[1, 1]), abs=1e-12)
    np.testing.assert_allclose(sp.euler_to_rot("ZYX", angles), R, atol=1e-12)
    # beta = -90 deg: gamma = -Atan2(r12, r22)
    R = sp.euler_to_rot("ZYX", [0.3, -np.pi / 2, 0.5])
    with pytest.warns(sp.GimbalLockWarning):
        angles = sp.rot_to_euler(R, "ZYX")
    assert angles[0] == 0.0
    assert angles[2] == pytest.approx(-np.arctan2(R[0, 1], R[1, 1]), abs=1e-12)
    with pytest.raises(sp.GimbalLock):
        sp.rot_to_euler(R, "ZYX", on_degenerate="raise")
