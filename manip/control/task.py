"""Task-space controllers: Khatib's operational-space control and Cartesian impedance (notes, ch. 8's
partitioned law tau = alpha tau' + beta carried into task space; Khatib 1987; Hogan 1985).

Both are callables ``(t, q, v) -> tau`` for :func:`manip.sim.simulate`; a :class:`CartesianImpedance`
with inertia shaping reads the force/torque sensor (``reads_wrench = True``: it is called
``(t, q, v, wrench)``, the wrench the environment exerts on the robot, in ``sensor_frame`` axes about
its origin). Task errors are world-axis [p* - p, log3(R* R^T)] of ``frame`` (default: the end
effector), as :class:`~manip.control.ResolvedRate` uses; twists [v w] in world axes (Pinocchio's
LOCAL_WORLD_ALIGNED). Redundant arms take an optional null-space posture task.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

import numpy as np

from .._util.types import ArrayLike
from ..errors import ArgumentTypeError
from ..kinematics import task_rows
from .fast import KD, KP, KernelStep
from .reference import as_reference, compliance_frame, per_direction
from .terms import FrictionModel, TaskTerms, block, pose_error, sensor_to_world

_ZERO6 = np.zeros(6)

if TYPE_CHECKING:
    from ..robot.robot import Robot


class TaskController:
    """What every task-space controller shares: the terms kernel, the reference and the posture task.

    The posture task is the dynamically consistent null-space torque N^T tau0 with
    tau0 = posture_kp (q_n - q) - posture_kd v [N m] (joint-space PD towards ``posture``; gains
    in N m/rad and N m s/rad, default kd = 2 sqrt(kp), critically damped for a unit joint inertia):
    it cannot disturb the task's acceleration (see :mod:`manip.control.terms`).

    The friction feed-forward (``friction=True``, on a robot with motor friction: ``robot.has_friction``)
    adds tau_f(qd_ref), the robot's friction model (:class:`~manip.control.terms.FrictionModel`) at the
    reference joint rates qd_ref = J_bar xd_ref (the dynamically consistent inverse of the reference
    twist xd_ref, its force-controlled rows zero; J^-1 on a non-redundant arm): what the controller
    knows is its reference and its model, not the friction the joints feel. It is evaluated on the
    reference, not the measured v, so Coulomb's sign(v) cannot chatter with the velocity's noise near
    rest, and an over-estimated viscous term cannot turn into negative damping; the price is that what
    the reference does not ask for (a joint the reference holds still, the force directions) is left to
    the feedback.
    """

    reads_wrench = False

    def __init__(
        self, robot: Robot, target: Any, frame: str | None, task: Any, posture: Any, posture_kp, posture_kd, friction
    ):
        self.robot, self.frame = robot, frame
        if not isinstance(friction, (bool, np.bool_)):
            raise ArgumentTypeError("friction", "True or False", type(friction).__name__, friction)
        self.friction = bool(friction) and robot.has_friction
        self._friction = FrictionModel(robot) if self.friction else None
        self.task = task_rows(task)
        self.terms = TaskTerms(robot, frame, self.task)  # FrameNotFound for an unknown frame
        self._ref = as_reference(target, "target")
        self.posture = None if posture is None else robot.check_q(posture, "posture").copy()
        self.posture_kp = per_direction(posture_kp, robot.nv, "posture_kp")
        self.posture_kd = (
            2.0 * np.sqrt(self.posture_kp) if posture_kd is None else per_direction(posture_kd, robot.nv, "posture_kd")
        )
        self._step = KernelStep(robot, self.terms.fid, self.task, target)
        self._step.posture(self.posture, self.posture_kp, self.posture_kd)
        self._step.friction(self._friction)
        # the compiled step reads q_n - q per joint: a robot whose q is not its v (nq != nv) with a posture
        # task takes the numpy path
        self._compiled = self.posture is None or robot.nq == robot.nv

    def target_pose(self, t: float) -> np.ndarray:
        """The reference pose [4x4] at t."""
        return self._ref(t)[0]

    def _tau0(self, q: np.ndarray, v: np.ndarray) -> np.ndarray | None:
        if self.posture is None:
            return None
        return self.posture_kp * (self.posture - q) - self.posture_kd * v

    def _errors(self, t: float, q: np.ndarray, v: np.ndarray):
        """terms updated at (q, v); (e [m], e_dot [m], xdd_d [m]) in world axes for the task rows (the
        reference twist of the rows is kept as ``_xd``)."""
        tt = self.terms
        tt.update(q, v)
        T, xd, xdd = self._ref(t)
        e = pose_error(T, tt.R, tt.p)
        if not tt.full:
            rows = self.task
            e, xd, xdd = e[rows], np.asarray(xd)[rows], np.asarray(xdd)[rows]
        self._xd = xd
        return e, xd - tt.xdot, xdd

    def _feed_forward(self, tau: np.ndarray, xd_ref: np.ndarray) -> np.ndarray:
        """tau + tau_f(J_bar xd_ref) with the friction feed-forward (class doc), tau otherwise."""
        if self._friction is None:
            return tau
        return tau + self._friction(self.terms.joint_rates(xd_ref))


class OperationalSpace(TaskController):
    """Khatib's operational-space PD: tau = J^T (Lambda (xdd_d + Kd e_dot + Kp e) + mu + p) + N^T tau0
    (plus the null-space share of C v + g: see :mod:`manip.control.terms`).

    The task-space closed loop is e'' + Kd e' + Kp e = 0 per task direction, the notes' unit-mass
    partitioned law (ch. 8) in task space, exact for the position rows when the model is exact (the
    rotation rows use log3, exact to first order in the error). Near a singularity the solve falls
    back to least squares (the lost direction gets no force).

    Args:
        target: a pose reference (:mod:`manip.control.reference`): a 4x4 pose, t -> pose, or
            t -> (pose, twist, accel) such as :func:`~manip.control.pose_line`.
        kp [1/s^2], kd [1/s]: per task direction (scalar or [m]); kd default 2 sqrt(kp) (zeta = 1).
        frame: the controlled frame (default: the end effector).  task: the task rows
            (:func:`manip.kinematics.task_rows`: "pose", "position", indices or six flags).
        posture: q_n [nq] for the null-space posture task (None: none); posture_kp, posture_kd:
            its gains (see :class:`TaskController`).
        friction: feed the robot's motor friction model forward at the reference joint rates (when
            ``robot.has_friction``; see :class:`TaskController`).
    """

    def __init__(
        self,
        robot: Robot,
        target: Any,
        kp: ArrayLike | float = 100.0,
        kd: ArrayLike | float | None = None,
        frame: str | None = None,
        task: Iterable[int] | str | None = None,
        posture: ArrayLike | None = None,
        posture_kp: ArrayLike | float = 10.0,
        posture_kd: ArrayLike | float | None = None,
        friction: bool = True,
    ):
        super().__init__(robot, target, frame, task, posture, posture_kp, posture_kd, friction)
        m = len(self.task)
        self.kp = per_direction(kp, m, "kp")
        self.kd = 2.0 * np.sqrt(self.kp) if kd is None else per_direction(kd, m, "kd")
        self._step.G[KP], self._step.G[KD] = self.kp, self.kd

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        if self._compiled:
            tau = self._step(t, q, v, self._ref, _ZERO6)
            if tau is not None:
                return tau
        return self.reference_torque(t, q, v)

    def reference_torque(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """The torque of :meth:`__call__` by the numpy path of :class:`~manip.control.terms.TaskTerms`
        (M^-1 from Pinocchio, a least-squares solve where the task is singular): what a step falls back
        to where J M^-1 J^T is singular, and the compiled step's check."""
        e, ed, xdd = self._errors(t, q, v)
        tau = self.terms.torque(xdd + self.kd * ed + self.kp * e, None, self._tau0(q, v))
        return self._feed_forward(tau, self._xd)


class CartesianImpedance(TaskController):
    """Cartesian impedance (Hogan 1985): the tool behaves as a spring K and damper D (per direction in
    a chosen frame) about a pose reference, towards the environment.

    Without inertia shaping (``inertia=None``): tau = J^T (Lambda xdd_d + K e + D e_dot + mu + p) +
    N^T (tau0 + nle), which for a non-redundant arm is J^T (Lambda xdd_d + K e + D e_dot) + C v + g:
    no force sensor needed; the closed loop is Lambda(q) e'' + D e' + K e = -F_ext (at rest).
    With inertia shaping (``inertia`` = Lambda_d, per direction): the measured wrench F_ext
    (environment on robot) is fed back so that Lambda_d e'' + D e' + K e = -F_ext exactly:
    F = Lambda (xdd_d + Lambda_d^-1 (K e + D e_dot + F_ext)) + mu + p - F_ext (``reads_wrench``).

    Args:
        stiffness: K [N/m, N m/rad] per direction [6] (or one number), in the ``axes`` frame.
        damping: D [N s/m, N m s/rad] per direction [6], or None: from ``damping_ratio`` zeta,
            d_i = 2 zeta sqrt(lambda_i k_i) with lambda_i the diagonal of Lambda(q) in the ``axes``
            frame (recomputed at each step), or of Lambda_d with inertia shaping: the per-direction
            form, exact where Lambda is diagonal in those axes, not the matrix square root.
        axes: the frame K, D and Lambda_d are diagonal in: "world" (default), "tool", a rotation
            R_world_axes [3x3] or a 4x4 pose, or t -> one (:mod:`manip.control.reference`).
        inertia: Lambda_d [kg, kg m^2] per direction [6] for inertia shaping, or None.
        sensor_frame: the F/T sensor's frame (default: ``frame``); used with inertia shaping.
        posture, posture_kp, posture_kd: the null-space posture task of :class:`OperationalSpace`.
        friction: feed the robot's motor friction model forward at the reference joint rates (when
            ``robot.has_friction``; see :class:`TaskController`).
    """

    def __init__(
        self,
        robot: Robot,
        target: Any,
        stiffness: ArrayLike | float,
        damping: ArrayLike | float | None = None,
        damping_ratio: float = 1.0,
        axes: Any = "world",
        inertia: ArrayLike | float | None = None,
        frame: str | None = None,
        sensor_frame: str | None = None,
        posture: ArrayLike | None = None,
        posture_kp: ArrayLike | float = 10.0,
        posture_kd: ArrayLike | float | None = None,
        friction: bool = True,
    ):
        super().__init__(robot, target, frame, "pose", posture, posture_kp, posture_kd, friction)
        self.stiffness = per_direction(stiffness, 6, "stiffness")
        self.damping = None if damping is None else per_direction(damping, 6, "damping")
        self.damping_ratio = float(per_direction(damping_ratio, 1, "damping_ratio")[0])
        self._axes = compliance_frame(axes, "axes")
        self.inertia = None if inertia is None else per_direction(inertia, 6, "inertia", allow_zero=False)
        self.reads_wrench = self.inertia is not None  # an instance attribute: the protocol reads it
        self.sensor_frame = sensor_frame if sensor_frame is not None else robot.frame_names[self.terms.fid]
        self._sensor = robot.frame_id(self.sensor_frame)

    def _axes_rotation(self, t: float) -> np.ndarray:
        return self.terms.R if isinstance(self._axes, str) else self._axes(t)

    def _damping(self, R6: np.ndarray) -> np.ndarray:
        if self.damping is not None:
            return self.damping
        lam = self.inertia if self.inertia is not None else np.diag(R6.T @ self.terms.inertia() @ R6)
        return 2.0 * self.damping_ratio * np.sqrt(np.maximum(lam, 0.0) * self.stiffness)

    def external_wrench(self, wrench: ArrayLike) -> np.ndarray:
        """The sensor's wrench (environment on robot, sensor axes) in world axes about ``frame``'s
        origin, at the state of the last call."""
        tt = self.terms
        R_s, p_s = (tt.R, tt.p) if self._sensor == tt.fid else tt.frame_pose(self._sensor)
        return sensor_to_world(np.asarray(wrench, dtype=float), R_s, p_s, tt.p, self._sensor == tt.fid)

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray, wrench: ArrayLike | None = None) -> np.ndarray:
        e, ed, xdd = self._errors(t, q, v)
        R6 = block(self._axes_rotation(t), 6)
        D = self._damping(R6)
        f_c = self.stiffness * (R6.T @ e) + D * (R6.T @ ed)  # the spring and damper, in the axes frame
        tau0 = self._tau0(q, v)
        if self.inertia is None:
            return self._feed_forward(self.terms.torque(xdd, R6 @ f_c, tau0), self._xd)
        F_ext = self.external_wrench(np.zeros(6) if wrench is None else wrench)
        a = xdd + R6 @ ((f_c + R6.T @ F_ext) / self.inertia)
        return self._feed_forward(self.terms.torque(a, -F_ext, tau0), self._xd)


__all__ = ["TaskController", "OperationalSpace", "CartesianImpedance"]
