"""Time-optimal retiming that keeps a planned path collision-free (course notes, chapter 7).

toppra retimes a smooth curve through the waypoints (:func:`manip.trajectory.time_optimal`), and a
smooth curve through the corners of a collision-free polyline leaves the polyline: near a corner it
cuts inside (or swings outside), and can pass through the obstacle that the corner went around. So
the timed trajectory is checked densely (at the scene's resolution in joint space, not only at the
waypoints) and certified free between its samples (:mod:`manip.planning.certify`, at steps derived
from the robot's geometry, whatever the resolution); where it collides or leaves the joint limits,
points of every straight segment are added near its ends (:func:`tight`), so that the curve hugs the
polyline, closer at each round; each such curve is checked densely before toppra times it (a curve
that collides is not timed), and the timed trajectory is checked and certified as the first one. After
:data:`MAX_REPAIRS` such rounds the path is retimed segment by segment (rest at each waypoint): that
motion is the checked polyline itself.
"""

from __future__ import annotations

import math
import time
import weakref
from typing import TYPE_CHECKING, Any

import numpy as np

from .._util import checks as _checks
from .._util.types import ArrayLike
from ..collision.scene import PathHit, check_resolution, segment_steps
from ..errors import ArgumentTypeError, ManipError, OptionError
from ..limits import LIMIT_SLACK, MAX_PATH_CHECKS, check_count
from ..trajectory import Trajectory, time_optimal
from ..trajectory.timeopt import BatchDynamics, spline_path
from .certify import certify, certify_path, speed_bounds, sphere_bounds

if TYPE_CHECKING:
    from ..collision import Scene
    from ..robot.robot import Robot

MAX_REPAIRS = 6
#: toppra's grid sized by the path (:func:`grid_size`): a point per GRID_STEP [rad or m] of its
#: joint-space length, GRID_PER_PIECE more per spline piece (between two of its points), at least
#: GRID_MIN and at most ``gridpoints``. Measured on the benchmark's 40 Panda paths (2026-12-18), the
#: curve through :func:`tight`'s points on this grid: trajectories 7 % shorter in time (median) than
#: the curve through the waypoints alone (which collided on 5 of them) on 4 more points per piece, on
#: a grid of about the same size (70 points). A coarser grid (0.25 rad) let a Puma's torque peak 8e-4
#: over its limit between the samples of the check (9 a piece) at the sharper corners of such a curve
GRID_STEP = 0.125
GRID_PER_PIECE = 1
GRID_MIN = 20
#: [rad or m] the distance from each waypoint of the first points :func:`tight` adds to the path
#: retimed first; each repair halves it (the curve closer to the checked polyline)
TIGHT_DISTANCE = 0.4


def retime(
    robot: Robot,
    scene: Scene,
    W: np.ndarray,
    resolution: float,
    torque: bool = True,
    acc: ArrayLike | None = None,
    gridpoints: int = 200,
    certified: bool = True,
    checker: str = "spheres",
) -> tuple[Trajectory, dict[str, Any]]:
    """A time-optimal trajectory along the waypoints W [m x nq] whose dense re-check is free and
    which :func:`~manip.planning.certify.certify` proves free between its samples.

    Args:
        W: the checked waypoints [m x nq]; resolution: the dense check's step [rad or m, in (0,
            :data:`~manip.limits.MAX_RESOLUTION`]].
        torque, acc: as :func:`~manip.trajectory.time_optimal` takes them; gridpoints: the most
            gridpoints toppra is given (the grid is sized by the path, :func:`grid_size`).
        certified: certify each free trajectory (False: the dense check only, for a stand-in scene
            without collision geometry; :func:`~manip.planning.plan` always certifies).
        checker: ``"spheres"``: the dense check and the certificates ask the scene's sphere checker
            first (:meth:`~manip.collision.Scene.sphere_checker`, conservative: sphere-free is
            mesh-free, a sphere clearance is at most the meshes'), and coal only where the spheres are
            not clear (the verdict is the same: a collision or a too-close pass is coal's); where the
            scene has no sphere checker, or with ``"meshes"``, coal alone, as before.

    Returns:
        (trajectory, info) with info = {"repairs": rounds of inserted points, "segmentwise": bool,
        "dense_checks": configurations checked densely, "certify_checks": checks of the certificates,
        "certificate": the returned trajectory's :class:`~manip.planning.certify.Certificate` (None if
        not certified: its dense check failed, or ``certified=False``), "hit": None, or the PathHit of
        the returned trajectory (possible only after the segment-by-segment retiming, whose polyline
        is the checked path, or when the certificate fails without a configuration to repair), and
        "path_certificate" when the certificate found a collision: the polyline W's own certificate (a
        collision of W itself ends the repairs), "certify_s": seconds of the dense checks and the
        certificates (part of the call's time), "toppra_s": seconds of toppra's retimings, "gridpoints":
        the last toppra grid's size, "checker": "spheres" or "meshes" (what the checks asked first),
        "setup_s": seconds of the sphere checker's first use (its build, numba's compilation), apart:
        a caller timing the call subtracts them}.

    Raises:
        ArgumentError: a resolution out of range.  Infeasible: toppra found no timing under the
        limits.  SizeLimitError: a dense check of more than :data:`~manip.limits.MAX_PATH_CHECKS` samples.
    """
    check_resolution(resolution)
    if not isinstance(checker, str) or checker not in CHECKERS:
        raise OptionError("checker", checker, CHECKERS)
    W = np.array(W, dtype=float)
    path = W
    spheres, setup_s = _warm(scene, robot) if checker == "spheres" else (None, 0.0)
    info: dict[str, Any] = {
        "repairs": 0,
        "segmentwise": False,
        "dense_checks": 0,
        "certify_checks": 0,
        "certificate": None,
        "hit": None,
        "certify_s": 0.0,
        "toppra_s": 0.0,
        "checker": "meshes" if spheres is None else "spheres",
        "spheres": spheres,
        "setup_s": setup_s,
    }
    if np.abs(path - path[0]).max() == 0:  # a zero-length plan (start = goal): held, checked as any other
        traj = hold(path[0])
        _check(robot, scene, traj, resolution, certified, info)
        return traj, info
    for level in range(MAX_REPAIRS + 1):
        path = tight(W, TIGHT_DISTANCE * 0.5**level)
        if level:  # a repair: the curve closer to the polyline, checked before it is timed
            if _curve_hit(robot, scene, path, resolution, info) is not None:
                info["repairs"] += 1  # the curve itself collides: a tighter one, toppra not run on this
                continue
        traj = _timed(info, robot, path, torque, acc, grid_size(path, gridpoints))
        hit = _check(robot, scene, traj, resolution, certified, info)
        if hit is None:  # free (or a certificate failed with nothing a repair could move)
            return traj, info
        if certified and _path_collides(scene, W, info, hit):  # no repair can help: the polyline collides
            return traj, info
        info["repairs"] += 1
    info["segmentwise"] = True
    parts = [
        _timed(info, robot, W[k : k + 2], torque, acc, grid_size(W[k : k + 2], gridpoints))
        for k in range(len(W) - 1)
        if np.abs(W[k + 1] - W[k]).max() > 0
    ]
    traj = Trajectory.concatenate(parts)
    _check(robot, scene, traj, resolution, certified, info)
    return traj, info


CHECKERS = ("spheres", "meshes")  #: what :func:`retime`'s checks ask first


def sphere_checker(scene):
    """The scene's sphere checker (:meth:`~manip.collision.Scene.sphere_checker`), or None where it
    has none or cannot build one (a stand-in scene, a robot without collision geometry, an obstacle
    the spheres cannot express): the checks then ask coal alone."""
    make = getattr(scene, "sphere_checker", None)
    if make is None:
        return None
    try:
        return make()
    except ManipError:
        return None


_WARMED: weakref.WeakSet = weakref.WeakSet()  # the sphere checkers whose first use was timed apart


def _warm(scene, robot) -> tuple[Any, float]:
    """(the scene's sphere checker or None, the seconds of its first use: building it (the sphere fit
    or its cache) and the first batch calls (numba's compilation or its on-disk cache); 0.0 for a
    checker used before). The first use is reported apart (info["setup_s"]), never as retiming."""
    t0 = time.perf_counter()
    spheres = sphere_checker(scene)
    if spheres is None or spheres in _WARMED:
        return spheres, 0.0
    q = np.asarray(robot.home() if hasattr(robot, "home") else robot.neutral(), dtype=float)[None, :]
    spheres.free_batch(q)
    spheres.clearance_batch(q)
    if hasattr(spheres, "pair_clearance_batch"):
        spheres.pair_clearance_batch(q)
    _WARMED.add(spheres)
    return spheres, time.perf_counter() - t0


def _timed(info: dict, robot, path: np.ndarray, torque: bool, acc, gridpoints: int) -> Trajectory:
    """time_optimal of ``path`` on ``gridpoints``, its seconds added to info["toppra_s"]."""
    t0 = time.perf_counter()
    try:
        return time_optimal(robot, path, torque=torque, acc=acc, gridpoints=gridpoints)
    finally:
        info["toppra_s"] += time.perf_counter() - t0
        info["gridpoints"] = gridpoints


def grid_size(W: np.ndarray, gridpoints: int) -> int:
    """toppra's gridpoints for the waypoints W [m x nq]: ceil(length / :data:`GRID_STEP`) +
    :data:`GRID_PER_PIECE` (m - 1), in [:data:`GRID_MIN`, ``gridpoints``] (the path's breakpoints are
    added to them by :func:`~manip.trajectory.time_optimal`)."""
    length = float(np.linalg.norm(np.diff(W, axis=0), axis=1).sum())
    wanted = math.ceil(length / GRID_STEP) + GRID_PER_PIECE * (len(W) - 1)
    return min(max(wanted, GRID_MIN), _checks.integer(gridpoints, "gridpoints", 2, 100_000))


#: [s] the duration of a zero-length plan's trajectory (:func:`hold`): one period of a 1 kHz controller
#: (a Trajectory holds its end points outside [0, duration] anyway)
HOLD_DURATION = 1e-3


def hold(q: np.ndarray) -> Trajectory:
    """The constant trajectory at ``q`` [nq] over :data:`HOLD_DURATION`: zero velocity and acceleration."""
    coeffs = np.asarray(q, dtype=float)[None, None, :]
    return Trajectory(np.array([0.0, HOLD_DURATION]), coeffs, name="hold")


def _path_collides(scene, W: np.ndarray, info: dict, hit: PathHit) -> bool:
    """After a collision (of the dense check, or one only the certificate found; not a joint limit nor a
    pass too close to certify): is it the polyline W's own (found between the samples of the search's
    checks)? Certified once (info["path_certificate"])."""
    cert = info["certificate"]
    collided = cert.collides if cert is not None and cert.hit is hit else hit.pairs != [("joint limits", "")]
    if not collided:
        return False
    if "path_certificate" not in info:
        t0 = time.perf_counter()
        path_cert = certify_path(scene, W, info.get("spheres"))
        info["certify_s"] += time.perf_counter() - t0
        info["certify_checks"] += path_cert.checks
        info["path_certificate"] = path_cert
    return bool(info["path_certificate"].collides)


def _check(robot, scene, traj, resolution: float, certified: bool, info: dict) -> PathHit | None:
    """The dense check of ``traj`` and (if it is free) its certificate: the first hit or None (also
    None for a certificate failed without a configuration, e.g. over its budget), counted into info
    (their seconds into info["certify_s"]); the sphere checker info["spheres"] asked first if any.

    The certificate runs first when the dense samples are within the joint limits: a certified
    trajectory is free at every instant (:mod:`manip.planning.certify`), its dense samples among them,
    so their collision check would find nothing and is not made (the samples count as checked: the
    joint limits by the one test, or by :func:`_inside_limits` for every instant, collisions by the
    certificate). Only when the certificate fails is the dense check made, and its hit (the first
    colliding sample) wins over the certificate's, exactly as when it came first; with a sample
    outside the limits the dense check comes first, as before."""
    t0 = time.perf_counter()
    spheres = info.get("spheres")
    t = _dense_times(robot, scene, traj, resolution)
    Q = None if certified and _inside_limits(robot, traj) else traj.positions(t)
    info["certificate"] = cert = None
    if certified and (Q is None or bool(robot.within_limits(Q).all())):
        cert = certify(scene, traj, **sphere_bounds(spheres))  # the sphere clearances first, if any
        info["certify_checks"] += cert.checks
    if cert is not None and cert.certified:
        hit, n = None, len(t)
        info["certificate"] = cert
    else:
        Q = traj.positions(t) if Q is None else Q
        hit, n = _samples_hit(robot, scene, Q, resolution, spheres)
        if hit is None and cert is not None:  # (certified with a sample outside the limits: a hit)
            info["certificate"] = cert
            hit = cert.hit
    info["dense_checks"] += n
    info["hit"] = hit
    info["certify_s"] += time.perf_counter() - t0
    return hit


def dense_check(
    robot: Robot, scene: Scene, traj: Trajectory, resolution: float, spheres: Any = None
) -> tuple[Any, int]:
    """(first PathHit or None, configurations checked) of ``traj`` sampled so that consecutive samples
    are at most ``resolution`` apart in every joint; a sample outside the joint limits
    (:meth:`~manip.robot.Robot.within_limits`, the one test) is a hit too. ``spheres``: a sphere
    checker (:class:`~manip.collision.fast.SphereChecker`) that clears the samples first, in one
    batch; coal checks only the others (the same verdict: sphere-free is mesh-free).

    Raises:
        ArgumentError: a resolution that is not > 0.  SizeLimitError (naming ``resolution``): more than
        :data:`~manip.limits.MAX_PATH_CHECKS` samples.
    """
    Q = traj.positions(_dense_times(robot, scene, traj, resolution))
    return _samples_hit(robot, scene, Q, check_resolution(resolution), spheres)


def _dense_times(robot: Robot, scene: Scene, traj: Trajectory, resolution: float) -> np.ndarray:
    """The times [n] of :func:`dense_check`'s samples: evenly spaced, consecutive samples at most
    ``resolution`` apart in every joint (the retimed |qd| within the velocity limits); the arguments
    checked as :func:`dense_check` documents."""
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
    return np.linspace(0.0, traj.duration, max(2, math.ceil(steps) + 1))


def _inside_limits(robot: Robot, traj: Trajectory) -> bool:
    """True if every instant of ``traj`` is provably inside the position limits (each widened by
    LIMIT_SLACK, as :meth:`~manip.robot.Robot.within_limits`), so every dense sample is: on each piece
    |q_j(tau) - c_0j| <= sum_p |c_pj| h^p for tau in [0, h] (h the piece's width), with 1e-9 of room
    for rounding. False says nothing (the samples are then tested one by one)."""
    c, h = traj.coeffs, np.diff(traj.breaks)
    if not np.isfinite(c).all():
        return False
    powers = h[:, None] ** np.arange(1, c.shape[1])[None, :]  # [K x d]
    spread = np.einsum("kp,kpj->kj", powers, np.abs(c[:, 1:, :])) + 1e-9
    model = robot.model
    lo, hi = model.lowerPositionLimit - LIMIT_SLACK, model.upperPositionLimit + LIMIT_SLACK
    return bool(((c[:, 0, :] - spread >= lo) & (c[:, 0, :] + spread <= hi)).all())


def _samples_hit(robot, scene, Q: np.ndarray, resolution: float, spheres: Any) -> tuple[Any, int]:
    """:func:`dense_check` of the samples Q [n x nq] (their segments at ``resolution`` where they are
    farther apart): (first PathHit or None, configurations checked)."""
    out = np.flatnonzero(~robot.within_limits(Q))
    before = getattr(scene, "checks", 0)
    if spheres is not None and (segment_steps(Q, resolution) == 1).all():  # the samples are the whole check
        hit, checked = _first_sample_hit(scene, Q, spheres.free_batch(Q)), len(Q)
    else:
        hit, checked = scene.first_collision(Q, resolution), 0
    if out.size and (hit is None or out[0] <= hit.segment):
        k = int(out[0])
        hit = PathHit(max(k - 1, 0), 1.0, Q[k].copy(), [("joint limits", "")])
    return hit, checked + getattr(scene, "checks", 0) - before


def _first_sample_hit(scene: Scene, Q: np.ndarray, free: np.ndarray) -> PathHit | None:
    """The PathHit of the first sample of Q [n x nq] that collides on the meshes (coal), checking only
    those the spheres do not clear (``free`` [n]); as :meth:`~manip.collision.Scene.first_collision`
    reports it (Q[0]: segment 0 at s = 0; Q[k]: segment k - 1 at s = 1), or None."""
    for k in np.flatnonzero(~np.asarray(free, dtype=bool)).tolist():
        if scene.in_collision(Q[k]):
            q = Q[k].copy()
            return PathHit(max(k - 1, 0), 1.0 if k else 0.0, q, scene.collisions(q))
    return None


def tight(W: np.ndarray, d: float) -> np.ndarray:
    """The waypoints W [m x nq] with points of each segment added at the distances d, 3 d, 7 d, ...
    [joint-space norm] from both its ends, up to its middle (a segment shorter than 2 d gets none):
    along a segment the knots' spacing grows by 2 at most from one to the next, so the chord-length
    spline through them cannot swing out on a long piece next to a short one; it stayed within 1.2 d
    of the polyline on 300 random 7-joint paths. The curve retimed first (d = :data:`TIGHT_DISTANCE`)
    and the repairs' (d halved at each round)."""
    W = np.asarray(W, dtype=float)
    parts = [W[:1]]
    for k in range(len(W) - 1):
        a, b = W[k], W[k + 1]
        length = math.sqrt(float(np.dot(b - a, b - a)))
        offsets, x, step = [], d, d
        while x < 0.5 * length:
            offsets.append(x / length)
            step *= 2.0
            x += step
        f = np.array(offsets + [1.0 - o for o in reversed(offsets)])  # increasing: all < 1/2, then > 1/2
        parts += [a + f[:, None] * (b - a), W[k + 1 : k + 2]]
    return np.concatenate(parts)


def _curve_hit(robot, scene, pts: np.ndarray, resolution: float, info: dict) -> PathHit | None:
    """The first hit of the geometric curve toppra would time for the waypoints ``pts``
    (:func:`~manip.trajectory.timeopt.spline_path`), sampled so that consecutive samples are at
    most ``resolution`` apart in every joint (by :func:`~manip.planning.certify.speed_bounds` of
    the curve): the dense check of any timing of it, before one is computed (the timed trajectory
    is checked and certified again, as always). Counted in info like :func:`_check`."""
    t0 = time.perf_counter()
    curve = spline_path(pts, len(pts[0]))
    _, S = speed_bounds(curve)
    steps = float(S.max()) * curve.duration / resolution
    check_count("resolution", resolution, steps + 1, MAX_PATH_CHECKS, "samples of a repaired curve")
    Q = curve(np.linspace(0.0, curve.duration, max(2, math.ceil(steps) + 1)))[0]
    hit, n = _samples_hit(robot, scene, Q, resolution, info.get("spheres"))
    info["dense_checks"] += n
    info["certify_s"] += time.perf_counter() - t0
    return hit


__all__ = [
    "retime",
    "BatchDynamics",
    "dense_check",
    "check_resolution",
    "grid_size",
    "tight",
    "sphere_checker",
    "MAX_REPAIRS",
    "CHECKERS",
]
