"""The task-space terms a task-space controller needs at each step, straight from Pinocchio.

One :meth:`TaskTerms.update` runs, once per control step and on the robot's own ``pin.Data``:
``forwardKinematics(q, v, 0)``, ``computeJointJacobians``, ``updateFramePlacement``,
``getFrameJacobian`` (LOCAL_WORLD_ALIGNED: the course's Jacobian, rows [vx vy vz wx wy wz]),
``getFrameClassicalAcceleration`` (with a = 0 it is dJ/dt v, the task drift), ``computeMinverse`` and
``nonLinearEffects``; no validation in this path (the controllers check their input once, at
construction). The torque law every controller here ends in is Khatib's (1987), solved with one
Cholesky solve of the 6x6 (or m x m) J M^-1 J^T and never forming Lambda unless asked:

    tau = J^T (Lambda (a - dJv) + f) + nle + N^T tau0
        = J^T (Lambda (a - dJv - J M^-1 tau0) + f) + nle + tau0,

with Lambda = (J M^-1 J^T)^-1, N^T = I - J^T Lambda J M^-1. Since Lambda (a - dJv) + J_bar^T nle =
Lambda a + mu + p, the first line is J^T (Lambda a + f + mu + p) + N^T (tau0 + nle): the task
acceleration is a + Lambda^-1 f exactly when the model is exact, whatever tau0 does in the null space.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from scipy.linalg import lapack

if TYPE_CHECKING:
    from ..robot.robot import Robot

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class TaskTerms:
    """Per-step task-space terms of ``frame`` (default: the end effector) for the ``task`` rows.

    After :meth:`update` (q, v) the attributes hold, for that state: ``R`` [3x3] and ``p`` [3] (the
    frame's pose in world), ``J6`` [6 x nv] (world-aligned), ``J`` [m x nv] (its task rows), ``dJv``
    [m], ``xdot`` [m] (J v), ``Minv`` [nv x nv] and ``nle`` [nv] (C v + g). Arrays are overwritten by
    the next update: copy what you keep.
    """

    __slots__ = (
        "robot", "model", "data", "fid", "task", "full", "zero", "R", "p", "J6", "J", "dJv", "xdot",
        "Minv", "nle", "_JM", "_A", "_rows", "_symmetric",
    )  # fmt: skip

    def __init__(self, robot: Robot, frame: str | None, task: list[int]):
        self.robot, self.model, self.data = robot, robot.model, robot.data
        self.fid = robot.frame_id(frame)
        self.task, self.full = list(task), list(task) == [0, 1, 2, 3, 4, 5]
        self._rows = np.asarray(task)
        self.zero = np.zeros(robot.nv)
        # Pinocchio's C++ fills only the upper triangle of M^-1; its Python binding (pin 3.x, 4.x)
        # returns the full matrix: checked once here, so the hot path symmetrises only if needed
        Minv = pin.computeMinverse(self.model, self.data, pin.neutral(self.model))
        self._symmetric = bool(np.array_equal(Minv, Minv.T))

    def update(self, q: np.ndarray, v: np.ndarray) -> None:
        m, d, fid = self.model, self.data, self.fid
        pin.forwardKinematics(m, d, q, v, self.zero)
        pin.computeJointJacobians(m, d)
        M = pin.updateFramePlacement(m, d, fid)
        self.R, self.p = M.rotation, M.translation
        self.J6 = J6 = pin.getFrameJacobian(m, d, fid, _LWA).reshape(6, -1)  # 6 x 1 comes back as [6]
        acc = pin.getFrameClassicalAcceleration(m, d, fid, _LWA).vector
        Minv = np.reshape(pin.computeMinverse(m, d, q), (self.robot.nv, self.robot.nv))
        self.Minv = Minv if self._symmetric else np.triu(Minv) + np.triu(Minv, 1).T
        self.nle = pin.nonLinearEffects(m, d, q, v)
        if self.full:
            self.J, self.dJv = J6, acc
        else:
            self.J, self.dJv = J6[self._rows], acc[self._rows]
        self.xdot = self.J @ v
        self._JM = JM = self.J @ self.Minv
        self._A = JM @ self.J.T  # Lambda^-1 = J M^-1 J^T

    def solve(self, b: np.ndarray) -> np.ndarray:
        """Lambda b = (J M^-1 J^T)^-1 b [m]: a Cholesky solve; a least-squares one where the task is
        singular (J M^-1 J^T not positive definite: the lost directions get no force)."""
        _, x, info = lapack.dposv(self._A, b)
        if info != 0:
            x = np.linalg.lstsq(self._A, b, rcond=1e-10)[0]
        return x

    def inertia(self) -> np.ndarray:
        """Lambda [m x m] = (J M^-1 J^T)^-1 (the damped form where singular, as :meth:`solve`)."""
        return self.solve(np.eye(len(self.task)))

    def torque(self, a: np.ndarray, f: np.ndarray | None = None, tau0: np.ndarray | None = None) -> np.ndarray:
        """tau [nv] = J^T (Lambda (a - dJv - J M^-1 tau0) + f) + nle + tau0 (the module's law): task
        acceleration a [m], extra task force f [m] (None: 0), null-space torque tau0 [nv] (None: 0)."""
        b = a - self.dJv if tau0 is None else a - self.dJv - self._JM @ tau0
        F = self.solve(b) if f is None else self.solve(b) + f
        tau = self.J.T @ F + self.nle
        return tau if tau0 is None else tau + tau0

    def joint_rates(self, xd: np.ndarray) -> np.ndarray:
        """qd [nv] = J_bar xd = M^-1 J^T Lambda xd: the dynamically consistent joint rates of the task
        twist xd [m] (the inverse J^-1 for a non-redundant arm; the least-kinetic-energy rates of a
        redundant one)."""
        return self._JM.T @ self.solve(xd)

    def frame_pose(self, fid: int) -> tuple[np.ndarray, np.ndarray]:
        """(R, p) of another frame at the state of the last update (one updateFramePlacement)."""
        M = pin.updateFramePlacement(self.model, self.data, fid)
        return M.rotation, M.translation


#: [rad/s or m/s] the band below which a friction feed-forward ramps its Coulomb term linearly to zero
#: (a joint whose reference rate is zero, or numerically so, gets no Coulomb torque of a random sign)
FRICTION_BAND = 1e-3


class FrictionModel:
    """The robot's motor friction tau_f(qd) = b qd + c(sign qd) (viscous and Coulomb, per joint: notes,
    ch. 5; :meth:`~manip.robot.Robot.friction`), its coefficients read once from ``robot.friction``, for a
    feed-forward: the Coulomb term ramps linearly to zero within :data:`FRICTION_BAND` of rest."""

    __slots__ = ("b", "c_pos", "c_neg")

    def __init__(self, robot: Robot):
        one = np.ones(robot.nv)
        f1, f2, fm = robot.friction(one), robot.friction(2.0 * one), robot.friction(-one)
        self.b = f2 - f1  # the model is b qd + c(sign qd): two positive rates give b, then c
        self.c_pos, self.c_neg = f1 - self.b, fm + self.b

    def __call__(self, qd: np.ndarray) -> np.ndarray:
        ramp = np.clip(qd / FRICTION_BAND, -1.0, 1.0)
        return self.b * qd + np.where(ramp > 0.0, self.c_pos * ramp, -self.c_neg * ramp)


def pose_error(T_star: np.ndarray, R: np.ndarray, p: np.ndarray) -> np.ndarray:
    """[p* - p, log3(R* R^T)] [6] (world axes): the pose error :class:`~manip.control.ResolvedRate` uses."""
    return np.concatenate((T_star[:3, 3] - p, pin.log3(T_star[:3, :3] @ R.T)))


def sensor_to_world(wrench: np.ndarray, R_s: np.ndarray, p_s: np.ndarray, p_c: np.ndarray, same: bool) -> np.ndarray:
    """The sensor's wrench [6] (environment on robot, sensor axes, about the sensor origin p_s) in world
    axes about the point p_c [3]: f = R_s f_s, t = R_s t_s + (p_s - p_c) x f (``same``: p_s is p_c)."""
    f = R_s @ wrench[:3]
    t = R_s @ wrench[3:]
    if not same:
        t = t + np.cross(p_s - p_c, f)
    return np.concatenate((f, t))


def block(R: np.ndarray, m: int) -> np.ndarray:
    """blockdiag(R, R) [6x6] for a pose task (m = 6), R [3x3] for a position or orientation task."""
    if m == 3:
        return R
    out = np.zeros((6, 6))
    out[:3, :3] = out[3:, 3:] = R
    return out


__all__ = ["TaskTerms", "FrictionModel", "FRICTION_BAND", "pose_error", "sensor_to_world", "block"]
