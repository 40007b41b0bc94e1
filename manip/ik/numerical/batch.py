"""Numerical IK for many targets at once: the LM of :mod:`manip.ik.numerical`, over a batch.

The targets are cut into chunks by one rule (:func:`manip.distributed.seeded_chunks`), solved here
or on a cluster's workers, and each chunk takes one of two paths, chosen by the whole batch's size
alone (the same targets always take the same one, whichever chunk they are in and wherever it runs):

- :data:`KERNEL_TARGETS` targets or more, on a chain of revolute and prismatic joints: the compiled
  kernel (:mod:`.kernel`, numba), one target at a time in machine code -- every first
  attempt from the nearest library pose, then, for the targets not yet solved, the next library
  poses and random restarts. About 1 us per target and iteration.
- otherwise, stacked numpy (:mod:`.stacked`): per iteration, every active target's frame
  pose and world-aligned Jacobian from one pass over the kinematic chain (:mod:`.chain`,
  built from the Pinocchio model and checked against it; Pinocchio per target for joints it does
  not model), and errors (log3), their Jacobians (Jlog3), the damped normal equations (a Cholesky
  written out over the targets), the joint limits and the restarts on [component x target] arrays;
  the last few targets go to the scalar solver. About 2.5 us per target and iteration, and no
  compilation.

Every result is verified by an FK independent of the solver: the kernel's by the chain's stacked
numpy FK (:meth:`.chain.Chain.poses`, all targets at once; the chain reproduces Pinocchio's FK to
1e-12 or is not used), the numpy path's (which solves on that chain) by Pinocchio's FK per target.
With a scene, the kernel's path checks the verified answers on the scene's sphere checker in batches,
on coal those the spheres do not clear, and runs the targets' further attempts for those in collision.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin
from tqdm import tqdm

from ..._util import checks as _checks
from ..._util.blas import single_threaded
from ..._util.types import ArrayLike
from ...distributed import runner as _parallel
from ...errors import ArgumentError, RobotError
from ...kinematics import legacy_task
from ..targets import as_poses, check_targets
from . import view as _view
from .cache import cache_of
from .chain import chain
from .limits import finite_bounds, full_turns
from .options import BatchProblem, IKOptions, resolve
from .scalar import DAMPING, NEAR, STALL_PERIOD, STALL_RATIO, checked_scene, one_of_task_or_mask, solve, through_view
from .seeds import N_SEEDS, GridLibrary, grid_library, nearest_seeds, seed_library
from .stacked import log3_batch, solve_stacked

if TYPE_CHECKING:
    from ...collision import Scene
    from ...robot.robot import Robot

KERNEL_TARGETS = 2000  # batches this large use the compiled kernel (numba loads once per process, ~1 s)
KERNEL_CHUNK = 2048  # targets per kernel call
#: targets per chunk of :func:`solve_batch` (here and on a cluster): about 0.5 s of work at 70,000
#: reachable targets/s (the compiled kernel), about 1.3 s for a reachability map's mix of reachable
#: and unreachable targets (the map also computes each solution's manipulability;
#: manip.distributed.CHUNK_SECONDS)
CHUNK_TARGETS = 32768
#: what ``scene.sphere_checker()`` raises for a robot the sphere checker cannot express (then coal alone)
SPHERELESS = (RobotError,)


@dataclass(frozen=True)
@_checks.read_only_arrays
class BatchIKResult:
    """The outcome of :func:`solve_batch`, one row per target.

    Attributes:
        q [N x nq], success [N] (verified, as for :class:`IKResult`), position_error [N, m],
        rotation_error [N, rad], iterations [N].
    """

    q: np.ndarray
    success: np.ndarray
    position_error: np.ndarray
    rotation_error: np.ndarray
    iterations: np.ndarray

    @property
    def success_rate(self) -> float:
        """The fraction of the targets solved, in [0, 1].

        Raises:
            ArgumentError: for an empty batch (0 targets), where it is undefined (not NaN, not a vacuous 1.0).
        """
        if not self.success.size:
            raise ArgumentError("BatchIKResult.success_rate: undefined for an empty batch (0 targets)", argument="Ts")
        return float(self.success.mean())


def solve_batch(
    robot: Robot,
    Ts: ArrayLike,
    q0: ArrayLike | None = None,
    frame: str | None = None,
    task: Iterable[int] | str | None = None,
    tol: float = 1e-9,
    rot_tol: float = 1e-9,
    max_iter: int = 30,
    restarts: int = 30,
    seed: int | None = 0,
    progress: bool | None = None,
    scene: Scene | None = None,
    client: Any = None,
    *,
    options: IKOptions | None = None,
    mask: Any = None,
    chunk_targets: int = CHUNK_TARGETS,
) -> BatchIKResult:
    """Solve IK for targets ``Ts`` [N x 4 x 4] (world poses of ``frame``); see :func:`~manip.ik.solve`
    (``task``, the tolerances, ``max_iter``, ``restarts``, ``seed``, ``options`` and the deprecated
    ``mask`` mean the same here; the targets are checked as there, :mod:`manip.ik.targets`).

    The targets are solved in chunks of ``chunk_targets`` by one rule
    (:func:`manip.distributed.seeded_chunks`: chunk k seeded with ``chunk_seed(seed, k)``), here one
    after the other or on a cluster's workers, each chunk by the path the whole batch's size chooses
    (see the module doc): the results are the same, bit for bit, wherever the chunks run.

    Args:
        q0: a common initial guess [nq], one per target [N x nq], or None (nearest library poses).
        progress: a tqdm progress bar (None: shown for N >= 2000 on a terminal).
        scene: a :class:`~manip.collision.Scene`: each solution is checked -- in batches of
            :data:`KERNEL_TARGETS` or more on the scene's sphere checker first (conservative: free there
            is free on the meshes) -- on the meshes (coal) where the spheres do not clear it; solutions
            in collision are solved again -- on the compiled kernel's path by the target's further
            attempts (``restarts`` in all, as without a scene), on the numpy path one by one
            (:func:`~manip.ik.solve` with the scene) -- and are no success if they stay so.
        client: a ``dask.distributed.Client``, a scheduler address or ``"local"``: the chunks run on the
            cluster's workers; None: here.
        chunk_targets: targets per chunk (default :data:`CHUNK_TARGETS`, about half a second of work).

    Returns:
        BatchIKResult with verified (and, with a scene, collision-free) ``success`` per target.
    """
    if mask is not None:  # the old spelling, with its own words
        one_of_task_or_mask(task)
        task = legacy_task(mask, "mask")
    opts = resolve(options, tol, rot_tol, max_iter, restarts, task)
    seed, scene = _checks.seed(seed, generator=False), checked_scene(scene, robot)
    client = _parallel.check_client(client)
    size = _checks.integer(chunk_targets, "chunk_targets", 1)
    check_targets(Ts, "Ts", opts.rot_tol if opts.uses_rotation else None)  # here, before any chunk runs
    Ts = as_poses(Ts, "Ts")[0]  # float64 [N x 4 x 4], to cut into chunks
    N = len(Ts)
    if q0 is not None:
        q0 = _checks.array(q0, (robot.nq,), "q0") if np.ndim(q0) == 1 else _checks.array(q0, (N, robot.nq), "q0")
    kernel = N >= KERNEL_TARGETS  # by the batch's size alone: every chunk takes the same path
    jobs = [
        (Ts[a:b], q0 if q0 is None or q0.ndim == 1 else q0[a:b], frame, opts, seed_k, kernel)
        for a, b, seed_k in _parallel.seeded_chunks(N, size, seed)
    ]
    if client is not None:
        parts = _parallel.run(
            _solve_chunk, jobs, client, desc="ik.solve_batch", progress=progress, objects=(robot, scene)
        )
    else:
        show = (N >= 2000) if progress is None else progress
        bar = tqdm(total=N, desc="ik.solve_batch", unit="target", disable=None if show else True, leave=False)
        with bar:
            parts = [_chunk(robot, scene, job, bar) for job in jobs]
    if not parts:
        empty = np.zeros(0)
        return BatchIKResult(
            np.zeros((0, robot.nq)), np.zeros(0, dtype=bool), empty, empty, np.zeros(0, dtype=np.int64)
        )
    return BatchIKResult(*(np.concatenate(x) for x in zip(*parts)))


def _solve_chunk(robot, scene, job) -> tuple[np.ndarray, ...]:
    """One chunk on a worker (the robot and scene rebuilt there once per thread), without a bar."""
    return _chunk(robot if scene is None else scene.robot, scene, job, None)


def _chunk(robot, scene, job, bar) -> tuple[np.ndarray, ...]:
    """One chunk of :func:`solve_batch`, here or on a worker: (q, success, position_error,
        rotation_error, iterations) of its targets. ``job``: (Ts, q0, frame, options, seed, kernel). BLAS
    runs on this thread alone meanwhile."""
    Ts, q0, frame, opts, seed, kernel = job
    with single_threaded():  # the seed ranking's products are small for BLAS threads (manip._util.blas)
        r = _here(robot, Ts, q0=q0, frame=frame, scene=scene, options=opts, seed=seed, bar=bar, kernel=kernel)
    return r.q, r.success, r.position_error, r.rotation_error, r.iterations


def _here(robot, Ts, q0=None, frame=None, scene=None, options=None, seed=0, bar=None, kernel=False) -> BatchIKResult:
    """The targets Ts of one chunk, here: by the compiled kernel when ``kernel`` and the chain has one,
    else by stacked numpy; then verified (and solved again where in collision, with a scene)."""
    opts = options
    if _view.needed(robot):  # see manip.ik.numerical.view
        return through_view(robot, _here, Ts, q0, frame, scene, opts, seed=seed, bar=bar, kernel=kernel)
    bar = tqdm(disable=True) if bar is None else bar
    lo, hi = finite_bounds(robot)
    R_t, p_t, gap = check_targets(Ts, "Ts", opts.rot_tol if opts.uses_rotation else None)
    fid = robot.frame_id(frame)
    stacked = _stacked_chain(robot, fid, lo, hi)
    grid = grid_library(robot, frame, stacked) if stacked is not None and kernel and q0 is None else None
    problem, Q = _problem(robot, frame, (R_t, p_t, gap), q0, lo, hi, opts, grid)
    run = None
    if stacked is not None and kernel:
        Q, total, run = _solve_compiled(stacked, Q, problem, seed, bar)
    else:
        Q, total = solve_stacked(robot, fid, stacked, Q, problem, seed, bar, frame)
    pos, rot, inside = _verify_all(robot, Q, fid, problem, opts.rows, None if run is None else stacked)
    result = BatchIKResult(Q, (pos <= opts.tol) & (rot <= opts.rot_tol) & inside, pos, rot, total)
    if scene is None:
        return result
    return _free_of_collisions(robot, result, Ts, problem, (frame, fid, seed), scene, run, kernel)


def _problem(robot, frame, goal, q0, lo, hi, opts, grid=None) -> tuple[BatchProblem, np.ndarray]:
    """The BatchProblem of checked targets ``goal`` (R_t, p_t, gap), and the first configurations Q
    [N x nq]: the nearest library pose of each target (from the kernel's library ``grid``, a
    :class:`.seeds.GridLibrary`, when given), or q0 (one for all, or one per target) clipped to the
    limits."""
    R_t, p_t, gap = goal
    N, nq = len(R_t), robot.nq
    if q0 is None and grid is not None:
        lib, n_seeds = grid, N_SEEDS
        Q = grid.Q[grid.nearest(R_t, p_t, 1, opts.uses_rotation)[:, 0]]
    elif q0 is None:
        lib = seed_library(robot, frame)
        Q = lib[0][nearest_seeds(lib, R_t, p_t, 1, opts.uses_rotation)[:, 0]].copy()  # the next seeds on restart
        n_seeds = N_SEEDS
    else:
        q0 = _checks.array(q0, (nq,), "q0") if np.ndim(q0) == 1 else _checks.array(q0, (N, nq), "q0")
        Q, lib, n_seeds = np.clip(np.broadcast_to(q0, (N, nq)), lo, hi), None, 1
    wraps = full_turns(robot)
    turns = wraps if wraps.any() else None  # (most arms: no joint to wrap)
    return BatchProblem(R_t, p_t, gap, lo, hi, turns, lib, n_seeds, opts), Q


def _free_of_collisions(robot, result: BatchIKResult, Ts, problem: BatchProblem, where, scene, run, spheres):
    """``result`` with each solution found in collision solved again: collision-free, or no success.
    On the kernel's path (``run``, a :class:`_Compiled`) by the target's further attempts in the
    kernel (:func:`_retry_compiled`: the same budget of ``restarts`` attempts per target as without a
    scene, every converged one verified and checked); on the numpy path, and for a kernel solution
    that failed the verification, by :func:`solve` with the scene (seed + i for target i, the target
    Ts[i] as given). ``where`` = (frame, its id, seed). With ``spheres`` (the batches of the kernel's
    size: the checker's first use in a process, ~1 s, would dwarf a small batch) the collision checks
    go to the scene's sphere checker first (:func:`_in_collision`); the answers are the same either way."""
    frame, fid, seed = where
    Q, success = result.q.copy(), result.success.copy()
    pos, rot, total = result.position_error.copy(), result.rotation_error.copy(), result.iterations.copy()
    again = np.flatnonzero(success)[_in_collision(scene, Q[success], spheres)]  # found, but in collision
    if run is not None and again.size:
        again = _retry_compiled(robot, run, fid, problem, scene, again, (Q, success, pos, rot, total), spheres)
    for i in again:  # solve again, one by one
        seed_i = None if seed is None else seed + int(i)
        res = solve(robot, Ts[i], frame=frame, options=problem.options, seed=seed_i, scene=scene)
        Q[i], success[i], pos[i], rot[i] = res.q, res.success, res.position_error, res.rotation_error
        total[i] += res.iterations
    return BatchIKResult(Q, success, pos, rot, total)


def _retry_compiled(robot, run, fid, problem: BatchProblem, scene, left, out, spheres) -> np.ndarray:
    """The targets ``left`` (solved, in collision) by their further attempts in the compiled kernel,
    round after round: each round runs every such target from the attempt after the one that
    converged to the next converged one, verifies it (:func:`_verify_all`) and checks it for
    collisions; a target out of attempts, or whose further attempts do not converge, is no success
    (:func:`solve` with the scene would spend another ``restarts`` attempts on it: tens of ms each,
    for targets it rarely solves). ``out`` = (Q, success, pos, rot, iterations), written in place.
    Returns the targets left for :func:`solve`: a converged attempt that failed the verification."""
    Q, success, pos, rot, total = out
    restarts, fallback = problem.options.restarts, []
    run.rank(left)
    while left.size:
        success[left] = False
        nxt = run.attempts[left] + 1
        left, nxt = left[nxt <= restarts], nxt[nxt <= restarts]  # the others: out of attempts
        run.attempt(left, nxt, restarts)  # each from the attempt after its last, in one pass
        Q[left], total[left] = run.Q[left], run.iterations[left]
        left = left[run.attempts[left] >= 0]  # the others: no further attempt converged
        p, r, inside = _verify_all(robot, Q[left], fid, _subset(problem, left), problem.options.rows, run.chain)
        pos[left], rot[left] = p, r
        ok = (p <= problem.options.tol) & (r <= problem.options.rot_tol) & inside
        fallback.append(left[~ok])
        left = left[ok]
        colliding = _in_collision(scene, Q[left], spheres)
        success[left[~colliding]] = True
        left = left[colliding]
    return np.sort(np.concatenate(fallback)) if fallback else np.zeros(0, dtype=np.int64)


def _subset(problem: BatchProblem, rows: np.ndarray) -> BatchProblem:
    """``problem`` for its targets ``rows`` alone."""
    return replace(problem, R_t=problem.R_t[rows], p_t=problem.p_t[rows], gap=problem.gap[rows])


def _in_collision(scene, Q, spheres: bool = True) -> np.ndarray:
    """[N] bool: Q's rows in collision with ``scene``, as :meth:`~manip.collision.Scene.in_collision_batch`
    finds them; the rows the scene's sphere checker calls free (conservative: free on the meshes too)
    are not checked on the meshes again, the others are (coal). The checker is the scene's own
    (``scene.sphere_checker()``: this layer does not import manip.collision); a scene without one, or
    whose robot the checker cannot express, is checked on the meshes alone."""
    out = np.zeros(len(Q), dtype=bool)
    if not len(Q):
        return out
    checker = _sphere_checker(scene) if spheres else None
    rest = np.arange(len(Q)) if checker is None else np.flatnonzero(~checker.free_batch(Q))
    if rest.size:
        out[rest] = scene.in_collision_batch(Q[rest])
    return out


def _sphere_checker(scene) -> Any:
    """The scene's sphere checker, or None when it has none for its robot."""
    make = getattr(scene, "sphere_checker", None)
    if make is None:
        return None
    try:
        return make()
    except SPHERELESS:
        return None


class _Compiled:
    """The compiled kernel's state for one chunk's targets (:func:`_solve_compiled`): the problem in
    the kernel's flat arrays, and per target Q, best |e|^2, iterations, attempts (the attempt that
    converged, -1: none), the random restarts' seeds and the library order."""

    def __init__(self, stacked, Q0, problem: BatchProblem, seed):
        R_t, p_t, lo, hi, turns, lib = problem.R_t, problem.p_t, problem.lo, problem.hi, problem.turns, problem.lib
        self.problem, self.chain = problem, stacked
        N, nq = Q0.shape
        self.Q0 = np.ascontiguousarray(Q0, dtype=float)
        self.Q, self.best = self.Q0.copy(), np.full(N, np.inf)
        self.iterations, self.attempts = np.zeros(N, dtype=np.int64), np.full(N, -1, dtype=np.int64)
        self.seeds = np.random.default_rng(seed).integers(0, 2**31, size=N)  # the random restarts of target i
        self.order = np.zeros((N, problem.n_seeds), dtype=np.int64)
        self.ranked = np.zeros(N, dtype=bool)  # the library ranked for target i (order[i])
        self.library = np.zeros((1, nq)) if lib is None else lib.Q
        lm = (STALL_PERIOD, float(STALL_RATIO), float(NEAR), float(DAMPING))  # the scalar solver's constants
        rows, max_iter = problem.options.rows, problem.options.max_iter
        no_turns = np.zeros(nq, dtype=bool)
        self.targets = (R_t, p_t)
        self.constants = (np.asarray(rows, dtype=np.int64), *stacked.arrays, lo, hi)
        self.constants += (no_turns if turns is None else turns, problem.stop, max_iter, lm)

    def rank(self, sub: np.ndarray) -> None:
        """The library ranked for the targets ``sub`` not ranked yet (as nearest_seeds does)."""
        lib = self.problem.lib
        assert lib is None or isinstance(lib, GridLibrary)  # the kernel's path ranks its own library
        sub = sub[~self.ranked[sub]]
        if lib is None or not sub.size:
            return
        R_t, p_t = self.targets
        ranked = lib.nearest(R_t[sub], p_t[sub], self.problem.n_seeds, self.problem.options.uses_rotation)
        self.order[sub, : ranked.shape[1]] = ranked
        self.ranked[sub] = True

    def attempt(self, sub: np.ndarray, first: int | np.ndarray, last: int) -> None:
        """Attempts first..last of the targets ``sub`` (``first``: one for all, or one per target; a
        converged attempt before forgotten), in chunks of KERNEL_CHUNK; the first converged attempt of
        each stops (Q keeps the least error's configuration of every attempt so far when none converges)."""
        self.attempts[sub] = -1
        R_t, p_t = self.targets
        first = np.ascontiguousarray(np.broadcast_to(np.asarray(first, dtype=np.int64), sub.shape))
        for a, b in _parallel.chunk_bounds(sub.size, KERNEL_CHUNK):
            s = sub[a:b]
            Q_s, best_s, it_s, at_s = self.Q[s], self.best[s], self.iterations[s], self.attempts[s]
            _kernel().solve_all(
                R_t[s], p_t[s], self.Q0[s], self.library, self.order[s], *self.constants,
                first[a:b], last, self.problem.n_seeds, self.seeds[s], Q_s, best_s, it_s, at_s,
            )  # fmt: skip
            self.Q[s], self.best[s], self.iterations[s], self.attempts[s] = Q_s, best_s, it_s, at_s


def _kernel():
    """manip.ik.numerical.kernel: numba, imported (and its machine code loaded) on the first large batch."""
    from . import kernel

    return kernel


def _solve_compiled(stacked, Q0, problem, seed, bar):
    """The same LM, one target at a time in the compiled kernel (:mod:`.kernel`), in chunks of
    KERNEL_CHUNK targets (the bar advances, and Ctrl-C is seen, between chunks): first every target's
    first attempt, then the library ranking (nearest_seeds) and the further attempts for those that
    did not converge. Returns (Q [N x nq], iterations [N], the :class:`_Compiled` state)."""
    run = _Compiled(stacked, Q0, problem, seed)
    N = len(Q0)
    for a, b in _parallel.chunk_bounds(N, KERNEL_CHUNK):
        run.attempt(np.arange(a, b), 0, 0)
        bar.update(int((run.attempts[a:b] >= 0).sum()))
    left = np.flatnonzero(run.attempts < 0)
    restarts = problem.options.restarts
    if restarts and left.size:
        run.rank(left)
        for a, b in _parallel.chunk_bounds(left.size, KERNEL_CHUNK):
            run.attempt(left[a:b], 1, restarts)
            bar.update(b - a)
    else:
        bar.update(left.size)
    return run.Q.copy(), run.iterations.copy(), run


def _stacked_chain(robot, fid, lo, hi):
    """The robot's :class:`~.chain.Chain` to frame fid (cached per robot), or None."""
    cache = cache_of(robot).chains
    if fid not in cache:
        cache[fid] = chain(robot.model, fid, lo, hi)
    return cache[fid]


def _verify_all(robot, Q, fid, problem: BatchProblem, rows, stacked=None):
    """Errors of every configuration by an FK pass independent of the solver, the rotation's against
    each target's rotation as given (the angle to R_t plus its gap): the compiled kernel's answers
    (``stacked``, the :class:`~.chain.Chain` the kernel's arrays came from) by the chain's stacked
    numpy FK, all targets at once (checked against Pinocchio's FK to 1e-12 when the chain was built;
    another implementation than the kernel's); the numpy path's (which solves on that chain) by
    Pinocchio's forwardKinematics per target; :data:`_FEW` or fewer (the retries' rounds) by
    Pinocchio per target on either path (:func:`_verify_few`)."""
    R_t, p_t = problem.R_t, problem.p_t
    if len(Q) <= _FEW:
        return _verify_few(robot, Q, fid, problem, rows)
    if stacked is not None:
        R, P = stacked.poses(Q)
    else:
        model, data = robot.model, robot.data
        H = np.empty((len(Q), 4, 4))
        for i, q in enumerate(Q):
            pin.forwardKinematics(model, data, q)
            H[i] = pin.updateFramePlacement(model, data, fid).homogeneous  # one conversion, not two
        R, P = H[:, :3, :3], H[:, :3, 3]
    e = np.concatenate([P - p_t, log3_batch(R @ R_t.transpose(0, 2, 1))], axis=1)
    pos_rows = [r for r in rows if r < 3]
    rot_rows = [r for r in rows if r >= 3]
    pos = np.linalg.norm(e[:, pos_rows], axis=1) if pos_rows else np.zeros(len(Q))
    rot = np.linalg.norm(e[:, rot_rows], axis=1) + problem.gap if rot_rows else np.zeros(len(Q))
    return pos, rot, robot.within_limits(Q)


_FEW = 12  # configurations up to which _verify_all runs Pinocchio per one (the stacked FK: ~0.3 ms at any size)


def _verify_few(robot, Q, fid, problem: BatchProblem, rows):
    """:func:`_verify_all` of a few configurations (the retries' rounds): Pinocchio's FK and log3 per
    configuration, the norms on Python floats."""
    model, data = robot.model, robot.data
    pos_rows = [int(r) for r in rows if r < 3]
    rot_rows = [int(r) - 3 for r in rows if r >= 3]
    pos, rot = np.zeros(len(Q)), np.zeros(len(Q))
    for i, q in enumerate(Q):
        pin.forwardKinematics(model, data, q)
        M = pin.updateFramePlacement(model, data, fid)
        if pos_rows:
            d = (M.translation - problem.p_t[i]).tolist()
            pos[i] = math.sqrt(sum(d[j] * d[j] for j in pos_rows))
        if rot_rows:
            r = pin.log3(M.rotation @ problem.R_t[i].T).tolist()
            rot[i] = math.sqrt(sum(r[j] * r[j] for j in rot_rows)) + problem.gap[i]
    return pos, rot, robot.within_limits(Q)


__all__ = ["BatchIKResult", "solve_batch", "CHUNK_TARGETS", "KERNEL_TARGETS"]
