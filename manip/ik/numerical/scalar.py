"""Numerical IK on Pinocchio: Levenberg-Marquardt with seeded restarts, verified results.

The error of the frame pose ``T`` against the target ``T*`` is taken in world axes,
e = [p - p*, log3(R R*^T)] [m, rad], with its exact Jacobian [I 0; 0 Jlog3] J (J the course's world
Jacobian). A step is dq = -J^T (J J^T + lam I)^-1 e with lam = ||e||^2 + 1e-12 (Sugihara's LM: damped
far from the target, Gauss-Newton close to it), then q is clipped to the joint limits. An attempt
that stalls or runs out of iterations restarts from another seed. Seeds (when no q0 is given) are
the configurations of a cached library of 4096 sampled poses nearest to the target (position, and
rotation angle weighted by 0.2 m), then random configurations (seeded).

``success`` is only ever True after an independent check: the returned q is inside the limits and
its FK reaches the target within ``tol`` [m] and ``rot_tol`` [rad] on the requested components, the
rotation error measured against the target's rotation as given (:mod:`manip.ik.targets`: a target
farther from a rotation than ``rot_tol`` is refused).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dposv

from ..._util import checks as _checks
from ..._util.types import ArrayLike, PoseLike
from ...errors import ArgumentError
from ...kinematics import legacy_task, task_rows
from ..targets import check_target, lm_rot_tol
from . import view as _view
from .limits import finite_bounds, full_turns, wrap_turns
from .options import IKOptions, resolve
from .seeds import N_SEEDS, nearest_seeds, seed_library

if TYPE_CHECKING:
    from ...collision import Scene
    from ...robot.robot import Robot

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
@_checks.read_only_arrays
class IKResult:
    """The outcome of :func:`solve`.

    Attributes:
        q: the best configuration found [nq] (inside the limits).
        success: True only if q reaches the target within the tolerances (verified by FK).
        position_error [m], rotation_error [rad]: of FK(q) against the target, on the masked
            components (rotation_error is the rotation angle when all rotation rows are used).
        iterations: total LM iterations over all attempts.  restarts: random restarts used.
        reason: "converged", or why not ("max iterations after 10 restarts: error 3.2e-2 m").
    """

    q: np.ndarray
    success: bool
    position_error: float
    rotation_error: float
    iterations: int
    reason: str
    restarts: int = 0


def _errors(rows: np.ndarray, e: np.ndarray) -> tuple[float, float]:
    """(position, rotation) error norms of the task's components of e [6]."""
    pos = [r for r in rows if r < 3]
    rot = [r for r in rows if r >= 3]
    return float(np.linalg.norm(e[pos])) if pos else 0.0, float(np.linalg.norm(e[rot])) if rot else 0.0


def verify(
    robot: Robot,
    q: ArrayLike,
    T: PoseLike,
    frame: str | None = None,
    task: Iterable[int] | str | None = None,
    *,
    mask: Any = None,
) -> tuple[float, float, bool]:
    """(position_error [m], rotation_error [rad], inside_limits) of configuration q against pose T on
    the ``task``'s components (as in :func:`solve`), computed by :meth:`Robot.fk` (independently of
    the solver; the rotation error against T's rotation as given, see :mod:`manip.ik.targets`).
    ``mask=`` is the deprecated spelling of ``task=`` (its "planar" was x, y)."""
    if mask is not None:
        one_of_task_or_mask(task)
        rows = legacy_task(mask, "mask")
    else:
        rows = task_rows(task)
    R_t, p_t, gap = check_target(T)
    return _verify(robot, robot.check_q(q), robot.frame_id(frame), R_t, p_t, np.array(rows), gap)


def one_of_task_or_mask(task: Any) -> None:
    """ArgumentError when ``task`` is given beside the deprecated ``mask``."""
    if task is not None:
        raise ArgumentError("ik: pass task= or the deprecated mask=, not both", argument="mask")


def _verify(robot, q, fid, R_t, p_t, rows, gap) -> tuple[float, float, bool]:
    """(position error, rotation error, inside the limits) of q: the rotation error against R_t plus
    the given rotation's distance ``gap`` from R_t (on a task holding a rotation)."""
    model, data = robot.model, robot.data
    pin.forwardKinematics(model, data, q)
    M = pin.updateFramePlacement(model, data, fid)
    dp = M.translation - p_t
    r = pin.log3(M.rotation.dot(R_t.T))
    if len(rows) == 6:  # rot is then the rotation angle
        pos, rot = math.sqrt(dp.dot(dp)), math.sqrt(r.dot(r)) + gap
    else:
        pos, rot = _errors(rows, np.concatenate((dp, r)))
        rot += gap if max(rows) >= 3 else 0.0
    return pos, rot, robot.within_limits(q)


STALL_PERIOD, STALL_RATIO = 2, 0.7  # an attempt ends when |e|^2 fell by less than 30% in 2 iterations
NEAR = 1e-8  # |e|^2 below this (|e| < 1e-4): close, let the attempt run to max_iter
DAMPING = 0.1  # lam = DAMPING * |e|^2 + 1e-12 (the three solvers: scalar, stacked numpy, compiled)


def _lm(model, data, fid, q, R_tT, p_t, rows, full, lo, hi, turns, tol, rot_tol, max_iter):
    """One Levenberg-Marquardt attempt from q: (q_end, error^2 at q_end, iterations, converged).

    Written for speed (about 10 us per iteration on a 6R arm): Pinocchio's calls take about 1.5 us,
    each numpy call a few tenths."""
    last = math.inf
    stop = 0.25 * min(tol, rot_tol) ** 2
    mid, half = 0.5 * (hi + lo), 0.5 * (hi - lo)
    e6 = np.empty(6)
    e_p, e_r = e6[:3], e6[3:]
    e = e6
    for k in range(max_iter):
        pin.computeJointJacobians(model, data, q)
        M = pin.updateFramePlacement(model, data, fid)
        R_err = M.rotation.dot(R_tT)
        np.subtract(M.translation, p_t, out=e_p)
        e_r[:] = pin.log3(R_err)
        if not full:
            e = e6[rows]
        err = e.dot(e)
        if err <= stop:  # then every component is within half its tolerance
            return q, err, k + 1, True
        if k % STALL_PERIOD == STALL_PERIOD - 1:  # stalled far from the target (see STALL_RATIO)
            if err > STALL_RATIO * last and err > NEAR:
                return q, err, k + 1, False
            last = err
        J = pin.getFrameJacobian(model, data, fid, LWA)
        if J.ndim == 1:  # eigenpy returns a 6 x 1 Jacobian (a one-joint robot) as a 1-D array
            J = J.reshape(6, 1)
        J[3:] = pin.Jlog3(R_err).dot(J[3:])
        if not full:
            J = J[rows]
        lam = DAMPING * err + 1e-12
        step = _step(J, e, lam)
        q_new = q - step
        if (np.abs(q_new - mid) > half).any():
            # joints on a limit that the step pushes outwards are frozen, and the step recomputed; a
            # full-turn joint is never blocked: it re-enters its limits a turn away (see full_turns)
            blocked = ((q <= lo) & (step > 0)) | ((q >= hi) & (step < 0))
            if turns is not None:
                blocked &= ~turns
            if blocked.any():
                J = J.copy()
                J[:, blocked] = 0.0
                q_new = q - _step(J, e, lam)
            if turns is not None:
                wrap_turns(q_new, turns, lo, hi)
            q_new = np.minimum(np.maximum(q_new, lo), hi)
        q = q_new
    return q, err, max_iter, False


def _step(J: np.ndarray, e: np.ndarray, lam: float) -> np.ndarray:
    """The LM step J^T (J J^T + lam I)^-1 e (Cholesky: J J^T + lam I is positive definite)."""
    Jt = J.T
    A = J.dot(Jt)
    A.ravel()[:: A.shape[0] + 1] += lam
    return Jt.dot(dposv(A, e)[1])


class _SceneOfView:
    """A scene seen from a ChainView: the view's configurations are checked as the robot's."""

    def __init__(self, scene, view, reference):
        self.scene, self.view, self.reference = scene, view, reference

    def in_collision(self, x) -> bool:
        return self.scene.in_collision(self.view.embed(np.asarray(x, dtype=float), self.reference))

    def in_collision_batch(self, X) -> np.ndarray:
        return np.array([self.in_collision(x) for x in X], dtype=bool)

    def sphere_checker(self) -> Any:
        """The scene's sphere checker seen from the view (only ``free_batch``), or None without one."""
        make = getattr(self.scene, "sphere_checker", None)
        return None if make is None else _CheckerOfView(make(), self.view, self.reference)


class _CheckerOfView:
    """A scene's sphere checker seen from a ChainView: the view's configurations checked as the robot's."""

    def __init__(self, checker, view, reference):
        self.checker, self.view, self.reference = checker, view, reference

    def free_batch(self, X) -> np.ndarray:
        return self.checker.free_batch(np.array([self.view.embed(x, self.reference) for x in X]))


def checked_scene(scene: Any, robot: Robot) -> Any:
    """The ``scene`` argument of solve and solve_batch: None, a Scene of ``robot`` (checks.scene), or
    the view's own wrapper, which :func:`through_view` hands to the solver on the view's robot."""
    return scene if isinstance(scene, _SceneOfView) else _checks.scene(scene, robot=robot)


def through_view(
    robot: Robot,
    solver: Any,
    T: PoseLike,
    q0: ArrayLike | None,
    frame: str | None,
    scene: Scene | None,
    options: IKOptions,
    **call: Any,
) -> Any:
    """``solver`` (solve or solve_batch) on the robot's ChainView for ``frame`` (see :mod:`.view`),
    its configurations embedded back into the robot's q; the other joints keep q0's values (or the
    neutral ones). ``call``: the solver's other arguments (seed, progress)."""
    v = _view.view(robot, frame)
    single = solver is solve
    if q0 is None:
        reference, x0 = None, None
    elif single or np.ndim(q0) == 1:
        reference = robot.check_q(q0, "q0")
        x0 = v.restrict(reference)
    else:
        Q0 = _checks.array(q0, (-1, robot.nq), "q0")
        reference, x0 = Q0[0], np.array([v.restrict(q) for q in Q0])
    sub_scene = None if scene is None else _SceneOfView(scene, v, reference)
    res = solver(v.robot, T, q0=x0, frame=None, scene=sub_scene, options=options, **call)
    if single:
        return replace(res, q=v.embed(res.q, reference))
    return replace(res, q=np.array([v.embed(x, reference) for x in res.q]).reshape(len(res.q), robot.nq))


def solve(
    robot: Robot,
    T: PoseLike,
    q0: ArrayLike | None = None,
    frame: str | None = None,
    task: Iterable[int] | str | None = None,
    tol: float = 1e-9,
    rot_tol: float = 1e-9,
    max_iter: int = 30,
    restarts: int = 30,
    seed: int | None = 0,
    scene: Scene | None = None,
    *,
    options: IKOptions | None = None,
    mask: Any = None,
) -> IKResult:
    """Joint values placing ``frame`` (default: the end effector) at the pose ``T`` [4x4, world].

    Args:
        q0: initial guess [nq] (default: the nearest poses of the seed library, see the module doc).
        task: the error components to hold, in the task vocabulary of :data:`manip.kinematics.TASKS`:
            None (all six), ``"position"``, ``"planar"`` (x, y, rot z), ``"planar-position"`` (x, y),
            ... or indices / six 0-1 flags over [x y z rx ry rz] (world axes), for robots with fewer
            than six joints or position-only targets.
        tol, rot_tol: verified position [m] and rotation [rad] tolerances.
        max_iter: iterations per attempt; restarts: further attempts after a failed one.
        seed: seed of the random restarts.
        scene: a :class:`~manip.collision.Scene`: a solution in collision (with an obstacle or
            itself) is no success, and the restarts go on (notes, chapter 4: "the presence of obstacles").
        options: an :class:`IKOptions` (task, tolerances, iterations, restarts) made once, instead of
            those keywords (which then keep their defaults).
        mask: the deprecated spelling of ``task`` (DeprecationWarning; its ``"planar"`` was x, y).

    Returns:
        IKResult; ``success`` is True only when verified (see the module doc) and, with a scene,
        collision-free.

    Example:
        >>> from manip import Robot
        >>> puma = Robot.load("puma560")
        >>> target = puma.fk([0.1, 0.7, -2.0, 0.3, 0.5, -0.2])
        >>> result = solve(puma, target)
        >>> result.success, result.position_error < 1e-9
        (True, True)
    """
    if mask is not None:  # the old spelling, with its own words
        one_of_task_or_mask(task)
        task = legacy_task(mask, "mask")
    opts = resolve(options, tol, rot_tol, max_iter, restarts, task)
    seed, scene = _checks.seed(seed), checked_scene(scene, robot)
    if _view.needed(robot):  # other joints, continuous joints, a free-flying base: solve on the chain alone
        return through_view(robot, solve, T, q0, frame, scene, opts, seed=seed)
    lo, hi = finite_bounds(robot)
    R_t, p_t, gap = check_target(T, rot_tol=opts.rot_tol if opts.uses_rotation else None)
    fid = robot.frame_id(frame)
    if q0 is not None:
        seeds, lib = [np.clip(robot.check_q(q0, "q0"), lo, hi)], None
    else:
        lib = seed_library(robot, frame)
        seeds = [lib[0][nearest_seeds(lib, R_t, p_t, 1, opts.uses_rotation)[0]]]  # the others only when needed
    return _search(robot, fid, (R_t, p_t, gap), seeds, lib, lo, hi, opts, seed, scene)


def _search(robot, fid, goal, seeds, lib, lo, hi, opts: IKOptions, seed, scene) -> IKResult:
    """solve's attempts within the bounds lo, hi: LM from each seed (the first given; the library's
    next nearest poses on the first restart, when there is a library), then from random
    configurations, until one is verified (and collision-free, with a scene) or the restarts run out.
    ``goal``: the checked target (R_t, p_t, gap)."""
    R_t, p_t, gap = goal
    wraps = full_turns(robot)
    turns = wraps if wraps.any() else None  # (most arms: no joint to wrap)
    tol, rot_tol, max_iter, restarts, rows = opts.tol, opts.rot_tol, opts.max_iter, opts.restarts, opts.rows
    aim = lm_rot_tol(rot_tol, gap)  # the LM's rotation tolerance: rot_tol less the target's gap
    full = len(rows) == 6
    R_tT = R_t.T.copy()
    rng = None  # made on the first random restart (it costs as much as an iteration)
    best_q, best_err, iterations, colliding = seeds[0], np.inf, 0, 0
    for attempt in range(restarts + 1):
        if attempt == 1 and lib is not None:
            seeds = list(lib[0][nearest_seeds(lib, R_t, p_t, N_SEEDS, opts.uses_rotation)])
        if attempt < len(seeds):
            q = seeds[attempt]
        else:
            rng = np.random.default_rng(seed) if rng is None else rng
            q = rng.uniform(lo, hi)
        q, err, its, converged = _lm(
            robot.model, robot.data, fid, q.copy(), R_tT, p_t, rows, full, lo, hi, turns, tol, aim, max_iter
        )
        iterations += its
        hit = False
        if converged or err <= min(tol, aim) ** 2:
            pos, rot, inside = _verify(robot, q, fid, R_t, p_t, rows, gap)
            if pos <= tol and rot <= rot_tol and inside:
                hit = scene is not None and scene.in_collision(q)
                if not hit:
                    return IKResult(q, True, pos, rot, iterations, "converged", attempt)
                colliding += 1
        if err < best_err and not hit:
            best_q, best_err = q, err
    return _best(robot, fid, goal, opts, scene, best_q, best_err, iterations, colliding)


def _best(robot, fid, goal, opts: IKOptions, scene, best_q, best_err, iterations, colliding) -> IKResult:
    """The IKResult after every attempt failed: the best configuration, verified once more, and why."""
    tol, rot_tol, restarts = opts.tol, opts.rot_tol, opts.restarts
    pos, rot, inside = _verify(robot, best_q, fid, goal[0], goal[1], opts.rows, goal[2])
    if pos <= tol and rot <= rot_tol and inside and (scene is None or not scene.in_collision(best_q)):
        return IKResult(best_q, True, pos, rot, iterations, "converged", restarts)
    if colliding and best_err == np.inf:
        reason = (
            f"no collision-free solution after {restarts} restarts ({iterations} iterations): the "
            f"{colliding} solutions found were all in collision"
        )
    else:
        reason = (
            f"no solution within tolerance after {restarts} restarts ({iterations} iterations): best "
            f"position error {pos:.2e} m, rotation error {rot:.2e} rad"
            + (f"; {colliding} solutions found were in collision" if colliding else "")
        )
    return IKResult(best_q, False, pos, rot, iterations, reason, restarts)


__all__ = ["IKResult", "solve", "verify", "seed_library", "nearest_seeds"]
