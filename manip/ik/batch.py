"""Numerical IK for many targets at once: the LM of :mod:`manip.ik.numerical`, over a batch.

Two paths, chosen by the batch's size alone (the same targets always take the same one):

- :data:`KERNEL_TARGETS` targets or more, on a chain of revolute and prismatic joints: the compiled
  kernel (:mod:`manip.ik._kernel`, numba), one target at a time in machine code -- every first
  attempt from the nearest library pose, then, for the targets not yet solved, the next library
  poses and random restarts. About 1 us per target and iteration.
- otherwise, stacked numpy: per iteration, every active target's frame pose and world-aligned
  Jacobian from one pass over the kinematic chain (:mod:`manip.ik._chain`, built from the Pinocchio
  model and checked against it; Pinocchio per target for joints it does not model), and errors
  (log3), their Jacobians (Jlog3), the damped normal equations (a Cholesky written out over the
  targets), the joint limits and the restarts on [component x target] arrays; the last few targets
  go to the scalar solver. About 2.5 us per target and iteration, and no compilation.

Both verify every result by Pinocchio's FK per target (independent of the solver).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin
from tqdm import tqdm

from .. import _checks, _parallel
from .._types import ArrayLike
from ..errors import NotARotation
from . import _view
from ._chain import chain
from .numerical import (
    LWA,
    N_SEEDS,
    NEAR,
    STALL_PERIOD,
    STALL_RATIO,
    finite_bounds,
    full_turns,
    nearest_seeds,
    options,
    seed_features,
    seed_library,
    seed_matrix,
    solve,
    task_mask,
    through_view,
    wrap_turns,
)

if TYPE_CHECKING:
    from ..collision import Scene
    from ..robot import Robot

_HANDOVER = 24  # below this many unsolved targets, finish them one by one
KERNEL_TARGETS = 2000  # batches this large use the compiled kernel (numba loads once per process, ~1 s)
KERNEL_CHUNK = 2048  # targets per kernel call
DAMPING = 0.1  # lam = DAMPING * |e|^2 (+ 1e-12), as in the scalar solver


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
        return float(self.success.mean()) if self.success.size else 1.0


def _targets(Ts) -> tuple[np.ndarray, np.ndarray]:
    Ts = _checks.array(Ts, (-1, 4, 4), "Ts")
    bottom = np.abs(Ts[:, 3] - [0.0, 0.0, 0.0, 1.0]).max(axis=1)
    if (bottom > 1e-12).any():
        raise _checks.ShapeError("Ts", "homogeneous transforms (bottom row [0 0 0 1])", f"row {int(bottom.argmax())}")
    R = Ts[:, :3, :3]
    err = np.abs(R.transpose(0, 2, 1) @ R - np.eye(3)).max(axis=(1, 2))
    det = np.linalg.det(R) if len(R) else np.ones(0)
    bad = (err > 1e-6) | (det < 0)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise NotARotation(f"Ts[{k}][:3, :3]", err[k])
    return R.copy(), Ts[:, :3, 3].copy()


def _log3(R: np.ndarray) -> np.ndarray:
    """Rotation vectors [N x 3] of rotation matrices [N x 3 x 3], exact near 0 and near pi."""
    s = 0.5 * np.stack([R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0], R[:, 1, 0] - R[:, 0, 1]], axis=1)
    sn = np.linalg.norm(s, axis=1)
    c = 0.5 * (R[:, 0, 0] + R[:, 1, 1] + R[:, 2, 2] - 1.0)
    theta = np.arctan2(sn, c)
    factor = np.where(theta < 1e-6, 1.0 + theta * theta / 6.0, theta / np.where(sn > 0, sn, 1.0))
    r = factor[:, None] * s
    near_pi = theta > np.pi - 1e-3  # sin(theta) is too small there: the axis from (R + I) / 2 = k k^T
    if near_pi.any():
        B = 0.5 * (R[near_pi] + np.eye(3))
        j = np.argmax(np.diagonal(B, axis1=1, axis2=2), axis=1)
        k = B[np.arange(len(j)), :, j] / np.sqrt(B[np.arange(len(j)), j, j])[:, None]
        k *= np.where(np.einsum("ij,ij->i", k, s[near_pi]) < 0, -1.0, 1.0)[:, None]
        r[near_pi] = theta[near_pi, None] * k / np.linalg.norm(k, axis=1)[:, None]
    return r


def _log3_t(R: np.ndarray) -> np.ndarray:
    """Rotation vectors [3 x N] of rotation matrices R [3 x 3 x N] (component-major), exact near 0 and
    near pi (as :func:`_log3`)."""
    s = 0.5 * np.stack([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    sn = np.sqrt(np.einsum("in,in->n", s, s))
    c = 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)
    theta = np.arctan2(sn, c)
    r = s * np.where(theta < 1e-6, 1.0 + theta * theta / 6.0, theta / np.where(sn > 0, sn, 1.0))
    near_pi = theta > np.pi - 1e-3  # sin(theta) is too small there: the axis from (R + I) / 2 = k k^T
    if near_pi.any():
        r[:, near_pi] = _log3(R[:, :, near_pi].transpose(2, 0, 1)).T
    return r


def _jlog3_times_t(r: np.ndarray, W: np.ndarray) -> np.ndarray:
    """Jlog3(exp(r)) W for r [3 x N], W [3 x k x N] (component-major): Jlog3 = I + [r]/2 + c [r]^2,
    c = 1/t^2 - (1 + cos t) / (2 t sin t), t = |r| (its series below 1e-2); [r]^2 = r r^T - t^2 I."""
    t2 = np.einsum("in,in->n", r, r)
    t = np.sqrt(t2)
    small = t < 1e-2
    ts = np.where(small, 1.0, t)
    coef = np.where(small, 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0,
                    1.0 / ts**2 - (1.0 + np.cos(ts)) / (2.0 * ts * np.maximum(np.sin(ts), 1e-12)))  # fmt: skip
    Jl = (coef * r)[:, None, :] * r[None, :, :]  # c r r^T
    d = 1.0 - coef * t2
    h = 0.5 * r
    Jl[0, 0] += d
    Jl[1, 1] += d
    Jl[2, 2] += d
    Jl[0, 1] -= h[2]
    Jl[1, 0] += h[2]
    Jl[0, 2] += h[1]
    Jl[2, 0] -= h[1]
    Jl[1, 2] -= h[0]
    Jl[2, 1] += h[0]
    return np.einsum("ikn,kjn->ijn", Jl, W)


def _steps_t(J: np.ndarray, e: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """LM steps J^T (J J^T + lam I)^-1 e for J [m x n x N], e [m x N], lam [N] (component-major):
    A = J J^T + lam I is positive definite, solved by a Cholesky factorisation written out over the
    targets (pivots floored at 1e-14 of their diagonal: a singular J cannot make a NaN)."""
    m = len(e)
    A = np.einsum("ikn,jkn->ijn", J, J)
    A[np.arange(m), np.arange(m)] += lam
    L = np.zeros_like(A)
    for j in range(m):
        d = A[j, j] - np.einsum("kn,kn->n", L[j, :j], L[j, :j]) if j else A[j, j]
        L[j, j] = ljj = np.sqrt(np.maximum(d, 1e-14 * A[j, j]))
        if j + 1 < m:
            below = A[j + 1 :, j] - np.einsum("ikn,kn->in", L[j + 1 :, :j], L[j, :j]) if j else A[j + 1 :, j]
            L[j + 1 :, j] = below / ljj
    y = np.empty_like(e)
    for i in range(m):  # L y = e
        y[i] = (e[i] - np.einsum("kn,kn->n", L[i, :i], y[:i])) / L[i, i] if i else e[i] / L[i, i]
    for i in reversed(range(m)):  # L^T x = y, in place
        if i + 1 < m:
            y[i] -= np.einsum("kn,kn->n", L[i + 1 :, i], y[i + 1 :])
        y[i] /= L[i, i]
    return np.einsum("ikn,in->kn", J, y)


def solve_batch(
    robot: Robot,
    Ts: ArrayLike,
    q0: ArrayLike | None = None,
    frame: str | None = None,
    mask: ArrayLike | None = None,
    tol: float = 1e-9,
    rot_tol: float = 1e-9,
    max_iter: int = 30,
    restarts: int = 30,
    seed: int | None = 0,
    progress: bool | None = None,
    scene: Scene | None = None,
    client: Any = None,
) -> BatchIKResult:
    """Solve IK for targets ``Ts`` [N x 4 x 4] (world poses of ``frame``); see :func:`~manip.ik.solve`.

    Args:
        q0: a common initial guess [nq], one per target [N x nq], or None (nearest library poses).
        progress: a tqdm progress bar (None: shown for N >= 2000 on a terminal).
        scene: a :class:`~manip.collision.Scene`: solutions in collision are solved again one by one
            (:func:`~manip.ik.solve` with the scene, further restarts) and are no success if they stay so.
        client: a ``dask.distributed.Client``, a scheduler address or ``"local"``: the targets are
            solved in chunks of :data:`CHUNK_TARGETS` on the cluster's workers, chunk k seeded with
            ``manip._parallel.chunk_seed(seed, k)`` (equal to solving those chunks here); None: here,
            in one batch.

    Returns:
        BatchIKResult with verified (and, with a scene, collision-free) ``success`` per target.
    """
    if client is not None:
        return _on_cluster(robot, Ts, q0, scene, client, progress, seed, dict(frame=frame, mask=mask, tol=tol,
                           rot_tol=rot_tol, max_iter=max_iter, restarts=restarts))  # fmt: skip
    if _view.needed(robot):  # see manip.ik._view
        return through_view(robot, solve_batch, Ts, q0, frame, scene, mask=mask, tol=tol, rot_tol=rot_tol,
                            max_iter=max_iter, restarts=restarts, seed=seed, progress=progress)  # fmt: skip
    lo, hi = finite_bounds(robot)
    tol, rot_tol, max_iter, restarts = options(tol, rot_tol, max_iter, restarts)
    rows = task_mask(mask)
    R_t, p_t = _targets(Ts)
    N, nq = len(R_t), robot.nq
    fid = robot.frame_id(frame)
    use_rot = bool(set(rows) & {3, 4, 5})
    if q0 is None:
        lib = seed_library(robot, frame)
        Q = lib[0][nearest_seeds(lib, R_t, p_t, 1, use_rot)[:, 0]].copy()  # the next seeds on restart
        n_seeds = N_SEEDS
    else:
        q0 = _checks.array(q0, (nq,), "q0") if np.ndim(q0) == 1 else _checks.array(q0, (N, nq), "q0")
        Q, lib, n_seeds = np.clip(np.broadcast_to(q0, (N, nq)), lo, hi), None, 1
    stop = 0.25 * min(tol, rot_tol) ** 2
    turns = full_turns(robot) if full_turns(robot).any() else None
    stacked = _stacked_chain(robot, fid, lo, hi)
    show = (N >= 2000) if progress is None else progress
    bar = tqdm(total=N, desc="ik.solve_batch", unit="target", disable=None if show else True, leave=False)
    problem = (R_t, p_t, rows, lo, hi, turns, stop, max_iter, restarts, lib, n_seeds, use_rot)
    if stacked is not None and N >= KERNEL_TARGETS:  # by N alone: the same targets, the same path
        Q, total = _solve_compiled(stacked, Q, problem, seed, bar)
    else:
        Q, total = _solve_stacked(robot, fid, stacked, Q, problem, seed, bar, frame, mask, tol, rot_tol)
    bar.close()
    pos, rot, inside = _verify_all(robot, Q, fid, R_t, p_t, rows)
    success = (pos <= tol) & (rot <= rot_tol) & inside
    if scene is not None:
        for i in np.flatnonzero(success & scene.in_collision_batch(Q)):  # found, but in collision: solve again
            T = np.eye(4)
            T[:3, :3], T[:3, 3] = R_t[i], p_t[i]
            res = solve(robot, T, frame=frame, mask=mask, tol=tol, rot_tol=rot_tol, max_iter=max_iter,
                        restarts=restarts, seed=None if seed is None else seed + int(i), scene=scene)  # fmt: skip
            Q[i], success[i], pos[i], rot[i] = res.q, res.success, res.position_error, res.rotation_error
            total[i] += res.iterations
    return BatchIKResult(Q, success, pos, rot, total)


def _solve_stacked(robot, fid, stacked, Q, problem, seed, bar, frame, mask, tol, rot_tol):
    """The LM over all targets at once on stacked numpy arrays (the chain's stacked FK and Jacobian, or
    Pinocchio per configuration without one); the last few targets go to the scalar solver. Returns
    (Q [N x nq], iterations [N])."""
    R_t, p_t, rows, lo, hi, turns, stop, max_iter, restarts, lib, n_seeds, use_rot = problem
    N, nq = Q.shape
    model, data = robot.model, robot.data
    rng = np.random.default_rng(seed)
    seed_order = np.full((N, n_seeds), -1)
    # component-major (structure of arrays): every quantity of the loop is [component x target], so
    # each numpy call below is one long contiguous operation over the active targets
    Qt = np.ascontiguousarray(Q.T)
    RT, PT = np.ascontiguousarray(R_t.transpose(1, 2, 0)), np.ascontiguousarray(p_t.T)
    lo_c, hi_c = lo[:, None], hi[:, None]
    attempt = np.zeros(N, dtype=int)
    inner = np.zeros(N, dtype=int)  # iterations in the current attempt
    total = np.zeros(N, dtype=int)
    last = np.full(N, np.inf)
    done = np.zeros(N, dtype=bool)
    act = np.arange(N)
    while act.size > _HANDOVER:
        q = Qt[:, act]
        if stacked is not None:
            R_a, p_a, J_a = stacked.pose_jacobian_t(q)
        else:
            R_a, p_a, J_a = _pose_jacobian_loop(model, data, fid, q)
        e = np.empty((6, act.size))
        e[:3] = p_a - PT[:, act]
        e[3:] = _log3_t(np.einsum("ikn,jkn->ijn", R_a, RT[:, :, act]))  # log3(R R*^T)
        em = e[rows]
        err = np.einsum("in,in->n", em, em)
        total[act] += 1
        inner[act] += 1
        conv = err <= stop
        # stalled (see STALL_RATIO) or out of iterations: the next seed
        check = inner[act] % STALL_PERIOD == 0
        stalled = check & (err > STALL_RATIO * last[act]) & (err > NEAR)
        last[act[check]] = err[check]
        give_up = ~conv & (stalled | (inner[act] >= max_iter))
        newly = act[conv | (give_up & (attempt[act] >= restarts))]
        done[newly] = True
        bar.update(newly.size)
        restart = act[give_up & (attempt[act] < restarts)]
        if restart.size:
            attempt[restart] += 1
            inner[restart] = 0
            last[restart] = np.inf
            k = attempt[restart]
            from_lib = k < n_seeds
            if from_lib.any():
                assert lib is not None  # library seeds exist only when there is a library (no q0)
                sub = restart[from_lib]
                fresh = sub[seed_order[sub, 0] < 0]  # first restart: rank the library for these once
                if fresh.size:
                    seed_order[fresh] = nearest_seeds(lib, R_t[fresh], p_t[fresh], n_seeds, use_rot)
                Qt[:, sub] = lib[0][seed_order[sub, k[from_lib]]].T
            rand = restart[~from_lib]
            Qt[:, rand] = rng.uniform(lo, hi, size=(rand.size, nq)).T
        step_mask = ~conv & ~give_up
        idx = act[step_mask]
        act = np.flatnonzero(~done)
        if idx.size == 0:
            continue
        J = J_a[:, :, step_mask]
        J[3:] = _jlog3_times_t(e[3:, step_mask], J[3:])  # d log3 / dq = Jlog3 J_w
        Jm = J[rows]
        e_s = em[:, step_mask]
        lam = DAMPING * err[step_mask] + 1e-12
        q = q[:, step_mask]
        step = _steps_t(Jm, e_s, lam)
        q_new = q - step
        # joints on a limit that the step pushes outwards are frozen, and the step recomputed; a
        # full-turn joint re-enters its limits a turn away instead (see numerical.full_turns)
        blocked = ((q <= lo_c) & (step > 0)) | ((q >= hi_c) & (step < 0))
        if turns is not None:
            blocked[turns] = False
        redo = blocked.any(axis=0) & ((q_new < lo_c) | (q_new > hi_c)).any(axis=0)
        if redo.any():
            Jb = Jm[:, :, redo] * ~blocked[None, :, redo]
            q_new[:, redo] = q[:, redo] - _steps_t(Jb, e_s[:, redo], lam[redo])
        if turns is not None:
            wrap_turns(q_new, turns, lo, hi)
        Qt[:, idx] = np.minimum(np.maximum(q_new, lo_c), hi_c)
    Q = np.ascontiguousarray(Qt.T)
    for i in act:  # the last few stragglers: the scalar solver has less overhead per iteration
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R_t[i], p_t[i]
        left = max(restarts - attempt[i], 0)
        res = solve(robot, T, q0=Q[i], frame=frame, mask=mask, tol=tol, rot_tol=rot_tol, max_iter=max_iter,
                    restarts=left, seed=None if seed is None else seed + int(i))  # fmt: skip
        Q[i] = res.q
        total[i] += res.iterations
        bar.update(1)
    return Q, total


def _solve_compiled(stacked, Q0, problem, seed, bar):
    """The same LM, one target at a time in the compiled kernel (manip.ik._kernel), in chunks of
    KERNEL_CHUNK targets (the bar advances, and Ctrl-C is seen, between chunks): first every target's
    first attempt, then the library ranking (nearest_seeds) and the further attempts for those that
    did not converge. Returns (Q [N x nq], iterations [N])."""
    from . import _kernel  # numba: imported (and its machine code loaded) on the first large batch

    R_t, p_t, rows, lo, hi, turns, stop, max_iter, restarts, lib, n_seeds, use_rot = problem
    N, nq = Q0.shape
    Q0 = np.ascontiguousarray(Q0, dtype=float)
    Q, best = Q0.copy(), np.full(N, np.inf)
    iterations, attempts = np.zeros(N, dtype=np.int64), np.full(N, -1, dtype=np.int64)
    seeds = np.random.default_rng(seed).integers(0, 2**31, size=N)  # the random restarts of target i
    order = np.zeros((N, n_seeds), dtype=np.int64)
    library = np.zeros((1, nq)) if lib is None else lib[0]
    constants = (np.asarray(rows, dtype=np.int64), *stacked.arrays, lo, hi,
                 np.zeros(nq, dtype=bool) if turns is None else turns, stop, max_iter)  # fmt: skip
    for a, b in _parallel.chunk_bounds(N, KERNEL_CHUNK):
        sl = slice(a, b)
        _kernel.solve_all(R_t[sl], p_t[sl], Q0[sl], library, order[sl], *constants, 0, 0, n_seeds, seeds[sl],
                          Q[sl], best[sl], iterations[sl], attempts[sl])  # fmt: skip
        bar.update(int((attempts[sl] >= 0).sum()))
    left = np.flatnonzero(attempts < 0)
    if restarts and left.size:
        if lib is not None:  # the library ranked for these targets (as nearest_seeds does)
            ranked = np.empty((left.size, min(n_seeds, len(lib[0]))), dtype=np.int64)
            _kernel.nearest(seed_matrix(lib), seed_features(R_t[left], p_t[left], use_rot), ranked)
            order[left, : ranked.shape[1]] = ranked
        for a, b in _parallel.chunk_bounds(left.size, KERNEL_CHUNK):
            sub = left[a:b]
            Q_s, best_s, it_s, at_s = Q[sub], best[sub], iterations[sub], attempts[sub]
            _kernel.solve_all(R_t[sub], p_t[sub], Q0[sub], library, order[sub], *constants, 1, restarts, n_seeds,
                              seeds[sub], Q_s, best_s, it_s, at_s)  # fmt: skip
            Q[sub], best[sub], iterations[sub], attempts[sub] = Q_s, best_s, it_s, at_s
            bar.update(sub.size)
    else:
        bar.update(left.size)
    return Q, iterations


#: targets per chunk on a cluster: about 0.6 s of work at 27,000 targets/s (manip._parallel.CHUNK_SECONDS)
CHUNK_TARGETS = 16384


def _on_cluster(robot, Ts, q0, scene, client, progress, seed, options) -> BatchIKResult:
    Ts = _checks.array(Ts, (-1, 4, 4), "Ts")
    N = len(Ts)
    if q0 is not None:
        q0 = _checks.array(q0, (robot.nq,), "q0") if np.ndim(q0) == 1 else _checks.array(q0, (N, robot.nq), "q0")
    spec, scene_spec = robot.spec(), None if scene is None else scene.spec()
    jobs = [(spec, scene_spec, Ts[a:b], q0 if q0 is None or q0.ndim == 1 else q0[a:b],
             {**options, "seed": _parallel.chunk_seed(seed, k)}) for k, (a, b) in enumerate(
                 _parallel.chunk_bounds(N, CHUNK_TARGETS))]  # fmt: skip
    parts = _parallel.run(_solve_chunk, jobs, client, desc="ik.solve_batch", progress=progress)
    if not parts:
        return solve_batch(robot, Ts, q0=q0, scene=scene, progress=False, **options, seed=seed)
    return BatchIKResult(*(np.concatenate(x) for x in zip(*parts)))


def _solve_chunk(job) -> tuple[np.ndarray, ...]:
    """One chunk of a cluster solve, on a worker: the robot (and scene) built once per worker."""
    spec, scene_spec, Ts, q0, options = job
    _parallel.worker_setup()
    scene = None if scene_spec is None else scene_spec.build()
    r = solve_batch(spec.build() if scene is None else scene.robot, Ts, q0=q0, scene=scene, progress=False, **options)
    return r.q, r.success, r.position_error, r.rotation_error, r.iterations


def _stacked_chain(robot, fid, lo, hi):
    """The robot's :class:`~manip.ik._chain.Chain` to frame fid (cached), or None."""
    cache = robot.caches.ik_chains
    if fid not in cache:
        cache[fid] = chain(robot.model, fid, lo, hi)
    return cache[fid]


def _pose_jacobian_loop(model, data, fid, Qt):
    """(R, p, J) like Chain.pose_jacobian_t (component-major), by Pinocchio per configuration (any
    joint types)."""
    N = Qt.shape[1]
    R, p, J = np.empty((N, 3, 3)), np.empty((N, 3)), np.empty((N, 6, model.nv))
    for i, q in enumerate(Qt.T):
        pin.computeJointJacobians(model, data, q)
        M = pin.updateFramePlacement(model, data, fid)
        R[i], p[i] = M.rotation, M.translation
        J[i] = pin.getFrameJacobian(model, data, fid, LWA).reshape(6, -1)
    return R.transpose(1, 2, 0), p.T, J.transpose(1, 2, 0)


def _verify_all(robot, Q, fid, R_t, p_t, rows):
    """Errors of every configuration by an independent FK pass (forwardKinematics per target)."""
    model, data = robot.model, robot.data
    H = np.empty((len(Q), 4, 4))
    for i, q in enumerate(Q):
        pin.forwardKinematics(model, data, q)
        H[i] = pin.updateFramePlacement(model, data, fid).homogeneous  # one conversion, not two
    R, P = H[:, :3, :3], H[:, :3, 3]
    e = np.concatenate([P - p_t, _log3(R @ R_t.transpose(0, 2, 1))], axis=1)
    pos_rows = [r for r in rows if r < 3]
    rot_rows = [r for r in rows if r >= 3]
    pos = np.linalg.norm(e[:, pos_rows], axis=1) if pos_rows else np.zeros(len(Q))
    rot = np.linalg.norm(e[:, rot_rows], axis=1) if rot_rows else np.zeros(len(Q))
    inside = ((Q >= model.lowerPositionLimit) & (Q <= model.upperPositionLimit)).all(axis=1)
    return pos, rot, inside


__all__ = ["BatchIKResult", "solve_batch"]
