"""Spatial descriptions: rotations, angle sets, axis-angle, quaternions, homogeneous transforms.

Course notes, chapter 2 ("Spatial descriptions", after Craig, *Introduction to Robotics*).

Conventions (stated once, used everywhere in manip):

* Angles are in radians. A rotation matrix ``R_a_b`` (the notes' :math:`{}^A R_B`) has as columns the
  axes of frame {b} written in frame {a}; it maps b-coordinates to a-coordinates.
* A pose ``T_a_b`` is a 4x4 homogeneous transform [[R, p], [0, 0, 0, 1]] (the notes' :math:`{}^A T_B`);
  a ``pin.SE3`` is accepted wherever a pose is taken.
* Angle-set names follow scipy: lowercase letters are fixed (extrinsic) axes, uppercase letters are
  Euler (moving, intrinsic) axes, and the angles are listed in the order the rotations are applied.
  Craig's "X-Y-Z fixed angles" (gamma, beta, alpha) is ``"xyz"`` with ``[gamma, beta, alpha]``;
  "Z-Y-X Euler angles" (alpha, beta, gamma) is ``"ZYX"`` with ``[alpha, beta, gamma]``; both give
  R = Rz(alpha) Ry(beta) Rx(gamma).
* Quaternions are (w, x, y, z), unit norm, returned with w >= 0.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
from scipy.spatial.transform import Rotation

from . import _checks
from .errors import (  # defined there, exported here too
    AngleSetError,
    GimbalLock,
    GimbalLockWarning,
    NotARotation,
    OptionError,
    ShapeError,
)

_TAIT_BRYAN = ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx")
_PROPER = ("xyx", "xzx", "yxy", "yzy", "zxz", "zyz")
#: The 24 angle-set conventions: 12 fixed-axis (lowercase) and 12 Euler (uppercase).
ANGLE_SETS: tuple[str, ...] = tuple(s for s in _TAIT_BRYAN + _PROPER) + tuple(s.upper() for s in _TAIT_BRYAN + _PROPER)

#: Below this |cos(beta)| (Tait-Bryan sets) or |sin(beta)| (proper Euler sets) a rotation is treated
#: as degenerate (gimbal lock) by :func:`rot_to_euler`.
DEGENERACY_TOL = 1e-9


# --------------------------------------------------------------------------------------------
# principal rotations (notes, Appendix A, eqs. A.1-A.3)


def rotx(theta: float) -> np.ndarray:
    """Rotation about the x axis by ``theta`` [rad] (notes, Appendix A, eq. A.1).

    Example:
        >>> rotx(np.pi / 2).round(3)
        array([[ 1.,  0.,  0.],
               [ 0.,  0., -1.],
               [ 0.,  1.,  0.]])
    """
    t = _checks.scalar(theta, "theta")
    c, s = np.cos(t), np.sin(t)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def roty(theta: float) -> np.ndarray:
    """Rotation about the y axis by ``theta`` [rad] (notes, Appendix A, eq. A.2)."""
    t = _checks.scalar(theta, "theta")
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rotz(theta: float) -> np.ndarray:
    """Rotation about the z axis by ``theta`` [rad] (notes, Appendix A, eq. A.3; Example 2.1).

    Example (notes, Example 2.1: {B} rotated 30 deg about Z maps B P = [0, 2, 0] to A P):
        >>> (rotz(np.radians(30)) @ [0.0, 2.0, 0.0]).round(3)
        array([-1.   ,  1.732,  0.   ])
    """
    t = _checks.scalar(theta, "theta")
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def is_rotation(R, tol: float = 1e-9) -> bool:
    """True when ``R`` [3x3] is orthonormal with determinant +1, to within ``tol``."""
    R = _checks.array(R, (3, 3), "R")
    return _rotation_error(R) <= tol


def _rotation_error(R: np.ndarray) -> float:
    return float(np.abs(R.T @ R - np.eye(3)).max() + abs(np.linalg.det(R) - 1.0))


def _rotation(R, name: str = "R", tol: float = 1e-6) -> np.ndarray:
    R = _checks.array(R, (3, 3), name)
    err = _rotation_error(R)
    if err > tol:
        raise NotARotation(name, err)
    return R


def rotation_angle(R: np.ndarray) -> float:
    """Angle [rad, in [0, pi]] of a rotation matrix, exact near 0 (atan2 of the skew part, not arccos)."""
    s = 0.5 * math.hypot(R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1])
    return float(math.atan2(s, (R[0, 0] + R[1, 1] + R[2, 2] - 1.0) / 2.0))


# --------------------------------------------------------------------------------------------
# axis-angle (notes, section 2.8, "Rotation about an arbitrary axis", eq. 2.80; Example 2.8)


def axis_angle(k, theta: float) -> np.ndarray:
    """Rotation by ``theta`` [rad] about the axis ``k`` [3] (normalised here), right-hand rule.

    R_K(theta) of the notes (eq. 2.80): entries k_i k_j v + c (diagonal) and k_i k_j v -+ k s.

    Example (notes, Example 2.8: K = [0.707, 0.707, 0], theta = 30 deg):
        >>> axis_angle([0.707, 0.707, 0.0], np.radians(30)).round(3)
        array([[ 0.933,  0.067,  0.354],
               [ 0.067,  0.933, -0.354],
               [-0.354,  0.354,  0.866]])
    """
    k = _checks.array(k, (3,), "k")
    t = _checks.scalar(theta, "theta")
    n = np.linalg.norm(k)
    if n < 1e-12:
        raise ShapeError("k", "a non-zero axis", k.tolist())
    return Rotation.from_rotvec(k / n * t).as_matrix()


def to_axis_angle(R) -> tuple[np.ndarray, float]:
    """Axis ``k`` [3, unit] and angle ``theta`` [rad, in [0, pi]] of a rotation matrix.

    The notes' inverse (theta = acos((r11 + r22 + r33 - 1) / 2), k = (r32 - r23, ...) / (2 sin theta))
    divides by sin(theta), which vanishes at theta = 0 and pi; this uses the quaternion route instead
    (scipy), which stays exact there. At theta = 0 any axis is valid and [0, 0, 1] is returned. At
    theta = pi, k and -k give the same rotation; the one whose first non-zero component is positive
    is returned.

    Raises:
        NotARotation: when R is not orthonormal with determinant +1 (tolerance 1e-6).
    """
    R = _rotation(R)
    rv = Rotation.from_matrix(R).as_rotvec()
    theta = float(np.linalg.norm(rv))
    if theta < 1e-15:
        return np.array([0.0, 0.0, 1.0]), 0.0
    k = rv / theta
    if theta >= np.pi:  # only there are k and -k the same rotation (just below pi, -k would turn the other way)
        theta = np.pi
        nz = k[np.abs(k) > 1e-12]
        if nz.size and nz[0] < 0:
            k = -k
    return k, theta


# --------------------------------------------------------------------------------------------
# angle sets (notes, section 2.8: X-Y-Z fixed, Z-Y-X Euler, Z-Y-Z Euler, and the other 24)


def _seq(seq) -> str:
    if not isinstance(seq, str) or seq not in ANGLE_SETS:
        raise AngleSetError(seq, ANGLE_SETS)
    return seq


def euler_to_rot(seq: str, angles) -> np.ndarray:
    """Rotation matrix of an angle set ``seq`` (one of :data:`ANGLE_SETS`) with ``angles`` [3, rad].

    Angles are listed in the order the rotations are applied (see the module conventions):
    ``euler_to_rot("xyz", [g, b, a]) == euler_to_rot("ZYX", [a, b, g]) == Rz(a) Ry(b) Rx(g)``,
    the notes' X-Y-Z fixed / Z-Y-X Euler matrix.

    Example:
        >>> R = euler_to_rot("ZYZ", np.radians([10, 20, 30]))
        >>> np.allclose(R, rotz(np.radians(10)) @ roty(np.radians(20)) @ rotz(np.radians(30)))
        True
    """
    seq = _seq(seq)
    angles = _checks.array(angles, (3,), "angles")
    return Rotation.from_euler(seq, angles).as_matrix()


def _principal(axis: str, M: np.ndarray) -> float:
    """Angle of a rotation M known to be about one principal axis."""
    if axis == "x":
        return float(np.arctan2(M[2, 1], M[1, 1]))
    if axis == "y":
        return float(np.arctan2(M[0, 2], M[0, 0]))
    return float(np.arctan2(M[1, 0], M[0, 0]))


_ROT = {"x": rotx, "y": roty, "z": rotz}


def is_degenerate(R, seq: str, tol: float = DEGENERACY_TOL) -> bool:
    """True when ``R`` is a degenerate (gimbal-lock) rotation of the angle set ``seq``.

    Tait-Bryan sets (three distinct axes, e.g. Z-Y-X) degenerate at beta = +-90 deg; proper Euler sets
    (first axis = last, e.g. Z-Y-Z) at beta = 0 or 180 deg.
    """
    seq = _seq(seq)
    R = _rotation(R)
    return _degenerate(seq, float(_scipy_angles(R, seq)[1]), tol)


def _scipy_angles(R: np.ndarray, seq: str) -> np.ndarray:
    """Angles of ``seq`` for R with no gimbal threshold (Bernardes & Viollet, PLoS ONE 2022).

    scipy's ``as_euler`` switches to a gimbal-lock branch below |sin(beta)| ~ 1e-7 that can lose the
    sign of beta; this quaternion formula is exact through the degeneracy (atan2 of small numbers).
    """
    if seq.isupper():  # Euler axes 'ABC' = fixed axes 'cba' with the angles reversed
        return _extrinsic_angles(R, seq[::-1].lower())[::-1]
    return _extrinsic_angles(R, seq)


def _extrinsic_angles(R: np.ndarray, seq: str) -> np.ndarray:
    x, y, z, w = Rotation.from_matrix(R).as_quat()
    q = (w, x, y, z)
    i, j, k = ("xyz".index(c) + 1 for c in seq)
    proper = i == k
    if proper:
        k = 6 - i - j
    eps = (i - j) * (j - k) * (k - i) / 2
    if proper:
        a, b, c, d = q[0], q[i], q[j], q[k] * eps
    else:
        a, b, c, d = q[0] - q[j], q[i] + q[k] * eps, q[j] + q[0], q[k] * eps - q[i]
    t2 = 2.0 * np.arctan2(np.hypot(c, d), np.hypot(a, b))
    t_plus, t_minus = np.arctan2(b, a), np.arctan2(d, c)
    t1, t3 = t_plus - t_minus, t_plus + t_minus
    if not proper:
        t3 *= eps
        t2 -= np.pi / 2
    return np.array([_wrap(t1), t2, _wrap(t3)])


def _wrap(t: float) -> float:
    return float((t + np.pi) % (2 * np.pi) - np.pi)


def _degenerate(seq: str, beta: float, tol: float) -> bool:
    s = seq.lower()
    if s[0] == s[2]:
        return abs(np.sin(beta)) < tol
    return abs(np.cos(beta)) < tol


def rot_to_euler(R, seq: str, on_degenerate: str = "warn", tol: float = DEGENERACY_TOL) -> np.ndarray:
    """Angles [3, rad] of the angle set ``seq`` such that ``euler_to_rot(seq, angles) == R``.

    The middle angle beta lies in [-pi/2, pi/2] for Tait-Bryan sets (e.g. the notes' Z-Y-X Euler /
    X-Y-Z fixed: beta = Atan2(-r31, sqrt(r11^2 + r21^2))) and in [0, pi] for proper Euler sets (Z-Y-Z:
    beta = Atan2(sqrt(r31^2 + r32^2), r33)).

    At a degenerate rotation (beta = +-90 deg, or 0 / 180 deg for proper sets) only the sum or
    difference of the outer angles is defined. As the notes do, the angle of the leftmost factor of
    the matrix product is set to zero (alpha = 0 for Z-Y-X Euler and for X-Y-Z fixed, where alpha is
    the last angle listed) and the other outer angle is solved for, so the returned angles still
    reproduce R. Near it (within ``tol``, where the outer angles are still defined but ill-conditioned)
    the exact angles are returned when the zeroed form would not reproduce R to 1e-13. The outer
    angles lie in [-pi, pi). The degeneracy is signalled according to ``on_degenerate``: ``"warn"`` (a
    :class:`GimbalLockWarning`), ``"raise"`` (:class:`GimbalLock`) or ``"ignore"``.

    Raises:
        AngleSetError: unknown ``seq``.  NotARotation: R is not a rotation.
        OptionError: unknown ``on_degenerate``.

    Example (notes: Z-Y-X Euler angles):
        >>> R = euler_to_rot("ZYX", [0.1, 0.2, 0.3])
        >>> rot_to_euler(R, "ZYX").round(6)
        array([0.1, 0.2, 0.3])
    """
    seq = _seq(seq)
    if on_degenerate not in ("warn", "raise", "ignore"):
        raise OptionError("on_degenerate", on_degenerate, ("warn", "raise", "ignore"))
    R = _rotation(R)
    angles = _scipy_angles(R, seq)
    beta = float(angles[1])
    if not _degenerate(seq, beta, tol):
        return angles
    # Degenerate: zero the leftmost factor of the product, solve the rightmost one.
    axes = seq.lower()
    if seq.islower():  # fixed axes: R = R_{a2}(t2) R_{a1}(t1) R_{a0}(t0)
        left, right = 2, 0
    else:  # Euler axes: R = R_{a0}(t0) R_{a1}(t1) R_{a2}(t2)
        left, right = 0, 2
    M = _ROT[axes[1]](beta).T @ R  # = R_right(t_right) once R_left = I
    out = np.empty(3)
    out[left] = 0.0
    out[1] = beta
    out[right] = _wrap(_principal(axes[right], M))
    if np.abs(euler_to_rot(seq, out) - R).max() > 1e-13:
        # near, not at, the degeneracy (|cos beta| up to the tolerance): the outer angles are still
        # defined, and the exact ones reproduce R to 1e-16 where the zeroed form would miss it by ~|cos beta|
        out = angles
    msg = (
        f"degenerate rotation for angle set {seq!r} (beta = {np.degrees(beta):.6g} deg): "
        f"angle {left + 1} set to 0 as in the notes; only a combination of the outer angles is defined"
    )
    if on_degenerate == "raise":
        raise GimbalLock(msg)
    if on_degenerate == "warn":
        warnings.warn(msg, GimbalLockWarning, stacklevel=2)
    return out


# --------------------------------------------------------------------------------------------
# quaternions (w, x, y, z)


def quat_to_rot(q_wxyz) -> np.ndarray:
    """Rotation matrix of the quaternion ``(w, x, y, z)``; a non-unit quaternion is normalised.

    Raises:
        ShapeError: not 4 finite numbers, or the zero quaternion.
    """
    q = _checks.array(q_wxyz, (4,), "q_wxyz")
    n = np.linalg.norm(q)
    if n < 1e-12:
        raise ShapeError("q_wxyz", "a non-zero quaternion", q.tolist())
    w, x, y, z = q / n
    return Rotation.from_quat([x, y, z, w]).as_matrix()


def rot_to_quat(R) -> np.ndarray:
    """Unit quaternion ``(w, x, y, z)`` with w >= 0 of a rotation matrix."""
    R = _rotation(R)
    x, y, z, w = Rotation.from_matrix(R).as_quat()
    q = np.array([w, x, y, z])
    return -q if w < 0 else q


# --------------------------------------------------------------------------------------------
# homogeneous transforms (notes, sections 2.3-2.6)


def transform(R=None, p=None) -> np.ndarray:
    """The 4x4 homogeneous transform [[R, p], [0, 0, 0, 1]] (notes, section 2.3, eq. 2.19).

    Args:
        R: rotation [3x3]; identity when None.
        p: translation [3, m]; zero when None.

    Example (notes, Example 2.2: {B} rotated 30 deg about Z, moved 10 in X_A and 5 in Y_A):
        >>> T = transform(rotz(np.radians(30)), [10.0, 5.0, 0.0])
        >>> apply(T, [3.0, 7.0, 0.0]).round(3)
        array([ 9.098, 12.562,  0.   ])
    """
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = _rotation(R)
    if p is not None:
        T[:3, 3] = _checks.array(p, (3,), "p")
    return T


def inv(T) -> np.ndarray:
    """Inverse of a homogeneous transform in closed form: [[R^T, -R^T p], [0, 1]] (notes, eq. 2.45).

    Example (notes, Example 2.5):
        >>> T_A_B = transform(rotz(np.radians(30)), [4.0, 3.0, 0.0])
        >>> inv(T_A_B).round(3)[:3]
        array([[ 0.866,  0.5  ,  0.   , -4.964],
               [-0.5  ,  0.866,  0.   , -0.598],
               [ 0.   ,  0.   ,  1.   ,  0.   ]])
    """
    T = _checks.pose(T, "T")
    R, p = T[:3, :3], T[:3, 3]
    out = np.eye(4)
    out[:3, :3] = R.T
    out[:3, 3] = -R.T @ p
    return out


def apply(T, points) -> np.ndarray:
    """Map points by a homogeneous transform: ``T @ [p; 1]`` for one point (3,) or a batch (N, 3).

    With ``T = T_a_b`` this maps b-coordinates to a-coordinates (notes, eq. 2.19); read as an
    operator it moves the points (notes, section 2.4).
    """
    T = _checks.pose(T, "T")
    P, single = _checks.points(points, "points")
    out = P @ T[:3, :3].T + T[:3, 3]
    return out[0] if single else out


__all__ = [
    "ANGLE_SETS",
    "DEGENERACY_TOL",
    "GimbalLock",
    "GimbalLockWarning",
    "rotx",
    "roty",
    "rotz",
    "is_rotation",
    "rotation_angle",
    "axis_angle",
    "to_axis_angle",
    "euler_to_rot",
    "rot_to_euler",
    "is_degenerate",
    "quat_to_rot",
    "rot_to_quat",
    "transform",
    "inv",
    "apply",
]
