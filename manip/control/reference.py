"""Task-space references and frames for the task-space and force controllers (checked once, at construction).

A *pose reference* is what a task-space controller tracks: a 4x4 pose (a set point), a ``pin.SE3``, a
callable ``t -> 4x4 pose`` (its twist and acceleration taken as zero: a moving set point), or a callable
``t -> (T [4x4], twist [6], accel [6])`` such as :func:`pose_line` (twist [v w] and acceleration in
world axes, v of the frame's origin). A *compliance frame* (Raibert & Craig 1981; the stiffness frame
of an impedance) is a rotation R_world_c [3x3] (or the rotation of a 4x4 pose), a callable t -> one,
``"world"`` (the identity) or ``"tool"`` (the controlled frame's own axes, moving with it).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin

from .._util import checks as _checks
from .._util.types import ArrayLike, PoseLike
from ..errors import ArgumentError, ArgumentTypeError, NotARotation, ShapeError
from ..trajectory import lspb

#: how far from orthonormal with det +1 a compliance or stiffness frame may be (|R^T R - I| + |det R - 1|)
ROTATION_TOL = 1e-6

Reference = Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]]
_ZERO6 = np.zeros(6)
_ZERO6.setflags(write=False)


def as_reference(target: Any, name: str = "target") -> Reference:
    """``t -> (T, twist, accel)`` from a pose reference (see the module doc); the callable's output is
    checked once, at t = 0."""
    if callable(target):
        out = target(0.0)
        if isinstance(out, tuple):
            if len(out) != 3:
                raise ShapeError(name, "a callable t -> 4x4 pose or t -> (pose, twist [6], accel [6])", repr(out))
            _checks.pose(out[0], name)
            _checks.array(out[1], (6,), f"{name} twist")
            _checks.array(out[2], (6,), f"{name} accel")
            return target
        _checks.pose(out, name)
        return lambda t: (target(t), _ZERO6, _ZERO6)
    T = _checks.pose(target, name).copy()
    T.setflags(write=False)
    return lambda t: (T, _ZERO6, _ZERO6)


class PoseLine:
    """A straight line of a frame from pose T0 to T1 [4x4] in ``duration`` [s], with trapezoidal
    (LSPB) timing s(t) at rest at both ends (:func:`manip.trajectory.lspb`): the position moves along
    the segment, the rotation along the geodesic R0 exp(s log(R0^T R1)). Callable: t -> (T [4x4],
    twist [6], accel [6]) in world axes; held at T0 until ``start`` [s] (default 0) and at T1 from
    ``start + duration`` on; a pose reference.

    Example (the notes' Figure 1.14 stroke: 0.3 m across a table at 0.1 m/s, 1 s blends):
        >>> T0 = np.eye(4); T1 = np.eye(4); T1[0, 3] = 0.3
        >>> line = pose_line(T0, T1, duration=4.0, v_max=0.1)
        >>> [round(float(x), 3) for x in (line(2.0)[0][0, 3], line(2.0)[1][0])]
        [0.15, 0.1]
    """

    def __init__(self, T0: PoseLike, T1: PoseLike, duration: float, v_max: float | None = None, start: float = 0.0):
        T0, T1 = _checks.pose(T0, "T0"), _checks.pose(T1, "T1")
        self.start = _checks.positive(start, "start", allow_zero=True)
        rotation(T0[:3, :3], "T0")
        rotation(T1[:3, :3], "T1")
        self.duration = _checks.positive(duration, "duration")
        self.T0, self.T1 = T0.copy(), T1.copy()
        self._dp = T1[:3, 3] - T0[:3, 3]
        self._w = pin.log3(T0[:3, :3].T @ T1[:3, :3])  # body axis-angle of the rotation
        self._w_world = T0[:3, :3] @ self._w  # R(s) w = R0 w: the world angular direction
        spline = lspb([0.0], [1.0], self.duration, v_max=None if v_max is None else self._scale(v_max))
        # the same profile in closed form (a Trajectory call costs ~10 us, the hot path's budget):
        # cruise rate V, blends of tb, acceleration V / tb, read off the spline's first piece
        self._tb = float(spline.breaks[1])
        self._V = float(spline(self._tb)[1][0])
        self._a = self._V / self._tb
        self._packed = np.concatenate(
            (
                T0[:3, :3].ravel(),
                T0[:3, 3],
                self._dp,
                self._w,
                self._w_world,
                [self.duration, self._tb, self._V, self._a, self.start],
            )
        )
        self._line: Callable | None = None

    def _scale(self, v_max: float) -> float:
        """v_max [m/s] of the tool as the rate of s [1/s] (of the rotation [rad/s] for a pure rotation)."""
        v = _checks.positive(v_max, "v_max")
        length = float(np.linalg.norm(self._dp)) or float(np.linalg.norm(self._w))
        return v / length if length > 0 else 1.0

    def timing(self, t: float) -> tuple[float, float, float]:
        """(s, s', s'') of the LSPB time scaling at t (at rest before ``start`` and after ``start +
        duration``)."""
        tf, tb, a = self.duration, self._tb, self._a
        t = t - self.start
        if t < 0.0:
            return 0.0, 0.0, 0.0
        if t > tf:
            return 1.0, 0.0, 0.0
        if t < tb:
            return 0.5 * a * t * t, a * t, a
        if t <= tf - tb:
            return self._V * (t - 0.5 * tb), self._V, 0.0
        r = tf - t
        return 1.0 - 0.5 * a * r * r, a * r, -a

    def packed(self) -> np.ndarray:
        """The line as the controllers' compiled step reads it (:func:`manip.control.kernel.line`):
        [R0 (9, row-major), p0 (3), dp (3), w (3, body axes), R0 w (3), duration, tb, V, a, start] [26]."""
        return self._packed.copy()

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        T, twist, accel = np.empty((4, 4)), np.empty(6), np.empty(6)
        if self._line is None:
            from . import kernel  # numba: compiled (or loaded from its cache) on the first call

            self._line = kernel.line
        self._line(self._packed, float(t), T, twist, accel)
        return T, twist, accel


def pose_line(T0: PoseLike, T1: PoseLike, duration: float, v_max: float | None = None, start: float = 0.0) -> PoseLine:
    """A :class:`PoseLine` from T0 to T1 in ``duration`` [s] (cruise speed ``v_max`` [m/s] of the
    tool, default 1.5 |p1 - p0| / duration), leaving T0 at time ``start`` [s] (held there before)."""
    return PoseLine(T0, T1, duration, v_max, start)


def rotation(R: ArrayLike, name: str) -> np.ndarray:
    """A 3x3 rotation (or the rotation of a 4x4 pose): orthonormal with det +1 to :data:`ROTATION_TOL`,
    else :class:`~manip.errors.NotARotation` naming ``name``."""
    a = np.asarray(R.homogeneous if isinstance(R, pin.SE3) else R, dtype=float) if not callable(R) else R
    if np.shape(a) == (4, 4):
        a = _checks.pose(a, name)[:3, :3]
    a = _checks.array(a, (3, 3), name)
    err = float(np.abs(a.T @ a - np.eye(3)).max() + abs(np.linalg.det(a) - 1.0))
    if err > ROTATION_TOL:
        raise NotARotation(name, err)
    return a.copy()


def compliance_frame(frame: Any, name: str = "compliance") -> Callable[[float], np.ndarray] | str:
    """``"tool"``, or t -> R_world_c [3x3] from a compliance-frame spec (module doc), checked."""
    if frame is None or (isinstance(frame, str) and frame == "world"):
        eye = np.eye(3)
        return lambda t: eye
    if isinstance(frame, str):
        if frame != "tool":
            raise ArgumentError(argument=name, value=frame, expected='"world", "tool", a rotation or t -> rotation')
        return "tool"
    if callable(frame):
        rotation(frame(0.0), name)
        return lambda t: _rot(frame(t))
    R = rotation(frame, name)
    return lambda t: R


def _rot(x: Any) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    return a[:3, :3] if a.shape == (4, 4) else a


def per_direction(g: Any, n: int, name: str, allow_zero: bool = True) -> np.ndarray:
    """Gains, stiffnesses or masses [n] from a number or n numbers: finite and >= 0 (> 0 without
    ``allow_zero``); NaN, a string or a negative value is named."""
    if isinstance(g, (str, bytes)):
        raise ArgumentTypeError(name, f"a number or {n} numbers", type(g).__name__, g)
    a = np.full(n, _checks.scalar(g, name)) if np.ndim(g) == 0 else _checks.array(g, (n,), name)
    if (a < 0).any() or (not allow_zero and (a == 0).any()):
        raise ArgumentError(argument=name, value=g, expected=f"values {'>=' if allow_zero else '>'} 0")
    return a


__all__ = ["as_reference", "pose_line", "PoseLine", "rotation", "compliance_frame", "per_direction", "ROTATION_TOL"]
