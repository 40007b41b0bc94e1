"""Orientation sets spread evenly, for the reachability map's per-voxel tasks.

* :func:`so3`: n rotations spread evenly over SO(3), by the super-Fibonacci spiral (M. Alexa,
  "Super-Fibonacci Spirals: Fast, Low-Discrepancy Sampling of SO(3)", CVPR 2022): deterministic, any n.
* :func:`about_z`: n angles evenly over [-pi, pi), for a planar task's orientation in its plane.
"""

from __future__ import annotations

import math

import numpy as np

from .._util import checks as _checks

_PHI = math.sqrt(2.0)
_PSI = 1.533751168755204288118041  # the root of x^4 = x + 4 of the paper


def orientation_count(n) -> int:
    """``n`` as a number of orientations (a whole number >= 1); ShapeError / ArgumentError naming ``orientations``."""
    return _checks.integer(n, "orientations", 1)


def so3(n: int) -> np.ndarray:
    """n rotation matrices [n x 3 x 3] spread evenly over SO(3) (the super-Fibonacci spiral; n = 1: the identity).

    Example: every one is a rotation, and no two are alike.
        >>> R = so3(50)
        >>> bool(np.allclose(R @ R.transpose(0, 2, 1), np.eye(3))), bool(np.allclose(np.linalg.det(R), 1.0))
        (True, True)
    """
    n = orientation_count(n)
    if n == 1:
        return np.eye(3)[None]
    s = np.arange(n) + 0.5
    r, R = np.sqrt(s / n), np.sqrt(1.0 - s / n)
    alpha, beta = 2.0 * np.pi * s / _PHI, 2.0 * np.pi * s / _PSI
    x, y, z, w = r * np.sin(alpha), r * np.cos(alpha), R * np.sin(beta), R * np.cos(beta)  # unit quaternions
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], axis=-1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], axis=-1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], axis=-1),
        ],
        axis=1,
    )


def about_z(n: int) -> np.ndarray:
    """n rotations [n x 3 x 3] about z by the angles -pi + 2 pi (k + 1/2) / n (a planar task's orientations)."""
    n = orientation_count(n)
    t = -np.pi + 2.0 * np.pi * (np.arange(n) + 0.5) / n
    c, s = np.cos(t), np.sin(t)
    R = np.zeros((n, 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1], R[:, 2, 2] = c, -s, s, c, 1.0
    return R


__all__ = ["so3", "about_z", "orientation_count"]
