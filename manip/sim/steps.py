"""The integrators' compiled arithmetic (private to :mod:`manip.sim.core`).

A run's samples are one array S [N+1 x (nq + 3 nv)], each row [q | v | a | tau] (nq = nv). Between
Pinocchio's ABA calls an integrator step is a few vector updates and the finiteness test; each
numpy operation costs about as much as the arithmetic of all of them, so they run here in machine
code. The formulas are those of :mod:`manip.sim.core`'s module doc (semi-implicit Euler: v += a dt
then q += v dt; rk4: the classic stages).

numba compiles on the first call (a few seconds) and caches the machine code on disk (``cache=True``).
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True, nogil=True)
def _store(S, k, nv, a, tau):
    row = S[k]
    for i in range(nv):
        row[2 * nv + i] = a[i]
        row[3 * nv + i] = tau[i]


@njit(cache=True, nogil=True)
def _sane(x, runaway):
    """|x| <= runaway and finite (NaN compares false)."""
    return abs(x) <= runaway and math.isfinite(x)


@njit(cache=True, nogil=True)
def euler(S, k, a, tau, dt, runaway):
    """Records a and tau in row k, writes row k + 1 (v' = v + a dt, q' = q + v' dt) when there is
    one; returns False when row k + 1 is non-finite or has a |v| beyond ``runaway``."""
    nv = a.shape[0]
    _store(S, k, nv, a, tau)
    if k + 1 == S.shape[0]:
        return True
    row, nxt = S[k], S[k + 1]
    ok = True
    for i in range(nv):
        vi = row[nv + i] + dt * a[i]
        qi = row[i] + dt * vi
        nxt[nv + i], nxt[i] = vi, qi
        if not (_sane(vi, runaway) and math.isfinite(qi)):
            ok = False
    return ok


@njit(cache=True, nogil=True)
def stage(S, k, dq, dv, h, q_out, v_out):
    """An rk4 stage's state from row k: q_out = q + h dq, v_out = v + h dv."""
    row = S[k]
    nv = dv.shape[0]
    for i in range(nv):
        q_out[i] = row[i] + h * dq[i]
        v_out[i] = row[nv + i] + h * dv[i]


@njit(cache=True, nogil=True)
def rk4(S, k, a1, a2, a3, a4, tau, dt, runaway, Vs):
    """Records a1 and tau in row k, writes row k + 1 from the stages' accelerations and velocities
    Vs [3 x nv] = (v2, v3, v4) when there is one; returns False as :func:`euler` does."""
    nv = a1.shape[0]
    _store(S, k, nv, a1, tau)
    if k + 1 == S.shape[0]:
        return True
    row, nxt = S[k], S[k + 1]
    sixth = dt / 6.0
    ok = True
    for i in range(nv):
        vi = row[nv + i] + sixth * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i])
        qi = row[i] + sixth * (row[nv + i] + 2.0 * Vs[0, i] + 2.0 * Vs[1, i] + Vs[2, i])
        nxt[nv + i], nxt[i] = vi, qi
        if not (_sane(vi, runaway) and math.isfinite(qi)):
            ok = False
    return ok


__all__ = ["euler", "stage", "rk4"]
