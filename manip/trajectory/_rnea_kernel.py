"""Pinocchio's RNEA in compiled code, for a chain of 1-DoF joints (private; :mod:`.timeopt.dynamics`).

The recursive Newton-Euler algorithm (course notes, chapter 6; Featherstone, "Rigid Body Dynamics
Algorithms", 2008, table 5.1) as Pinocchio writes it (``pinocchio/algorithm/rnea.hxx``): in each
joint's frame, v_i = X_i v_p + S_i qd_i, a_i = X_i a_p + S_i qdd_i + v_i x S_i qd_i (a_0 = -gravity),
f_i = I_i a_i + v_i x* I_i v_i, then tau_i = S_i^T f_i + armature_i qdd_i and f_p += X_i^T f_i.
Joints: revolute or prismatic about any axis (Pinocchio's RX, RY, RZ, RevoluteUnaligned, PX, PY, PZ,
PrismaticUnaligned); a model with another joint is evaluated by Pinocchio itself.

Motion and force vectors are [linear, angular] (6), as Pinocchio's. Two batched entry points, each one
call for many rows, so that toppra's problem and its verification cost no Python loop:
:func:`path_terms` (the torque constraint's a(s), b(s), c(s) on a grid, the joint transforms shared by
the three passes) and :func:`piece_peaks` (the timed trajectory's peak |qd| and |tau| ratios at
fractions of each polynomial piece).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def _transforms(kind, axis, Rp, pp, idx, q, R, p):
    """R[j], p[j]: joint j's frame in its parent's at q (placement, then the joint's own motion)."""
    for j in range(len(kind)):
        x = q[idx[j]]
        ax, ay, az = axis[j, 0], axis[j, 1], axis[j, 2]
        if kind[j] == 0:  # revolute: Rodrigues' rotation about the unit axis
            c, s = math.cos(x), math.sin(x)
            t = 1.0 - c
            r00, r01, r02 = c + t * ax * ax, t * ax * ay - s * az, t * ax * az + s * ay
            r10, r11, r12 = t * ax * ay + s * az, c + t * ay * ay, t * ay * az - s * ax
            r20, r21, r22 = t * ax * az - s * ay, t * ay * az + s * ax, c + t * az * az
            for i in range(3):
                a0, a1, a2 = Rp[j, i, 0], Rp[j, i, 1], Rp[j, i, 2]
                R[j, i, 0] = a0 * r00 + a1 * r10 + a2 * r20
                R[j, i, 1] = a0 * r01 + a1 * r11 + a2 * r21
                R[j, i, 2] = a0 * r02 + a1 * r12 + a2 * r22
                p[j, i] = pp[j, i]
        else:  # prismatic: a translation along the axis
            for i in range(3):
                R[j, i, 0], R[j, i, 1], R[j, i, 2] = Rp[j, i, 0], Rp[j, i, 1], Rp[j, i, 2]
                p[j, i] = pp[j, i] + x * (Rp[j, i, 0] * ax + Rp[j, i, 1] * ay + Rp[j, i, 2] * az)


@njit(cache=True, nogil=True)
def _pass(parent, kind, axis, mass, lever, Ic, armature, idx, R, p, v, a, g, vel, acc, f, tau, out, row):
    """One RNEA at the transforms R, p: out[row, idx[j]] = tau_j for joint velocities v and
    accelerations a [nv], the base accelerating at -g [3] (zeros: no gravity)."""
    # long on purpose: one joint's spatial algebra written out in scalars (no small arrays per joint)
    J = len(parent)
    for j in range(J):
        k = parent[j]
        # the parent's motion in this frame: w' = R^T w, v' = R^T (v - p x w); the universe at rest
        if k < 0:
            pv0 = pv1 = pv2 = pw0 = pw1 = pw2 = 0.0
            pa0, pa1, pa2, pb0, pb1, pb2 = -g[0], -g[1], -g[2], 0.0, 0.0, 0.0
        else:
            pv0, pv1, pv2, pw0, pw1, pw2 = vel[k, 0], vel[k, 1], vel[k, 2], vel[k, 3], vel[k, 4], vel[k, 5]
            pa0, pa1, pa2, pb0, pb1, pb2 = acc[k, 0], acc[k, 1], acc[k, 2], acc[k, 3], acc[k, 4], acc[k, 5]
        px, py, pz = p[j, 0], p[j, 1], p[j, 2]
        lv0, lv1, lv2 = pv0 - (py * pw2 - pz * pw1), pv1 - (pz * pw0 - px * pw2), pv2 - (px * pw1 - py * pw0)
        la0, la1, la2 = pa0 - (py * pb2 - pz * pb1), pa1 - (pz * pb0 - px * pb2), pa2 - (px * pb1 - py * pb0)
        for i in range(3):
            vel[j, i] = R[j, 0, i] * lv0 + R[j, 1, i] * lv1 + R[j, 2, i] * lv2
            vel[j, 3 + i] = R[j, 0, i] * pw0 + R[j, 1, i] * pw1 + R[j, 2, i] * pw2
            acc[j, i] = R[j, 0, i] * la0 + R[j, 1, i] * la1 + R[j, 2, i] * la2
            acc[j, 3 + i] = R[j, 0, i] * pb0 + R[j, 1, i] * pb1 + R[j, 2, i] * pb2
        qd, qdd = v[idx[j]], a[idx[j]]
        ax, ay, az = axis[j, 0], axis[j, 1], axis[j, 2]
        sv0, sv1, sv2 = ax * qd, ay * qd, az * qd  # S qd (its linear or angular part)
        if kind[j] == 0:  # S = (0, axis): acc += S qdd + v x (0, S qd)
            w0, w1, w2 = vel[j, 3], vel[j, 4], vel[j, 5]
            u0, u1, u2 = vel[j, 0], vel[j, 1], vel[j, 2]
            acc[j, 0] += u1 * sv2 - u2 * sv1
            acc[j, 1] += u2 * sv0 - u0 * sv2
            acc[j, 2] += u0 * sv1 - u1 * sv0
            acc[j, 3] += ax * qdd + w1 * sv2 - w2 * sv1
            acc[j, 4] += ay * qdd + w2 * sv0 - w0 * sv2
            acc[j, 5] += az * qdd + w0 * sv1 - w1 * sv0
            vel[j, 3] += sv0
            vel[j, 4] += sv1
            vel[j, 5] += sv2
        else:  # S = (axis, 0): acc += S qdd + v x (S qd, 0) = (w x S qd, 0)
            w0, w1, w2 = vel[j, 3], vel[j, 4], vel[j, 5]
            acc[j, 0] += ax * qdd + w1 * sv2 - w2 * sv1
            acc[j, 1] += ay * qdd + w2 * sv0 - w0 * sv2
            acc[j, 2] += az * qdd + w0 * sv1 - w1 * sv0
            vel[j, 0] += sv0
            vel[j, 1] += sv1
            vel[j, 2] += sv2
        m, c0, c1, c2 = mass[j], lever[j, 0], lever[j, 1], lever[j, 2]
        # h = I v: linear m (v - c x w), angular Ic w + c x h_lin; the same for I a
        u0, u1, u2, w0, w1, w2 = vel[j, 0], vel[j, 1], vel[j, 2], vel[j, 3], vel[j, 4], vel[j, 5]
        h0, h1, h2 = m * (u0 - (c1 * w2 - c2 * w1)), m * (u1 - (c2 * w0 - c0 * w2)), m * (u2 - (c0 * w1 - c1 * w0))
        k0 = Ic[j, 0, 0] * w0 + Ic[j, 0, 1] * w1 + Ic[j, 0, 2] * w2 + (c1 * h2 - c2 * h1)
        k1 = Ic[j, 1, 0] * w0 + Ic[j, 1, 1] * w1 + Ic[j, 1, 2] * w2 + (c2 * h0 - c0 * h2)
        k2 = Ic[j, 2, 0] * w0 + Ic[j, 2, 1] * w1 + Ic[j, 2, 2] * w2 + (c0 * h1 - c1 * h0)
        b0, b1, b2, e0, e1, e2 = acc[j, 0], acc[j, 1], acc[j, 2], acc[j, 3], acc[j, 4], acc[j, 5]
        f0, f1, f2 = m * (b0 - (c1 * e2 - c2 * e1)), m * (b1 - (c2 * e0 - c0 * e2)), m * (b2 - (c0 * e1 - c1 * e0))
        n0 = Ic[j, 0, 0] * e0 + Ic[j, 0, 1] * e1 + Ic[j, 0, 2] * e2 + (c1 * f2 - c2 * f1)
        n1 = Ic[j, 1, 0] * e0 + Ic[j, 1, 1] * e1 + Ic[j, 1, 2] * e2 + (c2 * f0 - c0 * f2)
        n2 = Ic[j, 2, 0] * e0 + Ic[j, 2, 1] * e1 + Ic[j, 2, 2] * e2 + (c0 * f1 - c1 * f0)
        # f = I a + v x* h: linear w x h_lin, angular w x h_ang + u x h_lin
        f[j, 0] = f0 + (w1 * h2 - w2 * h1)
        f[j, 1] = f1 + (w2 * h0 - w0 * h2)
        f[j, 2] = f2 + (w0 * h1 - w1 * h0)
        f[j, 3] = n0 + (w1 * k2 - w2 * k1) + (u1 * h2 - u2 * h1)
        f[j, 4] = n1 + (w2 * k0 - w0 * k2) + (u2 * h0 - u0 * h2)
        f[j, 5] = n2 + (w0 * k1 - w1 * k0) + (u0 * h1 - u1 * h0)
    for j in range(J - 1, -1, -1):
        o = 3 if kind[j] == 0 else 0
        tau[j] = axis[j, 0] * f[j, o] + axis[j, 1] * f[j, o + 1] + axis[j, 2] * f[j, o + 2]
        out[row, idx[j]] = tau[j] + armature[idx[j]] * a[idx[j]]
        k = parent[j]
        if k >= 0:  # the parent's force += X^T f: linear R f, angular R n + p x (R f)
            px, py, pz = p[j, 0], p[j, 1], p[j, 2]
            l0 = R[j, 0, 0] * f[j, 0] + R[j, 0, 1] * f[j, 1] + R[j, 0, 2] * f[j, 2]
            l1 = R[j, 1, 0] * f[j, 0] + R[j, 1, 1] * f[j, 1] + R[j, 1, 2] * f[j, 2]
            l2 = R[j, 2, 0] * f[j, 0] + R[j, 2, 1] * f[j, 1] + R[j, 2, 2] * f[j, 2]
            for i in range(3):
                f[k, 3 + i] += R[j, i, 0] * f[j, 3] + R[j, i, 1] * f[j, 4] + R[j, i, 2] * f[j, 5]
            f[k, 0] += l0
            f[k, 1] += l1
            f[k, 2] += l2
            f[k, 3] += py * l2 - pz * l1
            f[k, 4] += pz * l0 - px * l2
            f[k, 5] += px * l1 - py * l0


@njit(cache=True, nogil=True)
def rnea(parent, kind, axis, Rp, pp, mass, lever, Ic, armature, idx, gravity, Q, V, A):
    """[N x nv]: tau of each row of Q, V, A [N x nv] (Pinocchio's ``rnea``, friction excluded)."""
    J, N = len(parent), Q.shape[0]
    out = np.zeros((N, Q.shape[1]))
    R, p = np.empty((J, 3, 3)), np.empty((J, 3))
    vel, acc, f, tau = np.empty((J, 6)), np.empty((J, 6)), np.empty((J, 6)), np.empty(J)
    for r in range(N):
        _transforms(kind, axis, Rp, pp, idx, Q[r], R, p)
        _pass(parent, kind, axis, mass, lever, Ic, armature, idx, R, p, V[r], A[r], gravity, vel, acc, f, tau, out, r)
    return out


@njit(cache=True, nogil=True)
def path_terms(parent, kind, axis, Rp, pp, mass, lever, Ic, armature, idx, gravity, P, PS, PSS):
    """(a, b, c) [N x nv] of the path q(s) at N points (P = q, PS = q', PSS = q'' [N x nv]): tau =
    a(s) sdd + b(s) sd^2 + c(s) along it, i.e. a = M(q) q', b = M(q) q'' + C(q, q') q', c = g(q)
    (toppra's JointTorqueConstraint): three RNEA passes on one set of joint transforms."""
    J, N, n = len(parent), P.shape[0], P.shape[1]
    a, b, c = np.zeros((N, n)), np.zeros((N, n)), np.zeros((N, n))
    R, p = np.empty((J, 3, 3)), np.empty((J, 3))
    vel, acc, f, tau = np.empty((J, 6)), np.empty((J, 6)), np.empty((J, 6)), np.empty(J)
    zero, nog = np.zeros(n), np.zeros(3)
    for r in range(N):
        _transforms(kind, axis, Rp, pp, idx, P[r], R, p)
        _pass(parent, kind, axis, mass, lever, Ic, armature, idx, R, p, zero, zero, gravity, vel, acc, f, tau, c, r)
        _pass(parent, kind, axis, mass, lever, Ic, armature, idx, R, p, zero, PS[r], nog, vel, acc, f, tau, a, r)
        _pass(parent, kind, axis, mass, lever, Ic, armature, idx, R, p, PS[r], PSS[r], nog, vel, acc, f, tau, b, r)
    return a, b, c


@njit(cache=True, nogil=True)
def _peak(peak, r):
    """max(peak, r), NaN as soon as either is NaN."""
    if peak != peak or r != r:
        return math.nan
    return r if r > peak else peak


@njit(cache=True, nogil=True)
def piece_peaks(
    parent, kind, axis, Rp, pp, mass, lever, Ic, armature, idx, gravity, breaks, coeffs, fractions, vlim, alim, tlim
):
    """[3]: the peak |qd_j| / vlim_j, |qdd_j| / alim_j and |tau_j| / tlim_j (0 for an empty limit
    array) over the points at ``fractions`` of each piece of the piecewise polynomial (breaks [K + 1],
    coeffs [K x (d + 1) x n] in local time, each piece its own polynomial: a fraction of 1 is the value
    just before the next break); NaN where a value is."""
    K, d1, n = coeffs.shape
    J = len(parent)
    q, qd, qdd, out = np.empty(n), np.empty(n), np.empty(n), np.empty((1, n))
    R, pos = np.empty((J, 3, 3)), np.empty((J, 3))
    vel, acc, f, tau = np.empty((J, 6)), np.empty((J, 6)), np.empty((J, 6)), np.empty(J)
    peaks = np.zeros(3)
    for k in range(K):
        h = breaks[k + 1] - breaks[k]
        for fr in fractions:
            t = h * fr
            for i in range(n):  # Horner for q, q' and q''
                x, dx, ddx = coeffs[k, d1 - 1, i], 0.0, 0.0
                for e in range(d1 - 2, -1, -1):
                    ddx = ddx * t + 2.0 * dx
                    dx = dx * t + x
                    x = x * t + coeffs[k, e, i]
                q[i], qd[i], qdd[i] = x, dx, ddx
                peaks[0] = _peak(peaks[0], abs(dx) / vlim[i])
                if alim.shape[0]:
                    peaks[1] = _peak(peaks[1], abs(ddx) / alim[i])
            if tlim.shape[0]:
                _transforms(kind, axis, Rp, pp, idx, q, R, pos)
                _pass(
                    parent,
                    kind,
                    axis,
                    mass,
                    lever,
                    Ic,
                    armature,
                    idx,
                    R,
                    pos,
                    qd,
                    qdd,
                    gravity,
                    vel,
                    acc,
                    f,
                    tau,
                    out,
                    0,
                )
                for i in range(n):
                    peaks[2] = _peak(peaks[2], abs(out[0, i]) / tlim[i])
    return peaks
