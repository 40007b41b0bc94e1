"""Batch IK on stacked numpy arrays (private; the path of batches below
:data:`manip.ik.batch.KERNEL_TARGETS` targets, and of chains the compiled kernel does not model).

Per iteration, every active target's frame pose and world-aligned Jacobian come from one pass over
the kinematic chain (:mod:`manip.ik._chain`; Pinocchio per configuration without one); the errors
(log3), their Jacobians (Jlog3), the damped normal equations (a Cholesky written out over the
targets), the joint limits and the restarts run on [component x target] arrays, so that each numpy
call is one long contiguous operation. The last few targets go to the scalar solver, which has less
overhead per iteration. About 2.5 us per target and iteration.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .limits import wrap_turns
from .scalar import DAMPING, LWA, NEAR, STALL_PERIOD, STALL_RATIO, solve
from .seeds import nearest_seeds

_HANDOVER = 24  # below this many unsolved targets, finish them one by one


def log3_batch(R: np.ndarray) -> np.ndarray:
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
    near pi (as :func:`log3_batch`)."""
    s = 0.5 * np.stack([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    sn = np.sqrt(np.einsum("in,in->n", s, s))
    c = 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)
    theta = np.arctan2(sn, c)
    r = s * np.where(theta < 1e-6, 1.0 + theta * theta / 6.0, theta / np.where(sn > 0, sn, 1.0))
    near_pi = theta > np.pi - 1e-3  # sin(theta) is too small there: the axis from (R + I) / 2 = k k^T
    if near_pi.any():
        r[:, near_pi] = log3_batch(R[:, :, near_pi].transpose(2, 0, 1)).T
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


def solve_stacked(robot, fid, stacked, Q, problem, seed, bar, frame, mask, tol, rot_tol):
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
            R_a, p_a, J_a = pose_jacobian_loop(model, data, fid, q)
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
        # full-turn joint re-enters its limits a turn away instead (see manip.ik._limits.full_turns)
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


def pose_jacobian_loop(model, data, fid, Qt):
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
