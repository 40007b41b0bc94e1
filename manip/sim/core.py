"""Closed-loop simulation: integrate the robot's forward dynamics under a controller (notes, ch. 6, 8).

At each step of length dt the controller is evaluated once, ``tau = controller(t, q, v)`` (plus an
optional disturbance), held over the step (zero-order hold, as a digital controller does), optionally
clipped to the torque limits, and the motion is integrated with

* ``"rk4"``: classic fourth-order Runge-Kutta on (q, v) (four ABA calls per step), or
* ``"semi-implicit"``: symplectic Euler, v += a dt then q += v dt (one ABA call per step).

The forward dynamics are Pinocchio's ABA with the robot's rotor inertia, minus its motor friction
(when the model has it and ``friction=True``), plus, with ``contact=``, the generalized contact force
J_c^T F of :mod:`manip.sim.contact`, evaluated at every stage at that stage's state (the four of
rk4 each at their own). A simulation that produces NaN or runs away stops with
:class:`SimulationDiverged` naming the step and the time. Between Pinocchio's calls, the
integrators' vector updates and the contact's arithmetic run compiled (:mod:`manip.sim.steps`,
:mod:`manip.sim.kernel`): on a slow machine a Panda step with a table costs ~50 us with
semi-implicit Euler, ~130 us with rk4, plus the controller.

The controller protocol: ``tau = controller(t, q, v)``; a controller with the class attribute
``reads_wrench = True`` and a ``sensor_frame`` is called ``controller(t, q, v, wrench)`` with the
force/torque sensor's reading at the sample (:mod:`manip.sim.sensor`: the wrench the environment
exerts on the robot, sensor axes, about its origin), held over the step like the torque. A
controller's ``reset()``, when it has one, is called before the run.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from tqdm import tqdm

from .._util import checks as _checks
from .._util.types import ArrayLike
from ..errors import (
    ArgumentError,
    ArgumentTypeError,
    OptionError,
    RobotError,  # defined there, exported here too
    ShapeError,
    SimulationDiverged,
    shorten,
)
from ..limits import MAX_STEPS, check_count
from ..robot.robot import Robot
from .contact import Contact, ContactModel
from .record import ContactRecord, Samples
from .sensor import ForceSensor, SensorState


@dataclass(frozen=True)
@_checks.read_only_arrays
class SimResult:
    """Sampled closed-loop motion, N + 1 samples at t = 0, dt, ..., duration.

    Attributes:
        t [N+1, s]; q [N+1 x nq]; v, a [N+1 x nv]; tau [N+1 x nv] (the applied torque held from each
        sample to the next; the last row repeats the last command); q_ref [N+1 x nq] or None, when
        the controller tracks a reference (it has ``reference_q(t)``); limited [N+1 x nv] bool:
        where the torque limits clipped the command (all False when limits are off); contact: the
        :class:`~manip.sim.record.ContactRecord` of a run with ``contact=`` (else None); wrench
        [N+1 x 6]: the force/torque sensor's readings, what the controller saw (None without a sensor).
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    tau: np.ndarray
    q_ref: np.ndarray | None
    limited: np.ndarray
    contact: ContactRecord | None = None
    wrench: np.ndarray | None = None

    @property
    def dt(self) -> float:
        return float(self.t[1] - self.t[0]) if len(self.t) > 1 else 0.0

    @property
    def tracking_error(self) -> np.ndarray | None:
        """q_ref - q [N+1 x nq], or None without a reference."""
        return None if self.q_ref is None else self.q_ref - self.q


_INTEGRATORS = ("rk4", "semi-implicit")


def simulate(
    robot: Robot,
    controller: Callable[..., ArrayLike] | None,
    duration: float,
    dt: float,
    q0: ArrayLike,
    v0: ArrayLike | None = None,
    integrator: str = "rk4",
    disturbance: Callable[[float], ArrayLike] | ArrayLike | None = None,
    torque_limits: bool = False,
    friction: bool = True,
    runaway: float = 1e6,
    progress: bool | None = None,
    contact: Contact | None = None,
    sensor: ForceSensor | None = None,
) -> SimResult:
    """Simulate ``robot`` under ``controller`` for ``duration`` [s] with step ``dt`` [s].

    Args:
        controller: a callable ``(t, q, v) -> tau [nv]`` (``None`` or a zero torque: a passive robot),
            or ``(t, q, v, wrench) -> tau`` when it has ``reads_wrench = True`` (see the module doc).
        q0 [nq], v0 [nv] (default 0): the initial state.
        integrator: ``"rk4"`` or ``"semi-implicit"`` (see the module doc).
        disturbance: an extra joint torque, ``(t, q, v) -> [nv]`` or a constant [nv].
        torque_limits: clip the command to the model's effort limits (reported in ``limited``).
        friction: subtract the model's motor friction in the forward dynamics.
        runaway: |v| [rad/s or m/s] above which the simulation is declared diverged.
        progress: a progress bar on stderr (None: on a terminal, once the run has taken 1 s).
        contact: a :class:`~manip.sim.contact.Contact` (compliant contact with the Scene's obstacles).
        sensor: a :class:`~manip.sim.sensor.ForceSensor`; default, for a controller that reads the
            wrench, an ideal one at its ``sensor_frame``.

    Raises:
        ArgumentError: a dt too large for the contact's stiffness (the stable dt stated), a sensor at
            another frame than the controller's ``sensor_frame``; all checks come before the first step.
        SimulationDiverged: at the first step whose state is non-finite or beyond ``runaway``.
    """
    n, dt = _step_count(duration, dt, integrator, progress)
    q, v = _initial_state(robot, q0, v0)
    if controller is not None and not callable(controller):
        raise ArgumentTypeError(
            "controller", "a callable (t, q, v) -> tau or None", type(controller).__name__, controller
        )
    runaway = _checks.positive(runaway, "runaway", allow_inf=True)
    nv = robot.nv
    ctrl = controller if controller is not None else (lambda t, q, v: np.zeros(nv))
    model = _contact_model(robot, contact, q, dt, integrator)
    state = _sensor_state(robot, controller, sensor, dt, model)
    track = getattr(controller, "reference_q", None)
    rec = Samples(n, dt, robot.nq, nv, track is not None, state is not None, model)
    lim = robot.effort_limit if torque_limits else None
    command = _command(ctrl, nv, _disturbance(disturbance, nv), lim, rec, state is not None and _reads(controller))
    reset = getattr(controller, "reset", None)
    if callable(reset):
        reset()
    bar = _progress_bar(n, progress, controller)
    try:
        semi_implicit, use_friction = integrator == "semi-implicit", friction and robot.has_friction
        _integrate(robot, command, track, semi_implicit, use_friction, q, v, dt, runaway, rec, bar, model, state)
    finally:
        if bar is not None:
            bar.close()
    record = None if rec.contact is None else rec.contact.record()
    c = np.ascontiguousarray
    return SimResult(rec.t, c(rec.q), c(rec.v), c(rec.a), c(rec.tau), rec.q_ref, rec.limited, record, rec.wrench)


def _reads(controller) -> bool:
    return getattr(type(controller), "reads_wrench", getattr(controller, "reads_wrench", False)) is True


def _contact_model(robot: Robot, contact, q0: np.ndarray, dt: float, integrator: str) -> ContactModel | None:
    """The contact bound to the robot and its step checked at q0, or None without contact."""
    if contact is None:
        return None
    if not isinstance(contact, Contact):
        raise ArgumentTypeError("contact", "a manip.sim.Contact or None", type(contact).__name__, contact)
    model = ContactModel(contact, robot)
    model.check_step(q0, dt, integrator)
    return model


def _sensor_state(robot: Robot, controller, sensor, dt: float, model: ContactModel | None) -> SensorState | None:
    """The run's sensor (the given one, or an ideal one for a controller that reads the wrench), or None."""
    if sensor is not None and not isinstance(sensor, ForceSensor):
        raise ArgumentTypeError("sensor", "a manip.sim.ForceSensor or None", type(sensor).__name__, sensor)
    if _reads(controller):
        frame = getattr(controller, "sensor_frame", None)
        if not isinstance(frame, str):
            raise ArgumentTypeError("controller.sensor_frame", "a robot frame name", type(frame).__name__, frame)
        robot.frame_id(frame)  # FrameNotFound
        if sensor is None:
            sensor = ForceSensor(frame)
        elif (sensor.frame or robot.ee) != frame:
            raise ArgumentError(
                f"the sensor is at {sensor.frame or robot.ee!r} but the controller reads one at {frame!r}",
                argument="sensor",
                value=sensor.frame,
            )
    return None if sensor is None else sensor.bind(robot, dt, model)


def _step_count(duration: float, dt: float, integrator: str, progress: bool | None) -> tuple[int, float]:
    """The options checked; (the number of steps, dt): ``duration`` must be a whole number of ``dt``."""
    if integrator not in _INTEGRATORS:
        raise OptionError("integrator", integrator, _INTEGRATORS)
    if not (progress is None or isinstance(progress, bool)):
        raise OptionError("progress", progress, (None, True, False))
    duration, dt = _checks.positive(duration, "duration"), _checks.positive(dt, "dt")
    check_count("dt", dt, duration / dt, MAX_STEPS, f"steps for duration = {duration:g} s")
    n = int(round(duration / dt))
    if abs(n * dt - duration) > 1e-9 * max(1.0, duration):
        raise ArgumentError(argument="duration", value=duration, expected=f"a whole number of steps dt = {dt:g} s")
    return n, dt


def _initial_state(robot: Robot, q0: ArrayLike, v0: ArrayLike | None) -> tuple[np.ndarray, np.ndarray]:
    """(q, v): copies of the initial state, checked (robots with nq = nv only)."""
    if robot.nq != robot.nv:
        raise RobotError(f"{robot.name}: simulate supports robots with nq = nv", robot=robot.name)
    q = _checks.array(q0, (robot.nq,), "q0").copy()
    v = np.zeros(robot.nv) if v0 is None else _checks.array(v0, (robot.nv,), "v0").copy()
    return q, v


def _command(ctrl, nv: int, dist, lim, rec: Samples, wrench: bool) -> Callable[..., np.ndarray]:
    """The torque applied over step k: the controller's output checked (called with the sensor's
    reading w when ``wrench``), plus the disturbance, clipped to ``lim`` when given (where it clipped
    is written into ``rec.limited[k]``)."""
    limited = rec.limited

    def command(k: int, t: float, q: np.ndarray, v: np.ndarray, w: np.ndarray | None) -> np.ndarray:
        raw = ctrl(t, q, v, w) if wrench else ctrl(t, q, v)
        try:
            tau = np.asarray(raw, dtype=float)
        except (TypeError, ValueError):
            got = f"{shorten(repr(raw), 60)} at t = {t:g} s"
            raise ShapeError("controller", f"torques [{nv}] from (t, q, v)", got) from None
        if tau.shape != (nv,):
            raise ShapeError("controller", f"torques of shape ({nv},)", f"shape {tau.shape} at t = {t:g} s", tau)
        if dist is not None:
            tau = tau + dist(t, q, v)
        if lim is not None:
            clipped = np.clip(tau, -lim, lim)
            limited[k] = clipped != tau
            tau = clipped
        return tau

    return command


def _integrate(
    robot: Robot,
    command: Callable[..., np.ndarray],
    track: Callable[[float], ArrayLike] | None,
    semi_implicit: bool,
    use_friction: bool,
    q: np.ndarray,
    v: np.ndarray,
    dt: float,
    runaway: float,
    rec: Samples,
    bar: Any,
    contact: ContactModel | None = None,
    sensor: SensorState | None = None,
) -> None:
    """The time loop: at each sample evaluate the contact and read the sensor (at the sample's state),
    record (the reference, the contact), then step the state by the chosen integrator under the held
    torque (:mod:`manip.sim.steps` records q, v, a, tau and writes the next row); stop with
    SimulationDiverged at a runaway state. The controller sees row k's q and v (views, never changed)."""
    # long on purpose: the per-step hot loop, kept in one frame (no call per sample beyond the needed ones)
    from . import steps  # numba: compiled on the first run

    model, data = robot.model, robot.data
    aba, fric = pin.aba, robot.friction if use_friction else None
    ts, S, QR, W = rec.t, rec.state, rec.q_ref, rec.wrench
    nq = q.shape[0]
    S[0, :nq], S[0, nq : 2 * nq] = q, v
    log, tool = rec.contact, robot.frame_id()
    evaluate = contact.evaluate if contact is not None else None
    euler, rk4 = steps.euler, _rk4(steps, aba, model, data, fric, evaluate, nq)
    n = len(ts) - 1
    stride = max(1, n // 100)
    w = tc = None
    for k in range(n + 1):
        row = S[k]
        q, v = row[:nq], row[nq : 2 * nq]
        t = ts[k]
        if evaluate is not None:
            tc = evaluate(q, v)
            if log is not None and contact is not None and tc is not None:
                log.write(k, contact, tool)
        if sensor is not None and W is not None:
            w = sensor.read()
            W[k] = w
        tau = command(k, t, q, v, w)
        if bar is not None and k % stride == 0:
            bar.update(k - bar.n)
        if QR is not None and track is not None:
            QR[k] = track(t)
        if semi_implicit:
            u = tau if fric is None else tau - fric(v)
            ok = euler(S, k, aba(model, data, q, v, u if tc is None else u + tc), tau, dt, runaway)
        else:
            ok = rk4(S, k, q, v, tau, dt, runaway, tc)
        if not ok:
            raise _diverged(k + 1, ts[k + 1], S[k + 1, :nq], S[k + 1, nq : 2 * nq], tau, runaway)


def _diverged(step: int, t: float, q: np.ndarray, v: np.ndarray, tau: np.ndarray, runaway: float) -> SimulationDiverged:
    finite = bool(np.isfinite(v).all() and np.isfinite(q).all())
    return SimulationDiverged(
        f"simulation diverged at step {step} (t = {t:.6g} s): "
        + (f"|v| = {np.abs(v).max():.3g} > {runaway:g}" if finite else "non-finite state")
        + f"; the last applied torque was {np.round(tau, 4).tolist()}"
        + " (a controller too stiff for this dt diverges: control.closed_loop_rate gives a PD loop's rate;"
        " keep dt * rate below 0.5)"
    )


def _progress_bar(n: int, progress: bool | None, controller):
    """A tqdm bar over the n steps on stderr, or None (off; None: on a terminal, after 1 s). It is
    labelled with the controller's class (``simulate PD``), unless that is a plain function."""
    if progress is False:
        return None

    name = type(controller).__name__
    desc = "simulate" if controller is None or name in ("function", "partial", "method") else f"simulate {name}"
    bar = tqdm(
        total=n,
        desc=desc,
        unit="step",
        unit_scale=True,
        file=sys.stderr,
        leave=False,
        disable=None if progress is None else False,
        delay=1.0 if progress is None else 0.0,
    )
    return None if bar.disable else bar


def _rk4(steps, aba, model, data, fric, contact, nq: int):
    """One classic Runge-Kutta step of row k under the held torque tau (``rk4(S, k, q, v, tau, dt,
    runaway, tc) -> ok``). With ``contact`` (the contact model's evaluate) each stage adds the contact
    force at its own state; the first stage's, at the sample, is ``tc`` (already evaluated; None out
    of contact). The stages' states live in buffers reused from step to step."""
    Qs, Vs = np.empty((3, nq)), np.empty((3, nq))
    (q2, q3, q4), (v2, v3, v4) = Qs, Vs
    stage, combine = steps.stage, steps.rk4

    def f(qq, vv, tcc, tau):
        u = tau if fric is None else tau - fric(vv)
        return aba(model, data, qq, vv, u if tcc is None else u + tcc)

    def g(qq, vv, tau):
        return f(qq, vv, contact(qq, vv) if contact is not None else None, tau)

    def rk4(S, k, q, v, tau, dt, runaway, tc):
        half = 0.5 * dt
        a1 = f(q, v, tc, tau)
        stage(S, k, v, a1, half, q2, v2)
        a2 = g(q2, v2, tau)
        stage(S, k, v2, a2, half, q3, v3)
        a3 = g(q3, v3, tau)
        stage(S, k, v3, a3, dt, q4, v4)
        a4 = g(q4, v4, tau)
        return combine(S, k, a1, a2, a3, a4, tau, dt, runaway, Vs)

    return rk4


def _disturbance(d, nv: int):
    if d is None:
        return None
    if callable(d):
        return lambda t, q, v: np.asarray(d(t, q, v), dtype=float)
    const = _checks.array(d, (nv,), "disturbance")
    return lambda t, q, v: const


def energy(robot: Robot, result: SimResult) -> np.ndarray:
    """Total mechanical energy [J] (kinetic incl. rotors + potential) at each sample of a result."""
    _checks.instance(result, SimResult, "result", "a SimResult (sim.simulate's)")
    if result.q.shape[1:] != (robot.nq,):
        raise ArgumentError(argument="result", value=result, expected=f"a SimResult of a robot with nq = {robot.nq}")
    return np.array([robot.kinetic_energy(q, v) + robot.potential_energy(q) for q, v in zip(result.q, result.v)])


__all__ = ["simulate", "SimResult", "SimulationDiverged", "energy"]
