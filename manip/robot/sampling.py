"""Random valid configurations of a Pinocchio model, each joint sampled in its own space by its kind
(:class:`~manip.urdf.joints.JointKind`): what :meth:`manip.robot.Robot.random_q` returns."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..errors import RobotError
from ..limits import MAX_LIMIT
from ..urdf.joints import joint_kind

#: trailing q coordinates of a unit vector -> the velocities they take: (cos, sin) 1, a quaternion 3
_TAIL_VELOCITIES = {0: 0, 2: 1, 4: 3}


def random_configurations(model: pin.Model, name: str, rng: np.random.Generator, n: int | None) -> np.ndarray:
    """[nq] (n None) or [n x nq] random configurations of ``model`` (see :meth:`~manip.robot.Robot.random_q`);
    ``name`` (the robot's) names it in the RobotError of a joint it cannot sample."""
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    m = 1 if n is None else n
    if model.nq == model.nv and all(j.nq == 1 for j in model.joints[1:]):
        _check_bounded(model, name, range(model.nq))  # every joint 1-DoF: the whole vector at once
        return rng.uniform(lo, hi, size=None if n is None else (n, model.nq))
    Q = np.empty((m, model.nq))
    for j in model.joints[1:]:
        i, tail = j.idx_q, joint_kind(j).normalized
        # the joint's last coordinates: (cos, sin) of an angle (1 velocity), a quaternion (x, y, z, w;
        # 3 velocities), or none; the rest are bounded by the limits, one velocity each
        if j.nq - tail != j.nv - _TAIL_VELOCITIES[tail]:
            raise RobotError(f"{name}: random_q does not know how to sample joint type {j.shortname()}", robot=name)
        bounded, k = range(i, i + j.nq - tail), i + j.nq - tail
        _check_bounded(model, name, bounded)
        Q[:, bounded] = rng.uniform(lo[bounded], hi[bounded], (m, len(bounded)))
        if tail == 2:
            t = rng.uniform(-np.pi, np.pi, m)
            Q[:, k], Q[:, k + 1] = np.cos(t), np.sin(t)
        elif tail == 4:  # a normalized 4-D Gaussian is uniform on SO(3)
            g = rng.standard_normal((m, 4))
            Q[:, k : k + 4] = g / np.linalg.norm(g, axis=1, keepdims=True)
    return Q[0] if n is None else Q


def coordinate_joint(model: pin.Model, k: int) -> str:
    """The name of the joint whose coordinates hold q[k] ("?" when k is not a coordinate of ``model``)."""
    return next(
        (model.names[j] for j in range(1, model.njoints) if model.idx_qs[j] <= k < model.idx_qs[j] + model.nqs[j]),
        "?",
    )


def _check_bounded(model: pin.Model, name: str, indices) -> None:
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    for k in indices:
        if not max(abs(float(lo[k])), abs(float(hi[k]))) <= MAX_LIMIT:  # infinite, +-1.8e308 (a range of inf), NaN
            joint = coordinate_joint(model, k)
            raise RobotError(
                f"{name}: random_q needs finite limits within +-{MAX_LIMIT:g} (manip.limits.MAX_LIMIT), and joint "
                f"{joint!r} has [{lo[k]:.3g}, {hi[k]:.3g}] on q[{k}]",
                robot=name,
            )


__all__ = ["random_configurations", "coordinate_joint"]
