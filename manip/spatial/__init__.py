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

The package: :mod:`~manip.spatial.rotation` (principal rotations, axis-angle, quaternions,
transforms) and :mod:`~manip.spatial.angles` (the 24 angle sets); every name is exported here.
"""

from __future__ import annotations

from ..errors import GimbalLock, GimbalLockWarning  # defined there, exported here too
from .angles import ANGLE_SETS, DEGENERACY_TOL, angle_set, euler_to_rot, is_degenerate, rot_to_euler
from .frames import FrameGraph
from .rotation import (
    apply,
    as_rotation,
    axis_angle,
    inv,
    is_rotation,
    nearest_rotation,
    quat_to_rot,
    rot_to_quat,
    rotation_angle,
    rotx,
    roty,
    rotz,
    to_axis_angle,
    transform,
)

__all__ = [
    "FrameGraph",
    "ANGLE_SETS",
    "DEGENERACY_TOL",
    "GimbalLock",
    "GimbalLockWarning",
    "angle_set",
    "as_rotation",
    "rotx",
    "roty",
    "rotz",
    "is_rotation",
    "rotation_angle",
    "nearest_rotation",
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
