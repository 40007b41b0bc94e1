"""Batch IK on stacked numpy arrays (private; the path of batches below
:data:`manip.ik.numerical.batch.KERNEL_TARGETS` targets, and of chains the compiled kernel does not model).

Per iteration, every active target's frame pose and world-aligned Jacobian come from one pass over
the kinematic chain (:mod:`.chain`; Pinocchio per configuration without one); the errors
(log3), their Jacobians (Jlog3), the damped normal equations (a Cholesky written out over the
targets), the joint limits and the restarts run on [component x target] arrays, so that each numpy
call is one long contiguous operation. The last few targets go to the scalar solver, which has less
overhead per iteration. About 2.5 us per target and iteration.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
import pinocchio as pin

from ..targets import lm_rot_tol
from .limits import wrap_turns
from .options import BatchProblem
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
    coef = np.where(
        small,
        1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0,
        1.0 / ts**2 - (1.0 + np.cos(ts)) / (2.0 * ts * np.maximum(np.sin(ts), 1e-12)),
    )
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


class _Stack:
    """The stacked LM's state over N targets, component-major (see :func:`solve_stacked`): the
    configurations Qt [nq x N], the targets, and per target its attempt, its iterations in that
    attempt and in all, its error at the last stall check, and whether it is done."""

    def __init__(self, Q: np.ndarray, problem: BatchProblem, seed: int | None):
        N = len(Q)
        self.problem = problem
        self.rng = np.random.default_rng(seed)
        self.seed_order = np.full((N, problem.n_seeds), -1)  # each target's library ranking, made on its first restart
        self.Qt = np.ascontiguousarray(Q.T)
        self.RT = np.ascontiguousarray(problem.R_t.transpose(1, 2, 0))
        self.PT = np.ascontiguousarray(problem.p_t.T)
        self.attempt = np.zeros(N, dtype=int)
        self.inner = np.zeros(N, dtype=int)  # iterations in the current attempt
        self.total = np.zeros(N, dtype=int)
        self.last = np.full(N, np.inf)
        self.done = np.zeros(N, dtype=bool)

    def errors(self, act: np.ndarray, R_a: np.ndarray, p_a: np.ndarray) -> np.ndarray:
        """e = [p - p*; log3(R R*^T)] [6 x len(act)] of the active targets at their poses (R_a, p_a)."""
        e = np.empty((6, act.size))
        e[:3] = p_a - self.PT[:, act]
        e[3:] = _log3_t(np.einsum("ikn,jkn->ijn", R_a, self.RT[:, :, act]))
        return e

    def end_attempts(self, act: np.ndarray, err: np.ndarray, bar: Any) -> tuple[np.ndarray, np.ndarray]:
        """Counts an iteration of the active targets at squared errors ``err``: those converged, or
        out of attempts, are done; those whose attempt stalled (see STALL_RATIO) or ran out of
        iterations restart from their next seed. Returns (converged, gave up) over ``act``."""
        options = self.problem.options
        self.total[act] += 1
        self.inner[act] += 1
        conv = err <= self.problem.stop
        check = self.inner[act] % STALL_PERIOD == 0
        stalled = check & (err > STALL_RATIO * self.last[act]) & (err > NEAR)
        self.last[act[check]] = err[check]
        give_up = ~conv & (stalled | (self.inner[act] >= options.max_iter))
        newly = act[conv | (give_up & (self.attempt[act] >= options.restarts))]
        self.done[newly] = True
        bar.update(newly.size)
        restart = act[give_up & (self.attempt[act] < options.restarts)]
        if restart.size:
            self._restart(restart)
        return conv, give_up

    def _restart(self, restart: np.ndarray) -> None:
        """The next attempt of targets ``restart``: from the library's next nearest pose while there is
        one, then from a random configuration."""
        problem, lib = self.problem, self.problem.lib
        self.attempt[restart] += 1
        self.inner[restart] = 0
        self.last[restart] = np.inf
        k = self.attempt[restart]
        from_lib = k < problem.n_seeds
        if from_lib.any():
            assert lib is not None  # library seeds exist only when there is a library (no q0)
            sub = restart[from_lib]
            fresh = sub[self.seed_order[sub, 0] < 0]  # first restart: rank the library for these once
            if fresh.size:
                R_f, p_f, use_rot = problem.R_t[fresh], problem.p_t[fresh], problem.options.uses_rotation
                self.seed_order[fresh] = nearest_seeds(lib, R_f, p_f, problem.n_seeds, use_rot)
            self.Qt[:, sub] = lib[0][self.seed_order[sub, k[from_lib]]].T
        rand = restart[~from_lib]
        self.Qt[:, rand] = self.rng.uniform(problem.lo, problem.hi, size=(rand.size, len(problem.lo))).T


def _steps_within_limits(J: np.ndarray, e: np.ndarray, err: np.ndarray, q: np.ndarray, problem: BatchProblem):
    """The LM step of each target (columns of q [nq x n], J [6 x nv x n] its world Jacobians, e its
    errors [6 x n] and err = |e_task|^2), inside the joint limits: joints on a limit that the step
    pushes outwards are frozen and the step recomputed; a full-turn joint re-enters its limits a turn
    away instead (see :func:`.limits.full_turns`); the rest is clipped. Returns the new q [nq x n]."""
    rows, lo, hi, turns = problem.options.rows, problem.lo, problem.hi, problem.turns
    lo_c, hi_c = lo[:, None], hi[:, None]
    J[3:] = _jlog3_times_t(e[3:], J[3:])  # d log3 / dq = Jlog3 J_w
    Jm = J[rows]
    e_s = e[rows]
    lam = DAMPING * err + 1e-12
    step = _steps_t(Jm, e_s, lam)
    q_new = q - step
    blocked = ((q <= lo_c) & (step > 0)) | ((q >= hi_c) & (step < 0))
    if turns is not None:
        blocked[turns] = False
    redo = blocked.any(axis=0) & ((q_new < lo_c) | (q_new > hi_c)).any(axis=0)
    if redo.any():
        Jb = Jm[:, :, redo] * ~blocked[None, :, redo]
        q_new[:, redo] = q[:, redo] - _steps_t(Jb, e_s[:, redo], lam[redo])
    if turns is not None:
        wrap_turns(q_new, turns, lo, hi)
    return np.minimum(np.maximum(q_new, lo_c), hi_c)


def solve_stacked(robot, fid, stacked, Q, problem: BatchProblem, seed, bar, frame):
    """The LM over all targets at once on stacked numpy arrays (the chain's stacked FK and Jacobian, or
    Pinocchio per configuration without one); the last few targets go to the scalar solver. Returns
    (Q [N x nq], iterations [N])."""
    model, data = robot.model, robot.data
    rows = problem.options.rows
    # component-major (structure of arrays): every quantity of the loop is [component x target], so
    # each numpy call below is one long contiguous operation over the active targets
    st = _Stack(Q, problem, seed)
    act = np.arange(len(Q))
    while act.size > _HANDOVER:
        q = st.Qt[:, act]
        if stacked is not None:
            R_a, p_a, J_a = stacked.pose_jacobian_t(q)
        else:
            R_a, p_a, J_a = pose_jacobian_loop(model, data, fid, q)
        e = st.errors(act, R_a, p_a)
        em = e[rows]
        err = np.einsum("in,in->n", em, em)
        conv, give_up = st.end_attempts(act, err, bar)
        step_mask = ~conv & ~give_up
        idx = act[step_mask]
        act = np.flatnonzero(~st.done)
        if idx.size:
            J, e, err, q = J_a[:, :, step_mask], e[:, step_mask], err[step_mask], q[:, step_mask]
            st.Qt[:, idx] = _steps_within_limits(J, e, err, q, problem)
    return _stragglers(robot, st, act, seed, bar, frame)


def _stragglers(robot, st: _Stack, act: np.ndarray, seed, bar, frame) -> tuple[np.ndarray, np.ndarray]:
    """The last few targets ``act``, by the scalar solver (it has less overhead per iteration), with
    the attempts they have left; returns (Q [N x nq], iterations [N])."""
    problem = st.problem
    Q = np.ascontiguousarray(st.Qt.T)
    for i in act:
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = problem.R_t[i], problem.p_t[i]  # R_t: a rotation; its gap is added by the caller's check
        opts = problem.options
        left = max(opts.restarts - st.attempt[i], 0)
        aim = lm_rot_tol(opts.rot_tol, float(problem.gap[i])) if opts.uses_rotation else opts.rot_tol
        res = solve(
            robot,
            T,
            q0=Q[i],
            frame=frame,
            options=replace(opts, restarts=int(left), rot_tol=aim),
            seed=None if seed is None else seed + int(i),
        )
        Q[i] = res.q
        st.total[i] += res.iterations
        bar.update(1)
    return Q, st.total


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
