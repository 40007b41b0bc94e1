"""Rotations, axis-angle, quaternions and homogeneous transforms (course notes, chapter 2; the
conventions are stated in :mod:`manip.spatial`)."""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

from .._util import checks as _checks
from .._util.types import ArrayLike, PoseLike
from ..errors import ArgumentError, NotARotation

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


def is_rotation(R: ArrayLike, tol: float = 1e-9) -> bool:
    """True when ``R`` [3x3] is orthonormal with determinant +1, to within ``tol``."""
    R = _checks.array(R, (3, 3), "R")
    return _rotation_error(R) <= tol


def _rotation_error(R: np.ndarray) -> float:
    return float(np.abs(R.T @ R - np.eye(3)).max() + abs(np.linalg.det(R) - 1.0))


def as_rotation(R: ArrayLike, name: str = "R", tol: float = 1e-6) -> np.ndarray:
    """R [3x3] as a float array, checked: finite, orthonormal with det +1 to ``tol`` (NotARotation
    naming ``name`` otherwise)."""
    R = _checks.array(R, (3, 3), name)
    err = _rotation_error(R)
    if err > tol:
        raise NotARotation(name, err)
    return R


def nearest_rotation(M: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """The rotation nearest to ``M`` [3x3, or N x 3 x 3 stacked] and ``M``'s distance from it.

    With the singular values s1 >= s2 >= s3 of M = U diag(s) V^T and d = sign(det M), the nearest
    rotation (in the Frobenius and the spectral norm) is R = U diag(1, 1, d) V^T, and the distance is
    ||M - R||_2 = max(|s1 - 1|, |s2 - 1|, |d s3 - 1|) [dimensionless; for a small departure it bounds
    the angle by which M moves a unit vector off R's image]: 0 for a rotation, 2 for a reflection.

    Returns:
        (R [3x3 or N x 3 x 3], distance [scalar array, or N]).

    Example (an orthonormal matrix scaled by 1 + 1e-3):
        >>> R, distance = nearest_rotation(1.001 * rotz(0.3))
        >>> bool(np.allclose(R, rotz(0.3))), round(float(distance), 6)
        (True, 0.001)
    """
    A = np.asarray(M)
    A = _checks.array(M, (3, 3) if A.ndim == 2 else (-1, 3, 3), "M")
    U, s, Vt = np.linalg.svd(A)
    d = np.sign(np.linalg.det(U @ Vt))  # the sign of det M (0 for a singular M counts as +1)
    d = np.where(d == 0, 1.0, d)
    s = s.copy()
    s[..., 2] *= d
    U = U.copy()
    U[..., :, 2] *= d[..., None]
    return U @ Vt, np.abs(s - 1.0).max(axis=-1)


def rotation_angle(R: np.ndarray) -> float:
    """Angle [rad, in [0, pi]] of a rotation matrix, exact near 0 (atan2 of the skew part, not arccos)."""
    s = 0.5 * math.hypot(R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1])
    return float(math.atan2(s, (R[0, 0] + R[1, 1] + R[2, 2] - 1.0) / 2.0))


# --------------------------------------------------------------------------------------------
# axis-angle (notes, section 2.8, "Rotation about an arbitrary axis", eq. 2.80; Example 2.8)


def axis_angle(k: ArrayLike, theta: float) -> np.ndarray:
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
        raise ArgumentError(argument="k", value=k, expected="a non-zero axis")
    return Rotation.from_rotvec(k / n * t).as_matrix()


def to_axis_angle(R: ArrayLike) -> tuple[np.ndarray, float]:
    """Axis ``k`` [3, unit] and angle ``theta`` [rad, in [0, pi]] of a rotation matrix.

    The notes' inverse (theta = acos((r11 + r22 + r33 - 1) / 2), k = (r32 - r23, ...) / (2 sin theta))
    divides by sin(theta), which vanishes at theta = 0 and pi; this uses the quaternion route instead
    (scipy), which stays exact there. At theta = 0 any axis is valid and [0, 0, 1] is returned. At
    theta = pi, k and -k give the same rotation; the one whose first non-zero component is positive
    is returned.

    Raises:
        NotARotation: when R is not orthonormal with determinant +1 (tolerance 1e-6).
    """
    R = as_rotation(R)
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
# quaternions (w, x, y, z)


def quat_to_rot(q_wxyz: ArrayLike) -> np.ndarray:
    """Rotation matrix of the quaternion ``(w, x, y, z)``; a non-unit quaternion is normalised.

    Raises:
        ShapeError: not 4 finite numbers.  ArgumentError: the zero quaternion.
    """
    q = _checks.array(q_wxyz, (4,), "q_wxyz")
    n = np.linalg.norm(q)
    if n < 1e-12:
        raise ArgumentError(argument="q_wxyz", value=q, expected="a non-zero quaternion")
    w, x, y, z = q / n
    return Rotation.from_quat([x, y, z, w]).as_matrix()


def rot_to_quat(R: ArrayLike) -> np.ndarray:
    """Unit quaternion ``(w, x, y, z)`` with w >= 0 of a rotation matrix."""
    R = as_rotation(R)
    x, y, z, w = Rotation.from_matrix(R).as_quat()
    q = np.array([w, x, y, z])
    return -q if w < 0 else q


# --------------------------------------------------------------------------------------------
# homogeneous transforms (notes, sections 2.3-2.6)


def transform(R: ArrayLike | None = None, p: ArrayLike | None = None) -> np.ndarray:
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
        T[:3, :3] = as_rotation(R)
    if p is not None:
        T[:3, 3] = _checks.array(p, (3,), "p")
    return T


def inv(T: PoseLike) -> np.ndarray:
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


def apply(T: PoseLike, points: ArrayLike) -> np.ndarray:
    """Map points by a homogeneous transform: ``T @ [p; 1]`` for one point (3,) or a batch (N, 3).

    With ``T = T_a_b`` this maps b-coordinates to a-coordinates (notes, eq. 2.19); read as an
    operator it moves the points (notes, section 2.4).
    """
    T = _checks.pose(T, "T")
    P, single = _checks.points(points, "points")
    out = P @ T[:3, :3].T + T[:3, 3]
    return out[0] if single else out
