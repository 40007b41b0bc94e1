"""manip.spatial: property tests (fixed seed) and bad input."""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from manip import errors
from manip import spatial as sp

angle = st.floats(-np.pi, np.pi, allow_nan=False)
angles3 = st.tuples(angle, angle, angle)
unit_axis = st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda k: np.linalg.norm(k) > 1e-3)
# The three property tests below run once per angle set (24): 50 fixed-seed draws each, 1,200 a test
# (the profile's 200 made them 24.5 s of CPU, now 6.3 s); a wrong factor order, a lost sign in part
# of the domain or a wrong degenerate solve, planted in one set, still fails them (2026-12-18).
PER_SET = settings(max_examples=50)


# Appendix A principal rotations, written out again: an independent check of scipy's use.
def _rx(t):
    return np.array([[1, 0, 0], [0, np.cos(t), -np.sin(t)], [0, np.sin(t), np.cos(t)]])


def _ry(t):
    return np.array([[np.cos(t), 0, np.sin(t)], [0, 1, 0], [-np.sin(t), 0, np.cos(t)]])


def _rz(t):
    return np.array([[np.cos(t), -np.sin(t), 0], [np.sin(t), np.cos(t), 0], [0, 0, 1]])


_PRINCIPAL = {"x": _rx, "y": _ry, "z": _rz}


def _explicit(seq, a):
    """Fixed axes (lowercase): each rotation premultiplies; Euler axes (uppercase): postmultiplies."""
    R = np.eye(3)
    for axis, t in zip(seq.lower(), a):
        R = _PRINCIPAL[axis](t) @ R if seq.islower() else R @ _PRINCIPAL[axis](t)
    return R


def test_there_are_24_angle_sets():
    assert len(set(sp.ANGLE_SETS)) == 24
    assert sum(s.islower() for s in sp.ANGLE_SETS) == 12


@pytest.mark.parametrize("seq", sp.ANGLE_SETS)
@PER_SET
@given(a=angles3)
def test_each_angle_set_is_the_explicit_product_of_principal_rotations(seq, a):
    np.testing.assert_allclose(sp.euler_to_rot(seq, a), _explicit(seq, a), atol=1e-14)


@pytest.mark.parametrize("seq", sp.ANGLE_SETS)
@PER_SET
@given(a=angles3)
def test_rot_angles_rot_round_trip(seq, a):
    R = sp.euler_to_rot(seq, a)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", sp.GimbalLockWarning)
        back = sp.rot_to_euler(R, seq)
    np.testing.assert_allclose(sp.euler_to_rot(seq, back), R, atol=1e-9)


@pytest.mark.parametrize("seq", sp.ANGLE_SETS)
@PER_SET
@given(a=angle, c=angle, sign=st.sampled_from([-1.0, 1.0]))
def test_round_trip_at_the_degenerate_set(seq, a, c, sign):
    proper = seq[0].lower() == seq[2].lower()
    beta = (0.0 if sign > 0 else np.pi) if proper else sign * np.pi / 2
    R = sp.euler_to_rot(seq, [a, beta, c])
    assert sp.is_degenerate(R, seq)
    with pytest.warns(sp.GimbalLockWarning):
        back = sp.rot_to_euler(R, seq)
    left = 2 if seq.islower() else 0
    assert back[left] == 0.0  # the notes' choice: the leftmost factor's angle is zero
    np.testing.assert_allclose(sp.euler_to_rot(seq, back), R, atol=1e-9)


@given(k=unit_axis, t=st.floats(0.0, np.pi))
def test_axis_angle_round_trip(k, t):
    R = sp.axis_angle(k, t)
    k2, t2 = sp.to_axis_angle(R)
    assert 0.0 <= t2 <= np.pi
    assert np.linalg.norm(k2) == pytest.approx(1.0)
    np.testing.assert_allclose(sp.axis_angle(k2, t2), R, atol=1e-12)


@pytest.mark.parametrize("t", [0.0, 1e-14, 1e-9, 1e-6, np.pi - 1e-6, np.pi - 1e-9, np.pi])
@pytest.mark.parametrize("k", [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 2, 3], [-1, 0.5, 0.2]])
def test_axis_angle_exact_near_zero_and_pi(k, t):
    R = sp.axis_angle(k, t)
    k2, t2 = sp.to_axis_angle(R)
    assert t2 == pytest.approx(t, abs=1e-12)
    np.testing.assert_allclose(sp.axis_angle(k2, t2), R, atol=1e-12)
    if t > 1e-6:
        ku = np.asarray(k, float) / np.linalg.norm(k)
        assert min(np.abs(k2 - ku).max(), np.abs(k2 + ku).max()) < 1e-6


@given(a=angles3)
def test_quaternion_round_trip_and_convention(a):
    R = sp.euler_to_rot("ZYX", a)
    q = sp.rot_to_quat(R)
    assert q[0] >= 0 and np.linalg.norm(q) == pytest.approx(1.0)
    np.testing.assert_allclose(sp.quat_to_rot(q), R, atol=1e-12)
    # w = cos(theta / 2), (x, y, z) = k sin(theta / 2)
    k, t = sp.to_axis_angle(R)
    assert q[0] == pytest.approx(np.cos(t / 2), abs=1e-9)


def test_quaternion_is_w_first():
    np.testing.assert_allclose(sp.quat_to_rot([np.cos(0.5), 0, 0, np.sin(0.5)]), _rz(1.0), atol=1e-15)
    np.testing.assert_allclose(sp.rot_to_quat(_rx(1.0)), [np.cos(0.5), np.sin(0.5), 0, 0], atol=1e-15)


@given(a=angles3, p=st.tuples(*[st.floats(-10, 10)] * 3))
def test_inverse_transform(a, p):
    T = sp.transform(sp.euler_to_rot("xyz", a), p)
    np.testing.assert_allclose(sp.inv(T) @ T, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(T @ sp.inv(T), np.eye(4), atol=1e-12)


def test_apply_one_point_or_many():
    T = sp.transform(_rz(0.3), [1.0, 2.0, 3.0])
    pts = np.arange(12.0).reshape(4, 3)
    batch = sp.apply(T, pts)
    assert batch.shape == (4, 3)
    for p, out in zip(pts, batch):
        np.testing.assert_allclose(sp.apply(T, p), out)
        np.testing.assert_allclose(out, (T @ np.append(p, 1.0))[:3])


def test_pin_se3_is_accepted_as_a_pose():
    pin = pytest.importorskip("pinocchio")
    M = pin.SE3(_rz(0.3), np.array([1.0, 2.0, 3.0]))
    np.testing.assert_allclose(sp.inv(M), M.inverse().homogeneous, atol=1e-15)


def test_is_rotation():
    assert sp.is_rotation(_rx(0.2) @ _ry(0.4))
    assert not sp.is_rotation(np.diag([1.0, 1.0, -1.0]))  # a reflection
    assert not sp.is_rotation(1.01 * np.eye(3))
    assert sp.is_rotation(1.01 * np.eye(3), tol=0.1)


# ---------------------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    "call, argument",
    [
        (lambda: sp.rotx([1.0, 2.0]), "theta"),
        (lambda: sp.roty(float("nan")), "theta"),
        (lambda: sp.rotz("30"), "theta"),
        (lambda: sp.axis_angle([1, 0], 0.3), "k"),
        (lambda: sp.axis_angle([1, 0, np.inf], 0.3), "k"),
        (lambda: sp.to_axis_angle(np.eye(4)), "R"),
        (lambda: sp.to_axis_angle(np.full((3, 3), np.nan)), "R"),
        (lambda: sp.euler_to_rot("ZYX", [1.0, 2.0]), "angles"),
        (lambda: sp.quat_to_rot([1, 0, 0]), "q_wxyz"),
        (lambda: sp.transform(p=[1, 2]), "p"),
        (lambda: sp.inv(np.eye(3)), "T"),
        (lambda: sp.inv(np.ones((4, 4))), "T"),
        (lambda: sp.apply(np.eye(4), [[1, 2]]), "points"),
        (lambda: sp.apply(np.eye(4), [1, 2, np.nan]), "points"),
    ],
)
def test_bad_shapes_and_values_raise_shape_error_naming_the_argument(call, argument):
    with pytest.raises(errors.ShapeError) as info:
        call()
    assert info.value.argument == argument
    assert argument in str(info.value)


@pytest.mark.parametrize(
    "call, argument", [(lambda: sp.axis_angle([0, 0, 0], 0.3), "k"), (lambda: sp.quat_to_rot([0, 0, 0, 0]), "q_wxyz")]
)
def test_a_zero_axis_or_quaternion_is_out_of_range(call, argument):
    with pytest.raises(errors.ArgumentError) as info:
        call()
    assert info.value.argument == argument and f"{argument} = [0.0, 0.0, 0.0" in str(info.value)


def test_non_orthonormal_matrices_are_rejected():
    with pytest.raises(errors.NotARotation, match="R is not a rotation"):
        sp.to_axis_angle(np.diag([1.0, 2.0, 1.0]))
    with pytest.raises(errors.NotARotation):
        sp.rot_to_euler(np.diag([1.0, 1.0, -1.0]), "ZYX")
    with pytest.raises(errors.NotARotation):
        sp.transform(R=np.ones((3, 3)))


@pytest.mark.parametrize("seq", ["zyz ", "XYZ1", "abc", "ZyX", "", None, 3])
def test_unknown_angle_sets_are_rejected(seq):
    with pytest.raises(errors.AngleSetError) as info:
        sp.euler_to_rot(seq, [0, 0, 0])
    assert "ZYX" in str(info.value)  # the message lists the valid names
    with pytest.raises(errors.AngleSetError):
        sp.rot_to_euler(np.eye(3), seq)


def test_unknown_degenerate_option_is_rejected():
    with pytest.raises(errors.OptionError, match="on_degenerate"):
        sp.rot_to_euler(np.eye(3), "ZYX", on_degenerate="silent")
