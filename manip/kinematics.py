"""Jacobian analysis: manipulability, singularities, analytic Jacobians, statics, resolved rates.

Course notes, chapter 5 ("Jacobians: velocities and static forces"). Jacobians are 6 x nv with rows
[vx vy vz wx wy wz]; ``reference="world"`` is the course's Jacobian (velocity of the frame's origin
and angular velocity, in world axes), ``"local"`` the same in the frame's own axes. Where a task uses
only some rows (the notes' planar arm uses vx, vy), pass ``task`` (a name of :data:`TASKS` or row
indices).
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from . import spatial as sp
from ._util import checks as _checks
from ._util.types import ArrayLike
from .errors import ArgumentError, GimbalLock, OptionError, ShapeError
from .robot.robot import REFERENCES
from .spatial import rot_to_euler

if TYPE_CHECKING:
    from .robot.robot import Robot

#: The task vocabulary that ik, kinematics, control and workspace share: the rows of
#: [vx vy vz wx wy wz] (or of a pose error [x y z rx ry rz]) that a task holds. "planar" is a pose in
#: the x-y plane (x, y and the angle about z: a planar arm of 3 or more joints); "planar-position" is a
#: point in that plane (the notes' two-link arm).
TASKS: dict[str, tuple[int, ...]] = {
    "pose": (0, 1, 2, 3, 4, 5),
    "position": (0, 1, 2),
    "orientation": (3, 4, 5),
    "planar": (0, 1, 5),
    "planar-position": (0, 1),
}


def task_rows(task: Iterable[int] | str | None = None, argument: str = "task") -> list[int]:
    """Row indices of a task: None (all six), a name of :data:`TASKS`, a list of distinct indices into
    [vx vy vz wx wy wz], or six booleans / 0-1 flags over them (the Robotics Toolbox's ``mask``).

    Example (the notes' two-link arm holds x and y):
        >>> task_rows("planar-position"), task_rows([1, 1, 0, 0, 0, 1])
        ([0, 1], [0, 1, 5])
    """
    if task is None:
        return list(TASKS["pose"])
    if isinstance(task, str):
        if task not in TASKS:
            raise OptionError(argument, task, list(TASKS))
        return list(TASKS[task])
    try:
        m = np.asarray(task)
        flags = m.dtype == bool or (m.shape == (6,) and set(m.tolist()) <= {0, 1} and not (m == np.arange(6)).all())
        if flags:
            if m.shape != (6,) or not m.astype(bool).any():
                raise ShapeError(argument, "6 booleans over [x y z rx ry rz], at least one True", m.tolist())
            return np.flatnonzero(m.astype(bool)).tolist()
        if m.ndim != 1 or m.dtype.kind not in "iu":  # 1.7 is no row index (int() would truncate it)
            raise TypeError
        idx = [int(r) for r in m]
    except (TypeError, ValueError):
        raise ShapeError(argument, f"a task name ({', '.join(TASKS)}) or row indices", repr(task)) from None
    if not idx or any(r < 0 or r > 5 for r in idx) or len(set(idx)) != len(idx):
        raise ArgumentError(argument=argument, value=idx, expected="distinct indices in 0..5")
    return idx


def legacy_task(value: Any, argument: str, replacement: str = "task") -> list[int]:
    """The rows of an old spelling (``rows=`` in kinematics and control, ``mask=`` in ik), with a
    DeprecationWarning: its ``"full"`` is ``"pose"`` and its ``"planar"`` was (x, y), which the task
    vocabulary calls ``"planar-position"``. Kept for one release."""
    warnings.warn(
        f"{argument}= is deprecated; use {replacement}= (its 'full' is 'pose', its 'planar' is 'planar-position')",
        DeprecationWarning,
        stacklevel=3,
    )
    if isinstance(value, str):
        value = {"full": "pose", "planar": "planar-position"}.get(value, value)
    return task_rows(value, argument)


def _matrix(J, name: str = "J") -> np.ndarray:
    return _checks.array(J, (-1, -1), name)


def manipulability(J: ArrayLike) -> float:
    """Yoshikawa's manipulability: the product of the singular values of ``J`` [m x n].

    Equals sqrt(det(J J^T)) for m <= n (and |det J| for a square J): the volume of the velocity
    ellipsoid; zero exactly at a singularity.

    Example (notes, chapter 5: the two-link planar J, l1 = l2 = 1, theta2 = 90 deg: det J = l1 l2 s2):
        >>> J = [[-1.0, -1.0], [1.0, 0.0]]
        >>> round(manipulability(J), 12)
        1.0
    """
    return float(manipulability_batch(_matrix(J)[None])[0])


def manipulability_batch(J: ArrayLike) -> np.ndarray:
    """:func:`manipulability` of each of a stack of Jacobians ``J`` [M x m x n]: [M], by one batched
    SVD (equal to M calls; for the many solutions of a reachability map).

    Example (the two-link J of :func:`manipulability`, and one at a singularity):
        >>> manipulability_batch([[[-1.0, -1.0], [1.0, 0.0]], [[1.0, 1.0], [0.0, 0.0]]]).round(12).tolist()
        [1.0, 0.0]
    """
    s = np.linalg.svd(_checks.array(J, (-1, -1, -1), "J"), compute_uv=False)
    return np.prod(s, axis=-1)


def condition_number(J: ArrayLike) -> float:
    """sigma_max / sigma_min of ``J`` (inf at a singularity)."""
    s = np.linalg.svd(_matrix(J), compute_uv=False)
    return float(s[0] / s[-1]) if s[-1] > 0 else float("inf")


def singular_directions(J: ArrayLike, tol: float = 1e-6) -> np.ndarray:
    """The task-space directions [k x m] that ``J`` [m x n] cannot move along (sigma < tol * sigma_max).

    Rows are unit vectors in the task space (the left singular vectors of the lost directions), e.g.
    along the arm for the notes' two-link arm fully extended.
    """
    J = _matrix(J)
    U, s, _ = np.linalg.svd(J)
    rank_slots = np.concatenate([s, np.zeros(J.shape[0] - s.size)])
    lost = rank_slots < tol * max(s[0], 1e-300)
    return U[:, lost].T


def is_singular(
    robot: Robot,
    q: ArrayLike,
    tol: float = 1e-6,
    frame: str | None = None,
    task: Iterable[int] | str | None = None,
    *,
    rows: Any = None,
) -> bool:
    """True when the Jacobian's ``task`` rows (default: all six) lose rank at ``q``: sigma_min <
    tol * sigma_max, over the min(m, n) singular values of the m x n task Jacobian.

    For the notes' two-link planar arm, ``task="planar-position"`` (vx, vy) gives det J = l1 l2
    sin(theta2) = 0 at theta2 = 0 and pi. ``rows=`` is the deprecated spelling of ``task=``.
    """
    idx = legacy_task(rows, "rows") if rows is not None else task_rows(task)
    J = robot.jacobian(q, frame)[idx]
    s = np.linalg.svd(J, compute_uv=False)
    return bool(s[-1] < tol * max(s[0], 1e-300))


def euler_rate_matrix(seq: str, angles: ArrayLike) -> np.ndarray:
    """E [3x3] with omega = E(angles) d(angles)/dt, omega in world axes, for an angle set of
    :mod:`manip.spatial` (angles in the order applied)."""
    seq = sp.angle_set(seq)
    a = _checks.array(angles, (3,), "angles")
    axes = [{"x": 0, "y": 1, "z": 2}[c] for c in seq.lower()]
    E = np.zeros((3, 3))
    rot = {"x": sp.rotx, "y": sp.roty, "z": sp.rotz}
    if seq.isupper():  # R = R_a0(t0) R_a1(t1) R_a2(t2): moving axes
        R = np.eye(3)
        for k in range(3):
            E[:, k] = R[:, axes[k]]
            R = R @ rot[seq[k].lower()](a[k])
    else:  # R = R_a2(t2) R_a1(t1) R_a0(t0): fixed axes, each rotated by the later rotations
        R = np.eye(3)
        for k in (2, 1, 0):
            E[:, k] = R[:, axes[k]]
            R = R @ rot[seq[k]](a[k])
    return E


def analytic_jacobian(robot: Robot, q: ArrayLike, seq: str = "ZYX", frame: str | None = None) -> np.ndarray:
    """Analytic Jacobian [6 x nv]: rates of the frame's position and of its ``seq`` angles.

    J_a = blockdiag(I, E^-1) J, with J the geometric (world) Jacobian and E the angle-rate matrix
    (omega = E d(angles)/dt). For a position-only robot the top rows are the notes' Jacobian by
    partial derivatives (chapter 5, the spherical RRP example).

    Raises:
        ManipError: at a degenerate orientation of ``seq`` (E singular: the angle rates are unbounded).
    """
    T = robot.fk(q, frame)
    angles = rot_to_euler(T[:3, :3], seq, on_degenerate="ignore")
    E = euler_rate_matrix(seq, angles)
    if abs(np.linalg.det(E)) < 1e-9:
        raise GimbalLock(f"analytic_jacobian: the {seq!r} angles are degenerate at this pose (gimbal lock)")
    J = robot.jacobian(q, frame)
    out = J.copy()
    out[3:] = np.linalg.solve(E, J[3:])
    return out


def jacobian_derivative(
    robot: Robot, q: ArrayLike, v: ArrayLike, frame: str | None = None, reference: str = "world"
) -> np.ndarray:
    """Time derivative dJ/dt [6 x nv] of :meth:`Robot.jacobian` along the joint velocity ``v``
    (Pinocchio's ``computeJointJacobiansTimeVariation``)."""
    rf = REFERENCES.get(reference)
    if rf is None:
        raise OptionError("reference", reference, REFERENCES)
    q, v = robot.check_q(q), robot.check_v(v)
    fid = robot.frame_id(frame)
    pin.computeJointJacobiansTimeVariation(robot.model, robot.data, q, v)
    pin.updateFramePlacements(robot.model, robot.data)
    dJ = pin.getFrameJacobianTimeVariation(robot.model, robot.data, fid, rf)
    return dJ.reshape(6, robot.nv)


def static_torques(
    robot: Robot, q: ArrayLike, wrench: ArrayLike, frame: str | None = None, reference: str = "world"
) -> np.ndarray:
    """Joint torques/forces [nv; N m or N] that balance a wrench at a frame: tau = J^T F (notes, ch. 5).

    Args:
        wrench: [fx fy fz mx my mz] in N and N m, applied at the frame's origin, in world axes
            (``reference="world"``) or the frame's axes (``"local"``); a 3-vector is a pure force.

    Example (notes, chapter 5: l1 = l2 = 1 m, theta = (0, 60 deg), F = [0, 1] N -> tau = [1.5, 0.5]):
        >>> from manip import Robot
        >>> arm = Robot.load("planar2")
        >>> static_torques(arm, np.radians([0, 60]), [0, 1, 0]).round(6) + 0.0
        array([1.5, 0.5])
    """
    w = np.asarray(wrench, dtype=float)
    if w.shape == (3,):
        w = np.concatenate([w, np.zeros(3)])
    w = _checks.array(w, (6,), "wrench")
    return robot.jacobian(q, frame, reference).T @ w


def resolved_rate(
    robot: Robot,
    q: ArrayLike,
    twist: ArrayLike,
    frame: str | None = None,
    task: Iterable[int] | str | None = None,
    damping: float = 0.05,
    threshold: float = 0.05,
    *,
    rows: Any = None,
) -> np.ndarray:
    """Joint rates [nv] for a task twist (the notes' resolved motion rate control): qd = J^+ xd.

    Far from singularities this is the exact (minimum-norm) solution of J qd = xd. When the smallest
    singular value s of the task Jacobian drops below ``threshold``, the damped least-squares form
    J^T (J J^T + lam^2 I)^-1 xd is used with lam^2 = damping^2 (1 - (s / threshold)^2), so the rates
    stay bounded at and near singularities (Nakamura & Hanafusa 1986).

    Args:
        twist: task velocity for the ``task`` rows of [vx vy vz wx wy wz] (world axes; default all six).
        damping [rad/s-ish, >= 0], threshold [> 0]: the damped least-squares terms above.
    """
    damping = _checks.positive(damping, "damping", allow_zero=True)
    threshold = _checks.positive(threshold, "threshold")
    idx = legacy_task(rows, "rows") if rows is not None else task_rows(task)
    J = robot.jacobian(q, frame)[idx]
    xd = _checks.array(twist, (len(idx),), "twist")
    s = np.linalg.svd(J, compute_uv=False)
    smin = s[-1] if J.shape[0] <= J.shape[1] else 0.0
    lam2 = damping**2 * (1.0 - (smin / threshold) ** 2) if smin < threshold else 0.0
    A = J @ J.T + lam2 * np.eye(len(idx))
    return J.T @ np.linalg.lstsq(A, xd, rcond=None)[0] if lam2 == 0.0 else J.T @ np.linalg.solve(A, xd)


__all__ = [
    "manipulability",
    "manipulability_batch",
    "condition_number",
    "singular_directions",
    "is_singular",
    "euler_rate_matrix",
    "analytic_jacobian",
    "jacobian_derivative",
    "static_torques",
    "resolved_rate",
    "task_rows",
    "legacy_task",
    "TASKS",
]
