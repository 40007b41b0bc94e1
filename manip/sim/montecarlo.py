"""Monte-Carlo closed-loop runs over perturbed link masses and payloads (notes, ch. 8: a controller
designed on a model meets the real arm)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from .._util import checks as _checks
from .._util.types import ArrayLike
from ..distributed import runner as _parallel
from ..errors import ArgumentError, ArgumentTypeError, SimulationDiverged
from ..limits import MAX_STEPS, check_count
from ..robot.robot import Robot
from .core import simulate


@dataclass(frozen=True)
@_checks.read_only_arrays
class MonteCarloResult:
    """The figures of merit of :func:`monte_carlo`, one entry per run (in run order).

    Attributes:
        mass_scale [n x nb]: each body's mass (and rotational inertia) factor in that run.
        payload [n, kg]: the point mass added at the end effector.
        peak_error [n, rad or m]: max |q_ref - q| over the run and the joints (inf when diverged).
        rms_error [n]: the RMS tracking error over the run and the joints.
        torque_ratio [n]: max |tau| over the effort limits.
        diverged [n] bool: the simulation diverged (SimulationDiverged).
        seed: the job's seed (run k draws from ``numpy.random.default_rng([seed, k])``).
    """

    mass_scale: np.ndarray
    payload: np.ndarray
    peak_error: np.ndarray
    rms_error: np.ndarray
    torque_ratio: np.ndarray
    diverged: np.ndarray
    seed: int

    def __len__(self) -> int:
        return len(self.peak_error)


def monte_carlo(
    robot: Robot,
    controller: Callable[[Robot], Callable],
    n: int,
    duration: float,
    dt: float,
    q0: ArrayLike,
    mass_error: float = 0.1,
    payload: float = 0.0,
    seed: int = 0,
    client: Any = None,
    integrator: str = "rk4",
    torque_limits: bool = False,
    progress: bool | None = None,
) -> MonteCarloResult:
    """``n`` closed-loop simulations of ``robot`` with perturbed dynamics (model errors), for the
    spread of a controller's tracking (notes, chapter 8: a controller designed on a model meets the
    real arm).

    Run k scales every body's mass and rotational inertia by 1 + mass_error * N(0, 1) (clipped to
    at least 0.1) and adds a point mass drawn uniformly in [0, payload] kg at the end effector, then
    simulates ``controller(robot)``, a controller built on the nominal ``robot`` (e.g.
    ``lambda r: control.ComputedTorque(r, 100.0, 20.0, ref)``), from ``q0``. The controller must
    track a reference (``reference_q``).

    With ``client`` (a ``dask.distributed.Client``, an address or ``"local"``) the runs go to the
    cluster in chunks of about a second; each run's draws depend only on (seed, k), so the result is
    the same in process.
    """
    if not isinstance(robot, Robot):
        raise ArgumentTypeError("robot", "a Robot", type(robot).__name__, robot)
    if not callable(controller):
        raise ArgumentTypeError("controller", "a function robot -> controller", type(controller).__name__, controller)
    n = _checks.integer(n, "n", 1)
    seed = _checks.seed(seed, generator=False)
    if seed is None:  # fresh entropy, recorded in the result: the runs draw from (seed, k)
        seed = int(np.random.SeedSequence().entropy)
    client = _parallel.check_client(client)
    mass_error = _checks.positive(mass_error, "mass_error", allow_zero=True)
    payload = _checks.positive(payload, "payload", allow_zero=True)
    duration, dt = _checks.positive(duration, "duration"), _checks.positive(dt, "dt")
    check_count("n", n, int(n) * duration / dt, MAX_STEPS * 100, "steps in all runs")
    q0 = _checks.array(q0, (robot.nq,), "q0")
    steps = duration / dt
    per_chunk = max(1, int(_parallel.CHUNK_SECONDS / (steps * 4e-5)))  # ~40 us per rk4 step of a 6-joint arm
    options = dict(
        duration=duration,
        dt=dt,
        q0=q0,
        mass_error=mass_error,
        payload=payload,
        seed=int(seed),
        integrator=integrator,
        torque_limits=torque_limits,
    )
    jobs = [(controller, range(a, b), options) for a, b in _parallel.chunk_bounds(int(n), per_chunk)]
    parts = _parallel.run(_monte_carlo_chunk, jobs, client, desc="monte carlo", progress=progress, objects=(robot,))
    scale, load, peak, rms, ratio, diverged = (np.concatenate(x) for x in zip(*parts))
    return MonteCarloResult(scale, load, peak, rms, ratio, diverged, int(seed))


def _monte_carlo_chunk(robot: Robot, job) -> tuple[np.ndarray, ...]:
    """Runs range(a, b) of a Monte-Carlo job on ``robot`` (the caller's here; on a worker, rebuilt from its spec)."""
    controller, runs, o = job
    ctrl = controller(robot)
    if getattr(ctrl, "reference_q", None) is None:
        raise ArgumentError("monte_carlo: the controller tracks no reference (reference_q)", argument="controller")
    nb = robot.model.njoints - 1
    out = [
        np.empty((len(runs), nb)),
        np.empty(len(runs)),
        np.empty(len(runs)),
        np.empty(len(runs)),
        np.empty(len(runs)),
        np.zeros(len(runs), dtype=bool),
    ]
    for i, k in enumerate(runs):
        rng = np.random.default_rng([o["seed"], k])
        scale = np.maximum(0.1, 1.0 + o["mass_error"] * rng.standard_normal(nb))
        extra = float(rng.uniform(0.0, o["payload"])) if o["payload"] > 0 else 0.0
        plant = _perturbed(robot, scale, extra)
        out[0][i], out[1][i] = scale, extra
        try:
            res = simulate(
                plant,
                ctrl,
                o["duration"],
                o["dt"],
                o["q0"],
                integrator=o["integrator"],
                torque_limits=o["torque_limits"],
                progress=False,
            )
        except SimulationDiverged:
            out[2][i] = out[3][i] = out[4][i] = np.inf
            out[5][i] = True
            continue
        err = np.abs(res.q_ref - res.q)
        out[2][i], out[3][i] = float(err.max()), float(np.sqrt(np.mean(err**2)))
        out[4][i] = float((np.abs(res.tau) / robot.effort_limit).max())
    return tuple(out)


def _perturbed(robot: Robot, scale: np.ndarray, payload: float) -> Robot:
    """A copy of ``robot`` whose bodies weigh ``scale`` times as much, with ``payload`` kg at the end effector."""
    model = pin.Model(robot.model)
    for j in range(1, model.njoints):
        I = model.inertias[j]
        model.inertias[j] = pin.Inertia(I.mass * scale[j - 1], I.lever, I.inertia * scale[j - 1])
    if payload > 0:
        f = model.frames[robot.frame_id()]
        model.inertias[f.parentJoint] = model.inertias[f.parentJoint] + pin.Inertia(
            payload, f.placement.translation, np.zeros((3, 3))
        )
    return Robot(model, ee=robot.ee, name=f"{robot.name} (perturbed)", table=robot.table, urdf=robot.urdf)


__all__ = ["monte_carlo", "MonteCarloResult"]
