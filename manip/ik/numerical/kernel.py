"""Batch IK's compiled kernel (private): the Levenberg-Marquardt of :mod:`manip.ik.numerical`, one
target at a time in machine code (numba), over a serial chain given as constant arrays.

The stacked numpy version (:mod:`.stacked`) spends about 3 us per target and iteration, most of
it in numpy's per-call cost on short arrays: the same arithmetic compiled runs in about 0.3 us, and each
target runs its own attempts (library seeds, then random restarts) with no bookkeeping across targets.

The chain (from :class:`.chain.Chain`, checked against Pinocchio when it is built): joint k
has its placement (R_M, p_M) in its parent, a unit axis a and a type; with R, p the pose of its
parent,

    z = R R_M a,   o = p + R p_M,   R' = R R_M exp([a] q) (revolute) or R R_M,   p' = o (+ z q, prismatic),

and the frame's pose is (R R_F, p + R p_F) after the last joint. The Jacobian columns (course ch. 5,
at the frame origin, world axes) are [z x (p_e - o); z] for a revolute and [z; 0] for a prismatic joint.
Per iteration (as :func:`manip.ik.numerical.scalar._lm`): e = [p - p*; log3(R R*^T)], J_r = Jlog3 J_w, the
damped step J^T (J J^T + lam I)^-1 e with lam = DAMPING |e|^2 + 1e-12 (Cholesky), joints on a limit
that the step pushes out frozen, full-turn joints wrapped by 2 pi, the rest clipped; an attempt ends
converged (|e|^2 <= tol^2 / 4), stalled (|e|^2 fell by less than 1 - STALL_RATIO in STALL_PERIOD
iterations while above NEAR) or after max_iter iterations. Those constants are numerical's, passed
in as ``lm`` = (STALL_PERIOD, STALL_RATIO, NEAR, DAMPING): the cached machine code holds none.

numba compiles the kernel on its first call (a few seconds) and caches the machine code on disk
(``cache=True``: beside this file, or in numba's user cache when that is read-only).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

_EPS_SERIES = 1e-2  # |r| below which Jlog3's coefficient uses its series


@njit(cache=True, nogil=True)
def _fk_jacobian(q, kinds, aligned, iqs, cols, RM, pM, axes, RF, pF, R, p, J, z, o, Rc, pc, B):
    """Frame pose (R [3 x 3], p [3]) and world-aligned Jacobian J [6 x nv] at q, in place (z, o: the
    joints' world axes and origins; Rc, pc, B: scratch)."""
    # One function of 60-odd lines on purpose: the three joint branches of the forward pass and the
    # Jacobian columns after it share the scratch arrays z, o, Rc, pc, B, written out element by element
    # so that numba keeps them in registers and caches; helpers would only pass them around.
    for i in range(3):
        pc[i] = 0.0
        for j in range(3):
            Rc[i, j] = 1.0 if i == j else 0.0
    nj = kinds.shape[0]
    for k in range(nj):
        for i in range(3):
            o[k, i] = pc[i] + Rc[i, 0] * pM[k, 0] + Rc[i, 1] * pM[k, 1] + Rc[i, 2] * pM[k, 2]
            for j in range(3):
                B[i, j] = Rc[i, 0] * RM[k, 0, j] + Rc[i, 1] * RM[k, 1, j] + Rc[i, 2] * RM[k, 2, j]
        a0, a1, a2 = axes[k, 0], axes[k, 1], axes[k, 2]
        for i in range(3):
            z[k, i] = B[i, 0] * a0 + B[i, 1] * a1 + B[i, 2] * a2
        qk = q[iqs[k]]
        if kinds[k] == 0 and aligned[k] >= 0:  # revolute about +-x, +-y or +-z of its placement
            ax = aligned[k]
            b, c = (ax + 1) % 3, (ax + 2) % 3
            s = math.sin(qk) * (a0 + a1 + a2)  # the sign of the axis
            co = math.cos(qk)
            for i in range(3):
                Rc[i, ax] = B[i, ax]
                Rc[i, b] = co * B[i, b] + s * B[i, c]
                Rc[i, c] = co * B[i, c] - s * B[i, b]
            for i in range(3):
                pc[i] = o[k, i]
        elif kinds[k] == 0:  # revolute about any axis: R' = B (I + s [a] + (1 - c) [a]^2)
            s, c1 = math.sin(qk), 1.0 - math.cos(qk)
            # E = I + s K + c1 K^2, K = [a], K^2 = a a^T - I
            e00 = 1.0 + c1 * (a0 * a0 - 1.0)
            e11 = 1.0 + c1 * (a1 * a1 - 1.0)
            e22 = 1.0 + c1 * (a2 * a2 - 1.0)
            e01 = -s * a2 + c1 * a0 * a1
            e10 = s * a2 + c1 * a0 * a1
            e02 = s * a1 + c1 * a0 * a2
            e20 = -s * a1 + c1 * a0 * a2
            e12 = -s * a0 + c1 * a1 * a2
            e21 = s * a0 + c1 * a1 * a2
            for i in range(3):
                b0, b1, b2 = B[i, 0], B[i, 1], B[i, 2]
                Rc[i, 0] = b0 * e00 + b1 * e10 + b2 * e20
                Rc[i, 1] = b0 * e01 + b1 * e11 + b2 * e21
                Rc[i, 2] = b0 * e02 + b1 * e12 + b2 * e22
            for i in range(3):
                pc[i] = o[k, i]
        else:  # prismatic
            for i in range(3):
                for j in range(3):
                    Rc[i, j] = B[i, j]
                pc[i] = o[k, i] + z[k, i] * qk
    for i in range(3):
        p[i] = pc[i] + Rc[i, 0] * pF[0] + Rc[i, 1] * pF[1] + Rc[i, 2] * pF[2]
        for j in range(3):
            R[i, j] = Rc[i, 0] * RF[0, j] + Rc[i, 1] * RF[1, j] + Rc[i, 2] * RF[2, j]
    J[:, :] = 0.0
    for k in range(nj):
        c = cols[k]
        if kinds[k] == 0:
            d0, d1, d2 = p[0] - o[k, 0], p[1] - o[k, 1], p[2] - o[k, 2]
            J[0, c] = z[k, 1] * d2 - z[k, 2] * d1
            J[1, c] = z[k, 2] * d0 - z[k, 0] * d2
            J[2, c] = z[k, 0] * d1 - z[k, 1] * d0
            J[3, c], J[4, c], J[5, c] = z[k, 0], z[k, 1], z[k, 2]
        else:
            J[0, c], J[1, c], J[2, c] = z[k, 0], z[k, 1], z[k, 2]


@njit(cache=True, nogil=True)
def _log3(Re, r):
    """Rotation vector r of the rotation matrix Re, in place (exact near 0 and near pi)."""
    s0 = 0.5 * (Re[2, 1] - Re[1, 2])
    s1 = 0.5 * (Re[0, 2] - Re[2, 0])
    s2 = 0.5 * (Re[1, 0] - Re[0, 1])
    sn = math.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
    c = 0.5 * (Re[0, 0] + Re[1, 1] + Re[2, 2] - 1.0)
    theta = math.atan2(sn, c)
    if theta > math.pi - 1e-3:  # the axis from (R + I) / 2 = k k^T
        j = 0
        for i in range(1, 3):
            if Re[i, i] > Re[j, j]:
                j = i
        bjj = 0.5 * (Re[j, j] + 1.0)
        root = math.sqrt(bjj)
        k0 = 0.5 * (Re[0, j] + (1.0 if j == 0 else 0.0)) / root
        k1 = 0.5 * (Re[1, j] + (1.0 if j == 1 else 0.0)) / root
        k2 = 0.5 * (Re[2, j] + (1.0 if j == 2 else 0.0)) / root
        if k0 * s0 + k1 * s1 + k2 * s2 < 0.0:
            k0, k1, k2 = -k0, -k1, -k2
        kn = math.sqrt(k0 * k0 + k1 * k1 + k2 * k2)
        r[0], r[1], r[2] = theta * k0 / kn, theta * k1 / kn, theta * k2 / kn
        return
    f = 1.0 + theta * theta / 6.0 if theta < 1e-6 else theta / sn
    r[0], r[1], r[2] = f * s0, f * s1, f * s2


@njit(cache=True, nogil=True)
def _attempt(q, Rt, pt, rows, kinds, aligned, iqs, cols, RM, pM, axes, RF, pF, lo, hi, turns, stop, max_iter, lm, work):
    """One LM attempt from q (changed in place): (|e|^2 at the end, iterations, converged). The
    Jacobian and the step have one column per joint of the chain (``cols`` = 0..n-1; column c moves
    q[iqs[c]]): the robot's other joints (a hand's fingers) keep their values."""
    # One function of 70-odd lines on purpose: it is the kernel's iteration loop, the compiled twin of
    # manip.ik.numerical.scalar._lm step for step (error, stall test, Jacobian, damped step, limits), on
    # one set of scratch arrays (``work``); split, each part would take most of them as arguments.
    R, p, J, z, o, Re, r, e, Jr, A, L, y, step, qn, blocked, full, Rc, pc, B = work
    stall_period, stall_ratio, near, damping = lm
    m = rows.shape[0]
    nv = J.shape[1]
    last = np.inf
    err = np.inf
    for it in range(max_iter):
        _fk_jacobian(q, kinds, aligned, iqs, cols, RM, pM, axes, RF, pF, R, p, J, z, o, Rc, pc, B)
        for i in range(3):
            for j in range(3):
                Re[i, j] = R[i, 0] * Rt[j, 0] + R[i, 1] * Rt[j, 1] + R[i, 2] * Rt[j, 2]
        _log3(Re, r)
        full[0], full[1], full[2] = p[0] - pt[0], p[1] - pt[1], p[2] - pt[2]
        full[3], full[4], full[5] = r[0], r[1], r[2]
        err = 0.0
        for i in range(m):
            e[i] = full[rows[i]]
            err += e[i] * e[i]
        if err <= stop:
            return err, it + 1, True
        if it % stall_period == stall_period - 1:  # stalled far from the target (numerical.STALL_RATIO)
            if err > stall_ratio * last and err > near:
                return err, it + 1, False
            last = err
        # Jlog3 = I + [r]/2 + c [r]^2 applied to the angular rows
        t2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2]
        t = math.sqrt(t2)
        if t < _EPS_SERIES:
            cf = 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0
        else:
            cf = 1.0 / t2 - (1.0 + math.cos(t)) / (2.0 * t * max(math.sin(t), 1e-12))
        for c in range(nv):
            w0, w1, w2 = J[3, c], J[4, c], J[5, c]
            x0, x1, x2 = r[1] * w2 - r[2] * w1, r[2] * w0 - r[0] * w2, r[0] * w1 - r[1] * w0
            y0, y1, y2 = r[1] * x2 - r[2] * x1, r[2] * x0 - r[0] * x2, r[0] * x1 - r[1] * x0
            J[3, c] = w0 + 0.5 * x0 + cf * y0
            J[4, c] = w1 + 0.5 * x1 + cf * y1
            J[5, c] = w2 + 0.5 * x2 + cf * y2
        for i in range(m):
            for c in range(nv):
                Jr[i, c] = J[rows[i], c]
        lam = damping * err + 1e-12
        _step(Jr, e, lam, A, L, y, step)
        outside = False
        for c in range(nv):
            k = iqs[c]
            qn[c] = q[k] - step[c]
            if qn[c] < lo[k] or qn[c] > hi[k]:
                outside = True
        if outside:
            any_blocked = False
            for c in range(nv):
                k = iqs[c]
                blocked[c] = (not turns[k]) and ((q[k] <= lo[k] and step[c] > 0.0) or (q[k] >= hi[k] and step[c] < 0.0))
                any_blocked = any_blocked or blocked[c]
            if any_blocked:
                for i in range(m):
                    for c in range(nv):
                        if blocked[c]:
                            Jr[i, c] = 0.0
                _step(Jr, e, lam, A, L, y, step)
                for c in range(nv):
                    qn[c] = q[iqs[c]] - step[c]
            for c in range(nv):
                k = iqs[c]
                v = qn[c]
                if turns[k]:
                    if v > hi[k] and v - 2.0 * math.pi >= lo[k]:
                        v -= 2.0 * math.pi
                    elif v < lo[k] and v + 2.0 * math.pi <= hi[k]:
                        v += 2.0 * math.pi
                qn[c] = min(max(v, lo[k]), hi[k])
        for c in range(nv):
            q[iqs[c]] = qn[c]
    return err, max_iter, False


@njit(cache=True, nogil=True)
def _step(Jr, e, lam, A, L, y, step):
    """The damped step of :func:`_damped_step`, by :func:`_damped_step6` for the full pose (m = 6)."""
    if Jr.shape[0] == 6:
        _damped_step6(Jr, e, lam, A, y, step)
    else:
        _damped_step(Jr, e, lam, A, L, y, step)


@njit(cache=True, nogil=True)
def _damped_step6(Jr, e, lam, A, y, step):
    """:func:`_damped_step` for six rows, the bounds literal (LLVM unrolls the 6 x 6 loops): A =
    Jr Jr^T + lam I summed column by column, then its Cholesky factor in place of A's lower triangle,
    the pivots' reciprocals on the diagonal (multiplications instead of divisions). About 2/3 of the
    general version's time (0.64 against 1.0 us per step under load)."""
    nv = Jr.shape[1]
    for i in range(6):
        for j in range(i + 1):
            A[i, j] = 0.0
        A[i, i] = lam
    for c in range(nv):
        for i in range(6):
            x = Jr[i, c]
            for j in range(i + 1):
                A[i, j] += x * Jr[j, c]
    for j in range(6):
        d = A[j, j]
        for k in range(j):
            d -= A[j, k] * A[j, k]
        inv = 1.0 / math.sqrt(max(d, 1e-14 * A[j, j]))
        A[j, j] = inv  # the pivot's reciprocal (L[j, j] = 1 / inv)
        for i in range(j + 1, 6):
            s = A[i, j]
            for k in range(j):
                s -= A[i, k] * A[j, k]
            A[i, j] = s * inv
    for i in range(6):
        s = e[i]
        for k in range(i):
            s -= A[i, k] * y[k]
        y[i] = s * A[i, i]
    for i in range(5, -1, -1):
        s = y[i]
        for k in range(i + 1, 6):
            s -= A[k, i] * y[k]
        y[i] = s * A[i, i]
    for c in range(nv):
        s = 0.0
        for i in range(6):
            s += Jr[i, c] * y[i]
        step[c] = s


@njit(cache=True, nogil=True)
def _damped_step(Jr, e, lam, A, L, y, step):
    """step = Jr^T (Jr Jr^T + lam I)^-1 e by Cholesky (pivots floored at 1e-14 of their diagonal)."""
    m, nv = Jr.shape
    for i in range(m):
        for j in range(i + 1):
            s = 0.0
            for c in range(nv):
                s += Jr[i, c] * Jr[j, c]
            A[i, j] = s
        A[i, i] += lam
    for j in range(m):
        d = A[j, j]
        for k in range(j):
            d -= L[j, k] * L[j, k]
        ljj = math.sqrt(max(d, 1e-14 * A[j, j]))
        L[j, j] = ljj
        for i in range(j + 1, m):
            s = A[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            L[i, j] = s / ljj
    for i in range(m):
        s = e[i]
        for k in range(i):
            s -= L[i, k] * y[k]
        y[i] = s / L[i, i]
    for i in range(m - 1, -1, -1):
        s = y[i]
        for k in range(i + 1, m):
            s -= L[k, i] * y[k]
        y[i] = s / L[i, i]
    for c in range(nv):
        s = 0.0
        for i in range(m):
            s += Jr[i, c] * y[i]
        step[c] = s


@njit(cache=True, nogil=True)
def solve_all(
    Rts,
    pts,
    Q0,
    lib,
    order,
    rows,
    kinds,
    aligned,
    iqs,
    cols,
    RM,
    pM,
    axes,
    RF,
    pF,
    lo,
    hi,
    turns,
    stop,
    max_iter,
    lm,
    first,
    last,
    n_seeds,
    seeds,
    Q,
    best_err,
    iterations,
    attempts,
):
    """Attempts first..last of every target i still unsolved (attempts[i] < 0; ``lm``: see the module
    doc): attempt 0 from Q0[i], attempt a < n_seeds from the library pose lib[order[i, a]], later ones
    from uniform random configurations (numpy's legacy generator, seeded with seeds[i] + a); the first
    converged attempt stops. In place: Q [N x nq] the converged configuration (or the attempt of least error, best_err
    [N] its |e|^2), iterations [N] summed, attempts [N] the attempt that converged (-1: none yet)."""
    # One function of 60-odd lines on purpose: the loop over targets allocates the scratch arrays once
    # and runs each target's attempts on them in machine code; a split would pass them all back out.
    N = Rts.shape[0]
    nq = Q0.shape[1]
    nj = kinds.shape[0]
    m = rows.shape[0]
    chain_cols = np.arange(nj)  # the Jacobian's columns: the chain's joints alone (see _attempt)
    work = (
        np.empty((3, 3)),
        np.empty(3),
        np.empty((6, nj)),
        np.empty((nj, 3)),
        np.empty((nj, 3)),
        np.empty((3, 3)),
        np.empty(3),
        np.empty(m),
        np.empty((m, nj)),
        np.zeros((m, m)),
        np.zeros((m, m)),
        np.empty(m),
        np.empty(nj),
        np.empty(nj),
        np.zeros(nj, dtype=np.bool_),
        np.empty(6),
        np.empty((3, 3)),
        np.empty(3),
        np.empty((3, 3)),
    )
    q = np.empty(nq)
    for i in range(N):
        if attempts[i] >= 0:
            continue
        for a in range(first, last + 1):
            if a == 0:
                q[:] = Q0[i]
            elif a < n_seeds:
                q[:] = lib[order[i, a]]
            else:
                np.random.seed(seeds[i] + a)  # noqa: NPY002 - numba compiles only the legacy generator
                for c in range(nq):
                    q[c] = lo[c] + (hi[c] - lo[c]) * np.random.random()  # noqa: NPY002
            err, its, conv = _attempt(
                q,
                Rts[i],
                pts[i],
                rows,
                kinds,
                aligned,
                iqs,
                chain_cols,
                RM,
                pM,
                axes,
                RF,
                pF,
                lo,
                hi,
                turns,
                stop,
                max_iter,
                lm,
                work,
            )
            iterations[i] += its
            if conv or err < best_err[i]:
                best_err[i] = err
                Q[i] = q
            if conv:
                attempts[i] = a
                break
