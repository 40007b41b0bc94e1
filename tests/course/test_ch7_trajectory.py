"""Course notes, chapter 7 (trajectory generation): polynomials, via points, LSPB."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from manip import trajectory as tr

val = st.floats(-3, 3)
dur = st.floats(0.2, 10)


@given(q0=val, q1=val, v0=val, v1=val, T=dur)
def test_cubic_boundary_conditions_and_the_notes_coefficients(q0, q1, v0, v1, T):
    traj = tr.cubic([q0], [q1], T, v0=[v0], v1=[v1])
    q, qd, _ = traj(np.array([0.0, T]))
    np.testing.assert_allclose(q[:, 0], [q0, q1], atol=1e-9)
    np.testing.assert_allclose(qd[:, 0], [v0, v1], atol=1e-9)
    a0, a1 = q0, v0
    a2 = 3 / T**2 * (q1 - q0) - 2 / T * v0 - 1 / T * v1
    a3 = -2 / T**3 * (q1 - q0) + 1 / T**2 * (v1 + v0)  # the notes print +2: a typo (u(tf) would not be uf)
    np.testing.assert_allclose(traj.coeffs[0, :, 0], [a0, a1, a2, a3], rtol=1e-12, atol=1e-12)


@given(q0=val, q1=val, v0=val, v1=val, a0=val, a1=val, T=dur)
def test_quintic_boundary_conditions(q0, q1, v0, v1, a0, a1, T):
    traj = tr.quintic([q0], [q1], T, v0=v0, v1=v1, a0=a0, a1=a1)
    q, qd, qdd = traj(np.array([0.0, T]))
    np.testing.assert_allclose(q[:, 0], [q0, q1], atol=1e-8)
    np.testing.assert_allclose(qd[:, 0], [v0, v1], atol=1e-8)
    np.testing.assert_allclose(qdd[:, 0], [a0, a1], atol=1e-7)


def test_straight_line_has_discontinuous_velocity_at_path_points():
    a = tr.linear([0.0], [1.0], 1.0)
    b = tr.linear([1.0], [0.5], 1.0)
    both = a + b
    assert both(0.999)[1][0] == pytest.approx(1.0) and both(1.001)[1][0] == pytest.approx(-0.5)


@pytest.mark.parametrize("mode", ["heuristic", "spline"])
def test_via_points_are_reached_with_continuous_velocity(mode):
    P = np.array([[0.0, 1.0], [0.5, 0.2], [1.2, 0.4], [0.8, 1.5], [1.0, 1.0]])
    t = np.array([0.0, 1.0, 1.5, 3.0, 4.0])
    traj = tr.via_points(P, t, velocities=mode)
    np.testing.assert_allclose(traj(t)[0], P, atol=1e-12)
    eps = 1e-9
    for tk in t[1:-1]:
        np.testing.assert_allclose(traj(tk - eps)[1], traj(tk + eps)[1], atol=1e-6)
        if mode == "spline":  # and continuous acceleration
            np.testing.assert_allclose(traj(tk - eps)[2], traj(tk + eps)[2], atol=1e-6)
    np.testing.assert_allclose(traj(np.array([0.0, 4.0]))[1], 0.0, atol=1e-12)


def test_heuristic_velocities():
    """Average of the neighbouring slopes; zero where the slope changes sign."""
    P = np.array([[0.0], [1.0], [3.0], [2.0]])
    t = np.array([0.0, 1.0, 2.0, 3.0])
    traj = tr.via_points(P, t)
    assert traj(1.0)[1][0] == pytest.approx(0.5 * (1.0 + 2.0))
    assert traj(2.0)[1][0] == pytest.approx(0.0)  # slope +2 then -1


def test_lspb_blend_time_and_peak_velocity():
    q0, q1, T, v = np.array([0.0, 1.0]), np.array([2.0, 0.0]), 4.0, np.array([0.8, 0.4])
    traj = tr.lspb(q0, q1, T, v_max=v)
    h = np.abs(q1 - q0)
    tb = T - h / v  # blends at start and end, the linear segment in between
    np.testing.assert_allclose(traj.blend_time, tb)
    t, Q, QD, QDD = traj.sample(1e-3)
    np.testing.assert_allclose(np.abs(QD).max(axis=0), v, rtol=1e-9)
    np.testing.assert_allclose(Q[[0, -1]], [q0, q1], atol=1e-12)
    np.testing.assert_allclose(QD[[0, -1]], 0.0, atol=1e-12)
    # constant acceleration v / tb during the blends, zero while cruising
    for j in range(2):
        assert abs(traj(0.5 * tb[j])[2][j]) == pytest.approx(v[j] / tb[j], rel=1e-9)
    np.testing.assert_allclose(traj(0.5 * T)[2], 0.0, atol=1e-12)
    # velocity continuous everywhere
    assert np.abs(np.diff(QD, axis=0)).max() < 1e-3 * (v / tb).max() * 1.01


def test_lspb_defaults_and_impossible_speeds():
    traj = tr.lspb([0.0], [3.0], 3.0)  # cruise at 1.5 h / T: blends of T / 3
    assert traj.blend_time[0] == pytest.approx(1.0) and traj(1.5)[1][0] == pytest.approx(1.5)
    tri = tr.lspb([0.0], [3.0], 3.0, v_max=10.0)  # capped at 2 h / T: a triangle
    assert tri.blend_time[0] == pytest.approx(1.5) and tri(1.5)[1][0] == pytest.approx(2.0)
    from manip.errors import ManipError

    with pytest.raises(ManipError, match="cannot reach|reaches at most"):
        tr.lspb([0.0], [3.0], 3.0, v_max=0.9)
