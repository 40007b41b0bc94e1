"""TOPP-RA's two passes in compiled code (private; :func:`manip.trajectory.time_optimal` calls it).

The problem is toppra's own (Pham and Pham, "A new approach to time-optimal path parameterization
based on reachability analysis", IEEE T-RO 2018), on the same grid with the same constraints: at
stage i (gridpoint s_i) the variables are x = sd^2 and u = sdd, x_(i+1) = x_i + 2 delta_i u_i, and
the constraints

    A[i, k] u + B[i, k] x <= G[i, k]   (every k),   XLO[i] <= x <= XHI[i]

(toppra's canonical linear constraints F (a u + b x + c) <= g, interpolated over the interval, and its
bounds on x). Each stage's linear programme has two variables, so it is solved exactly here: u is
eliminated (Fourier-Motzkin: every pair of an upper and a lower bound on u gives a bound on x), where
toppra calls its seidel solver from a Python loop. The backward pass computes the controllable sets
K_i, the forward pass takes the largest u_i that keeps x_(i+1) in K_(i+1), with toppra's guards
against rounding (x_(i+1) reduced by max(1e-8, 1e-4 x), a retry with x_i reduced by 0.1 %).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

TINY = 1e-8  # toppra.constants.TINY
EPS = 1e-12  # |coefficient of u| below this: a bound on x alone
MAX_TRIES = 100  # toppra's retries of a forward step


@njit(cache=True, nogil=True)
def _x_range(A, B, G, i, xlo, xhi, klo, khi, delta):
    """(lowest, highest) x at stage i for which some u satisfies its rows and x + 2 delta u in
    [klo, khi]; (nan, nan) when none does."""
    m = A.shape[1]
    n = m + 2
    a = np.empty(n)
    b = np.empty(n)
    g = np.empty(n)
    for k in range(m):
        a[k], b[k], g[k] = A[i, k], B[i, k], G[i, k]
    a[m], b[m], g[m] = 2.0 * delta, 1.0, khi
    a[m + 1], b[m + 1], g[m + 1] = -2.0 * delta, -1.0, -klo
    lo, hi = xlo, xhi
    for k in range(n):  # rows without u
        if abs(a[k]) <= EPS:
            if b[k] > 0.0:
                hi = min(hi, g[k] / b[k])
            elif b[k] < 0.0:
                lo = max(lo, g[k] / b[k])
            elif g[k] < 0.0:
                return math.nan, math.nan
    for k in range(n):  # an upper bound on u (a > 0) against each lower bound (a < 0)
        if a[k] <= EPS:
            continue
        for j in range(n):
            if a[j] >= -EPS:
                continue
            alpha = a[k] * b[j] - a[j] * b[k]
            beta = a[k] * g[j] - a[j] * g[k]
            if alpha > 0.0:
                hi = min(hi, beta / alpha)
            elif alpha < 0.0:
                lo = max(lo, beta / alpha)
            elif beta < 0.0:
                return math.nan, math.nan
    if not lo <= hi:
        return math.nan, math.nan
    return lo, hi


@njit(cache=True, nogil=True)
def _u_max(A, B, G, i, x, klo, khi, delta):
    """The largest u at stage i with x fixed (its rows and x + 2 delta u in [klo, khi]), nan if none."""
    lo, hi = (klo - x) / (2.0 * delta), (khi - x) / (2.0 * delta)
    for k in range(A.shape[1]):
        r = G[i, k] - B[i, k] * x
        if A[i, k] > EPS:
            hi = min(hi, r / A[i, k])
        elif A[i, k] < -EPS:
            lo = max(lo, r / A[i, k])
        elif r < -1e-9 * max(1.0, abs(G[i, k])):
            return math.nan
    if not lo <= hi + 1e-9 * max(1.0, abs(hi)):
        return math.nan
    return hi


@njit(cache=True, nogil=True)
def topp(deltas, A, B, G, XLO, XHI):
    """(xs [N + 1] of a rest-to-rest parametrization, the first stage whose controllable set is
    empty or -1): the backward pass (controllable sets), then the greedy forward pass (module doc).
    deltas [N], A, B, G [N x m] (stage N has only its bounds on x), XLO, XHI [N + 1]."""
    N = deltas.shape[0]
    K = np.zeros((N + 1, 2))
    xs = np.full(N + 1, math.nan)
    K[N, 0], K[N, 1] = 0.0, 0.0
    if XLO[N] > 0.0 or XHI[N] < 0.0:
        return xs, N
    for i in range(N - 1, -1, -1):
        lo, hi = _x_range(A, B, G, i, XLO[i], XHI[i], K[i + 1, 0], K[i + 1, 1], deltas[i])
        if not lo <= hi:
            return xs, i
        K[i, 0], K[i, 1] = max(lo, 0.0), hi
    if K[0, 0] > 1e-5:  # toppra's SMALL: the start at rest is not controllable
        return xs, 0
    xs[0] = 0.0
    i, tries = np.int64(0), 0  # not the literal 0: _u_max(..., i, ...) would compile for Literal[int](0) too
    while i < N:
        u = _u_max(A, B, G, i, xs[i], K[i + 1, 0], K[i + 1, 1], deltas[i])
        if u != u:
            if tries < MAX_TRIES:
                xs[i] = max(xs[i] - TINY, 0.999 * xs[i])
                tries += 1
                continue
            xs[i + 1 :] = math.nan
            return xs, i
        tries = 0
        x_next = xs[i] + 2.0 * deltas[i] * u
        x_next = max(x_next - TINY, 0.9999 * x_next)
        xs[i + 1] = min(K[i + 1, 1], max(K[i + 1, 0], x_next))
        i += 1
    return xs, -1


@njit(cache=True, nogil=True)
def _horner3(coeffs, k, t, i):
    """(q, q', q'') of joint i of piece k at local time t (the piece's coefficients by ascending power)."""
    d1 = coeffs.shape[1]
    x, dx, ddx = coeffs[k, d1 - 1, i], 0.0, 0.0
    for e in range(d1 - 2, -1, -1):
        ddx = ddx * t + 2.0 * dx
        dx = dx * t + x
        x = x * t + coeffs[k, e, i]
    return x, dx, ddx


@njit(cache=True, nogil=True)
def _piece(breaks, s):
    """The piece of a point s (the one it starts, the last at the end), as Trajectory evaluates it."""
    K = len(breaks) - 1
    lo, hi = 0, K  # the largest k with breaks[k] <= s, clipped to [0, K - 1]
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if breaks[mid] <= s:
            lo = mid
        else:
            hi = mid - 1
    return min(lo, K - 1)


@njit(cache=True, nogil=True)
def grid_terms(breaks, coeffs, grid):
    """(P, PS, PSS, PEAK) [N x n] of the path q(s) (breaks [K + 1], coeffs [K x (d + 1) x n] in local
    s) on the sorted grid [N] (its breakpoints among it): q, q', q'' at each gridpoint, and the largest
    |q'_j| over the intervals next to it (of a cubic piece exactly: its ends or the vertex of the
    quadratic q'; of another degree at 8 more points of each interval)."""
    K, d1, n = coeffs.shape
    N = len(grid)
    P, PS, PSS = np.empty((N, n)), np.empty((N, n)), np.empty((N, n))
    for g in range(N):
        k = _piece(breaks, grid[g])
        t = grid[g] - breaks[k]
        for i in range(n):
            P[g, i], PS[g, i], PSS[g, i] = _horner3(coeffs, k, t, i)
    peak = np.empty((N - 1, n))  # per interval
    for g in range(N - 1):
        lo, hi = grid[g], grid[g + 1]
        k = _piece(breaks, 0.5 * (lo + hi))
        for i in range(n):
            m = max(abs(PS[g, i]), abs(PS[g + 1, i]))
            if d1 == 4:  # q' = c1 + 2 c2 t + 3 c3 t^2: its vertex t* = -c2 / (3 c3), when inside
                c1, c2, c3 = coeffs[k, 1, i], coeffs[k, 2, i], coeffs[k, 3, i]
                t = -c2 / (3.0 * c3) if c3 != 0.0 else 0.0
                t = min(max(breaks[k] + t, lo), hi) - breaks[k]
                m = max(m, abs(c1 + 2.0 * c2 * t + 3.0 * c3 * t * t))
            else:
                for f in range(1, 9):
                    m = max(m, abs(_horner3(coeffs, k, lo + f / 9.0 * (hi - lo) - breaks[k], i)[1]))
            peak[g, i] = m
    PEAK = np.empty((N, n))
    for i in range(n):
        PEAK[0, i], PEAK[N - 1, i] = peak[0, i], peak[N - 2, i]
        for g in range(1, N - 1):
            PEAK[g, i] = max(peak[g - 1, i], peak[g, i])
    return P, PS, PSS, PEAK


@njit(cache=True, nogil=True)
def stage_rows(deltas, a, b, c, upper, lower):
    """(A, B, G) [N - 1 x 4 L n] of :func:`topp` from L second-order limits lower <= a(s) sdd + b(s)
    sd^2 + c(s) <= upper (a, b, c [L x N x n] at the gridpoints; upper, lower [L x n]), interpolated as
    toppra's Interpolation scheme does: the rows of gridpoint i, and those of i + 1 written in (u_i,
    x_i): a_(i+1) + 2 delta_i b_(i+1), b_(i+1)."""
    L, N, n = a.shape
    A, B, G = np.empty((N - 1, 4 * L * n)), np.empty((N - 1, 4 * L * n)), np.empty((N - 1, 4 * L * n))
    for i in range(N - 1):
        col = 0
        for l in range(L):
            for j in range(n):
                a0, b0, c0 = a[l, i, j], b[l, i, j], c[l, i, j]
                b1, c1 = b[l, i + 1, j], c[l, i + 1, j]
                a1 = a[l, i + 1, j] + 2.0 * deltas[i] * b1
                A[i, col], B[i, col], G[i, col] = a0, b0, upper[l, j] - c0
                A[i, col + 1], B[i, col + 1], G[i, col + 1] = -a0, -b0, c0 - lower[l, j]
                A[i, col + 2], B[i, col + 2], G[i, col + 2] = a1, b1, upper[l, j] - c1
                A[i, col + 3], B[i, col + 3], G[i, col + 3] = -a1, -b1, c1 - lower[l, j]
                col += 4
    return A, B, G


@njit(cache=True, nogil=True)
def compose(breaks, coeffs, ss, vs, us):
    """[M x (2 d + 1) x n]: q(s(tau)) on each interval [ss_i, ss_(i+1)] (M = len(ss) - 1, each inside
    one piece of the path), s(tau) = ss_i + vs_i tau + us_i tau^2 / 2 (toppra's ConstAccel), as the
    coefficients of tau^p: sum_p c_p sigma^p with sigma = s - b_k, by the powers of sigma's quadratic."""
    K, d1, n = coeffs.shape
    d = d1 - 1
    M = len(ss) - 1
    out = np.zeros((M, 2 * d + 1, n))
    pw = np.zeros((d1, 2 * d + 1))  # pw[p] = coefficients of sigma^p
    for m in range(M):
        k = _piece(breaks, 0.5 * (ss[m] + ss[m + 1]))
        s0, s1, s2 = ss[m] - breaks[k], vs[m], 0.5 * us[m]
        pw[:, :] = 0.0
        pw[0, 0] = 1.0
        for p in range(1, d1):
            for e in range(2 * p - 2, -1, -1):  # sigma^(p - 1) has degree 2 (p - 1)
                x = pw[p - 1, e]
                if x != 0.0:
                    pw[p, e] += s0 * x
                    pw[p, e + 1] += s1 * x
                    pw[p, e + 2] += s2 * x
        for p in range(d1):
            for e in range(2 * p + 1):
                x = pw[p, e]
                for i in range(n):
                    out[m, e, i] += x * coeffs[k, p, i]
    return out


@njit(cache=True, nogil=True)
def spline_coefficients(s, P):
    """[m - 1 x 4 x n]: the cubic spline through the points P [m x n] at the increasing knots s [m],
    in local s, as scipy's ``CubicSpline(s, P, bc_type="not-a-knot" if m > 3 else "natural")`` gives
    it (a straight segment for m = 2): the slopes' linear system, solved by LAPACK as numpy would."""
    m, n = P.shape
    h = np.empty(m - 1)
    delta = np.empty((m - 1, n))  # chord slopes
    for k in range(m - 1):
        h[k] = s[k + 1] - s[k]
        for j in range(n):
            delta[k, j] = (P[k + 1, j] - P[k, j]) / h[k]
    c = np.zeros((m - 1, 4, n))
    if m == 2:
        for j in range(n):
            c[0, 0, j], c[0, 1, j] = P[0, j], delta[0, j]
        return c
    M, r = np.zeros((m, m)), np.zeros((m, n))
    for i in range(1, m - 1):
        M[i, i - 1], M[i, i], M[i, i + 1] = h[i], 2.0 * (h[i - 1] + h[i]), h[i - 1]
        for j in range(n):
            r[i, j] = 3.0 * (h[i] * delta[i - 1, j] + h[i - 1] * delta[i, j])
    if m > 3:  # not-a-knot: the third derivative continuous at the second and the second-last knots
        d = h[0] + h[1]
        M[0, 0], M[0, 1] = h[1], d
        e = h[m - 2] + h[m - 3]
        M[m - 1, m - 1], M[m - 1, m - 2] = h[m - 3], e
        for j in range(n):
            r[0, j] = ((h[0] + 2.0 * d) * h[1] * delta[0, j] + h[0] ** 2 * delta[1, j]) / d
            r[m - 1, j] = (h[m - 2] ** 2 * delta[m - 3, j] + (2.0 * e + h[m - 2]) * h[m - 3] * delta[m - 2, j]) / e
    else:  # natural: no second derivative at the ends
        M[0, 0], M[0, 1], M[m - 1, m - 2], M[m - 1, m - 1] = 2.0, 1.0, 1.0, 2.0
        for j in range(n):
            r[0, j], r[m - 1, j] = 3.0 * delta[0, j], 3.0 * delta[m - 2, j]
    slopes = np.linalg.solve(M, r)
    for k in range(m - 1):
        for j in range(n):
            t = (slopes[k, j] + slopes[k + 1, j] - 2.0 * delta[k, j]) / h[k]
            c[k, 0, j], c[k, 1, j] = P[k, j], slopes[k, j]
            c[k, 2, j], c[k, 3, j] = (delta[k, j] - slopes[k, j]) / h[k] - t, t / h[k]
    return c
