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
damped step J^T (J J^T + lam I)^-1 e with lam = DAMPING |e|^2 + 1e-12 (:mod:`.damped`), joints on a limit
that the step pushes out frozen, full-turn joints wrapped by 2 pi, the rest clipped; an attempt ends
converged (|e|^2 <= tol^2 / 4), stalled (|e|^2 fell by less than 1 - STALL_RATIO in STALL_PERIOD
iterations while above NEAR) or after max_iter iterations. Those constants are numerical's, passed
in as ``lm`` = (STALL_PERIOD, STALL_RATIO, NEAR, DAMPING): the cached machine code holds none.

Per iteration about 0.88 us on the Panda under load (1.08 before, the same iterations): the
Jacobian is left out of the last iteration and built in place of the full pose's rows, the running
pose and the 6 x 6 step are written out on scalars (numba keeps those in registers).

numba compiles the kernel on its first call (a few seconds) and caches the machine code on disk
(``cache=True``: beside this file, or in numba's user cache when that is read-only); that cache is
dropped when :mod:`.damped`, whose step it links in, changes (``manip._util.kernelcache.drop_stale``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..._util.kernelcache import drop_stale
from .damped import damped_step, damped_step6

_EPS_SERIES = 1e-2  # |r| below which Jlog3's coefficient uses its series


@njit(cache=True, nogil=True)
def _fk(q, kinds, aligned, iqs, RM, pM, axes, RF, pF, R, p, z, o):
    """Frame pose (R [3 x 3], p [3]) at q and the joints' world axes z and origins o [nj x 3], in place."""
    # One function of 80-odd lines on purpose: the running pose (r.., p0..p2) and the product
    # B = R R_M (b..) are scalars written out, which numba keeps in registers (as small arrays it
    # stores and loads them at every joint: a third slower).
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    p0, p1, p2 = 0.0, 0.0, 0.0
    for k in range(kinds.shape[0]):
        m0, m1, m2 = pM[k, 0], pM[k, 1], pM[k, 2]
        o0 = p0 + r00 * m0 + r01 * m1 + r02 * m2
        o1 = p1 + r10 * m0 + r11 * m1 + r12 * m2
        o2 = p2 + r20 * m0 + r21 * m1 + r22 * m2
        o[k, 0], o[k, 1], o[k, 2] = o0, o1, o2
        b00 = r00 * RM[k, 0, 0] + r01 * RM[k, 1, 0] + r02 * RM[k, 2, 0]
        b01 = r00 * RM[k, 0, 1] + r01 * RM[k, 1, 1] + r02 * RM[k, 2, 1]
        b02 = r00 * RM[k, 0, 2] + r01 * RM[k, 1, 2] + r02 * RM[k, 2, 2]
        b10 = r10 * RM[k, 0, 0] + r11 * RM[k, 1, 0] + r12 * RM[k, 2, 0]
        b11 = r10 * RM[k, 0, 1] + r11 * RM[k, 1, 1] + r12 * RM[k, 2, 1]
        b12 = r10 * RM[k, 0, 2] + r11 * RM[k, 1, 2] + r12 * RM[k, 2, 2]
        b20 = r20 * RM[k, 0, 0] + r21 * RM[k, 1, 0] + r22 * RM[k, 2, 0]
        b21 = r20 * RM[k, 0, 1] + r21 * RM[k, 1, 1] + r22 * RM[k, 2, 1]
        b22 = r20 * RM[k, 0, 2] + r21 * RM[k, 1, 2] + r22 * RM[k, 2, 2]
        a0, a1, a2 = axes[k, 0], axes[k, 1], axes[k, 2]
        z0 = b00 * a0 + b01 * a1 + b02 * a2
        z1 = b10 * a0 + b11 * a1 + b12 * a2
        z2 = b20 * a0 + b21 * a1 + b22 * a2
        z[k, 0], z[k, 1], z[k, 2] = z0, z1, z2
        qk = q[iqs[k]]
        ax = aligned[k]
        if kinds[k] == 0 and ax >= 0:  # revolute about +-x, +-y or +-z: columns u, v of B turn, w stays
            s = math.sin(qk) * (a0 + a1 + a2)  # the sign of the axis
            co = math.cos(qk)
            if ax == 2:
                r02, r12, r22 = b02, b12, b22
                r00, r01 = co * b00 + s * b01, co * b01 - s * b00
                r10, r11 = co * b10 + s * b11, co * b11 - s * b10
                r20, r21 = co * b20 + s * b21, co * b21 - s * b20
            elif ax == 0:
                r00, r10, r20 = b00, b10, b20
                r01, r02 = co * b01 + s * b02, co * b02 - s * b01
                r11, r12 = co * b11 + s * b12, co * b12 - s * b11
                r21, r22 = co * b21 + s * b22, co * b22 - s * b21
            else:
                r01, r11, r21 = b01, b11, b21
                r02, r00 = co * b02 + s * b00, co * b00 - s * b02
                r12, r10 = co * b12 + s * b10, co * b10 - s * b12
                r22, r20 = co * b22 + s * b20, co * b20 - s * b22
            p0, p1, p2 = o0, o1, o2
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
            r00 = b00 * e00 + b01 * e10 + b02 * e20
            r01 = b00 * e01 + b01 * e11 + b02 * e21
            r02 = b00 * e02 + b01 * e12 + b02 * e22
            r10 = b10 * e00 + b11 * e10 + b12 * e20
            r11 = b10 * e01 + b11 * e11 + b12 * e21
            r12 = b10 * e02 + b11 * e12 + b12 * e22
            r20 = b20 * e00 + b21 * e10 + b22 * e20
            r21 = b20 * e01 + b21 * e11 + b22 * e21
            r22 = b20 * e02 + b21 * e12 + b22 * e22
            p0, p1, p2 = o0, o1, o2
        else:  # prismatic
            r00, r01, r02, r10, r11, r12, r20, r21, r22 = b00, b01, b02, b10, b11, b12, b20, b21, b22
            p0, p1, p2 = o0 + z0 * qk, o1 + z1 * qk, o2 + z2 * qk
    f0, f1, f2 = pF[0], pF[1], pF[2]
    p[0] = p0 + r00 * f0 + r01 * f1 + r02 * f2
    p[1] = p1 + r10 * f0 + r11 * f1 + r12 * f2
    p[2] = p2 + r20 * f0 + r21 * f1 + r22 * f2
    for j in range(3):
        R[0, j] = r00 * RF[0, j] + r01 * RF[1, j] + r02 * RF[2, j]
        R[1, j] = r10 * RF[0, j] + r11 * RF[1, j] + r12 * RF[2, j]
        R[2, j] = r20 * RF[0, j] + r21 * RF[1, j] + r22 * RF[2, j]


@njit(cache=True, nogil=True)
def _jacobian(kinds, p, z, o, J):
    """The world-aligned Jacobian J [6 x nj] at the frame origin p from the joints' axes z and origins
    o of :func:`_fk` (course ch. 5): [z x (p - o); z] for a revolute, [z; 0] for a prismatic joint."""
    for c in range(kinds.shape[0]):
        if kinds[c] == 0:
            d0, d1, d2 = p[0] - o[c, 0], p[1] - o[c, 1], p[2] - o[c, 2]
            J[0, c] = z[c, 1] * d2 - z[c, 2] * d1
            J[1, c] = z[c, 2] * d0 - z[c, 0] * d2
            J[2, c] = z[c, 0] * d1 - z[c, 1] * d0
            J[3, c], J[4, c], J[5, c] = z[c, 0], z[c, 1], z[c, 2]
        else:
            J[0, c], J[1, c], J[2, c] = z[c, 0], z[c, 1], z[c, 2]
            J[3, c], J[4, c], J[5, c] = 0.0, 0.0, 0.0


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
def _attempt(q, Rt, pt, rows, kinds, aligned, iqs, RM, pM, axes, RF, pF, lo, hi, turns, stop, max_iter, lm, work):
    """One LM attempt from q (changed in place): (|e|^2 at the end, iterations, converged). The
    Jacobian and the step have one column per joint of the chain (column c moves q[iqs[c]]): the
    robot's other joints (a hand's fingers) keep their values."""
    # One function of 80-odd lines on purpose: it is the kernel's iteration loop, the compiled twin of
    # manip.ik.numerical.scalar._lm step for step (error, stall test, Jacobian, damped step, limits), on
    # one set of scratch arrays (``work``); split, each part would take most of them as arguments.
    R, p, J, z, o, Re, r, e, Jr, A, L, y, step, qn, blocked, full = work
    stall_period, stall_ratio, near, damping = lm
    m = rows.shape[0]
    nv = J.shape[1]
    whole = m == 6 and rows[0] == 0 and rows[1] == 1 and rows[2] == 2 and rows[3] == 3 and rows[4] == 4
    whole = whole and rows[5] == 5
    Jw = Jr if whole else J  # the full pose: the Jacobian built in place of its six rows
    last = np.inf
    err = np.inf
    for it in range(max_iter):
        _fk(q, kinds, aligned, iqs, RM, pM, axes, RF, pF, R, p, z, o)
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
        if err <= stop:  # (the Jacobian at the answer is not needed)
            return err, it + 1, True
        if it % stall_period == stall_period - 1:  # stalled far from the target (numerical.STALL_RATIO)
            if err > stall_ratio * last and err > near:
                return err, it + 1, False
            last = err
        _jacobian(kinds, p, z, o, Jw)
        # Jlog3 = I + [r]/2 + c [r]^2 applied to the angular rows
        t2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2]
        t = math.sqrt(t2)
        if t < _EPS_SERIES:
            cf = 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0
        else:
            cf = 1.0 / t2 - (1.0 + math.cos(t)) / (2.0 * t * max(math.sin(t), 1e-12))
        for c in range(nv):
            w0, w1, w2 = Jw[3, c], Jw[4, c], Jw[5, c]
            x0, x1, x2 = r[1] * w2 - r[2] * w1, r[2] * w0 - r[0] * w2, r[0] * w1 - r[1] * w0
            y0, y1, y2 = r[1] * x2 - r[2] * x1, r[2] * x0 - r[0] * x2, r[0] * x1 - r[1] * x0
            Jw[3, c] = w0 + 0.5 * x0 + cf * y0
            Jw[4, c] = w1 + 0.5 * x1 + cf * y1
            Jw[5, c] = w2 + 0.5 * x2 + cf * y2
        if not whole:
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
    """The damped step of :mod:`.damped` (written out for the full pose, m = 6)."""
    if Jr.shape[0] == 6:
        damped_step6(Jr, e, lam, step)
    else:
        damped_step(Jr, e, lam, A, L, y, step)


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
    """Attempts first[i]..last of every target i still unsolved (attempts[i] < 0; ``lm``: see the module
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
    )
    q = np.empty(nq)
    for i in range(N):
        if attempts[i] >= 0:
            continue
        for a in range(first[i], last + 1):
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


drop_stale(solve_all, __file__, [damped_step, damped_step6])
