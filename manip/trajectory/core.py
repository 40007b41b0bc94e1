"""The Trajectory type: a piecewise polynomial q(t) in joint space (course notes, chapter 7).

Every generator of :mod:`manip.trajectory` returns one: on each interval [t_k, t_k+1] of its
breakpoints, each joint is a polynomial in the local time tau = t - t_k. Evaluation is vectorised
(one ``searchsorted`` and a Horner scheme over all samples and joints at once); derivatives are exact.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from collections.abc import Iterable
from typing import TYPE_CHECKING

import numpy as np

from .._util import checks as _checks
from .._util.types import ArrayLike
from ..errors import ArgumentError, OptionError
from ..limits import MAX_SAMPLES, check_count

if TYPE_CHECKING:
    from ..robot.robot import Robot


class Trajectory:
    """q(t) [n] for t in [0, duration], with exact qd(t) and qdd(t).

    Args:
        breaks: [K + 1] increasing times, breaks[0] = 0 [s].
        coeffs: [K x (d + 1) x n]: coeffs[k, p, j] multiplies tau^p on interval k for joint j.
        name: what generated it (shown in plots and reports).

    Outside [0, duration] the trajectory holds its end points (zero velocity and acceleration).

    Example (notes, chapter 7: a cubic from 0 to 1 rad in 2 s, at rest at both ends):
        >>> from manip.trajectory import cubic
        >>> traj = cubic([0.0], [1.0], 2.0)
        >>> q, qd, qdd = traj(1.0)
        >>> float(q[0]), float(qd[0])
        (0.5, 0.75)
    """

    def __init__(self, breaks: ArrayLike, coeffs: ArrayLike, name: str = "trajectory", _checked: bool = False):
        if not _checked:  # the generators pass arrays they have already checked
            breaks = _checks.array(breaks, (-1,), "breaks")
            coeffs = _checks.array(coeffs, (-1, -1, -1), "coeffs")
            if len(breaks) < 2 or coeffs.shape[0] != len(breaks) - 1:
                raise ArgumentError(
                    f"Trajectory: {len(breaks)} breaks for {coeffs.shape[0]} intervals", argument="breaks"
                )
            if breaks[0] != 0.0 or (np.diff(breaks) <= 0).any():
                raise ArgumentError("Trajectory: breaks must start at 0 and increase strictly", argument="breaks")
        self._breaks: np.ndarray = np.asarray(breaks)  # arrays already (checked above, or by a generator)
        self._c: np.ndarray = np.asarray(coeffs)
        coeffs = self._c
        K, d1, n = coeffs.shape
        p = np.arange(d1, dtype=float)
        flat = coeffs.reshape(K, d1 * n)  # rows of contiguous coefficients: one fast product each
        self._c1 = (flat[:, n:] * np.repeat(p[1:], n)).reshape(K, d1 - 1, n) if d1 >= 2 else np.zeros((K, 1, n))
        self._c2 = (
            (flat[:, 2 * n :] * np.repeat(p[2:] * (p[2:] - 1), n)).reshape(K, d1 - 2, n)
            if d1 >= 3
            else np.zeros((K, 1, n))
        )
        self.name = name
        self._one: tuple[list, float, np.ndarray] | None = (
            None  # what evaluation at one time needs, built on its first use (see _at)
        )

    # ------------------------------------------------------------------ properties

    @property
    def duration(self) -> float:
        """Total duration [s]."""
        return float(self._breaks[-1])

    @property
    def n(self) -> int:
        """Number of joints."""
        return self._c.shape[2]

    @property
    def breaks(self) -> np.ndarray:
        """Interval boundaries [s] (a copy)."""
        return self._breaks.copy()

    @property
    def coeffs(self) -> np.ndarray:
        """Polynomial coefficients [K x (d + 1) x n] in local time (a copy)."""
        return self._c.copy()

    def __repr__(self) -> str:
        return f"Trajectory({self.name!r}, n={self.n}, duration={self.duration:.6g} s, {len(self._c)} pieces)"

    # ------------------------------------------------------------------ evaluation

    def __call__(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, qd, qdd) at time(s) t [s]: shapes (n,) for a scalar t, (N, n) for an array."""
        if isinstance(t, float):  # one time (np.float64 too): a controller's call at every step
            return self._at(t)
        scalar = np.ndim(t) == 0
        ts = np.atleast_1d(np.asarray(t, dtype=float))
        if ts.ndim != 1 or not np.isfinite(ts).all():
            raise _checks.ShapeError("t", "a finite time or 1-D array of times", value=t)
        q, qd, qdd = self._eval(ts)
        return (q[0], qd[0], qdd[0]) if scalar else (q, qd, qdd)

    def positions(self, t: ArrayLike) -> np.ndarray:
        """q only [N x n; rad or m] at the times t [N; s] (1-D, clipped to [0, duration]): bit-identical
        to ``self(t)[0]`` (the same arithmetic), without the velocities and accelerations a call also
        computes (a dense check, a certificate's samples). ShapeError names ``t`` if it is not 1-D
        or not finite."""
        ts = np.asarray(t, dtype=float)
        if ts.ndim != 1 or not np.isfinite(ts).all():
            raise _checks.ShapeError("t", "a 1-D array of finite times", value=t)
        return self._q(np.clip(ts, 0.0, self._breaks[-1]))[0]

    def _q(self, tc: np.ndarray):
        """(q [N x n], what the derivatives reuse: ("powers", P) on one piece, ("pieces", (k, tau))
        on several) at the times tc [N], already within [0, duration]."""
        b = self._breaks
        if len(b) == 2:  # one piece: the powers of the times and a matrix product
            d = self._c.shape[1] - 1
            P = np.empty((len(tc), d + 1))
            P[:, 0] = 1.0
            if d >= 1:
                P[:, 1] = tc
            for p in range(2, d + 1):
                np.multiply(P[:, p - 1], tc, out=P[:, p])
            return P @ self._c[0], ("powers", P)
        k = np.clip(np.searchsorted(b, tc, side="right") - 1, 0, len(b) - 2)
        tau = (tc - b[k])[:, None]
        return _horner(self._c, k, tau), ("pieces", (k, tau))

    def _eval(self, ts: np.ndarray):
        b = self._breaks
        before, after = ts < 0.0, ts > b[-1]
        tc = np.clip(ts, 0.0, b[-1])
        d = self._c.shape[1] - 1
        q, (how, kept) = self._q(tc)
        if how == "powers":  # one piece: two more matrix products
            P = kept
            qd = P[:, :d] @ self._c1[0] if d >= 1 else np.zeros_like(q)
            qdd = P[:, : d - 1] @ self._c2[0] if d >= 2 else np.zeros_like(q)
        else:
            k, tau = kept
            qd, qdd = _horner(self._c1, k, tau), _horner(self._c2, k, tau)
        if before.any() or after.any():  # held at the end points
            qd[before | after] = 0.0
            qdd[before | after] = 0.0
        return q, qd, qdd

    def _at(self, t: float):
        """(q, qd, qdd) [n each] at one time: the interval by bisection, then one product of the powers
        of the local time with the interval's coefficients of q, qd and qdd side by side (about 3 us,
        against about 25 us through the vectorised path)."""
        if not math.isfinite(t):
            raise _checks.ShapeError("t", "a finite time or 1-D array of times", value=t)
        if self._one is None:
            K, d1, n = self._c.shape
            c1 = np.zeros((K, d1, n))
            c1[:, : self._c1.shape[1]] = self._c1
            c2 = np.zeros((K, d1, n))
            c2[:, : self._c2.shape[1]] = self._c2
            self._one = (self._breaks.tolist(), float(self._breaks[-1]), np.concatenate([self._c, c1, c2], axis=2))
        breaks, end, C = self._one
        tc = 0.0 if t < 0.0 else (end if t > end else t)
        k = min(bisect_right(breaks, tc), len(breaks) - 1) - 1
        tau, p, powers = tc - breaks[k], 1.0, []
        for _ in range(C.shape[1]):
            powers.append(p)
            p *= tau
        row = np.dot(powers, C[k])
        n = self._c.shape[2]
        if tc != t:  # held at the end points
            return row[:n], np.zeros(n), np.zeros(n)
        return row[:n], row[n : 2 * n], row[2 * n :]

    def derivative(self, ts: np.ndarray, order: int) -> np.ndarray:
        """Only q (order 0), qd (1) or qdd (2) at the times ts [N] (inside [0, duration]) -> [N x n]."""
        if isinstance(order, bool) or order not in (0, 1, 2):
            raise OptionError("order", order, ("0", "1", "2"))
        b = self._breaks
        tc = np.clip(ts, 0.0, b[-1])
        k = (
            np.zeros(len(tc), dtype=int)
            if len(b) == 2
            else np.clip(np.searchsorted(b, tc, side="right") - 1, 0, len(b) - 2)
        )
        return _horner((self._c, self._c1, self._c2)[order], k, (tc - b[k])[:, None])

    def sample(self, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(t [N], Q, QD, QDD [N x n]) at t = 0, dt, 2 dt, ..., duration (the last sample at duration)."""
        dt = _checks.positive(dt, "dt")
        check_count("dt", dt, self.duration / dt + 1, MAX_SAMPLES, "samples")
        n = int(np.floor(self.duration / dt + 1e-9))
        t = np.arange(n + 1) * dt
        if self.duration - t[-1] > 1e-9 * max(1.0, self.duration):
            t = np.append(t, self.duration)
        return (t, *self._eval(t))

    # ------------------------------------------------------------------ composition

    def then(self, other: Trajectory) -> Trajectory:
        """This trajectory followed by ``other`` (which should start where this one ends)."""
        if not isinstance(other, Trajectory) or other.n != self.n:
            raise ArgumentError("then: expected a Trajectory with the same number of joints", argument="other")
        q_end = self(self.duration)[0]
        q_start = other(0.0)[0]
        if np.abs(q_end - q_start).max() > 1e-9:
            raise ArgumentError(
                f"then: the second trajectory starts at {np.round(q_start, 6).tolist()}, "
                f"not where the first ends ({np.round(q_end, 6).tolist()})",
                argument="other",
            )
        d = max(self._c.shape[1], other._c.shape[1])
        c = np.concatenate([_pad(self._c, d), _pad(other._c, d)])
        breaks = np.concatenate([self._breaks, self.duration + other._breaks[1:]])
        return Trajectory(breaks, c, name=f"{self.name} + {other.name}")

    def __add__(self, other: Trajectory) -> Trajectory:
        return self.then(other)

    @classmethod
    def concatenate(cls, parts: Iterable[Trajectory]) -> Trajectory:
        """Segments one after the other (each starting where the previous ends)."""
        parts = list(parts)
        if not parts:
            raise ArgumentError("concatenate: no trajectories given", argument="parts")
        out = parts[0]
        for p in parts[1:]:
            out = out.then(p)
        return out

    # ------------------------------------------------------------------ limits

    def limits_report(self, robot: Robot, dt: float | None = None, torque: bool = True) -> dict:
        """Peak |qd|, |qdd| (and |tau| by RNEA, friction excluded) per joint against the robot's limits.

        Sampled every ``dt`` (default: 2000 samples over the duration). Returns a dict with
        ``peak_velocity``, ``velocity_limit``, ``peak_acceleration``, ``peak_torque``,
        ``torque_limit`` [n each] and the worst ``velocity_ratio`` / ``torque_ratio`` (1 = at the limit).
        """
        if robot.nv != self.n:
            raise ArgumentError(
                f"limits_report: the trajectory has {self.n} joints, {robot.name} has {robot.nv}", argument="robot"
            )
        t, Q, QD, QDD = self.sample(dt or self.duration / 2000)
        out = {
            "peak_velocity": np.abs(QD).max(axis=0),
            "velocity_limit": robot.velocity_limit,
            "peak_acceleration": np.abs(QDD).max(axis=0),
        }
        out["velocity_ratio"] = float((out["peak_velocity"] / out["velocity_limit"]).max())
        if torque:
            tau = np.array([robot.inverse_dynamics(q, v, a, friction=False) for q, v, a in zip(Q, QD, QDD)])
            out["peak_torque"] = np.abs(tau).max(axis=0)
            out["torque_limit"] = robot.effort_limit
            out["torque_ratio"] = float((out["peak_torque"] / out["torque_limit"]).max())
        return out


def _horner(c: np.ndarray, k: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """sum_p c[k, p] tau^p for each sample (k [N], tau [N x 1]) -> [N x n]."""
    if c.shape[0] == 1:  # one piece: broadcast its coefficients, no gather
        ck = c[0]
        out = np.empty((len(tau), c.shape[2]))
        out[:] = ck[-1]
        for p in range(c.shape[1] - 2, -1, -1):
            out *= tau
            out += ck[p]
        return out
    ck = c[k]  # N x (d + 1) x n
    out = ck[:, -1].copy()
    for p in range(c.shape[1] - 2, -1, -1):
        out *= tau
        out += ck[:, p]
    return out


def _pad(c: np.ndarray, d: int) -> np.ndarray:
    if c.shape[1] == d:
        return c
    return np.concatenate([c, np.zeros((c.shape[0], d - c.shape[1], c.shape[2]))], axis=1)
