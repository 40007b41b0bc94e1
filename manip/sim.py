"""Closed-loop simulation: integrate the robot's forward dynamics under a controller (notes, ch. 6, 8).

At each step of length dt the controller is evaluated once, ``tau = controller(t, q, v)`` (plus an
optional disturbance), held over the step (zero-order hold, as a digital controller does), optionally
clipped to the torque limits, and the motion is integrated with

* ``"rk4"``: classic fourth-order Runge-Kutta on (q, v) (four ABA calls per step), or
* ``"semi-implicit"``: symplectic Euler, v += a dt then q += v dt (one ABA call per step).

The forward dynamics are Pinocchio's ABA with the robot's rotor inertia, minus its motor friction
(when the model has it and ``friction=True``). A simulation that produces NaN or runs away stops with
:class:`SimulationDiverged` naming the step and the time.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from tqdm import tqdm

from . import _checks
from ._types import ArrayLike
from .errors import (
    ArgumentError,
    ArgumentTypeError,
    OptionError,
    RobotError,  # defined there, exported here too
    ShapeError,
    SimulationDiverged,
    shorten,
)
from .limits import MAX_STEPS, check_count

if TYPE_CHECKING:
    from .robot import Robot


@dataclass(frozen=True)
@_checks.read_only_arrays
class SimResult:
    """Sampled closed-loop motion, N + 1 samples at t = 0, dt, ..., duration.

    Attributes:
        t [N+1, s]; q [N+1 x nq]; v, a [N+1 x nv]; tau [N+1 x nv] (the applied torque held from each
        sample to the next; the last row repeats the last command); q_ref [N+1 x nq] or None, when
        the controller tracks a reference (it has ``reference_q(t)``); limited [N+1 x nv] bool:
        where the torque limits clipped the command (all False when limits are off).
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    tau: np.ndarray
    q_ref: np.ndarray | None
    limited: np.ndarray

    @property
    def dt(self) -> float:
        return float(self.t[1] - self.t[0]) if len(self.t) > 1 else 0.0

    @property
    def tracking_error(self) -> np.ndarray | None:
        """q_ref - q [N+1 x nq], or None without a reference."""
        return None if self.q_ref is None else self.q_ref - self.q


_INTEGRATORS = ("rk4", "semi-implicit")


def simulate(robot: Robot, controller: Callable[[float, np.ndarray, np.ndarray], ArrayLike], duration: float,
             dt: float, q0: ArrayLike, v0: ArrayLike | None = None, integrator: str = "rk4",
             disturbance: Callable[[float], ArrayLike] | ArrayLike | None = None, torque_limits: bool = False,
             friction: bool = True, runaway: float = 1e6, progress: bool | None = None) -> SimResult:  # fmt: skip
    """Simulate ``robot`` under ``controller`` for ``duration`` [s] with step ``dt`` [s].

    Args:
        controller: any callable ``(t, q, v) -> tau [nv]`` (``None`` or a zero torque: a passive robot).
        q0 [nq], v0 [nv] (default 0): the initial state.
        integrator: ``"rk4"`` or ``"semi-implicit"`` (see the module doc).
        disturbance: an extra joint torque, ``(t, q, v) -> [nv]`` or a constant [nv].
        torque_limits: clip the command to the model's effort limits (reported in ``limited``).
        friction: subtract the model's motor friction in the forward dynamics.
        runaway: |v| [rad/s or m/s] above which the simulation is declared diverged.
        progress: a progress bar on stderr (None: on a terminal, once the run has taken 1 s).

    Raises:
        SimulationDiverged: at the first step whose state is non-finite or beyond ``runaway``.
    """
    if integrator not in _INTEGRATORS:
        raise OptionError("integrator", integrator, _INTEGRATORS)
    if not (progress is None or isinstance(progress, bool)):
        raise OptionError("progress", progress, (None, True, False))
    duration, dt = _checks.scalar(duration, "duration"), _checks.scalar(dt, "dt")
    if dt <= 0 or duration <= 0:
        raise ArgumentError(
            f"simulate: duration and dt must be positive, got duration = {duration}, dt = {dt}", argument="duration, dt"
        )
    check_count("dt", dt, duration / dt, MAX_STEPS, f"steps for duration = {duration:g} s")
    n = int(round(duration / dt))
    if abs(n * dt - duration) > 1e-9 * max(1.0, duration):
        raise ArgumentError(
            f"simulate: duration {duration} s is not a whole number of steps dt = {dt} s", argument="duration, dt"
        )
    model, data = robot.model, robot.data
    nq, nv = robot.nq, robot.nv
    if nq != nv:
        raise RobotError(f"{robot.name}: simulate supports robots with nq = nv", robot=robot.name)
    q = _checks.array(q0, (nq,), "q0").copy()
    v = np.zeros(nv) if v0 is None else _checks.array(v0, (nv,), "v0").copy()
    if controller is not None and not callable(controller):
        raise ArgumentTypeError("controller", "a callable (t, q, v) -> tau, or None", type(controller).__name__)
    runaway = _checks.positive(runaway, "runaway", allow_inf=True)
    ctrl = controller if controller is not None else (lambda t, q, v: np.zeros(nv))
    dist = _disturbance(disturbance, nv)
    use_friction = friction and robot.has_friction
    lim = robot.effort_limit if torque_limits else None
    track = getattr(controller, "reference_q", None)

    T = np.arange(n + 1) * dt
    Q, V, A, TAU = np.empty((n + 1, nq)), np.empty((n + 1, nv)), np.empty((n + 1, nv)), np.empty((n + 1, nv))
    LIM = np.zeros((n + 1, nv), dtype=bool)
    QR = np.empty((n + 1, nq)) if track is not None else None
    aba, fric = pin.aba, robot.friction
    half, sixth = 0.5 * dt, dt / 6.0
    isfinite = math.isfinite
    bar, stride = _progress_bar(n, progress, controller), max(1, n // 100)
    try:
        for k in range(n + 1):
            t = T[k]
            raw = ctrl(t, q, v)
            try:
                tau = np.asarray(raw, dtype=float)
            except (TypeError, ValueError):
                got = f"{shorten(repr(raw), 60)} at t = {t:g} s"
                raise ShapeError("controller", f"torques [{nv}] from (t, q, v)", got) from None
            if tau.shape != (nv,):
                raise ShapeError("controller", f"torques of shape ({nv},)", f"shape {tau.shape} at t = {t:g} s")
            if dist is not None:
                tau = tau + dist(t, q, v)
            if lim is not None:
                clipped = np.clip(tau, -lim, lim)
                LIM[k] = clipped != tau
                tau = clipped
            Q[k], V[k], TAU[k] = q, v, tau
            if bar is not None and k % stride == 0:
                bar.update(k - bar.n)
            if QR is not None and track is not None:
                QR[k] = track(t)
            if integrator == "semi-implicit":
                a = aba(model, data, q, v, tau - fric(v) if use_friction else tau)
                A[k] = a
                if k == n:
                    break
                v = v + a * dt
                q = q + v * dt
            else:
                a1, q, v = _rk4(aba, model, data, q, v, tau, dt, half, sixth, fric if use_friction else None)
                A[k] = a1
                if k == n:
                    break
            vl = v.tolist()
            if not isfinite(sum(vl) + sum(q.tolist())) or max(vl) > runaway or min(vl) < -runaway:
                finite = bool(np.isfinite(v).all() and np.isfinite(q).all())
                raise SimulationDiverged(
                    f"simulation diverged at step {k + 1} (t = {T[k + 1]:.6g} s): "
                    + (f"|v| = {np.abs(v).max():.3g} > {runaway:g}" if finite else "non-finite state")
                    + f"; the last applied torque was {np.round(tau, 4).tolist()}"
                    + " (a controller too stiff for this dt diverges: control.closed_loop_rate gives a PD loop's rate;"
                    " keep dt * rate below 0.5)"
                )
    finally:
        if bar is not None:
            bar.close()
    return SimResult(T, Q, V, A, TAU, QR, LIM)


def _progress_bar(n: int, progress: bool | None, controller):
    """A tqdm bar over the n steps on stderr, or None (off; None: on a terminal, after 1 s). It is
    labelled with the controller's class (``simulate PD``), unless that is a plain function."""
    if progress is False:
        return None

    name = type(controller).__name__
    desc = "simulate" if controller is None or name in ("function", "partial", "method") else f"simulate {name}"
    bar = tqdm(total=n, desc=desc, unit="step", unit_scale=True, file=sys.stderr, leave=False,
               disable=None if progress is None else False, delay=1.0 if progress is None else 0.0)  # fmt: skip
    return None if bar.disable else bar


def _rk4(aba, model, data, q, v, tau, dt, half, sixth, fric):
    """One classic Runge-Kutta step of (q, v) under the held torque tau: (a at the start, q, v)."""

    def f(qq, vv):
        return aba(model, data, qq, vv, tau - fric(vv) if fric is not None else tau)

    a1 = f(q, v)
    v2 = v + half * a1
    a2 = f(q + half * v, v2)
    v3 = v + half * a2
    a3 = f(q + half * v2, v3)
    v4 = v + dt * a3
    a4 = f(q + dt * v3, v4)
    return a1, q + sixth * (v + 2.0 * v2 + 2.0 * v3 + v4), v + sixth * (a1 + 2.0 * a2 + 2.0 * a3 + a4)


def _disturbance(d, nv: int):
    if d is None:
        return None
    if callable(d):
        return lambda t, q, v: np.asarray(d(t, q, v), dtype=float)
    const = _checks.array(d, (nv,), "disturbance")
    return lambda t, q, v: const


def energy(robot: Robot, result: SimResult) -> np.ndarray:
    """Total mechanical energy [J] (kinetic incl. rotors + potential) at each sample of a result."""
    return np.array([robot.kinetic_energy(q, v) + robot.potential_energy(q) for q, v in zip(result.q, result.v)])


__all__ = ["simulate", "SimResult", "SimulationDiverged", "energy"]
