"""Time-optimal retiming of a joint path with toppra (optional part, imported lazily).

The path q(s) is a piecewise polynomial (a Trajectory, or a clamped cubic spline through waypoints);
toppra finds the fastest s(t) under the joint velocity, acceleration and (optionally) torque limits,
with Pinocchio's RNEA as its inverse-dynamics callable. Its ``ParametrizeConstAccel`` output is
piecewise quadratic in t on the gridpoints, which include the path's breakpoints, so q(s(t)) is
converted exactly into a :class:`Trajectory` of degree 2d (6 for a cubic path).

This module holds :func:`time_optimal`'s loop (solve, verify against the true limits, tighten or slow)
and toppra's loading; the two solvers of one problem are :mod:`.solvers` (toppra's) and
:mod:`.compiled` (the same algorithm compiled, the default), the peak ratios and the batched RNEA that
verify a result :mod:`.ratios`, the compiled RNEA :mod:`.dynamics`.
"""

from __future__ import annotations

import functools
import logging
import time
import types
import weakref
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ..._util import checks as _checks
from ..._util.types import ArrayLike
from ...errors import ArgumentError, Infeasible, MissingDependency  # defined there, exported here too
from .. import timeopt as _package  # its COMPILED switch, read at each call (set it there)
from ..core import Trajectory
from .compiled import Problem, solve_compiled
from .dynamics import CompiledDynamics
from .ratios import batch_dynamics, peak_ratios
from .solvers import geometric_path, solve_toppra

if TYPE_CHECKING:
    from ...robot.robot import Robot


@functools.cache
def _toppra():
    try:
        import toppra
        import toppra.algorithm
        import toppra.constraint
    except ImportError:  # pragma: no cover - a dependency
        raise MissingDependency("time_optimal needs toppra: pip install toppra", package="toppra") from None

    logging.getLogger("toppra").setLevel(logging.ERROR)  # its own setup_logging adds a handler per call
    # every TOPPRA instance asks which optional solvers are installed (importlib's search of sys.path,
    # ~1 ms), whatever solver it is given: asked once per process, the same answer
    found = toppra.solverwrapper.available_solvers
    toppra.solverwrapper.available_solvers = functools.wraps(found)(
        functools.lru_cache(maxsize=2)(lambda output_msg=True: found(output_msg))
    )
    return toppra


def load_toppra() -> float:
    """Import toppra now, once per process, and load the compiled passes (:mod:`manip.trajectory._topp_kernel`:
    numba's compilation, or its on-disk cache): the seconds it took (about 1 s: toppra imports
    matplotlib's pyplot), 0.0 when both were loaded before. Callers that time a retiming load it
    first, so that the one-time costs are reported apart from the retiming's own time."""
    if _toppra.cache_info().currsize and (_WARM or not _package.COMPILED):
        return 0.0
    t0 = time.perf_counter()
    _toppra()
    if _package.COMPILED and not _WARM:
        _warm_compiled()
        _WARM.append(True)
    return time.perf_counter() - t0


_WARM: list = []  # the compiled passes were loaded (load_toppra)


def _warm_compiled() -> None:
    """Every compiled function of the retiming (the spline, the grid's terms and rows, both passes,
    the composition, the RNEA's passes and the peak ratios) called once, on a one-joint arm, with the
    argument types of a real retiming: numba compiles or loads each of them here, not in one."""
    model = pin.Model()
    joint = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "warm")
    model.appendBodyToJoint(joint, pin.Inertia(1.0, np.array([0.1, 0.0, 0.0]), 0.01 * np.eye(3)), pin.SE3.Identity())
    model.gravity.linear = np.array([0.0, -9.81, 0.0])
    dynamics = CompiledDynamics.of(model)
    assert dynamics is not None  # a revolute joint: always expressed
    held = types.SimpleNamespace(compiled=dynamics)  # what solve_compiled and peak_ratios read
    path = spline_path(np.array([[0.0], [0.3], [0.5], [1.0]]), 1)
    limits = {k: np.array([[-v, v]]) for k, v in (("velocity", 1.0), ("acceleration", 5.0), ("torque", 10.0))}
    grid = np.linspace(0.0, path.duration, 8)
    traj = solve_compiled(path, grid, limits, held, Problem(path, grid, limits, held))
    peak_ratios(None, traj, limits, held)  # type: ignore[arg-type]
    dynamics(np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1)))


def spline_path(path, n: int) -> Trajectory:
    """The geometric path q(s), s in [0, 1], that :func:`time_optimal` hands to toppra for ``path``
    (waypoints [m x n] or a Trajectory): a not-a-knot cubic spline by chord length (the same
    coefficients for the same waypoints: a caller may check the curve before timing it).

    Its end derivatives are non-zero: a path that starts at rest (q'(0) = 0, as a clamped spline or any
    rest-to-rest Trajectory does) leaves the path acceleration unconstrained by the torque limits at
    s = 0 and lets toppra pick a huge one. A Trajectory's geometry is kept by resampling it (its
    breakpoints and 8 points inside each piece); its timing is discarded.
    """
    if isinstance(path, Trajectory):
        if path.n != n:
            raise ArgumentError(f"time_optimal: the path has {path.n} joints, the robot {n}", argument="path")
        b = path.breaks
        t = np.unique(np.concatenate([b, (b[:-1, None] + np.diff(b)[:, None] * np.linspace(0, 1, 10)[1:-1]).ravel()]))
        P = path(t)[0]
    else:
        P = _checks.array(path, (-1, n), "path")
    if len(P) < 2:
        raise ArgumentError("time_optimal: a path needs at least 2 waypoints", argument="path")
    chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))])
    if chord[-1] == 0:
        raise ArgumentError("time_optimal: the waypoints do not move", argument="path")
    s = chord / chord[-1]
    keep = np.concatenate([[True], np.diff(s) > 1e-12])  # drop repeated waypoints
    s, P = s[keep], P[keep]
    return Trajectory(s, spline_coefficients(s, P), name="path", _checked=True)


_as_path = spline_path


def spline_coefficients(s: np.ndarray, P: np.ndarray) -> np.ndarray:
    """[m - 1 x 4 x n]: the cubic spline through the points P [m x n] at the knots s [m] (increasing),
    in local s, as scipy's ``CubicSpline(s, P, bc_type="not-a-knot" if m > 3 else "natural")`` gives it
    (the same slopes' linear system, solved densely and compiled:
    :func:`manip.trajectory._topp_kernel.spline_coefficients`, without scipy's per-call overhead)."""
    from .._topp_kernel import spline_coefficients as compiled

    return compiled(np.ascontiguousarray(s, dtype=float), np.ascontiguousarray(P, dtype=float))


def _limit_vector(value, robot_value, n, name):
    if value is None:
        lim = np.asarray(robot_value, dtype=float)
    else:
        lim = (
            np.broadcast_to(np.asarray(value, dtype=float), (n,))
            if np.ndim(value) == 0
            else _checks.array(value, (n,), name)
        )
    if not np.isfinite(lim).all() or (lim <= 0).any():
        raise ArgumentError(argument=name, value=value if value is not None else lim, expected="finite limits > 0")
    return np.column_stack([-lim, lim])


def time_optimal(
    robot: Robot,
    path: Trajectory | ArrayLike,
    vel: ArrayLike | None = None,
    acc: ArrayLike | None = None,
    torque: bool = False,
    gridpoints: int = 1000,
) -> Trajectory:
    """The fastest rest-to-rest motion along ``path`` under the robot's limits (toppra, ConstAccel).

    Args:
        path: a Trajectory (its geometric path is kept, its timing replaced) or waypoints [m x n]; either
            becomes a chord-length cubic spline through its points (see :func:`_as_path`).
        vel: velocity limits [n] (default: the robot's); acc: acceleration limits [n] (robots carry
            none: give them, or ask for ``torque``).
        torque: also bound |tau| <= the robot's effort limits, with tau from RNEA (rigid-body terms and
            rotor inertia; friction excluded).
        gridpoints: about how many points toppra discretises the path with (the path's breakpoints are
            always among them).

    Raises:
        Infeasible: toppra's reason, with the gridpoint where the path stops being controllable.
    """
    gridpoints = _checks.integer(gridpoints, "gridpoints", 2, 100_000)
    ta = _toppra()
    n = robot.nv
    traj = _as_path(path, n)
    limits = {"velocity": _limit_vector(vel, robot.velocity_limit, n, "vel")}
    if acc is not None:
        limits["acceleration"] = _limit_vector(acc, None, n, "acc")
    elif not torque:
        raise ArgumentError(
            "time_optimal: give acceleration limits (acc=...) or torque=True; robots carry no acceleration limits",
            argument="acc",
        )
    if torque:
        limits["torque"] = _limit_vector(None, robot.effort_limit, n, "effort")
    grid = np.unique(np.concatenate([np.linspace(0.0, traj.duration, int(gridpoints)), traj.breaks]))
    scale = dict.fromkeys(limits, 1.0 - MARGIN)
    dynamics = batch_dynamics(robot) if torque else None  # one batched RNEA for every solve and check
    compiled = _package.COMPILED
    # what the limits do not change, once for every solve (compiled), or toppra's view of the path
    problem = Problem(traj, grid, limits, dynamics) if compiled else geometric_path(traj, ta)
    result = None
    for _ in range(4):  # verified against the true limits; one exceeded is tightened by its overshoot
        scaled = {k: v * scale[k] for k, v in limits.items()}
        try:
            if compiled:
                found = solve_compiled(traj, grid, scaled, dynamics, problem)
            else:
                found = solve_toppra(ta, robot, problem, grid, scaled, dynamics)
        except Infeasible:  # tightened past what holds the path (e.g. gravity at a torque limit cut down)
            if result is None:
                raise
            break  # the last parametrization found, slowed below the true limits instead
        result = found
        over = peak_ratios(robot, result, limits, dynamics)
        if all(r <= 1.0 - _ROOM for r in over.values()):
            return _remember(result, limits, over)
        for k, r in over.items():
            if r > 1.0 - _ROOM:
                scale[k] *= (1.0 - MARGIN) / r
    assert result is not None  # the first solve found one, or raised
    return _slowed(robot, result, limits, dynamics)


#: the limits toppra is given are the true ones scaled by (1 - MARGIN): its gridpoints bound the
#: motion, the ConstAccel pieces between them overshoot by up to ~2e-4 (velocity) and ~1e-4 (torque)
MARGIN = 5e-4
#: the result is accepted when every sampled ratio (:func:`peak_ratios`) is at most 1 - _ROOM: the
#: room for a peak between its samples (9 per piece)
_ROOM = 1e-5


def _slowed(robot, traj: Trajectory, limits: dict, dynamics=None) -> Trajectory:
    """``traj`` run slower, q(t / k), by the least factor k found that brings every ratio to at most
    1 - _ROOM: qd scales by 1 / k, qdd by 1 / k^2, the torques' velocity and acceleration terms by 1 / k^2
    (gravity not at all; the torque limits hold at rest wherever toppra found a timing)."""
    k = 1.0
    for _ in range(40):
        over = peak_ratios(robot, _stretched(traj, k), limits, dynamics)
        worst = max(over.values())
        if worst <= 1.0 - _ROOM:
            return _remember(_stretched(traj, k), limits, over)
        k *= max(worst / (1.0 - 2.0 * _ROOM), 1.0 + 1e-4) ** 0.5
    raise Infeasible(f"time_optimal: the retimed motion stays above its limits (ratios {over}) when slowed")


_RATIOS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()  # _remember: peak_ratios of a result


def _remember(traj: Trajectory, limits: dict, over: dict) -> Trajectory:
    """``traj``, its :func:`peak_ratios` against ``limits`` kept for :func:`limit_ratios` (a
    Trajectory's pieces are read-only: the ratios stay its own)."""
    _RATIOS[traj] = ({k: v.tobytes() for k, v in limits.items()}, over)
    return traj


def limit_ratios(robot: Robot, traj: Trajectory, torque: bool = True) -> tuple[float, float]:
    """(peak |qd| / velocity limit, peak |tau| / effort limit, nan if not ``torque``) of ``traj`` under
    the robot's own limits, by :func:`peak_ratios` (9 points a piece, both sides of each break): read
    from :func:`time_optimal`'s own verification of the trajectory it returned when it had these very
    limits, computed otherwise."""
    n = robot.nv
    limits = {"velocity": _limit_vector(None, robot.velocity_limit, n, "velocity_limit")}
    if torque:
        limits["torque"] = _limit_vector(None, robot.effort_limit, n, "effort")
    kept = _RATIOS.get(traj)
    if kept is not None and all(kept[0].get(k) == v.tobytes() for k, v in limits.items()):
        over = kept[1]
    else:
        over = peak_ratios(robot, traj, limits, batch_dynamics(robot) if torque else None)
    return over["velocity"], over["torque"] if torque else float("nan")


def _stretched(traj: Trajectory, k: float) -> Trajectory:
    """q(t / k): the same motion, k times as long (coefficient p of each piece divided by k^p)."""
    if k == 1.0:
        return traj
    c = traj.coeffs / k ** np.arange(traj.coeffs.shape[1])[None, :, None]
    return Trajectory(traj.breaks * k, c, name=traj.name, _checked=True)


__all__ = ["time_optimal", "load_toppra", "limit_ratios", "spline_path", "Infeasible", "MARGIN"]
