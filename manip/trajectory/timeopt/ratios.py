"""The peak ratios of a timed trajectory to its limits (velocity, acceleration, torque), sampled in
every piece on both sides of its breaks, and the batched RNEA (:class:`BatchDynamics`) they and the
torque constraints evaluate.
"""

from __future__ import annotations

import functools
import weakref
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ..core import Trajectory
from .dynamics import CompiledDynamics

if TYPE_CHECKING:
    from ...robot.robot import Robot


def peak_ratios(
    robot: Robot, traj: Trajectory, limits: dict, dynamics: BatchDynamics | None = None
) -> dict[str, float]:
    """The largest |value| / limit of each limited quantity ("velocity", "acceleration", "torque": the
    keys of ``limits``, each [n x 2] of (-limit, limit)), sampled in every piece of the piecewise
    polynomial on both sides of its breaks (where qdd jumps): 9 points a piece for qd, qdd and the
    torques (RNEA, friction excluded; ``dynamics``: a :class:`BatchDynamics` of ``robot`` to reuse).
    Three points a piece were too few for the torques once the grid is sized by the path (a piece of
    a planar2 plan peaked 4.5e-5 above its three samples, past the 1e-5 of room)."""
    dynamics = dynamics or batch_dynamics(robot)
    if dynamics.compiled is not None:  # one compiled pass over the samples, no arrays of them
        peaks = dynamics.compiled.piece_peaks(
            traj.breaks,
            traj.coeffs,
            FRACTIONS,
            limits["velocity"][:, 1],
            limits["acceleration"][:, 1] if "acceleration" in limits else None,
            limits["torque"][:, 1] if "torque" in limits else None,
        )
        if peaks is not None and np.isfinite(peaks).all():  # else below: the row-by-row RNEA names a bad value
            return {k: float(v) for k, v in zip(("velocity", "acceleration", "torque"), peaks) if k in limits}
    Q, QD, QDD = _piece_points(traj, FRACTIONS)
    out = {"velocity": float((np.abs(QD) / limits["velocity"][:, 1]).max())}
    if "acceleration" in limits:
        out["acceleration"] = float((np.abs(QDD) / limits["acceleration"][:, 1]).max())
    if "torque" in limits:
        tau = dynamics(Q, QD, QDD)
        out["torque"] = float((np.abs(tau) / limits["torque"][:, 1]).max())
    return out


FRACTIONS = np.linspace(0.0, 1.0, 9)  #: where each piece is sampled (:func:`peak_ratios`)


class BatchDynamics:
    """``robot.inverse_dynamics(q, qd, qdd, friction=False)`` of many rows at once ([N x nv] each of q [rad or m],
    qd, qdd; torques [N x nv; N m or N]): Pinocchio's
    RNEA over a batch in one C++ call (``rneaInParallel`` on one thread, the same arithmetic: equal to
    the float), built from the robot's model as it is now. A batch with a non-finite torque is
    evaluated row by row by the robot itself, whose error names the offending row's values."""

    def __init__(self, robot: Robot):
        self.robot, self.pool = robot, pin.ModelPool(robot.model, 1)
        #: the same RNEA compiled (:class:`~.dynamics.CompiledDynamics`), for the retiming's batched
        #: passes; None for a model it cannot express
        self.compiled = CompiledDynamics.of(robot.model)

    def __call__(self, Q: np.ndarray, QD: np.ndarray, QDD: np.ndarray) -> np.ndarray:
        n, nv = len(Q), self.robot.model.nv
        tau = np.zeros((nv, n), order="F")
        if n:
            columns = (np.asfortranarray(np.asarray(X, dtype=float).T) for X in (Q, QD, QDD))
            pin.rneaInParallel(1, self.pool, *columns, tau)
        if np.isfinite(tau).all():
            return tau.T
        rnea = functools.partial(self.robot.inverse_dynamics, friction=False)
        return np.array([rnea(q, v, a) for q, v, a in zip(Q, QD, QDD)]).reshape(n, nv)


_DYNAMICS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()  # batch_dynamics, per robot


def batch_dynamics(robot: Robot) -> BatchDynamics:
    """The robot's :class:`BatchDynamics`, kept between calls (its model pool costs about 1 ms to
    build) while the robot's model keeps its dynamic parameters (inertias, armature, gravity: an
    identified or perturbed model edited in place gets a new one)."""
    model = robot.model
    key = (
        id(model),
        np.concatenate(
            [np.ravel([I.toDynamicParameters() for I in model.inertias]), model.armature, model.gravity.linear]
        ).tobytes(),
    )
    kept = _DYNAMICS.get(robot)
    if kept is None or kept[0] != key:
        kept = (key, BatchDynamics(robot))
        _DYNAMICS[robot] = kept
    return kept[1]


def _piece_points(traj: Trajectory, fractions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, qd, qdd) [K F x n] at the ``fractions`` [F] of each of the K pieces, from the piece's own
    polynomial (so a fraction of 1 is the value just before the next break, not after it)."""
    c, b = traj.coeffs, traj.breaks  # K x (d + 1) x n
    p = np.arange(c.shape[1], dtype=float)
    tau = np.diff(b)[:, None] * fractions[None, :]  # K x F
    T = tau[:, :, None] ** p  # K x F x (d + 1)
    Tm1 = np.concatenate([np.zeros_like(T[:, :, :1]), T[:, :, :-1]], axis=2)  # tau^(p-1)
    Tm2 = np.concatenate([np.zeros_like(T[:, :, :2]), T[:, :, :-2]], axis=2)[:, :, : c.shape[1]]  # tau^(p-2)
    n = c.shape[2]
    q = (T @ c).reshape(-1, n)
    qd = ((Tm1 * p) @ c).reshape(-1, n)
    qdd = ((Tm2 * p * (p - 1)) @ c).reshape(-1, n)
    return q, qd, qdd


__all__ = ["peak_ratios", "BatchDynamics", "batch_dynamics"]
