"""Gain design and response measures (course notes, chapter 8: PD control of one link).

The closed loop of a link of inertia m under PD control is m s^2 + kd s + kp = 0, i.e.
s^2 + 2 zeta wn s + wn^2 with kp = m wn^2 and kd = 2 zeta m wn. The notes choose wn from the 2%
settling time ts = 4 / (zeta wn) (the envelope estimate) and keep wn <= w_resonance / 2.
"""

from __future__ import annotations

import functools
import math
import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from scipy.linalg import eigh
from scipy.optimize import brentq

from .._util import checks as _checks
from .._util.types import ArrayLike
from ..errors import ArgumentError, ResonanceWarning
from ..robot.dynamics import max_inertia

if TYPE_CHECKING:
    from ..robot.robot import Robot


@dataclass(frozen=True)
class SecondOrder:
    """Step response figures of s^2 + 2 zeta wn s + wn^2 (unit step, from rest).

    Attributes:
        zeta, wn [rad/s]; damped_frequency wd = wn sqrt(1 - zeta^2) (0 unless zeta < 1);
        overshoot Mp = exp(-zeta pi / sqrt(1 - zeta^2)) for zeta < 1, else 0 (a fraction);
        settling_time_notes = 4 / (zeta wn) [s] (the notes' envelope estimate);
        settling_time: the exact 2% settling time [s] (about 5.834 / wn for zeta = 1, where the
        envelope estimate 4 / wn is too short); rise_time: 10% to 90% [s].
    """

    zeta: float
    wn: float
    damped_frequency: float
    overshoot: float
    settling_time_notes: float
    settling_time: float
    rise_time: float


def step_response(zeta: float, wn: float, t: ArrayLike) -> np.ndarray:
    """Unit step response y(t) of the standard second-order system (zeta > 0, wn > 0)."""
    zeta, wn = _checks.positive(zeta, "zeta"), _checks.positive(wn, "wn")
    t = _checks.array(t, (-1,) * np.ndim(t), "t")
    with np.errstate(over="ignore", invalid="ignore"):
        y = _unit_step(zeta, wn * t)
    return _checks.finite(y, "zeta, wn, t", (zeta, wn, t), "the response")


def _unit_step(zeta: float, x):
    """y at the dimensionless times x = wn t."""
    if abs(zeta - 1.0) < 1e-12:
        return 1.0 - (1.0 + x) * np.exp(-x)
    if zeta < 1.0:
        r = math.sqrt(1.0 - zeta * zeta)
        return 1.0 - np.exp(-zeta * x) * (np.cos(r * x) + zeta / r * np.sin(r * x))
    r = zeta * math.sqrt(1.0 - (1.0 / zeta) ** 2)  # sqrt(zeta^2 - 1) without squaring a large zeta
    s2 = -(zeta + r)
    s1 = 1.0 / s2  # = -zeta + r (s1 s2 = 1), without its cancellation
    return 1.0 - (s2 * np.exp(s1 * x) - s1 * np.exp(s2 * x)) / (s2 - s1)


def second_order(zeta: float, wn: float, band: float = 0.02) -> SecondOrder:
    """Step response figures of a second-order system (see :class:`SecondOrder`).

    The times scale as 1 / wn: they are found at wn = 1 and divided by wn. The 2% settling time is
    the last exit from the band, searched where it must lie (before the envelope, exp(-zeta x) /
    sqrt(1 - zeta^2) or the slow pole's, enters the band; within two damped periods of that time when
    the response rings), so a light or a heavy damping is measured as finely as zeta = 1.

    Example (notes: zeta = 1, wn = 10 rad/s; the envelope says 0.4 s, the response takes 0.583 s):
        >>> r = second_order(1.0, 10.0)
        >>> round(r.settling_time_notes, 3), round(r.settling_time, 3), r.overshoot
        (0.4, 0.583, 0.0)
    """
    zeta, wn = _checks.positive(zeta, "zeta"), _checks.positive(wn, "wn")
    band = _checks.positive(band, "band")
    if band >= 1.0:
        raise ArgumentError(argument="band", value=band, expected="a fraction of the step in (0, 1)")
    ts, tr = _unit_times(zeta, band)
    wd = wn * math.sqrt(1 - zeta * zeta) if zeta < 1 else 0.0
    mp = math.exp(-zeta * math.pi / math.sqrt(1 - zeta * zeta)) if zeta < 1 else 0.0
    with np.errstate(over="ignore"):
        times = [4.0 / zeta / wn, ts / wn, tr / wn]
    _checks.finite(np.array(times), "zeta, wn", (zeta, wn), "the response times")
    return SecondOrder(zeta, wn, wd, mp, times[0], times[1], times[2])


def _unit_times(zeta: float, band: float) -> tuple[float, float]:
    """(2% settling time, 10-90% rise time) at wn = 1."""
    f = functools.partial(_unit_step, zeta)
    if zeta < 1.0:
        r = math.sqrt(1.0 - zeta * zeta)
        # |y - 1| <= exp(-zeta x) / r: inside the band after x_in; a peak above it lies within a period
        x_in = math.log(1.0 / (band * r)) / zeta
        lo, hi = max(0.0, x_in - 4.0 * math.pi / r), x_in
        rise_end = math.pi / r  # y first reaches 1 before half a damped period
    else:
        slow = zeta + math.sqrt(zeta * zeta - 1.0) if zeta < 1e150 else 2.0 * zeta  # 1 / |s1|
        lo, hi = 0.0, (math.log(1.0 / band) + 10.0) * slow + 10.0
        rise_end = hi
        if not math.isfinite(hi):  # zeta near the top of the float range: times that overflow (named)
            return math.inf, math.inf
    with np.errstate(over="ignore", invalid="ignore"):
        t = np.linspace(lo, hi, 200001)
        outside = np.flatnonzero(np.abs(f(t) - 1.0) > band) if zeta > 1e-8 else np.zeros(0, dtype=int)
        if len(outside) == 0 or outside[-1] + 1 == len(t):
            # zeta <= 1e-8: the envelope exceeds the band by a factor below exp(4 pi zeta) in the whole
            # window, finer than its samples resolve; the exit lies within 4 pi / r of x_in (3e-7 of it)
            ts = hi
        else:
            k = outside[-1]  # the last sample outside the band; the exit lies just after it
            ts = brentq(lambda s: abs(f(s) - 1.0) - band, t[k], t[k + 1])
        tr = np.linspace(0.0, rise_end, 200001)
        t10, t90 = (_first_crossing(f, tr, f(tr), level) for level in (0.1, 0.9))
    return float(ts), float(t90 - t10)


def _first_crossing(f, t: np.ndarray, y: np.ndarray, level: float) -> float:
    """The first time f(t) = level, on the samples (t, y) of f (y[0] < level), refined by brentq."""
    k = int(np.argmax(y >= level))
    return brentq(lambda s: f(s) - level, t[k - 1], t[k])


def pd_gains(
    mass: ArrayLike,
    zeta: float = 1.0,
    wn: float | None = None,
    settling_time: float | None = None,
    resonance: float | None = None,
    exact: bool = False,
) -> tuple[np.ndarray | float, np.ndarray | float]:
    """(kp, kd) placing the poles of m s^2 + kd s + kp at zeta, wn: kp = m wn^2, kd = 2 zeta m wn.

    Args:
        mass: the inertia m [kg or kg m^2] (scalar or per joint; the notes' m L^2 for a link).
        wn: natural frequency [rad/s]; or ``settling_time`` [s], from which wn = 4 / (zeta ts) as in
            the notes (so kp = 16 m / ts^2 for zeta = 1), or, with ``exact=True``, the wn whose exact 2%
            settling time is ts.
        resonance: the lowest structural resonance [rad/s]; wn above half of it warns
            (:class:`ResonanceWarning`), as the notes require wn <= w_res / 2.

    Example (notes, chapter 8: m = 1 kg, L = 1 m, zeta = 1, wn = 10 rad/s):
        >>> pd_gains(1.0 * 1.0**2, zeta=1.0, wn=10.0)
        (100.0, 20.0)
    """
    m = _positive(mass, "mass")
    zeta = _checks.scalar(zeta, "zeta")
    if zeta <= 0:
        raise ArgumentError(argument="zeta", value=zeta, expected="a finite number > 0")
    if (wn is None) == (settling_time is None):
        raise ArgumentError("pd_gains: give exactly one of wn and settling_time", argument="wn, settling_time")
    if wn is None:
        ts = _checks.scalar(settling_time, "settling_time")
        if ts <= 0:
            raise ArgumentError(argument="settling_time", value=ts, expected="a finite time > 0 [s]")
        wn = second_order(zeta, 1.0).settling_time / ts if exact else 4.0 / zeta / ts
        _checks.finite(wn, "zeta, settling_time", (zeta, ts), "wn")  # 4 / (zeta ts) = inf for zeta = 1e-300
        given = ("mass, zeta, settling_time", (mass, zeta, ts))
    else:
        given = ("mass, zeta, wn", (mass, zeta, wn))
    wn = _checks.scalar(wn, "wn")
    if wn <= 0:
        raise ArgumentError(argument="wn", value=wn, expected="a finite number > 0 [rad/s]")
    if resonance is not None and wn > 0.5 * _checks.scalar(resonance, "resonance"):
        warnings.warn(
            f"wn = {wn:.4g} rad/s exceeds half the structural resonance ({resonance:.4g} rad/s)",
            ResonanceWarning,
            stacklevel=2,
        )
    with np.errstate(over="ignore"):
        kp, kd = m * wn * wn, 2.0 * zeta * m * wn
    for gain in (kp, kd):  # a finite mass and wn whose gains overflow (m = 1e300, wn = 1e10) are named
        _checks.finite(gain, *given, "the gains kp, kd")
    return (float(kp), float(kd)) if np.ndim(kp) == 0 else (kp, kd)


def _positive(x, name):
    a = np.asarray(x, dtype=float) if np.ndim(x) else _checks.scalar(x, name)
    if np.ndim(a):
        a = _checks.array(a, (-1,), name)
    if np.any(np.asarray(a) <= 0):
        raise ArgumentError(argument=name, value=x, expected="values > 0")
    return a


def independent_joint_gains(
    robot: Robot, settling_time: float, zeta: float = 1.0, exact: bool = False, samples: int = 2000
) -> tuple[np.ndarray, np.ndarray]:
    """Per-joint (kp [nv], kd [nv]) for independent-joint PD control: each joint designed as a single
    link with the largest diagonal inertia it meets within the limits (:func:`max_inertia`, the
    notes' m11max at full extension), so every configuration settles at least as fast."""
    m, _ = max_inertia(robot, samples)
    kp, kd = pd_gains(m, zeta=zeta, settling_time=settling_time, exact=exact)
    return np.asarray(kp), np.asarray(kd)  # arrays already: m has one entry per joint


def closed_loop_rate(robot: Robot, kp: ArrayLike, kd: ArrayLike, Q: ArrayLike) -> float:
    """The fastest rate [1/s] of the PD loop M(q) e'' + Kd e' + Kp e = 0 at the configurations Q [N x nq]
    (or one [nq]): the largest of max eig(M^-1 Kd) and sqrt(max eig(M^-1 Kp)) over Q.

    A digital PD with step dt is stable only with dt * rate well below 2 (for one link of inertia m,
    dt kd / m < 2 for semi-implicit Euler; about the same with the command held over a step). The
    notes' independent-joint design (ch. 8) sizes each joint's gains by its own largest m_ii and
    ignores the coupling in M; where joint axes line up, M has a small eigenvalue and this rate is far
    above the design's 2 zeta wn: the Panda's PD for a 0.3 s settling time (2 zeta wn = 27 1/s) has
    about 4000 1/s at its zero pose, which a 1 kHz loop cannot hold.
    """
    kp = _checks.array(kp, (robot.nv,), "kp")
    kd = _checks.array(kd, (robot.nv,), "kd")
    if (kp < 0).any() or (kd < 0).any():
        bad = "kp" if (kp < 0).any() else "kd"
        raise ArgumentError(argument=bad, value=kp if bad == "kp" else kd, expected="non-negative gains (>= 0)")
    Q = _checks.array(Q, (robot.nq,) if np.ndim(Q) == 1 else (-1, robot.nq), "Q").reshape(-1, robot.nq)
    rate = 0.0
    for q in Q:  # eig(M^-1 K): the symmetric-definite generalised problem K x = lambda M x, real, >= 0
        M = robot.mass_matrix(q)
        lam_d, lam_p = (eigh(np.diag(K), M, eigvals_only=True)[-1] for K in (kd, kp))
        rate = max(rate, lam_d, math.sqrt(max(lam_p, 0.0)))
    return _checks.finite(float(rate), "kp, kd", (kp, kd), "the rate")


@dataclass(frozen=True)
@_checks.read_only_arrays
class Metrics:
    """Measured step-response figures (arrays for several joints).

    Attributes:
        overshoot: (peak beyond the target) / |step| (a fraction; 0 without overshoot);
        settling_time [s]: the first time after which |y - target| stays within 2% of the step;
        rise_time [s]: 10% to 90% of the step (nan if not reached);
        steady_state_error: target - y at the end.
    """

    overshoot: np.ndarray | float
    settling_time: np.ndarray | float
    rise_time: np.ndarray | float
    steady_state_error: np.ndarray | float


def response_metrics(
    t: ArrayLike, y: ArrayLike, target: ArrayLike, y0: ArrayLike | None = None, band: float = 0.02
) -> Metrics:
    """Overshoot, 2% settling time, 10-90% rise time and steady-state error of a response y(t)
    [N] or [N x n] towards ``target`` (from ``y0``, default y[0])."""
    t = _checks.array(t, (-1,), "t")
    Y = np.asarray(y, dtype=float)
    single = Y.ndim == 1
    Y = Y[:, None] if single else Y
    if Y.shape[0] != len(t):
        raise _checks.ShapeError("y", f"{len(t)} samples like t", f"shape {np.shape(y)}", y)
    target = np.broadcast_to(np.asarray(target, dtype=float), Y.shape[1:])
    start = Y[0] if y0 is None else np.broadcast_to(np.asarray(y0, dtype=float), Y.shape[1:])
    step = target - start
    if np.any(step == 0):
        raise ArgumentError("response_metrics: the step (target - y0) is zero for some joint", argument="target")
    z = (Y - start) / step  # normalised: 0 -> 1
    over = np.maximum(z.max(axis=0) - 1.0, 0.0)
    outside = np.abs(z - 1.0) > band
    settle = np.array(
        [
            t[np.flatnonzero(col)[-1] + 1]
            if col.any() and np.flatnonzero(col)[-1] + 1 < len(t)
            else (t[0] if not col.any() else np.nan)
            for col in outside.T
        ]
    )
    rise = np.array([_cross(t, z[:, j], 0.9) - _cross(t, z[:, j], 0.1) for j in range(z.shape[1])])
    sse = target - Y[-1]
    if single:
        return Metrics(float(over[0]), float(settle[0]), float(rise[0]), float(sse[0]))
    return Metrics(over, settle, rise, sse)


def _cross(t, z, level):
    k = np.flatnonzero(z >= level)
    if not k.size:
        return np.nan
    k = k[0]
    if k == 0:
        return t[0]
    return t[k - 1] + (level - z[k - 1]) * (t[k] - t[k - 1]) / (z[k] - z[k - 1])
