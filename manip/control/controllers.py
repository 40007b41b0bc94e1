"""Controllers: callables ``controller(t, q, v) -> tau`` for :func:`manip.sim.simulate` (notes, ch. 8).

A reference is a :class:`~manip.trajectory.Trajectory` (q_d, qd_d, qdd_d follow it) or a constant
configuration (a set point: qd_d = qdd_d = 0). Gains are scalars or per-joint arrays, non-negative.
Every controller exposes ``reference_q(t)``, so the simulation records the reference it tracks.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from .._util import checks as _checks
from .._util.types import ArrayLike
from ..errors import ArgumentError
from ..kinematics import legacy_task, resolved_rate, task_rows
from ..trajectory import Trajectory

if TYPE_CHECKING:
    from ..robot.robot import Robot


class _Reference:
    def __init__(self, reference, n: int):
        self.traj = reference if isinstance(reference, Trajectory) else None
        if self.traj is not None:
            if reference.n != n:
                raise ArgumentError(
                    f"reference: the trajectory has {reference.n} joints, expected {n}", argument="reference"
                )
        else:
            self.q = _checks.array(reference, (n,), "reference")
            self.zero = np.zeros(n)

    def __call__(self, t: float):
        if self.traj is not None:
            return self.traj(t)
        return self.q, self.zero, self.zero


def _gain(g, n: int, name: str) -> np.ndarray:
    """Gains [n] from a number or an array: finite and non-negative (a string or NaN is named)."""
    a = np.full(n, _checks.positive(g, name, allow_zero=True)) if np.ndim(g) == 0 else _checks.array(g, (n,), name)
    if (a < 0).any():
        raise ArgumentError(argument=name, value=g, expected="non-negative gains (>= 0)")
    return a


def _size(reference, robot=None) -> int:
    if robot is not None:
        return robot.nv
    if hasattr(reference, "n"):
        return reference.n
    return len(np.atleast_1d(reference))


class PD:
    """tau = Kp (q_d - q) + Kd (qd_d - v): independent-joint PD (the notes' PD law)."""

    def __init__(self, kp: ArrayLike, kd: ArrayLike, reference: Trajectory | ArrayLike):
        n = _size(reference)
        self.kp, self.kd = _gain(kp, n, "kp"), _gain(kd, n, "kd")
        self._ref = _Reference(reference, n)

    def reference_q(self, t: float) -> np.ndarray:
        return self._ref(t)[0]

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        qd, vd, _ = self._ref(t)
        return self.kp * (qd - q) + self.kd * (vd - v)


class PID(PD):
    """PD plus Ki times the integral of the position error, clamped to +-``integral_limit`` (anti-windup).

    The integral advances by e * dt [s] at each call: call it once per control period dt (as
    :func:`manip.sim.simulate` does with the same dt). ``reset()`` clears it.
    """

    def __init__(
        self,
        kp: ArrayLike,
        ki: ArrayLike,
        kd: ArrayLike,
        reference: Trajectory | ArrayLike,
        dt: float,
        integral_limit: ArrayLike | float = np.inf,
    ):
        super().__init__(kp, kd, reference)
        n = len(self.kp)
        self.ki = _gain(ki, n, "ki")
        self.dt = _checks.scalar(dt, "dt")
        if self.dt <= 0:
            raise ArgumentError(argument="dt", value=self.dt, expected="a finite time step > 0 [s]")
        if np.ndim(integral_limit) == 0:  # inf (no clamp) allowed; NaN, a string or a negative number are not
            self.integral_limit = np.full(n, _checks.positive(integral_limit, "integral_limit", True, True))
        else:
            self.integral_limit = _checks.array(integral_limit, (n,), "integral_limit")
            if (self.integral_limit < 0).any():
                raise ArgumentError(argument="integral_limit", value=integral_limit, expected="limits >= 0")
        self.integral = np.zeros(n)

    def reset(self) -> None:
        self.integral[:] = 0.0

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        qd, vd, _ = self._ref(t)
        e = qd - q
        self.integral = np.clip(self.integral + e * self.dt, -self.integral_limit, self.integral_limit)
        return self.kp * e + self.ki * self.integral + self.kd * (vd - v)


class GravityCompensatedPD(PD):
    """tau = Kp e + Kd e_dot + g(q): PD with the model's gravity torques added (zero steady-state
    error at a set point when the model's gravity is right)."""

    def __init__(self, robot: Robot, kp: ArrayLike, kd: ArrayLike, reference: Trajectory | ArrayLike):
        super().__init__(kp, kd, reference)
        self.robot = robot

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        return PD.__call__(self, t, q, v) + self.robot.gravity(q)


class ComputedTorque:
    """The notes' partitioned control law tau = alpha tau' + beta with alpha = M(q), beta = C(q, v) v + g(q)
    and tau' = qdd_d + Kd (qd_d - v) + Kp (q_d - q): the error obeys e'' + Kd e' + Kp e = 0 when the
    model is exact.

    Args:
        model: the robot whose M, C, g the controller uses (default: ``robot``); pass a robot with wrong
            masses to see the effect of an imperfect model.
        friction: add the model's motor friction to beta (the notes list friction among the nonlinear
            terms), evaluated at the desired velocity qd_d: feed-forward on the reference, so Coulomb
            friction does not chatter with the sign of the measured velocity near rest. Without it a
            robot with friction tracks with a friction-induced error.
    """

    def __init__(
        self,
        robot: Robot,
        kp: ArrayLike,
        kd: ArrayLike,
        reference: Trajectory | ArrayLike,
        model: Robot | None = None,
        friction: bool = True,
    ):
        n = robot.nv
        self.robot, self.model = robot, model if model is not None else robot
        if self.model.nv != n:
            raise ArgumentError("ComputedTorque: the model robot has a different number of joints", argument="model")
        self.kp, self.kd = _gain(kp, n, "kp"), _gain(kd, n, "kd")
        self._ref = _Reference(reference, n)
        self.friction = friction and self.model.has_friction

    def reference_q(self, t: float) -> np.ndarray:
        return self._ref(t)[0]

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        qd, vd, ad = self._ref(t)
        m = self.model
        tau = m.mass_matrix(q) @ (ad + self.kd * (vd - v) + self.kp * (qd - q)) + m.nonlinear_effects(q, v)
        return tau + m.friction(vd) if self.friction else tau


class ResolvedRate:
    """Task-space resolved-rate control (the notes' "resolved motion rate control") on a torque robot.

    The Cartesian error of ``frame`` towards the target pose (or a Cartesian path's pose at t) gives a
    twist xd = gain * [p* - p, log3(R* R^T)]; the joint rates qd_d = J^+ xd (damped near
    singularities, :func:`manip.kinematics.resolved_rate`) are tracked by a velocity loop
    tau = g(q) + tau_f(qd_d) + kv (qd_d - v), with the robot's friction fed forward at the commanded
    rates (when it has motor data).

    Args:
        target: a 4x4 pose, or a callable t -> 4x4 pose.
    """

    def __init__(
        self,
        robot: Robot,
        target: ArrayLike,
        gain: float = 2.0,
        kv: ArrayLike | float = 20.0,
        frame: str | None = None,
        task: Iterable[int] | str | None = None,
        *,
        rows: Any = None,
    ):
        self.robot, self.frame = robot, frame
        self.task = legacy_task(rows, "rows") if rows is not None else task_rows(task)  # the rows, checked once
        self.gain = _gain(gain, 1, "gain")[0]
        self.kv = _gain(kv, robot.nv, "kv")
        self._target: Callable[[float], np.ndarray]
        if callable(target):
            self._target = target
        else:
            pose = _checks.pose(target, "target")
            self._target = lambda t: pose

    def task_error(self, t: float, q: np.ndarray) -> np.ndarray:
        """[p* - p, log3(R* R^T)] [6] at time t (world axes)."""
        T_star = self._target(t)
        T = self.robot.fk(q, self.frame)
        return np.concatenate([T_star[:3, 3] - T[:3, 3], pin.log3(T_star[:3, :3] @ T[:3, :3].T)])

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        e = self.task_error(t, q)[self.task]
        qd_d = resolved_rate(self.robot, q, self.gain * e, frame=self.frame, task=self.task)
        tau = self.robot.gravity(q) + self.kv * (qd_d - v)
        return tau + self.robot.friction(qd_d) if self.robot.has_friction else tau
