"""The damped least-squares step of batch IK's compiled kernel (private, numba; :mod:`.kernel`):

    step = Jr^T (Jr Jr^T + lam I)^-1 e

by a factorisation of the m x m matrix Jr Jr^T + lam I (pivots floored at 1e-14 of their diagonal), for the
m error rows held (course ch. 6, damped least squares). :func:`damped_step6`, the full pose (m = 6),
is written out on scalars and factors L D L^T instead (the 21 entries of the lower triangle, the
factor, the pivots' reciprocals and the two triangular solves stay in registers; no square roots):
about 0.16 us against 0.26 us for Cholesky's loops on a 6 x 6 array; :func:`damped_step` serves any m.
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True, nogil=True)
def damped_step6(Jr, e, lam, step):
    """step [nv] = Jr^T (Jr Jr^T + lam I)^-1 e for Jr [6 x nv], e [6] (see the module doc): a_ij the
    lower triangle of A = Jr Jr^T + lam I; A = L D L^T with l_ij = w_ij r_j, r_j = 1 / d_j (the pivot
    d_j floored at 1e-14 a_jj, as Cholesky's l_jj^2); y solves L y = e, u solves D L^T u = y."""
    # 80 lines written out on purpose: numba keeps scalars in registers, not small arrays; LDL^T needs
    # no square root on the critical path (checked against numpy's solve in tests/ik/test_kernel_step.py).
    nv = Jr.shape[1]
    a00 = lam
    a10, a11 = 0.0, lam
    a20, a21, a22 = 0.0, 0.0, lam
    a30, a31, a32, a33 = 0.0, 0.0, 0.0, lam
    a40, a41, a42, a43, a44 = 0.0, 0.0, 0.0, 0.0, lam
    a50, a51, a52, a53, a54, a55 = 0.0, 0.0, 0.0, 0.0, 0.0, lam
    for c in range(nv):
        x0, x1, x2, x3, x4, x5 = Jr[0, c], Jr[1, c], Jr[2, c], Jr[3, c], Jr[4, c], Jr[5, c]
        a00 += x0 * x0
        a10 += x1 * x0
        a11 += x1 * x1
        a20 += x2 * x0
        a21 += x2 * x1
        a22 += x2 * x2
        a30 += x3 * x0
        a31 += x3 * x1
        a32 += x3 * x2
        a33 += x3 * x3
        a40 += x4 * x0
        a41 += x4 * x1
        a42 += x4 * x2
        a43 += x4 * x3
        a44 += x4 * x4
        a50 += x5 * x0
        a51 += x5 * x1
        a52 += x5 * x2
        a53 += x5 * x3
        a54 += x5 * x4
        a55 += x5 * x5
    r0 = 1.0 / max(a00, 1e-14 * a00)
    w10 = a10
    l10 = w10 * r0
    w20 = a20
    l20 = w20 * r0
    w30 = a30
    l30 = w30 * r0
    w40 = a40
    l40 = w40 * r0
    w50 = a50
    l50 = w50 * r0
    r1 = 1.0 / max(a11 - w10 * l10, 1e-14 * a11)
    w21 = a21 - w20 * l10
    l21 = w21 * r1
    w31 = a31 - w30 * l10
    l31 = w31 * r1
    w41 = a41 - w40 * l10
    l41 = w41 * r1
    w51 = a51 - w50 * l10
    l51 = w51 * r1
    r2 = 1.0 / max(a22 - w20 * l20 - w21 * l21, 1e-14 * a22)
    w32 = a32 - w30 * l20 - w31 * l21
    l32 = w32 * r2
    w42 = a42 - w40 * l20 - w41 * l21
    l42 = w42 * r2
    w52 = a52 - w50 * l20 - w51 * l21
    l52 = w52 * r2
    r3 = 1.0 / max(a33 - w30 * l30 - w31 * l31 - w32 * l32, 1e-14 * a33)
    w43 = a43 - w40 * l30 - w41 * l31 - w42 * l32
    l43 = w43 * r3
    w53 = a53 - w50 * l30 - w51 * l31 - w52 * l32
    l53 = w53 * r3
    r4 = 1.0 / max(a44 - w40 * l40 - w41 * l41 - w42 * l42 - w43 * l43, 1e-14 * a44)
    w54 = a54 - w50 * l40 - w51 * l41 - w52 * l42 - w53 * l43
    l54 = w54 * r4
    r5 = 1.0 / max(a55 - w50 * l50 - w51 * l51 - w52 * l52 - w53 * l53 - w54 * l54, 1e-14 * a55)
    y0 = e[0]
    y1 = e[1] - l10 * y0
    y2 = e[2] - l20 * y0 - l21 * y1
    y3 = e[3] - l30 * y0 - l31 * y1 - l32 * y2
    y4 = e[4] - l40 * y0 - l41 * y1 - l42 * y2 - l43 * y3
    y5 = e[5] - l50 * y0 - l51 * y1 - l52 * y2 - l53 * y3 - l54 * y4
    u5 = y5 * r5
    u4 = y4 * r4 - l54 * u5
    u3 = y3 * r3 - l43 * u4 - l53 * u5
    u2 = y2 * r2 - l32 * u3 - l42 * u4 - l52 * u5
    u1 = y1 * r1 - l21 * u2 - l31 * u3 - l41 * u4 - l51 * u5
    u0 = y0 * r0 - l10 * u1 - l20 * u2 - l30 * u3 - l40 * u4 - l50 * u5
    for c in range(nv):
        step[c] = Jr[0, c] * u0 + Jr[1, c] * u1 + Jr[2, c] * u2 + Jr[3, c] * u3 + Jr[4, c] * u4 + Jr[5, c] * u5


@njit(cache=True, nogil=True)
def damped_step(Jr, e, lam, A, L, y, step):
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
