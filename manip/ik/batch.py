"""Numerical IK for many targets at once: the LM of :mod:`manip.ik.numerical`, stacked.

Per iteration, every active target's frame pose and world-aligned Jacobian come from one stacked
pass over the kinematic chain (:mod:`manip.ik._chain`, built from the Pinocchio model and checked
against it; Pinocchio per target for joints it does not model). Everything else -- errors (log3),
their Jacobians (Jlog3), the damped normal equations and their solution, the joint-limit handling,
restarts -- runs on stacked numpy arrays. The results are verified by Pinocchio's FK per target.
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
    nearest_seeds,
    options,
    seed_library,
    solve,
    task_mask,
    through_view,
)

if TYPE_CHECKING:
    from ..collision import Scene
    from ..robot import Robot

_HANDOVER = 24  # below this many unsolved targets, finish them one by one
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


def _skew(r: np.ndarray) -> np.ndarray:
    S = np.zeros((len(r), 3, 3))
    S[:, 0, 1], S[:, 0, 2], S[:, 1, 2] = -r[:, 2], r[:, 1], -r[:, 0]
    S[:, 1, 0], S[:, 2, 0], S[:, 2, 1] = r[:, 2], -r[:, 1], r[:, 0]
    return S


def _jlog3(r: np.ndarray) -> np.ndarray:
    """Jlog3 of exp(r): I + [r]/2 + (1/t^2 - (1 + cos t) / (2 t sin t)) [r]^2, t = |r| (series near 0)."""
    t = np.linalg.norm(r, axis=1)
    small = t < 1e-4
    ts = np.where(small, 1.0, t)
    coef = np.where(small, 1.0 / 12.0 + t * t / 720.0,
                    1.0 / ts**2 - (1.0 + np.cos(ts)) / (2.0 * ts * np.maximum(np.sin(ts), 1e-12)))  # fmt: skip
    S = _skew(r)
    return np.eye(3) + 0.5 * S + coef[:, None, None] * (S @ S)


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
    m = len(rows)
    R_t, p_t = _targets(Ts)
    N, nq = len(R_t), robot.nq
    fid = robot.frame_id(frame)
    model, data = robot.model, robot.data
    rng = np.random.default_rng(seed)
    use_rot = bool(set(rows) & {3, 4, 5})
    if q0 is None:
        lib = seed_library(robot, frame)
        Q = lib[0][nearest_seeds(lib, R_t, p_t, 1, use_rot)[:, 0]].copy()  # the next seeds on restart
        n_seeds = N_SEEDS
        seed_order = np.full((N, n_seeds), -1)
    else:
        q0 = _checks.array(q0, (nq,), "q0") if np.ndim(q0) == 1 else _checks.array(q0, (N, nq), "q0")
        Q, lib, n_seeds = np.clip(np.broadcast_to(q0, (N, nq)), lo, hi), None, 1
    R_tT = R_t.transpose(0, 2, 1)
    attempt = np.zeros(N, dtype=int)
    inner = np.zeros(N, dtype=int)  # iterations in the current attempt
    total = np.zeros(N, dtype=int)
    last = np.full(N, np.inf)
    done = np.zeros(N, dtype=bool)
    stop = 0.25 * min(tol, rot_tol) ** 2
    stacked = _stacked_chain(robot, fid, lo, hi)
    show = (N >= 2000) if progress is None else progress
    bar = tqdm(total=N, desc="ik.solve_batch", unit="target", disable=None if show else True, leave=False)
    eye = np.eye(m)
    while True:
        act = np.flatnonzero(~done)
        if act.size <= _HANDOVER:
            break
        if stacked is not None:
            R_a, p_a, J_a = stacked.pose_jacobian(Q[act])
        else:
            R_a, p_a, J_a = _pose_jacobian_loop(model, data, fid, Q[act])
        R_err = R_a @ R_tT[act]
        e = np.empty((act.size, 6))
        e[:, :3] = p_a - p_t[act]
        e[:, 3:] = _log3(R_err)
        em = e[:, rows]
        err = np.einsum("ij,ij->i", em, em)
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
                Q[sub] = lib[0][seed_order[sub, k[from_lib]]]
            rand = restart[~from_lib]
            Q[rand] = rng.uniform(lo, hi, size=(rand.size, nq))
        step_mask = ~conv & ~give_up
        idx = act[step_mask]
        if idx.size == 0:
            continue
        Jr = J_a[step_mask]
        Jr[:, 3:] = _jlog3(e[step_mask, 3:]) @ Jr[:, 3:]
        Jm = Jr[:, rows]
        lam = DAMPING * err[step_mask] + 1e-12
        q = Q[idx]
        step = _steps(Jm, em[step_mask], lam, eye)
        q_new = q - step
        blocked = ((q <= lo) & (step > 0)) | ((q >= hi) & (step < 0))
        redo = blocked.any(axis=1) & ((q_new < lo) | (q_new > hi)).any(axis=1)
        if redo.any():
            Jb = Jm[redo].copy()
            Jb[blocked[redo][:, None, :].repeat(m, axis=1)] = 0.0
            q_new[redo] = q[redo] - _steps(Jb, em[step_mask][redo], lam[redo], eye)
        Q[idx] = np.minimum(np.maximum(q_new, lo), hi)
    for i in act:  # the last few stragglers: the scalar solver has less overhead per iteration
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R_t[i], p_t[i]
        left = max(restarts - attempt[i], 0)
        res = solve(robot, T, q0=Q[i], frame=frame, mask=mask, tol=tol, rot_tol=rot_tol, max_iter=max_iter,
                    restarts=left, seed=None if seed is None else seed + int(i))  # fmt: skip
        Q[i] = res.q
        total[i] += res.iterations
        bar.update(1)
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


def _pose_jacobian_loop(model, data, fid, Q):
    """(R, p, J) like Chain.pose_jacobian, by Pinocchio per configuration (any joint types)."""
    R, p, J = np.empty((len(Q), 3, 3)), np.empty((len(Q), 3)), np.empty((len(Q), 6, model.nv))
    for i, q in enumerate(Q):
        pin.computeJointJacobians(model, data, q)
        M = pin.updateFramePlacement(model, data, fid)
        R[i], p[i] = M.rotation, M.translation
        J[i] = pin.getFrameJacobian(model, data, fid, LWA).reshape(6, -1)
    return R, p, J


def _steps(J: np.ndarray, e: np.ndarray, lam: np.ndarray, eye: np.ndarray) -> np.ndarray:
    """Stacked LM steps J^T (J J^T + lam I)^-1 e."""
    A = J @ J.transpose(0, 2, 1) + lam[:, None, None] * eye
    return np.einsum("nij,ni->nj", J, np.linalg.solve(A, e[..., None])[..., 0])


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
