"""The samples of a lower bound of the clearance (a sphere checker's) along a trajectory, and the
stretches they certify by the motion bound (1): :func:`sphere_cover` for all the checked pairs at once,
:func:`hard_pairs` for each pair on its own; coal's advancement runs only on what they leave
(:mod:`manip.planning.certify.core`'s module doc).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ...trajectory import Trajectory
from .advance import CLEARANCES, STEP
from .bounds import cached_speed_bounds, scene_tables

if TYPE_CHECKING:
    from ...collision import Scene

SPHERE_SPACING = 0.05  #: [m] of motion (1) between the first samples of :func:`sphere_cover`
MAX_SPHERE_SAMPLES = 50_000  #: sphere clearances of one certificate (about 1 us each in batches)
_SPHERE_ROUNDS = 12  # rounds of samples added in the gaps, each one batch
_PER_GAP = 256  # samples added in one gap per round
PAIR_SPACING = 0.01  #: [m] of a pair's motion (1) between the samples of :func:`hard_pairs`
MAX_PAIR_SAMPLES = 512  #: per-pair sphere clearances of one gap


def sphere_cover(scene: Scene, traj: Trajectory, clearance, rates) -> tuple[list[tuple[float, float]], int]:
    """(the time intervals [(t_a, t_b)] of ``traj`` that the lower bounds ``clearance`` (Q [N x nq] ->
    [N], m) leave uncertified, the samples taken): samples at :data:`SPHERE_SPACING` of motion (1)
    (``rates`` = :func:`motion_rates` of all the checked pairs), then more in each gap between the
    certified stretches, in batches, until they close or a sample there is not clear (bound - margin
    below :data:`CLEARANCES` [0]: coal decides that gap). A sample u of the motion (1), clear by r,
    certifies [u - r, u + r]."""
    times, w = rates
    C = np.concatenate([[0.0], np.cumsum(w * np.diff(times))])
    total, floor, margin = float(C[-1]), CLEARANCES[0], float(getattr(scene, "margin", 0.0))
    u = np.linspace(0.0, total, max(2, math.ceil(total / SPHERE_SPACING) + 1))
    r = np.empty(0)
    U = np.empty(0)
    n = 0
    for _ in range(_SPHERE_ROUNDS):
        Q = traj.positions(_time_of(u, C, times))
        d = (np.asarray(clearance(Q), dtype=float) - margin) * STEP
        n += len(u)
        U, r = np.concatenate([U, u]), np.concatenate([r, np.where(d >= floor, d, 0.0)])
        order = np.argsort(U, kind="stable")
        U, r = U[order], r[order]
        gaps = _gaps(U, r, total)
        fill = [(a, b, s) for a, b, s in gaps if s >= floor]
        if not fill or n >= MAX_SPHERE_SAMPLES:
            break
        u = np.concatenate([a + (b - a) * (np.arange(k) + 0.5) / k for a, b, k in _counts(fill)])
    if total <= 0.0:  # no motion (1) at all: one configuration, certified only if it is clear
        return ([] if (r > 0).all() else [(0.0, float(times[-1]))]), n
    return [(float(_time_of(a, C, times)), float(_time_of(b, C, times))) for a, b, _ in _gaps(U, r, total)], n


def hard_pairs(scene: Scene, traj: Trajectory, gaps, pair_clearance) -> tuple[list, int]:
    """([((t_a, t_b), the pairs coal must check there or None: all)], samples taken): each gap that
    :func:`sphere_cover` left, sampled at :data:`PAIR_SPACING` of the fastest pair's motion (1) (at
    most :data:`MAX_PAIR_SAMPLES`); pair p is certified on the gap when its own samples, each clear
    by r beyond the margin (at least :data:`CLEARANCES` [0]), cover its motion (1) there, every point
    within r of a sample's: the others are left to coal."""
    f, index = pair_clearance
    index = np.asarray(index, dtype=int)
    tables = scene_tables(scene)
    times, S = cached_speed_bounds(traj)
    a, b = np.array(tables["pairs"])[index].T
    R, moves = tables["R"], tables["moves"]
    P = (R[a] + R[b]) * (moves[a] ^ moves[b])
    if not np.isfinite(P[moves[a] ^ moves[b]]).all():
        return [(gap, None) for gap in gaps], 0
    C = np.vstack(
        [np.zeros(len(index)), np.cumsum((S @ np.where(np.isfinite(P), P, 0.0).T) * np.diff(times)[:, None], axis=0)]
    )
    margin, out, n = float(getattr(scene, "margin", 0.0)), [], 0
    for t_a, t_b in gaps:
        Ca, Cb = _rows_at(np.array([t_a, t_b]), times, C)
        m = int(min(max(math.ceil(float((Cb - Ca).max()) / PAIR_SPACING) + 1, 2), MAX_PAIR_SAMPLES))
        T = np.linspace(t_a, t_b, m)
        D = (np.asarray(f(traj.positions(T)), dtype=float) - margin) * STEP  # [m x P]
        n += m
        Cs = _rows_at(T, times, C)  # [m x P]
        hard, holes = [], []
        for k in _maybe_uncovered(Cs, D, Ca, Cb).tolist():
            left = _uncovered(Cs[:, k], D[:, k], Ca[k], Cb[k])
            if left:
                hard.append(index[k])
                holes += [(float(T[i]), float(T[j])) for i, j in left]
        for span in _merged(holes):
            out.append((span, np.array(hard, dtype=int)))
    return out, n


def _rows_at(T: np.ndarray, times: np.ndarray, C: np.ndarray) -> np.ndarray:
    """[len(T) x P]: each column of C [len(times) x P] interpolated linearly at the times T (within
    [times[0], times[-1]], ``times`` increasing), as ``np.interp`` of each column."""
    k = np.clip(np.searchsorted(times, T, side="right") - 1, 0, len(times) - 2)
    h = times[k + 1] - times[k]
    w = np.clip(np.divide(T - times[k], h, out=np.zeros(len(T)), where=h > 0), 0.0, 1.0)[:, None]
    return C[k] + w * (C[k + 1] - C[k])


def _maybe_uncovered(c: np.ndarray, d: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The columns (pairs) of c, d [m x P] that :func:`_uncovered` must look at: all but those whose
    every sample is clear (d >= CLEARANCES [0]) and whose intervals [c - d, c + d] chain from lo to
    hi without a hole (:func:`_uncovered`'s own test on such a column, for all columns at once)."""
    ok = (d >= CLEARANCES[0]).all(axis=0)
    reach = np.maximum.accumulate(c + d, axis=0)
    holes = (c[0] - d[0] > lo) | (reach[-1] < hi) | (c[1:] - d[1:] > reach[:-1]).any(axis=0)
    return np.flatnonzero(~ok | holes)


def _uncovered(c: np.ndarray, d: np.ndarray, lo: float, hi: float) -> list[tuple[int, int]]:
    """The sample index ranges (i, j) between which the intervals [c_i - d_i, c_i + d_i] of the samples
    clear by d_i >= CLEARANCES [0] (c nondecreasing, from c[0] = lo to c[-1] = hi) leave a hole."""
    ok = np.flatnonzero(d >= CLEARANCES[0])
    last = len(c) - 1
    if not len(ok):  # no sample is clear: nothing certifies the pair, whether or not it moves
        return [(0, last)]
    reach = np.maximum.accumulate(c[ok] + d[ok])
    out = [(0, int(ok[0]))] if c[ok[0]] - d[ok[0]] > lo else []
    out += [(int(ok[i]), int(ok[i + 1])) for i in np.flatnonzero(c[ok[1:]] - d[ok[1:]] > reach[:-1]).tolist()]
    return out + ([(int(ok[-1]), last)] if reach[-1] < hi else [])


def _merged(spans: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """The union of the time intervals ``spans``, as disjoint sorted intervals."""
    out: list[tuple[float, float]] = []
    for a, b in sorted(spans):
        if out and a <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], b))
        else:
            out.append((a, b))
    return out


def _gaps(U: np.ndarray, r: np.ndarray, total: float) -> list[tuple[float, float, float]]:
    """The stretches (a, b, s) of [0, total] that no [U_i - r_i, U_i + r_i] (r_i > 0, U sorted)
    covers; s the smaller clearance of the samples next to it, or 0 where a sample that is not clear
    (r = 0) lies in it or it reaches an end of the trajectory uncovered (coal decides those)."""
    ok = r > 0
    Uk, rk = U[ok], r[ok]
    ends = np.maximum.accumulate(Uk + rk) if len(Uk) else np.empty(0)  # covered up to, from the left
    starts = np.minimum.accumulate((Uk - rk)[::-1])[::-1] if len(Uk) else np.empty(0)  # from the right
    lo, hi = np.concatenate([[0.0], ends]), np.concatenate([starts, [total]])
    blocked = U[~ok]
    out = []
    for k in np.flatnonzero(lo < hi).tolist():
        a, b = float(lo[k]), float(hi[k])
        unclear = bool(((blocked >= a) & (blocked <= b)).any())
        s = 0.0 if unclear or k == 0 or k == len(Uk) else float(min(rk[k - 1], rk[k]))
        out.append((max(a - 1e-12, 0.0), min(b + 1e-12, total), s))
    return out


def _counts(fill) -> list[tuple[float, float, int]]:
    """(a, b, samples) for each gap (a, b, s) to fill: pieces of at most 2 s, at most :data:`_PER_GAP`."""
    return [(a, b, int(min(max(math.ceil((b - a) / (2.0 * s)), 1), _PER_GAP))) for a, b, s in fill]


def _time_of(u, C: np.ndarray, times: np.ndarray):
    """The time(s) at which the bound (1) from t = 0 reaches u (C nondecreasing over ``times``)."""
    return np.interp(u, C, times)


#: the interval arithmetic of the covers, for the segment certificate's stages (:mod:`.segment`): the
#: stretches samples leave uncovered (one lower bound for all pairs; one pair's), and the samples to add
gaps, fill_counts, uncovered, merged = _gaps, _counts, _uncovered, _merged

__all__ = ["sphere_cover", "gaps", "fill_counts", "uncovered", "merged"]
