"""The task-space terms' compiled arithmetic (private to :mod:`manip.taskspace`).

From Pinocchio's outputs (the upper triangle of M^-1, the 6 x nv frame Jacobian and its time
variation, g and the nonlinear effects h = C v + g) to Lambda, mu, p, J_bar and N (the definitions
are in :mod:`manip.taskspace.dynamics`). It is a dozen small products: numpy would spend about 1 us on
each call's overhead, as long as the Pinocchio calls themselves, so they run here in machine code.

numba compiles the kernel on its first call (a few seconds) and caches the machine code on disk
(``cache=True``: beside this file, or in numba's user cache when that is read-only).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def terms(Mu, J6, dJ6, v, g, h, rows, moving, lam, tol, out):
    """Fills ``out`` = (Minv, J, dJv, A, Lambda, mu, p, J_bar, N), arrays of their shapes (allocated by
    the caller: an array numba returns costs more to hand back than this arithmetic), with
    A = J M^-1 J^T + lam I; returns ``regular``: True when tr(A) tr(A^-1) < 1 / tol proves
    cond(A) < 1 / tol (an SPD A's condition number is at most that product), so that no
    eigen-decomposition is needed."""
    # long on purpose: one compiled pass from Pinocchio's outputs to the terms; split into several
    # compiled functions, each would pass the same arrays again
    Minv, J, dJv, A, Lambda, mu, p, J_bar, N = out
    nv, m = Mu.shape[0], rows.shape[0]
    for i in range(nv):
        for j in range(i, nv):
            Minv[i, j] = Mu[i, j]
            Minv[j, i] = Mu[i, j]
    for a in range(m):
        r = rows[a]
        s = 0.0
        for k in range(nv):
            J[a, k] = J6[r, k]
            if moving:
                s += dJ6[r, k] * v[k]
        dJv[a] = s
    JMinv = np.zeros((m, nv))
    for a in range(m):
        for k in range(nv):
            s = 0.0
            for i in range(nv):
                s += J[a, i] * Minv[i, k]
            JMinv[a, k] = s
    for a in range(m):
        for b in range(m):
            s = 0.0
            for k in range(nv):
                s += JMinv[a, k] * J[b, k]
            A[a, b] = s
        A[a, a] += lam
    spd = _spd_inverse(A, Lambda)
    tr, tr_inv = 0.0, 0.0
    for a in range(m):
        tr += A[a, a]
        tr_inv += Lambda[a, a]
    regular = spd and tr > 0.0 and tr_inv > 0.0 and tr * tr_inv * tol < 1.0
    for a in range(m):
        for b in range(a + 1, m):
            x = 0.5 * (Lambda[a, b] + Lambda[b, a])
            Lambda[a, b] = x
            Lambda[b, a] = x
    bias, grav = np.empty(m), np.empty(m)  # J M^-1 C v - dJ v, J M^-1 g
    for a in range(m):
        sb, sg = 0.0, 0.0
        for k in range(nv):
            sg += JMinv[a, k] * g[k]
            if moving:
                sb += JMinv[a, k] * (h[k] - g[k])
        bias[a] = sb - dJv[a]
        grav[a] = sg
    for a in range(m):
        mu[a], p[a] = 0.0, 0.0
        for b in range(m):
            mu[a] += Lambda[a, b] * bias[b]
            p[a] += Lambda[a, b] * grav[b]
    for k in range(nv):
        for b in range(m):
            s = 0.0
            for a in range(m):
                s += JMinv[a, k] * Lambda[a, b]
            J_bar[k, b] = s
    for i in range(nv):
        for j in range(nv):
            s = 0.0
            for a in range(m):
                s += J_bar[i, a] * J[a, j]
            N[i, j] = (1.0 if i == j else 0.0) - s
    return regular


@njit(cache=True, nogil=True)
def _spd_inverse(A, out):
    """out = A^-1 by Cholesky and True, for a symmetric positive definite A; out = NaN and False when
    A is not."""
    m = A.shape[0]
    L = np.zeros((m, m))
    for j in range(m):
        s = A[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        if not s > 0.0:
            out[:, :] = np.nan
            return False
        L[j, j] = np.sqrt(s)
        for i in range(j + 1, m):
            s = A[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            L[i, j] = s / L[j, j]
    Li = np.zeros((m, m))  # L^-1, lower triangular
    for j in range(m):
        Li[j, j] = 1.0 / L[j, j]
        for i in range(j + 1, m):
            s = 0.0
            for k in range(j, i):
                s -= L[i, k] * Li[k, j]
            Li[i, j] = s / L[i, i]
    for i in range(m):  # A^-1 = L^-T L^-1
        for j in range(i, m):
            s = 0.0
            for k in range(j, m):
                s += Li[k, i] * Li[k, j]
            out[i, j] = s
            out[j, i] = s
    return True
