"""Force-loop gain design (notes, ch. 8's second-order design carried to Craig's ch. 9 force control of
a mass m against a spring of stiffness k_e).

Under the law of :class:`~manip.control.ForceControl` (F = f_d + kp (f_d - f) - kd x'), the tool's
penetration x into a surface of stiffness k_e (force f = k_e x) obeys

    m x'' + kd x' + (1 + kp) k_e x = (1 + kp) f_d,   i.e.   f'' + 2 zeta wn f' + wn^2 f = wn^2 f_d

with wn^2 = (1 + kp) k_e / m and 2 zeta wn = kd / m: kp = m wn^2 / k_e - 1, kd = 2 zeta wn m. The
feed-forward makes the steady force f_d exactly; kp >= 0 needs wn >= sqrt(k_e / m), the contact's own
frequency (a slower loop would need a negative force gain: refused). m is the task-space mass along
the force direction (:func:`manip.taskspace.task_mass`, or 1 / (n^T J M^-1 J^T n)).

The control rate bounds wn. The controller samples f and x' every dt and holds its command (zero-order
hold) while the contact spring acts continuously; :func:`force_loop_radius` is the exact spectral
radius of that sampled loop. ``force_gains(..., dt=...)`` refuses a design whose sampled loop is
unstable (radius >= 1: about wn dt > 1.0 for zeta = 1, 1.43 for zeta = 0.7) and warns
(:class:`~manip.errors.ControlRateWarning`) above wn dt = 0.1, i.e. wn above a fraction 0.1 / (2 pi)
= 1/63 of the control rate 1/dt [Hz]: there the sampled step response departs from the continuous
second-order one by more than about 2-3% of the step (it grows about as wn dt / 4).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from .._util import checks as _checks
from ..errors import ArgumentError, ControlRateWarning
from .design import SecondOrder, second_order

#: above this wn dt the sampled force loop departs from its continuous design by more than ~2-3% (warned)
WN_DT_WARN = 0.1


@dataclass(frozen=True)
class ForceGains:
    """A force-loop design (module doc).

    Attributes:
        kp [-], kd [N s/m], ki [1/s] (0: the second-order design has no integral term);
        mass [kg], stiffness k_e [N/m], wn [rad/s], zeta; contact_frequency sqrt(k_e / m) [rad/s];
        response: the predicted step response figures (:class:`SecondOrder`);
        dt [s] and spectral_radius of the sampled loop at that rate (None without dt).
    """

    kp: float
    kd: float
    ki: float
    mass: float
    stiffness: float
    wn: float
    zeta: float
    contact_frequency: float
    response: SecondOrder
    dt: float | None
    spectral_radius: float | None


def force_loop_radius(mass: float, stiffness: float, kp: float, kd: float, dt: float) -> float:
    """Spectral radius of the sampled force loop: m x'' = u - k_e x with u = -kp k_e x_k - kd x'_k held
    over each step dt (zero-order hold, exact discretisation of the continuous spring); < 1 is stable.

    Example (m = 2 kg, k_e = 1e4 N/m, wn = 100 rad/s, zeta = 1 at 1 kHz):
        >>> g = force_gains(2.0, 1e4, wn=100.0, zeta=1.0)
        >>> round(force_loop_radius(2.0, 1e4, g.kp, g.kd, 1e-3), 3)
        0.924
    """
    m, k = _checks.positive(mass, "mass"), _checks.positive(stiffness, "stiffness")
    dt = _checks.positive(dt, "dt")
    A = np.array([[0.0, 1.0, 0.0], [-k / m, 0.0, 1.0 / m], [0.0, 0.0, 0.0]])
    E = expm(A * dt)
    Ad, Bd = E[:2, :2], E[:2, 2:]
    given = ("mass, stiffness, kp, kd, dt", (m, k, kp, kd, dt))
    with np.errstate(over="ignore", invalid="ignore"):
        K = _checks.finite(np.array([[kp * k, kd]]), *given, "the loop's gains")
        A_cl = _checks.finite(Ad - Bd @ K, *given, "the sampled loop")
    return float(np.abs(np.linalg.eigvals(A_cl)).max())


def force_gains(
    mass: float,
    stiffness: float,
    wn: float | None = None,
    zeta: float = 1.0,
    settling_time: float | None = None,
    dt: float | None = None,
) -> ForceGains:
    """Force-loop gains (kp, kd) placing f'' + 2 zeta wn f' + wn^2 f = wn^2 f_d (module doc) for a task
    mass ``mass`` [kg] against a surface of stiffness ``stiffness`` k_e [N/m].

    Args:
        wn [rad/s], or ``settling_time`` [s] (wn = 4 / (zeta ts), the notes' envelope rule).
        dt: the control period [s]: refused when the sampled loop is unstable, warned above wn dt = 0.1.

    Raises:
        ArgumentError: wn below the contact frequency sqrt(k_e / m) (kp would be negative), or an
            unstable sampled loop at dt (the largest stable wn is stated).

    Example (m = 2 kg, k_e = 1e4 N/m: the contact alone rings at 70.7 rad/s; wn = 100, zeta = 1):
        >>> g = force_gains(2.0, 1e4, wn=100.0)
        >>> round(g.kp, 3), round(g.kd, 3), round(g.contact_frequency, 2)
        (1.0, 400.0, 70.71)
    """
    m, k = _checks.positive(mass, "mass"), _checks.positive(stiffness, "stiffness")
    zeta = _checks.positive(zeta, "zeta")
    if (wn is None) == (settling_time is None):
        raise ArgumentError("force_gains: give exactly one of wn and settling_time", argument="wn, settling_time")
    if wn is None:
        ts = _checks.positive(settling_time, "settling_time")
        wn, given = 4.0 / zeta / ts, ("mass, stiffness, zeta, settling_time", (m, k, zeta, ts))
    else:
        wn = _checks.positive(wn, "wn")
        given = ("mass, stiffness, zeta, wn", (m, k, zeta, wn))
    wc = _checks.finite(math.sqrt(k / m), "mass, stiffness", (m, k), "the contact frequency sqrt(k_e / m)")
    _checks.finite(wn, *given, "wn")
    if wn < wc * (1.0 - 1e-12):
        raise ArgumentError(
            argument="wn",
            value=wn,
            expected=f"wn >= sqrt(k_e / m) = {wc:.4g} rad/s, the contact's own frequency (a slower force loop needs "
            "a softer contact or a heavier task mass)",
        )
    kp = m * wn * wn / k
    if not math.isfinite(kp) and wc > 0.0:  # m wn^2 alone may overflow: (wn / wc)^2 is the same
        kp = (wn / wc) * (wn / wc)
    kp = max(kp - 1.0, 0.0)
    kd = 2.0 * zeta * wn * m
    for gain in (kp, kd):
        _checks.finite(gain, *given, "the gains kp, kd")
    radius = None
    if dt is not None:
        dt = _checks.positive(dt, "dt")
        radius = force_loop_radius(m, k, kp, kd, dt)
        if radius >= 1.0:
            raise ArgumentError(
                argument="dt",
                value=dt,
                expected=f"a control period at which the force loop is stable (sampled spectral radius {radius:.3g} "
                f">= 1 at wn dt = {wn * dt:.3g}; keep wn dt <= {WN_DT_WARN:g}: dt <= {WN_DT_WARN / wn:.3g} s)",
            )
        if wn * dt > WN_DT_WARN:
            warnings.warn(
                f"force_gains: wn dt = {wn * dt:.3g} > {WN_DT_WARN:g}: the sampled force response departs from the "
                f"continuous design by more than ~{100 * wn * dt / 4:.0f}% of the step (dt <= {WN_DT_WARN / wn:.3g} s)",
                ControlRateWarning,
                stacklevel=2,
            )
    return ForceGains(kp, kd, 0.0, m, k, wn, zeta, wc, second_order(zeta, wn), dt, radius)


__all__ = ["ForceGains", "force_gains", "force_loop_radius", "WN_DT_WARN"]
