"""The 24 angle sets (course notes, section 2.8: X-Y-Z fixed, Z-Y-X Euler, Z-Y-Z Euler and the others;
the naming convention is stated in :mod:`manip.spatial`)."""

from __future__ import annotations

import warnings

import numpy as np
from scipy.spatial.transform import Rotation

from .._util import checks as _checks
from .._util.types import ArrayLike
from ..errors import AngleSetError, GimbalLock, GimbalLockWarning, OptionError
from .rotation import as_rotation, rotx, roty, rotz

_TAIT_BRYAN = ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx")
_PROPER = ("xyx", "xzx", "yxy", "yzy", "zxz", "zyz")
#: The 24 angle-set conventions: 12 fixed-axis (lowercase) and 12 Euler (uppercase).
ANGLE_SETS: tuple[str, ...] = tuple(s for s in _TAIT_BRYAN + _PROPER) + tuple(s.upper() for s in _TAIT_BRYAN + _PROPER)

#: Below this |cos(beta)| (Tait-Bryan sets) or |sin(beta)| (proper Euler sets) a rotation is treated
#: as degenerate (gimbal lock) by :func:`rot_to_euler`.
DEGENERACY_TOL = 1e-9


# --------------------------------------------------------------------------------------------
# angle sets (notes, section 2.8: X-Y-Z fixed, Z-Y-X Euler, Z-Y-Z Euler, and the other 24)


def angle_set(seq: str) -> str:
    """``seq`` if it names one of the 24 angle sets (:data:`ANGLE_SETS`), else AngleSetError listing them."""
    if not isinstance(seq, str) or seq not in ANGLE_SETS:
        raise AngleSetError(seq, ANGLE_SETS)
    return seq


def euler_to_rot(seq: str, angles: ArrayLike) -> np.ndarray:
    """Rotation matrix of an angle set ``seq`` (one of :data:`ANGLE_SETS`) with ``angles`` [3, rad].

    Angles are listed in the order the rotations are applied (see the module conventions):
    ``euler_to_rot("xyz", [g, b, a]) == euler_to_rot("ZYX", [a, b, g]) == Rz(a) Ry(b) Rx(g)``,
    the notes' X-Y-Z fixed / Z-Y-X Euler matrix.

    Example:
        >>> R = euler_to_rot("ZYZ", np.radians([10, 20, 30]))
        >>> np.allclose(R, rotz(np.radians(10)) @ roty(np.radians(20)) @ rotz(np.radians(30)))
        True
    """
    seq = angle_set(seq)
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


def is_degenerate(R: ArrayLike, seq: str, tol: float = DEGENERACY_TOL) -> bool:
    """True when ``R`` is a degenerate (gimbal-lock) rotation of the angle set ``seq``.

    Tait-Bryan sets (three distinct axes, e.g. Z-Y-X) degenerate at beta = +-90 deg; proper Euler sets
    (first axis = last, e.g. Z-Y-Z) at beta = 0 or 180 deg.
    """
    seq = angle_set(seq)
    R = as_rotation(R)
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
    return np.array([_wrap_from_minus_pi(t1), t2, _wrap_from_minus_pi(t3)])


def _wrap_from_minus_pi(t: float) -> float:
    """Into [-pi, pi) (the angle sets' first and third angles)."""
    return float((t + np.pi) % (2 * np.pi) - np.pi)


def _degenerate(seq: str, beta: float, tol: float) -> bool:
    s = seq.lower()
    if s[0] == s[2]:
        return abs(np.sin(beta)) < tol
    return abs(np.cos(beta)) < tol


def rot_to_euler(R: ArrayLike, seq: str, on_degenerate: str = "warn", tol: float = DEGENERACY_TOL) -> np.ndarray:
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
    seq = angle_set(seq)
    if on_degenerate not in ("warn", "raise", "ignore"):
        raise OptionError("on_degenerate", on_degenerate, ("warn", "raise", "ignore"))
    R = as_rotation(R)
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
    out[right] = _wrap_from_minus_pi(_principal(axes[right], M))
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
