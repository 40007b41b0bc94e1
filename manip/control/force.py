"""Force controllers: hybrid position/force (Raibert & Craig 1981), direct force control along one
direction, and admittance (notes, ch. 1, Figures 1.13 and 1.14: position, force and hybrid control;
Craig, ch. 9: force control of a mass against a spring of stiffness k_e).

Every controller here reads the force/torque sensor (``reads_wrench = True``; called
``(t, q, v, wrench)`` with the wrench the ENVIRONMENT exerts ON THE ROBOT, in ``sensor_frame`` axes
about its origin) and states its desired forces as the force the ROBOT applies ON THE ENVIRONMENT
(pressing down on a table with 10 N is [0, 0, -10] in world axes), so the measured applied force is
-wrench. Each keeps a little state (a force integral, the time of the last call: dt is the step between
successive calls, the first call initialises) that ``reset()`` clears.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from .._util import checks as _checks
from .._util.types import ArrayLike
from ..errors import ArgumentError, ShapeError
from . import fast
from .reference import compliance_frame, per_direction
from .task import TaskController
from .terms import block, sensor_to_world

if TYPE_CHECKING:
    from ..robot.robot import Robot


def selection(S: Any, m: int) -> np.ndarray:
    """The diagonal of a selection matrix [m] of 0/1 (1: force-controlled direction) from m flags or an
    m x m 0/1 diagonal matrix; ShapeError for the wrong size, ArgumentError for anything else."""
    a = np.asarray(S, dtype=float) if not isinstance(S, (str, bytes)) else np.asarray([np.nan])
    if a.shape == (m, m):
        if np.abs(a - np.diag(np.diag(a))).max() > 0:
            raise ArgumentError(argument="S", value=S, expected=f"a diagonal {m}x{m} matrix of 0 and 1")
        a = np.diag(a)
    if a.shape != (m,):
        raise ShapeError("S", f"{m} flags or an {m}x{m} 0/1 diagonal matrix", f"shape {a.shape}", S)
    if not np.isin(a, (0.0, 1.0)).all():
        raise ArgumentError(argument="S", value=S, expected="flags of 0 (position) or 1 (force) only")
    return a


class HybridForcePosition(TaskController):
    """Raibert and Craig's hybrid position/force control, decoupled through Lambda (Khatib 1987).

    In the compliance frame c (rotation R_c; R6 = blockdiag(R_c, R_c)), S = diag(s) selects the
    force-controlled directions and S' = I - S the position-controlled ones. With all vectors in c:

        F = R6 (Lambda_c S' (xdd_d + Kd e_dot + Kp e) + S f_cmd) + mu + p,   tau = J^T F (+ N^T tau0),
        f_cmd = f_d + kf (f_d - f) + ki int (f_d - f) dt - kv x_dot,

    where f = -R6^T F_ext is the measured force the robot applies (F_ext: the sensor's wrench in world
    axes about ``frame``'s origin) and x_dot the tool's velocity in c. Along a force direction the tool,
    of task mass m, against a surface of stiffness k_e obeys the notes' m x'' + kv x' + (1 + kf) k_e x
    = (1 + kf) f_d: the steady force is f_d exactly (the feed-forward), and :func:`force_gains` places
    its poles. Figure 1.14: S = [0, 0, 1, 0, 0, 0] with the table's normal as c's z axis presses with
    f_d while x, y and the orientation follow the pose reference.

    Args:
        target: the pose reference for the position directions (its force-direction components are
            ignored): a 4x4 pose, t -> pose, or t -> (pose, twist, accel), e.g. :func:`pose_line`.
        S: m flags or an m x m 0/1 diagonal matrix, in the compliance frame (m = 6 for task "pose", 3
            for "position").
        wrench: the desired wrench f_d [m] the robot applies on the environment (N, N m; compliance
            axes), or t -> one.
        kp [1/s^2], kd [1/s]: position gains per direction (kd default 2 sqrt(kp)).
        force_kp [-], force_ki [1/s], force_kd [N s/m or N m s/rad]: force gains per direction.
        compliance: R_world_c [3x3], a 4x4 pose, t -> either, "world" or "tool".
        task: "pose" (default) or "position" (a robot that cannot turn its tool, e.g. the Cartesian PPP).
        q0: when given, the desired wrench is checked against the effort limits there
            (:meth:`check_effort`); integral_limit: clamp of the force integral [N s].
        friction: feed the robot's motor friction model forward at the joint rates of the position
            rows' reference twist (when ``robot.has_friction``; see :class:`TaskController`).
    """

    reads_wrench = True

    def __init__(
        self,
        robot: Robot,
        target: Any,
        S: Any,
        wrench: Any,
        kp: ArrayLike | float = 100.0,
        kd: ArrayLike | float | None = None,
        force_kp: ArrayLike | float = 0.0,
        force_ki: ArrayLike | float = 0.0,
        force_kd: ArrayLike | float = 0.0,
        compliance: Any = "world",
        frame: str | None = None,
        sensor_frame: str | None = None,
        task: str = "pose",
        posture: ArrayLike | None = None,
        posture_kp: ArrayLike | float = 10.0,
        posture_kd: ArrayLike | float | None = None,
        q0: ArrayLike | None = None,
        integral_limit: float = np.inf,
        friction: bool = True,
    ):
        if task not in ("pose", "position"):
            raise ArgumentError(argument="task", value=task, expected='"pose" or "position"')
        super().__init__(robot, target, frame, task, posture, posture_kp, posture_kd, friction)
        m = self.m = len(self.task)
        self.s = selection(S, m)
        self._wrench, self._fd_const = _desired(wrench, m)
        self.kp = per_direction(kp, m, "kp")
        self.kd = 2.0 * np.sqrt(self.kp) if kd is None else per_direction(kd, m, "kd")
        self.force_kp, self.force_ki = per_direction(force_kp, m, "force_kp"), per_direction(force_ki, m, "force_ki")
        self.force_kd = per_direction(force_kd, m, "force_kd")
        self.integral_limit = _checks.positive(integral_limit, "integral_limit", allow_inf=True)
        self._frame = compliance_frame(compliance, "compliance")
        # R_c(t), written into the compiled step at each call (a constant R_c is written once)
        self._turning = self._frame if callable(compliance) and not isinstance(self._frame, str) else None
        self.sensor_frame = sensor_frame if sensor_frame is not None else robot.frame_names[self.terms.fid]
        self._sensor = robot.frame_id(self.sensor_frame)
        G = self._step.G
        self._step.frames(self._sensor, isinstance(self._frame, str))
        if not isinstance(self._frame, str) and self._turning is None:
            self._step.Rc[:] = self._frame(0.0)
        G[fast.S], G[fast.KP], G[fast.KD] = self.s, self.kp, self.kd
        G[fast.FKP], G[fast.FKI], G[fast.FKD] = self.force_kp, self.force_ki, self.force_kd
        if self._fd_const is not None:
            G[fast.FD] = self._fd_const
        self.reset()
        if q0 is not None:
            self.check_effort(q0)

    def reset(self) -> None:
        """Clear the force integral and the time of the last call."""
        self._step.reset(self.integral_limit)

    @property
    def integral(self) -> np.ndarray:
        """The force error's integral [m] (N s, N m s; compliance axes)."""
        return self._step.state[: self.m]

    def desired_wrench(self, t: float) -> np.ndarray:
        """f_d [m] (compliance axes) at t."""
        return self._wrench(t)

    def compliance_rotation(self, t: float) -> np.ndarray:
        """R_world_c [3x3] at t (for "tool": at the state of the last call)."""
        return self.terms.R if isinstance(self._frame, str) else self._frame(t)

    def check_effort(self, q: ArrayLike, t: float = 0.0) -> np.ndarray:
        """The static torque g(q) + J^T f_d [nv] that holds the desired wrench at q (compliance frame at
        t); ArgumentError naming the first joint whose effort limit it exceeds."""
        q = self.robot.check_q(q, "q0")
        tt = self.terms
        tt.update(q, np.zeros(self.robot.nv))
        R6 = block(self.compliance_rotation(t), self.m)
        tau = tt.nle + tt.J.T @ (R6 @ (self.s * self.desired_wrench(t)))
        lim = self.robot.effort_limit
        over = np.flatnonzero((lim > 0) & (np.abs(tau) > lim))
        if over.size:
            i = int(over[0])
            name = self.robot.joint_names[i] if i < len(self.robot.joint_names) else str(i)
            raise ArgumentError(
                f"{type(self).__name__}: the desired wrench {np.round(self.desired_wrench(t), 4).tolist()} needs "
                f"{abs(tau[i]):.4g} on joint {name!r} at q0 (g + J^T f_d), beyond its effort limit {lim[i]:.4g}",
                argument="wrench",
                value=self.desired_wrench(t),
            )
        return tau

    def _dt(self, t: float) -> float:
        state, k = self._step.state, self.m + 1
        last, state[k] = state[k], t
        return 0.0 if np.isnan(last) else max(t - last, 0.0)

    def measured_force(self, wrench: ArrayLike) -> np.ndarray:
        """-F_ext [6] in world axes about ``frame``'s origin: the wrench the robot applies, measured
        (at the state of the last call)."""
        tt = self.terms
        same = self._sensor == tt.fid
        R_s, p_s = (tt.R, tt.p) if same else tt.frame_pose(self._sensor)
        return -sensor_to_world(np.asarray(wrench, dtype=float), R_s, p_s, tt.p, same)

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray, wrench: ArrayLike) -> np.ndarray:
        if self._compiled:
            step = self._step
            if self._fd_const is None:
                step.G[fast.FD] = self._wrench(t)
            if self._turning is not None:
                step.Rc[:] = self._turning(t)
            tau = step(t, q, v, self._ref, np.ascontiguousarray(wrench, dtype=float))
            if tau is not None:
                return tau
        return self.reference_torque(t, q, v, wrench)

    def reference_torque(self, t: float, q: np.ndarray, v: np.ndarray, wrench: ArrayLike) -> np.ndarray:
        """The torque of :meth:`__call__` by the numpy path (see
        :meth:`~manip.control.OperationalSpace.reference_torque`); it advances the force integral too."""
        e, ed, xdd = self._errors(t, q, v)
        R6 = block(self.compliance_rotation(t), self.m)
        s = self.s
        a_c = (1.0 - s) * (R6.T @ xdd + self.kd * (R6.T @ ed) + self.kp * (R6.T @ e))  # gains in c
        f_app = self.measured_force(wrench)[: self.m]
        f_d = self.desired_wrench(t)
        ef = s * (f_d - R6.T @ f_app)
        dt = self._dt(t)
        if dt > 0.0:
            lim = self.integral_limit
            self.integral[:] = np.clip(self.integral + ef * dt, -lim, lim)
        damping = self.force_kd * (R6.T @ self.terms.xdot)
        f_cmd = s * (f_d + self.force_kp * ef + self.force_ki * self.integral - damping)
        tau = self.terms.torque(R6 @ a_c, R6 @ f_cmd, self._tau0(q, v))
        if self._friction is None:
            return tau
        return self._feed_forward(tau, R6 @ ((1.0 - s) * (R6.T @ self._xd)))  # the position rows' twist


class ForceControl(HybridForcePosition):
    """Direct force regulation along one direction n (notes, ch. 1 "Force Control"; Craig, ch. 9): the
    desired force as feed-forward plus PI on the force error with active damping,

        F_n = f_d + kp (f_d - f) + ki int (f_d - f) dt - kd x_dot_n,

    f the measured force the robot applies along n (f = -n . F_ext), x_dot_n the tool's velocity along
    n; the other directions are held by an operational-space PD on a set pose (a
    :class:`HybridForcePosition` with S selecting n). For a tool of task mass m against a surface of
    stiffness k_e the force obeys (m / k_e) f'' + (kd / k_e) f' + (1 + kp) f = (1 + kp) f_d
    (ki = 0): wn^2 = (1 + kp) k_e / m, 2 zeta wn = kd / m (:func:`force_gains`), no steady error.

    Args:
        direction: a unit vector [3] in world axes, or a tool axis "x", "y", "z", "-x", "-y", "-z"
            (moving with ``frame``).
        force: f_d [N] applied on the environment along ``direction``.
        kp [-], ki [1/s], kd [N s/m]: the force law's gains.
        target: the pose held in the other directions (None: the pose at the first call); pose_kp
            [1/s^2], pose_kd [1/s]: its PD gains.  task: "pose" or "position".
        q0: when given, the force is checked against the effort limits there.
        friction: the friction feed-forward of :class:`HybridForcePosition`.
    """

    def __init__(
        self,
        robot: Robot,
        direction: Any,
        force: float,
        kp: float = 0.0,
        ki: float = 0.0,
        kd: float = 0.0,
        target: Any = None,
        pose_kp: ArrayLike | float = 100.0,
        pose_kd: ArrayLike | float | None = None,
        frame: str | None = None,
        sensor_frame: str | None = None,
        task: str = "pose",
        posture: ArrayLike | None = None,
        q0: ArrayLike | None = None,
        integral_limit: float = np.inf,
        friction: bool = True,
    ):
        m = 6 if task == "pose" else 3
        compliance, axis, sign = _direction(direction)
        f = _checks.scalar(force, "force")
        S, w = np.zeros(m), np.zeros(m)
        S[axis], w[axis] = 1.0, sign * f
        self._hold = target is None
        fkp, fki, fkd = (per_direction(g, 1, name)[0] for g, name in ((kp, "kp"), (ki, "ki"), (kd, "kd")))
        super().__init__(
            robot, np.eye(4) if target is None else target, S, w, pose_kp, pose_kd, fkp, fki, fkd,
            compliance=compliance, frame=frame, sensor_frame=sensor_frame, task=task, posture=posture,
            integral_limit=integral_limit, friction=friction,
        )  # fmt: skip
        self.direction, self.force = direction, f
        if q0 is not None:
            self.check_effort(q0)

    def reset(self) -> None:
        """Clear the force integral, the time of the last call and (without a target) the held pose."""
        super().reset()
        if getattr(self, "_hold", False):
            self._ref = None  # type: ignore[assignment]

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray, wrench: ArrayLike) -> np.ndarray:
        if self._ref is None:  # hold the pose of the first call
            T = self.robot.fk(q, self.frame).copy()
            zero = np.zeros(6)
            self._ref = lambda t: (T, zero, zero)
        return super().__call__(t, q, v, wrench)


def _direction(direction: Any) -> tuple[Any, int, float]:
    """(compliance frame, axis index, sign) of a ForceControl direction."""
    if isinstance(direction, str):
        axes = {"x": 0, "y": 1, "z": 2}
        name = direction.lstrip("+-")
        if name not in axes or len(direction) - len(name) > 1:
            raise ArgumentError(argument="direction", value=direction, expected='a unit vector [3] or "x", "-z", ...')
        return "tool", axes[name], -1.0 if direction.startswith("-") else 1.0
    n = _checks.array(direction, (3,), "direction")
    norm = float(np.linalg.norm(n))
    if abs(norm - 1.0) > 1e-6:
        raise ArgumentError(argument="direction", value=direction, expected="a unit vector (|n| = 1 to 1e-6)")
    return _frame_with_z(n / norm), 2, 1.0


def _frame_with_z(n: np.ndarray) -> np.ndarray:
    """A rotation R_world_c whose z axis is n."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, n)
    x /= np.linalg.norm(x)
    return np.column_stack((x, np.cross(n, x), n))


def _desired(wrench: Any, m: int):
    """(t -> f_d [m], the constant f_d or None)."""
    if callable(wrench):
        _checks.array(wrench(0.0), (m,), "wrench")
        return (lambda t: np.asarray(wrench(t), dtype=float)), None
    w = _checks.array(wrench, (m,), "wrench").copy()
    return (lambda t: w), w


__all__ = ["HybridForcePosition", "ForceControl", "selection"]
