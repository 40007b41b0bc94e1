"""The Python side of the controllers' compiled step (:mod:`manip.control.kernel`): the Pinocchio calls,
straight on the robot's own ``pin.Data``, and one kernel call into preallocated arrays.

Per step: ``forwardKinematics(q, v, 0)``, ``computeJointJacobians``, ``updateFramePlacement`` (and the
sensor frame's, when it is another), ``getFrameJacobian`` and ``getFrameClassicalAcceleration``
(LOCAL_WORLD_ALIGNED; with a = 0 the latter is dJ/dt v), ``crba`` (M, factored in the kernel: cheaper
here than ``computeMinverse``) and ``rnea(q, v, 0)`` (C v + g: the same as ``nonLinearEffects``, and
cheaper here). A step whose J M^-1 J^T is singular returns None: the caller takes the least-squares
path of :class:`~manip.control.terms.TaskTerms`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from .reference import PoseLine
from .terms import FRICTION_BAND, FrictionModel

if TYPE_CHECKING:
    from ..robot.robot import Robot

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

#: rows of the per-direction gains array G [7 x m]: selection s, kp, kd, force kp, ki, kd, f_d
S, KP, KD, FKP, FKI, FKD, FD = range(7)
#: rows of the per-joint array P [6 x nv]: posture q_n, posture kp, kd, friction b, c+, c-
QN, PKP, PKD, FB, FCP, FCN = range(6)
#: the packed array's header: m, nv; the flags (> 0: on) posture task, friction feed-forward, the
#: reference is a pose line, the compliance frame is the tool's, the sensor frame is another; then the
#: offsets of rows [m], G [7 x m], P [6 x nv], the line [26], T [16] xd [6] xdd [6], Rc [9], Hs [16],
#: state [m + 3] (row-major)
NM, NNV, FPOSTURE, FFRICTION, FLINE, FTOOL, FSENSOR, OROWS, OG, OP, OLINE, OT, ORC, OHS, OSTATE = range(15)


class KernelStep:
    """The compiled step of one controller (``fid``: its frame, ``sid``: the sensor's, ``task``: the task
    rows, m of them): the packed array ``C`` of :func:`manip.control.kernel.step` and numpy views into
    it (``G``, ``P``, ``Rc``, ``state``) that the controller sets once, or per step where they vary."""

    __slots__ = ("model", "data", "fid", "sid", "m", "nv", "zero", "C", "G", "P", "Rc", "Hs", "state", "T",
                 "xd", "xdd", "step", "tool")  # fmt: skip

    def __init__(self, robot: Robot, fid: int, task: list[int], target: Any):
        from . import kernel  # numba: compiled (or loaded from its cache) on the first use

        self.step = kernel.step
        self.model, self.data, self.fid, self.sid = robot.model, robot.data, fid, fid
        m, nv = self.m, self.nv = len(task), robot.nv
        self.zero = np.zeros(nv)
        sizes = {OROWS: m, OG: 7 * m, OP: 6 * nv, OLINE: 26, OT: 28, ORC: 9, OHS: 16, OSTATE: m + 3}
        offsets, at = {}, OSTATE + 1
        for k, n in sizes.items():
            offsets[k], at = at, at + n
        C = self.C = np.zeros(at)
        C[NM], C[NNV] = m, nv
        for k, o in offsets.items():
            C[k] = o

        def view(k, shape):
            return C[offsets[k] : offsets[k] + sizes[k]].reshape(shape)

        view(OROWS, (m,))[:] = task
        self.G, self.P, self.Rc, self.Hs = view(OG, (7, m)), view(OP, (6, nv)), view(ORC, (3, 3)), view(OHS, (4, 4))
        self.Rc[:] = np.eye(3)
        self.state = view(OSTATE, (m + 3,))
        self.state[m], self.state[m + 1], self.state[m + 2] = np.inf, np.nan, FRICTION_BAND
        ref = view(OT, (28,))
        self.T, self.xd, self.xdd = ref[:16].reshape(4, 4), ref[16:22], ref[22:]
        if isinstance(target, PoseLine):
            view(OLINE, (26,))[:] = target.packed()
            C[FLINE] = 1.0
        self.tool = False

    def posture(self, q_n: np.ndarray | None, kp: np.ndarray, kd: np.ndarray) -> None:
        if q_n is not None:
            self.P[QN], self.P[PKP], self.P[PKD], self.C[FPOSTURE] = q_n, kp, kd, 1.0

    def friction(self, model: FrictionModel | None) -> None:
        if model is not None:
            self.P[FB], self.P[FCP], self.P[FCN], self.C[FFRICTION] = model.b, model.c_pos, model.c_neg, 1.0

    def frames(self, sensor: int, tool: bool) -> None:
        """The sensor frame's id; ``tool``: the compliance frame is the controlled frame's own axes."""
        self.sid, self.C[FSENSOR], self.C[FTOOL] = sensor, float(sensor != self.fid), float(tool)

    def reset(self, limit: float) -> None:
        """Clear the force integral and the time of the last call; ``limit``: the integral's clamp."""
        self.state[: self.m] = 0.0
        self.state[self.m], self.state[self.m + 1] = limit, np.nan

    def __call__(self, t, q, v, ref, wrench) -> np.ndarray | None:
        """tau [nv] at (t, q, v), or None where the task is singular; ``ref``: the reference function
        (unused for a pose line), ``wrench``: the sensor's [6] (zeros for a controller without one).
        A varying compliance rotation is written into ``Rc`` before the call."""
        m, d, fid = self.model, self.data, self.fid
        pin.forwardKinematics(m, d, q, v, self.zero)
        pin.computeJointJacobians(m, d)
        H = pin.updateFramePlacement(m, d, fid).homogeneous
        if self.sid != fid:
            self.Hs[:] = pin.updateFramePlacement(m, d, self.sid).homogeneous
        J6 = pin.getFrameJacobian(m, d, fid, _LWA)
        acc = pin.getFrameClassicalAcceleration(m, d, fid, _LWA).vector
        M = pin.crba(m, d, q)
        if self.nv == 1:  # eigenpy hands a 6 x 1 Jacobian (and a 1 x 1 M) back with fewer dimensions
            J6, M = J6.reshape(6, 1), np.reshape(M, (1, 1))
        h = pin.rnea(m, d, q, v, self.zero)
        if not self.C[FLINE]:
            self.T[:], self.xd[:], self.xdd[:] = ref(t)
        tau = np.empty(self.nv)
        return tau if self.step(t, q, v, H, J6, acc, M, h, wrench, self.C, tau) else None


def _f(x: Any) -> np.ndarray:
    return np.ascontiguousarray(x, dtype=float)


__all__ = ["KernelStep", "S", "KP", "KD", "FKP", "FKI", "FKD", "FD"]
