"""Admittance control: the measured wrench moves the reference of a position-controlled robot through
a virtual mass-spring-damper (notes, ch. 1 "Force Control"; the dual of impedance, for robots whose
joints are stiff position servos).

At each call the compliant offset delta [6] of the reference from the target (translation [m] and
rotation vector [rad], in the ``axes`` frame) obeys

    M_a delta'' + D_a delta' + K_a delta = F_ext,

F_ext the measured wrench (environment on robot, rotated into the axes frame, about ``frame``'s
origin), integrated by semi-implicit Euler over dt = the time since the previous call (the first call
initialises). The compliant pose T_r = (p* + R_a delta_p, exp(R_a delta_w) R*) becomes a joint
reference q_r by differential IK (q_r' = J(q_r)^+ (twist_r + ik_gain err(T_r, q_r)),
:func:`manip.kinematics.resolved_rate`), tracked by an inner joint-space computed-torque loop
tau = M(q) (kp (q_r - q) + kd (q_r' - v)) + C v + g.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from .._util.types import ArrayLike
from ..errors import ArgumentTypeError
from ..kinematics import resolved_rate
from .reference import as_reference, compliance_frame, per_direction
from .terms import FrictionModel, block, pose_error, sensor_to_world

if TYPE_CHECKING:
    from ..robot.robot import Robot


class Admittance:
    """Admittance control (module doc) of ``frame`` (default: the end effector) about a pose reference.

    Args:
        target: a pose reference (a 4x4 pose, t -> pose, or t -> (pose, twist, accel)).
        mass [kg, kg m^2] (> 0), damping [N s/m, N m s/rad], stiffness [N/m, N m/rad] (>= 0): the
            virtual M_a, D_a, K_a per direction [6] (or one number each), in the ``axes`` frame.
        axes: "world" (default), "tool", a rotation [3x3] / 4x4 pose, or t -> one.
        kp [1/s^2], kd [1/s]: the inner computed-torque loop's gains (kd default 2 sqrt(kp)).
        ik_gain [1/s]: the differential IK's pull of q_r towards the compliant pose.
        sensor_frame: the F/T sensor's frame (default: ``frame``).
        friction: feed the robot's motor friction forward at the joint reference rate qd_r (when
            ``robot.has_friction``; :class:`~manip.control.terms.FrictionModel`), as
            :class:`~manip.control.ComputedTorque` does: qd_r is the damped least-squares J^+ of the
            compliant twist, the inner loop's own reference.

    Attributes:
        offset [6], offset_rate [6]: delta and delta' (axes frame); q_ref [nq], qd_ref [nv]: the joint
        reference (None before the first call).
    """

    reads_wrench = True

    def __init__(
        self,
        robot: Robot,
        target: Any,
        mass: ArrayLike | float,
        damping: ArrayLike | float,
        stiffness: ArrayLike | float,
        axes: Any = "world",
        kp: ArrayLike | float = 400.0,
        kd: ArrayLike | float | None = None,
        ik_gain: float = 50.0,
        frame: str | None = None,
        sensor_frame: str | None = None,
        friction: bool = True,
    ):
        self.robot, self.frame = robot, frame
        if not isinstance(friction, (bool, np.bool_)):
            raise ArgumentTypeError("friction", "True or False", type(friction).__name__, friction)
        self.friction = bool(friction) and robot.has_friction
        self._friction = FrictionModel(robot) if self.friction else None
        self._fid = robot.frame_id(frame)
        self._ref = as_reference(target, "target")
        self.mass = per_direction(mass, 6, "mass", allow_zero=False)
        self.damping, self.stiffness = per_direction(damping, 6, "damping"), per_direction(stiffness, 6, "stiffness")
        self._axes = compliance_frame(axes, "axes")
        self.kp = per_direction(kp, robot.nv, "kp")
        self.kd = 2.0 * np.sqrt(self.kp) if kd is None else per_direction(kd, robot.nv, "kd")
        self.ik_gain = float(per_direction(ik_gain, 1, "ik_gain")[0])
        self.sensor_frame = sensor_frame if sensor_frame is not None else robot.frame_names[self._fid]
        self._sensor = robot.frame_id(self.sensor_frame)
        self.reset()

    def reset(self) -> None:
        """Clear the virtual dynamics' state, the joint reference and the time of the last call."""
        self.offset, self.offset_rate = np.zeros(6), np.zeros(6)
        self.q_ref: np.ndarray | None = None
        self.qd_ref: np.ndarray | None = None
        self._t: float | None = None

    def reference_q(self, t: float) -> np.ndarray:
        """The joint reference q_r [nq] of the last call (the robot's start before the first)."""
        return self.q_ref if self.q_ref is not None else np.full(self.robot.nq, np.nan)

    def compliant_pose(self, t: float, R_a: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(T_r [4x4], twist_r [6]): the target displaced by the current offset (world axes); ``R_a``:
        the axes frame's rotation (default: "tool" is read at the joint reference)."""
        T_star, xd, _ = self._ref(t)
        if R_a is None:
            R_a = self._axes(t) if not isinstance(self._axes, str) else self._tool(self.q_ref)
        T = np.array(T_star, dtype=float)
        T[:3, 3] += R_a @ self.offset[:3]
        T[:3, :3] = pin.exp3(R_a @ self.offset[3:]) @ T[:3, :3]
        return T, xd + block(R_a, 6) @ self.offset_rate

    def _tool(self, q: np.ndarray | None) -> np.ndarray:
        return np.eye(3) if q is None else self.robot.fk(q, self.frame)[:3, :3].copy()

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray, wrench: ArrayLike) -> np.ndarray:
        robot = self.robot
        dt = 0.0 if self._t is None else max(t - self._t, 0.0)
        self._t = t
        T = robot.fk(q, self.frame)
        R, p = T[:3, :3].copy(), T[:3, 3].copy()
        if self._sensor == self._fid:
            F = sensor_to_world(np.asarray(wrench, dtype=float), R, p, p, True)
        else:
            Ts = robot.fk(q, self.sensor_frame)
            F = sensor_to_world(np.asarray(wrench, dtype=float), Ts[:3, :3], Ts[:3, 3], p, False)
        R_a = R if isinstance(self._axes, str) else self._axes(t)
        if self.q_ref is None:
            self.q_ref, self.qd_ref = q.copy(), np.zeros(robot.nv)
        elif dt > 0.0:  # the virtual mass-spring-damper, semi-implicit Euler
            F_a = block(R_a, 6).T @ F
            dd = (F_a - self.damping * self.offset_rate - self.stiffness * self.offset) / self.mass
            self.offset_rate = self.offset_rate + dd * dt
            self.offset = self.offset + self.offset_rate * dt
            self._track(t, R_a, dt)
        M = robot.mass_matrix(q)
        tau = M @ (self.kp * (self.q_ref - q) + self.kd * (self.qd_ref - v)) + robot.nonlinear_effects(q, v)
        return tau if self._friction is None or self.qd_ref is None else tau + self._friction(self.qd_ref)

    def _track(self, t: float, R_a: np.ndarray, dt: float) -> None:
        """One differential-IK step of q_r towards the compliant pose."""
        T_r, twist = self.compliant_pose(t, R_a)
        q_ref = self.q_ref if self.q_ref is not None else self.robot.neutral()  # set by the first call
        Tq = self.robot.fk(q_ref, self.frame)
        err = pose_error(T_r, Tq[:3, :3], Tq[:3, 3])
        qd_ref = resolved_rate(self.robot, q_ref, twist + self.ik_gain * err, frame=self.frame)
        self.q_ref, self.qd_ref = q_ref + qd_ref * dt, qd_ref


__all__ = ["Admittance"]
