"""Pinocchio's RNEA in compiled code, for a chain of 1-DoF joints (private; :mod:`.timeopt.dynamics`).

The recursive Newton-Euler algorithm (course notes, chapter 6; Featherstone, "Rigid Body Dynamics
Algorithms", 2008, table 5.1) as Pinocchio writes it (``pinocchio/algorithm/rnea.hxx``): in each
joint's frame, v_i = X_i v_p + S_i qd_i, a_i = X_i a_p + S_i qdd_i + v_i x S_i qd_i (a_0 = -gravity),
f_i = I_i a_i + v_i x* I_i v_i, then tau_i = S_i^T f_i + armature_i qdd_i and f_p += X_i^T f_i.
Joints: revolute or prismatic about any axis (Pinocchio's RX, RY, RZ, RevoluteUnaligned, PX, PY, PZ,
PrismaticUnaligned); a model with another joint is evaluated by Pinocchio itself.

Motion and force vectors are [linear, angular] (6), as Pinocchio's. Configurations are taken :data:`S`
at a time, each scalar of the algebra an inner loop over them (about a quarter faster than one at a
time, measured on the Panda). Two batched entry points, each one call for many rows, so that toppra's
problem and its verification cost no Python loop:
:func:`path_terms` (the torque constraint's a(s), b(s), c(s) on a grid, the joint transforms shared by
the three passes) and :func:`piece_peaks` (the timed trajectory's peak |qd| and |tau| ratios at
fractions of each polynomial piece).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

S = 8  #: configurations per batch of the passes (their inner loops: a compile-time trip count)


@njit(cache=True, nogil=True)
def _transforms(kind, axis, Rp, pp, idx, QT, c0, R, p):
    """R[j, :, :, s], p[j, :, s]: joint j's frame in its parent's at the configuration in column c0 + s
    of QT [n x N] (s < :data:`S`): its placement, then its own motion (Rodrigues' rotation about the
    unit axis, or a translation along it)."""
    for j in range(len(kind)):
        ax, ay, az = axis[j, 0], axis[j, 1], axis[j, 2]
        jj = idx[j]
        if kind[j] == 0:
            for s in range(S):
                x = QT[jj, c0 + s]
                c, sn = math.cos(x), math.sin(x)
                t = 1.0 - c
                r00, r01, r02 = c + t * ax * ax, t * ax * ay - sn * az, t * ax * az + sn * ay
                r10, r11, r12 = t * ax * ay + sn * az, c + t * ay * ay, t * ay * az - sn * ax
                r20, r21, r22 = t * ax * az - sn * ay, t * ay * az + sn * ax, c + t * az * az
                for i in range(3):
                    a0, a1, a2 = Rp[j, i, 0], Rp[j, i, 1], Rp[j, i, 2]
                    R[j, i, 0, s] = a0 * r00 + a1 * r10 + a2 * r20
                    R[j, i, 1, s] = a0 * r01 + a1 * r11 + a2 * r21
                    R[j, i, 2, s] = a0 * r02 + a1 * r12 + a2 * r22
                    p[j, i, s] = pp[j, i]
        else:
            for s in range(S):
                x = QT[jj, c0 + s]
                for i in range(3):
                    R[j, i, 0, s], R[j, i, 1, s], R[j, i, 2, s] = Rp[j, i, 0], Rp[j, i, 1], Rp[j, i, 2]
                    p[j, i, s] = pp[j, i] + x * (Rp[j, i, 0] * ax + Rp[j, i, 1] * ay + Rp[j, i, 2] * az)


@njit(cache=True, nogil=True)
def _pass(parent, kind, axis, mass, lever, Ic, armature, idx, g, R, p, VT, AT, c0, vel, acc, f, out):
    """One RNEA per column c0 + s (s < :data:`S`) at the transforms R, p: out[idx[j], s] = tau_j for
    the joint velocities VT and accelerations AT [n x N], the base accelerating at -g [3] (zeros: no
    gravity); the spatial algebra of the module doc, written out in scalars."""
    # long on purpose: one joint's spatial algebra written out in scalars, each an inner loop over S
    J = len(parent)
    for j in range(J):
        ax, ay, az = axis[j, 0], axis[j, 1], axis[j, 2]
        jj = idx[j]
        k = parent[j]
        m, l0, l1, l2 = mass[j], lever[j, 0], lever[j, 1], lever[j, 2]
        I00, I01, I02, I11, I12, I22 = Ic[j, 0, 0], Ic[j, 0, 1], Ic[j, 0, 2], Ic[j, 1, 1], Ic[j, 1, 2], Ic[j, 2, 2]
        rev = kind[j] == 0
        for s in range(S):
            if k < 0:
                pv0 = pv1 = pv2 = pw0 = pw1 = pw2 = 0.0
                pa0, pa1, pa2, pb0, pb1, pb2 = -g[0], -g[1], -g[2], 0.0, 0.0, 0.0
            else:
                pv0, pv1, pv2, pw0, pw1, pw2 = (
                    vel[k, 0, s],
                    vel[k, 1, s],
                    vel[k, 2, s],
                    vel[k, 3, s],
                    vel[k, 4, s],
                    vel[k, 5, s],
                )
                pa0, pa1, pa2, pb0, pb1, pb2 = (
                    acc[k, 0, s],
                    acc[k, 1, s],
                    acc[k, 2, s],
                    acc[k, 3, s],
                    acc[k, 4, s],
                    acc[k, 5, s],
                )
            px, py, pz = p[j, 0, s], p[j, 1, s], p[j, 2, s]
            lv0, lv1, lv2 = pv0 - (py * pw2 - pz * pw1), pv1 - (pz * pw0 - px * pw2), pv2 - (px * pw1 - py * pw0)
            la0, la1, la2 = pa0 - (py * pb2 - pz * pb1), pa1 - (pz * pb0 - px * pb2), pa2 - (px * pb1 - py * pb0)
            R00, R01, R02 = R[j, 0, 0, s], R[j, 0, 1, s], R[j, 0, 2, s]
            R10, R11, R12 = R[j, 1, 0, s], R[j, 1, 1, s], R[j, 1, 2, s]
            R20, R21, R22 = R[j, 2, 0, s], R[j, 2, 1, s], R[j, 2, 2, s]
            u0 = R00 * lv0 + R10 * lv1 + R20 * lv2
            u1 = R01 * lv0 + R11 * lv1 + R21 * lv2
            u2 = R02 * lv0 + R12 * lv1 + R22 * lv2
            w0 = R00 * pw0 + R10 * pw1 + R20 * pw2
            w1 = R01 * pw0 + R11 * pw1 + R21 * pw2
            w2 = R02 * pw0 + R12 * pw1 + R22 * pw2
            b0 = R00 * la0 + R10 * la1 + R20 * la2
            b1 = R01 * la0 + R11 * la1 + R21 * la2
            b2 = R02 * la0 + R12 * la1 + R22 * la2
            e0 = R00 * pb0 + R10 * pb1 + R20 * pb2
            e1 = R01 * pb0 + R11 * pb1 + R21 * pb2
            e2 = R02 * pb0 + R12 * pb1 + R22 * pb2
            qd, qdd = VT[jj, c0 + s], AT[jj, c0 + s]
            sv0, sv1, sv2 = ax * qd, ay * qd, az * qd
            if rev:
                b0 += u1 * sv2 - u2 * sv1
                b1 += u2 * sv0 - u0 * sv2
                b2 += u0 * sv1 - u1 * sv0
                e0 += ax * qdd + w1 * sv2 - w2 * sv1
                e1 += ay * qdd + w2 * sv0 - w0 * sv2
                e2 += az * qdd + w0 * sv1 - w1 * sv0
                w0 += sv0
                w1 += sv1
                w2 += sv2
            else:
                b0 += ax * qdd + w1 * sv2 - w2 * sv1
                b1 += ay * qdd + w2 * sv0 - w0 * sv2
                b2 += az * qdd + w0 * sv1 - w1 * sv0
                u0 += sv0
                u1 += sv1
                u2 += sv2
            vel[j, 0, s], vel[j, 1, s], vel[j, 2, s], vel[j, 3, s], vel[j, 4, s], vel[j, 5, s] = u0, u1, u2, w0, w1, w2
            acc[j, 0, s], acc[j, 1, s], acc[j, 2, s], acc[j, 3, s], acc[j, 4, s], acc[j, 5, s] = b0, b1, b2, e0, e1, e2
            h0, h1, h2 = m * (u0 - (l1 * w2 - l2 * w1)), m * (u1 - (l2 * w0 - l0 * w2)), m * (u2 - (l0 * w1 - l1 * w0))
            k0 = I00 * w0 + I01 * w1 + I02 * w2 + (l1 * h2 - l2 * h1)
            k1 = I01 * w0 + I11 * w1 + I12 * w2 + (l2 * h0 - l0 * h2)
            k2 = I02 * w0 + I12 * w1 + I22 * w2 + (l0 * h1 - l1 * h0)
            f0, f1, f2 = m * (b0 - (l1 * e2 - l2 * e1)), m * (b1 - (l2 * e0 - l0 * e2)), m * (b2 - (l0 * e1 - l1 * e0))
            n0 = I00 * e0 + I01 * e1 + I02 * e2 + (l1 * f2 - l2 * f1)
            n1 = I01 * e0 + I11 * e1 + I12 * e2 + (l2 * f0 - l0 * f2)
            n2 = I02 * e0 + I12 * e1 + I22 * e2 + (l0 * f1 - l1 * f0)
            f[j, 0, s] = f0 + (w1 * h2 - w2 * h1)
            f[j, 1, s] = f1 + (w2 * h0 - w0 * h2)
            f[j, 2, s] = f2 + (w0 * h1 - w1 * h0)
            f[j, 3, s] = n0 + (w1 * k2 - w2 * k1) + (u1 * h2 - u2 * h1)
            f[j, 4, s] = n1 + (w2 * k0 - w0 * k2) + (u2 * h0 - u0 * h2)
            f[j, 5, s] = n2 + (w0 * k1 - w1 * k0) + (u0 * h1 - u1 * h0)
    for j in range(J - 1, -1, -1):
        o = 3 if kind[j] == 0 else 0
        ax, ay, az = axis[j, 0], axis[j, 1], axis[j, 2]
        jj, k, arm = idx[j], parent[j], armature[idx[j]]
        for s in range(S):
            out[jj, s] = ax * f[j, o, s] + ay * f[j, o + 1, s] + az * f[j, o + 2, s] + arm * AT[jj, c0 + s]
        if k >= 0:
            for s in range(S):
                px, py, pz = p[j, 0, s], p[j, 1, s], p[j, 2, s]
                g0, g1, g2, g3, g4, g5 = f[j, 0, s], f[j, 1, s], f[j, 2, s], f[j, 3, s], f[j, 4, s], f[j, 5, s]
                L0 = R[j, 0, 0, s] * g0 + R[j, 0, 1, s] * g1 + R[j, 0, 2, s] * g2
                L1 = R[j, 1, 0, s] * g0 + R[j, 1, 1, s] * g1 + R[j, 1, 2, s] * g2
                L2 = R[j, 2, 0, s] * g0 + R[j, 2, 1, s] * g1 + R[j, 2, 2, s] * g2
                f[k, 3, s] += R[j, 0, 0, s] * g3 + R[j, 0, 1, s] * g4 + R[j, 0, 2, s] * g5 + py * L2 - pz * L1
                f[k, 4, s] += R[j, 1, 0, s] * g3 + R[j, 1, 1, s] * g4 + R[j, 1, 2, s] * g5 + pz * L0 - px * L2
                f[k, 5, s] += R[j, 2, 0, s] * g3 + R[j, 2, 1, s] * g4 + R[j, 2, 2, s] * g5 + px * L1 - py * L0
                f[k, 0, s] += L0
                f[k, 1, s] += L1
                f[k, 2, s] += L2


@njit(cache=True, nogil=True)
def _columns(X, width):
    """X [N x n] transposed into [n x width] (width >= N, the columns past N zero)."""
    N, n = X.shape
    T = np.zeros((n, width))
    for r in range(N):
        for i in range(n):
            T[i, r] = X[r, i]
    return T


@njit(cache=True, nogil=True)
def _scratch(J):
    return np.empty((J, 3, 3, S)), np.empty((J, 3, S)), np.empty((J, 6, S)), np.empty((J, 6, S)), np.empty((J, 6, S))


@njit(cache=True, nogil=True)
def rnea(parent, kind, axis, Rp, pp, mass, lever, Ic, armature, idx, gravity, Q, V, A):
    """[N x nv]: tau of each row of Q, V, A [N x nv] (Pinocchio's ``rnea``, friction excluded)."""
    N, n = Q.shape
    width = (N + S - 1) // S * S
    QT, VT, AT = _columns(Q, width), _columns(V, width), _columns(A, width)
    R, p, vel, acc, f = _scratch(len(parent))
    o, out = np.empty((n, S)), np.empty((N, n))
    for c0 in range(0, width, S):
        _transforms(kind, axis, Rp, pp, idx, QT, c0, R, p)
        _pass(parent, kind, axis, mass, lever, Ic, armature, idx, gravity, R, p, VT, AT, c0, vel, acc, f, o)
        for s in range(min(S, N - c0)):
            for i in range(n):
                out[c0 + s, i] = o[i, s]
    return out


@njit(cache=True, nogil=True)
def path_terms(parent, kind, axis, Rp, pp, mass, lever, Ic, armature, idx, gravity, P, PS, PSS):
    """(a, b, c) [N x nv] of the path q(s) at N points (P = q, PS = q', PSS = q'' [N x nv]): tau =
    a(s) sdd + b(s) sd^2 + c(s) along it, i.e. a = M(q) q', b = M(q) q'' + C(q, q') q', c = g(q)
    (toppra's JointTorqueConstraint): three RNEA passes on one set of joint transforms."""
    N, n = P.shape
    width = (N + S - 1) // S * S
    PT, PST, PSST, ZT = _columns(P, width), _columns(PS, width), _columns(PSS, width), np.zeros((n, width))
    R, p, vel, acc, f = _scratch(len(parent))
    oa, ob, oc, nog = np.empty((n, S)), np.empty((n, S)), np.empty((n, S)), np.zeros(3)
    a, b, c = np.empty((N, n)), np.empty((N, n)), np.empty((N, n))
    for c0 in range(0, width, S):
        _transforms(kind, axis, Rp, pp, idx, PT, c0, R, p)
        _pass(parent, kind, axis, mass, lever, Ic, armature, idx, gravity, R, p, ZT, ZT, c0, vel, acc, f, oc)
        _pass(parent, kind, axis, mass, lever, Ic, armature, idx, nog, R, p, ZT, PST, c0, vel, acc, f, oa)
        _pass(parent, kind, axis, mass, lever, Ic, armature, idx, nog, R, p, PST, PSST, c0, vel, acc, f, ob)
        for s in range(min(S, N - c0)):
            for i in range(n):
                a[c0 + s, i], b[c0 + s, i], c[c0 + s, i] = oa[i, s], ob[i, s], oc[i, s]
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
    F = len(fractions)
    N = K * F
    width = (N + S - 1) // S * S
    QT, VT, AT = np.zeros((n, width)), np.zeros((n, width)), np.zeros((n, width))
    peaks = np.zeros(3)
    for k in range(K):
        h = breaks[k + 1] - breaks[k]
        for m in range(F):
            t, col = h * fractions[m], k * F + m
            for i in range(n):  # Horner for q, q' and q''
                x, dx, ddx = coeffs[k, d1 - 1, i], 0.0, 0.0
                for e in range(d1 - 2, -1, -1):
                    ddx = ddx * t + 2.0 * dx
                    dx = dx * t + x
                    x = x * t + coeffs[k, e, i]
                QT[i, col], VT[i, col], AT[i, col] = x, dx, ddx
                peaks[0] = _peak(peaks[0], abs(dx) / vlim[i])
                if alim.shape[0]:
                    peaks[1] = _peak(peaks[1], abs(ddx) / alim[i])
    if tlim.shape[0]:
        R, p, vel, acc, f = _scratch(len(parent))
        o = np.empty((n, S))
        for c0 in range(0, width, S):
            _transforms(kind, axis, Rp, pp, idx, QT, c0, R, p)
            _pass(parent, kind, axis, mass, lever, Ic, armature, idx, gravity, R, p, VT, AT, c0, vel, acc, f, o)
            for s in range(min(S, N - c0)):
                for i in range(n):
                    peaks[2] = _peak(peaks[2], abs(o[i, s]) / tlim[i])
    return peaks
