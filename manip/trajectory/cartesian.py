"""Straight lines in task space, converted to joint space by IK (course notes, chapter 7: the
"geometric difficulties" -- an unreachable intermediate point, high joint rates near a singularity)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from .._util import checks as _checks
from .._util.types import ArrayLike, PoseLike
from ..errors import SingularPath, Unreachable  # defined there, exported here too
from ..ik import solve
from ..ik.targets import checked_pose
from ..limits import MAX_CARTESIAN_POSES
from .core import Trajectory
from .poly import quintic, via_points

if TYPE_CHECKING:
    from ..robot.robot import Robot


def cartesian_line(
    robot: Robot,
    T0: PoseLike,
    T1: PoseLike,
    duration: float,
    n: int = 50,
    frame: str | None = None,
    q0: ArrayLike | None = None,
    singular_tol: float = 1e-3,
) -> CartesianLine:
    """Move ``frame`` (default: the end effector) along the straight line from pose T0 to T1 [4x4].

    This ignores the scene: no collision check of the steps or between them, no joint-jump check. For
    a line checked against obstacles, with the fraction achieved and the reason it stopped, use
    :func:`manip.planning.cartesian` (the planning layer, above this one).

    The position follows the segment and the rotation the geodesic R0 exp(s log(R0^T R1)), with a
    rest-to-rest quintic time scaling s(t) over ``duration`` [s]. The n + 1 poses at equal times are
    solved by IK, each seeded with the previous solution (the first with ``q0``, or the IK's own
    seeds), and joined by a clamped cubic spline: a :class:`CartesianLine`, which keeps the knot times,
    poses and joint values (``knot_times`` [n + 1], ``knot_poses`` [n + 1 x 4 x 4], ``knot_q`` [n + 1 x nq]).

    Raises:
        ShapeError, NotARotation: T0 or T1 is no pose, or its rotation is farther from one than IK's
            rotation tolerance (1e-9; :mod:`manip.ik.targets`).
        Unreachable: naming the first pose that IK cannot reach (e.g. a line leaving the workspace).
        SingularPath: naming the first pose whose Jacobian's smallest singular value is below
            ``singular_tol`` (the joint rates would grow without bound).
    """
    T0, T1 = checked_pose(T0, "T0"), checked_pose(T1, "T1")  # IK targets: rotations to solve's rot_tol
    duration = _checks.scalar(duration, "duration")
    n = _checks.integer(n, "n", 1, MAX_CARTESIAN_POSES)  # each pose an IK solve: 10**6 ran past a minute
    scale = quintic([0.0], [1.0], duration)
    t = np.linspace(0.0, duration, n + 1)
    s = scale(t)[0][:, 0]
    dR = pin.log3(T0[:3, :3].T @ T1[:3, :3])
    poses = np.empty((n + 1, 4, 4))
    for k, sk in enumerate(s):
        poses[k] = np.eye(4)
        poses[k][:3, :3] = T0[:3, :3] @ pin.exp3(sk * dR)
        poses[k][:3, 3] = T0[:3, 3] + sk * (T1[:3, 3] - T0[:3, 3])
    Q = np.empty((n + 1, robot.nq))
    guess = q0  # the IK's initial guess: q0, then the previous knot's solution
    for k, T in enumerate(poses):
        res = solve(robot, T, q0=guess, frame=frame, restarts=0 if (guess is not None and k) else 30)
        if not res.success and guess is not None and k:
            res = solve(robot, T, frame=frame)  # lost the branch: try the IK's own seeds
        if not res.success:
            raise Unreachable(
                f"cartesian_line: pose {k} of {n} (s = {s[k]:.3f}, position {np.round(T[:3, 3], 4).tolist()} m) "
                f"is not reached: {res.reason}"
            )
        sigma = np.linalg.svd(robot.jacobian(res.q, frame), compute_uv=False)[-1]
        if sigma < singular_tol:
            raise SingularPath(
                f"cartesian_line: pose {k} of {n} (s = {s[k]:.3f}, position {np.round(T[:3, 3], 4).tolist()} m) "
                f"is at a singularity (smallest singular value {sigma:.2e} < {singular_tol:g})"
            )
        Q[k] = guess = res.q
    spline = via_points(Q, t, velocities="spline")
    return CartesianLine(spline.breaks, spline.coeffs, t, poses, Q)


class CartesianLine(Trajectory):
    """The joint trajectory of :func:`cartesian_line`, with its knots: ``knot_times`` [n + 1, s],
    ``knot_poses`` [n + 1 x 4 x 4, the poses on the line] and ``knot_q`` [n + 1 x nq, their IK
    solutions] (read-only)."""

    def __init__(
        self, breaks: ArrayLike, coeffs: ArrayLike, knot_times: ArrayLike, knot_poses: ArrayLike, knot_q: ArrayLike
    ):
        super().__init__(breaks, coeffs, name="cartesian line", _checked=True)
        self.knot_times, self.knot_poses, self.knot_q = (_read_only(x) for x in (knot_times, knot_poses, knot_q))


def _read_only(x: ArrayLike) -> np.ndarray:
    view = np.asarray(x, dtype=float).view()
    view.setflags(write=False)
    return view


__all__ = ["cartesian_line", "CartesianLine", "SingularPath"]
