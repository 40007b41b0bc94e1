"""Time-optimal retiming that keeps a planned path collision-free (course notes, chapter 7).

toppra retimes a smooth curve through the waypoints (:func:`manip.trajectory.time_optimal`), and a
smooth curve through the corners of a collision-free polyline leaves the polyline: near a corner it
cuts inside (or swings outside), and can pass through the obstacle that the corner went around. So
the timed trajectory is checked densely (at the scene's resolution in joint space, not only at the
waypoints) and certified free between its samples (:mod:`manip.planning.certify`, at steps derived
from the robot's geometry, whatever the resolution); where it collides or leaves the joint limits,
points of the straight segments next to the nearest corner are inserted, so that the curve hugs the
polyline there, and the path is retimed. After
:data:`MAX_REPAIRS` such rounds the path is retimed segment by segment (rest at each waypoint): that
motion is the checked polyline itself.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from .._util import checks as _checks
from .._util.types import ArrayLike
from ..collision.scene import PathHit, check_resolution
from ..errors import ArgumentTypeError
from ..limits import MAX_PATH_CHECKS, check_count
from ..trajectory import Trajectory, time_optimal
from .certify import certify, certify_path

if TYPE_CHECKING:
    from ..collision import Scene
    from ..robot.robot import Robot

MAX_REPAIRS = 6
HUG = (0.05, 0.2, 0.5, 0.8, 0.95)  # fractions of a segment inserted next to a corner, one more each round


def retime(
    robot: Robot,
    scene: Scene,
    W: np.ndarray,
    resolution: float,
    torque: bool = True,
    acc: ArrayLike | None = None,
    gridpoints: int = 200,
    certified: bool = True,
) -> tuple[Trajectory, dict[str, Any]]:
    """A time-optimal trajectory along the waypoints W [m x nq] whose dense re-check is free and
    which :func:`~manip.planning.certify.certify` proves free between its samples.

    Args:
        W: the checked waypoints [m x nq]; resolution: the dense check's step [rad or m, in (0,
            :data:`~manip.limits.MAX_RESOLUTION`]].
        torque, acc, gridpoints: as :func:`~manip.trajectory.time_optimal` takes them.
        certified: certify each free trajectory (False: the dense check only, for a stand-in scene
            without collision geometry; :func:`~manip.planning.plan` always certifies).

    Returns:
        (trajectory, info) with info = {"repairs": rounds of inserted points, "segmentwise": bool,
        "dense_checks": configurations checked densely, "certify_checks": checks of the certificates,
        "certificate": the returned trajectory's :class:`~manip.planning.certify.Certificate` (None if
        not certified: its dense check failed, or ``certified=False``), "hit": None, or the PathHit of
        the returned trajectory (possible only after the segment-by-segment retiming, whose polyline
        is the checked path, or when the certificate fails without a configuration to repair), and
        "path_certificate" when the certificate found a collision: the polyline W's own certificate (a
        collision of W itself ends the repairs)}.

    Raises:
        ArgumentError: a resolution out of range.  Infeasible: toppra found no timing under the
        limits.  SizeLimitError: a dense check of more than :data:`~manip.limits.MAX_PATH_CHECKS` samples.
    """
    check_resolution(resolution)
    path = np.array(W, dtype=float)
    info: dict[str, Any] = {
        "repairs": 0,
        "segmentwise": False,
        "dense_checks": 0,
        "certify_checks": 0,
        "certificate": None,
        "hit": None,
    }
    if np.abs(path - path[0]).max() == 0:  # a zero-length plan (start = goal): held, checked as any other
        traj = hold(path[0])
        _check(robot, scene, traj, resolution, certified, info)
        return traj, info
    inserted: dict[int, int] = {}
    for _ in range(MAX_REPAIRS + 1):
        traj = time_optimal(robot, path, torque=torque, acc=acc, gridpoints=gridpoints)
        hit = _check(robot, scene, traj, resolution, certified, info)
        if hit is None:  # free (or a certificate failed with nothing a repair could move)
            return traj, info
        if _path_collides(scene, W, info):  # no repair can help: the waypoints' polyline itself collides
            return traj, info
        info["repairs"] += 1
        path = _hug(path, W, hit.q, inserted)
    info["segmentwise"] = True
    parts = [
        time_optimal(robot, W[k : k + 2], torque=torque, acc=acc, gridpoints=max(50, gridpoints // 4))
        for k in range(len(W) - 1)
        if np.abs(W[k + 1] - W[k]).max() > 0
    ]
    traj = Trajectory.concatenate(parts)
    _check(robot, scene, traj, resolution, certified, info)
    return traj, info


#: [s] the duration of a zero-length plan's trajectory (:func:`hold`): one period of a 1 kHz controller
#: (a Trajectory holds its end points outside [0, duration] anyway)
HOLD_DURATION = 1e-3


def hold(q: np.ndarray) -> Trajectory:
    """The constant trajectory at ``q`` [nq] over :data:`HOLD_DURATION`: zero velocity and acceleration."""
    coeffs = np.asarray(q, dtype=float)[None, None, :]
    return Trajectory(np.array([0.0, HOLD_DURATION]), coeffs, name="hold")


def _path_collides(scene, W: np.ndarray, info: dict) -> bool:
    """After a collision that only the certificate found: is it the polyline W's own (found between the
    samples of the search's checks)? Certified once (info["path_certificate"])."""
    cert = info["certificate"]
    if cert is None or not cert.collides:
        return False
    if "path_certificate" not in info:
        path_cert = certify_path(scene, W)
        info["certify_checks"] += path_cert.checks
        info["path_certificate"] = path_cert
    return bool(info["path_certificate"].collides)


def _check(robot, scene, traj, resolution: float, certified: bool, info: dict) -> PathHit | None:
    """The dense check of ``traj``, then (if it is free) its certificate: the first hit or None (also
    None for a certificate failed without a configuration, e.g. over its budget), counted into info."""
    hit, n = dense_check(robot, scene, traj, resolution)
    info["dense_checks"] += n
    info["certificate"] = None
    if hit is None and certified:
        cert = certify(scene, traj)
        info["certify_checks"] += cert.checks
        info["certificate"] = cert
        hit = cert.hit
    info["hit"] = hit
    return hit


def dense_check(robot: Robot, scene: Scene, traj: Trajectory, resolution: float) -> tuple[Any, int]:
    """(first PathHit or None, configurations checked) of ``traj`` sampled so that consecutive samples
    are at most ``resolution`` apart in every joint; a sample outside the joint limits
    (:meth:`~manip.robot.Robot.within_limits`, the one test) is a hit too.

    Raises:
        ArgumentError: a resolution that is not > 0.  SizeLimitError (naming ``resolution``): more than
        :data:`~manip.limits.MAX_PATH_CHECKS` samples.
    """
    try:
        _checks.scene(scene, robot=robot, optional=False)
    except ArgumentTypeError:
        if not callable(getattr(scene, "first_collision", None)):  # a stand-in of retime(certified=False) passes
            raise
    _checks.instance(traj, Trajectory, "traj", "a Trajectory")
    resolution = check_resolution(resolution)
    vmax = float(np.max(np.abs(robot.velocity_limit))) * 1.01  # retimed |qd| <= the limits (1e-4 slack)
    steps = traj.duration * vmax / resolution
    check_count("resolution", resolution, steps + 1, MAX_PATH_CHECKS, f"samples of a {traj.duration:.3g} s trajectory")
    n = max(2, math.ceil(steps) + 1)
    t = np.linspace(0.0, traj.duration, n)
    Q = traj(t)[0]
    out = np.flatnonzero(~robot.within_limits(Q))
    before = getattr(scene, "checks", 0)
    hit = scene.first_collision(Q, resolution)
    if out.size and (hit is None or out[0] <= hit.segment):
        k = int(out[0])
        hit = PathHit(max(k - 1, 0), 1.0, Q[k].copy(), [("joint limits", "")])
    return hit, getattr(scene, "checks", 0) - before


def _hug(path: np.ndarray, W: np.ndarray, q_hit: np.ndarray, inserted: dict) -> np.ndarray:
    """The waypoints W with more points of the two segments at the corner nearest to q_hit."""
    corner = _nearest_corner(W, q_hit)
    inserted[corner] = inserted.get(corner, 0) + 1
    pts = [W[0]]
    for k in range(len(W) - 1):
        fractions = set()
        for c, rounds in inserted.items():
            f = HUG[: min(rounds, len(HUG))]
            if c == k + 1:  # the segment ends at that corner: points near its end
                fractions |= {1.0 - x for x in f} if rounds < len(HUG) else set(np.linspace(0, 1, 11)[1:-1])
            if c == k:  # it starts there
                fractions |= set(f) if rounds < len(HUG) else set(np.linspace(0, 1, 11)[1:-1])
        for s in sorted(fractions):
            pts.append(W[k] + s * (W[k + 1] - W[k]))
        pts.append(W[k + 1])
    return np.array(pts)


def _nearest_corner(W: np.ndarray, q: np.ndarray) -> int:
    """Index of the inner waypoint of W nearest to q (1 .. m-2), or the nearest end for two points."""
    if len(W) <= 2:
        return int(np.argmin(np.linalg.norm(W - q, axis=1)))
    d = np.linalg.norm(W[1:-1] - q, axis=1)
    return int(np.argmin(d)) + 1


__all__ = ["retime", "dense_check", "check_resolution", "MAX_REPAIRS"]
