"""toppra's own solver of :func:`~manip.trajectory.timeopt.time_optimal`'s problem (its Python loop and
seidel solver, with constraints of its own kinds built faster: :func:`solve_toppra`; the same algorithm
compiled is :mod:`.compiled`), parametrized at constant path acceleration between gridpoints and
composed exactly with the path into a :class:`~manip.trajectory.Trajectory` (:func:`compose`).
"""

from __future__ import annotations

import numpy as np

from ..._util.types import ArrayLike
from ...errors import ArgumentError, Infeasible
from ..core import Trajectory
from .ratios import BatchDynamics


def solve_toppra(ta, robot, geometric, grid, limits, dynamics=None) -> Trajectory:
    dc = ta.constraint.DiscretizationType.Interpolation  # constraints hold over each interval, not only at points
    constraints = [_constraint_classes(ta)[0](limits["velocity"])]
    if "acceleration" in limits:
        constraints.append(ta.constraint.JointAccelerationConstraint(limits["acceleration"], discretization_scheme=dc))
    if "torque" in limits:
        torque = _constraint_classes(ta)[1](limits["torque"], dynamics or BatchDynamics(robot), dc)
        constraints.append(torque)
    # "seidel" is what toppra picks itself for linear constraints (the first solver, always available)
    instance = ta.algorithm.TOPPRA(
        constraints, geometric, gridpoints=grid, solver_wrapper="seidel", parametrizer="ParametrizeConstAccel"
    )
    out = instance.compute_trajectory(0.0, 0.0)
    if out is None:
        data = instance.problem_data
        where = ""
        K = getattr(data, "K", None)
        if K is not None:
            empty = np.flatnonzero(~np.isfinite(K).all(axis=1) | (K[:, 1] < K[:, 0]))
            if empty.size:
                where = (
                    f" (first uncontrollable gridpoint {int(empty[0])} of {len(grid)}, s = {grid[int(empty[0])]:.4g})"
                )
        raise Infeasible(f"time_optimal: toppra found no parametrization: {data.return_code.value}{where}")
    return compose(geometric._traj, out._ss, out._velocities, out._ts, out._us)


_CONSTRAINT_CLASSES: list = []


def _constraint_classes(ta) -> tuple[type, type]:
    """(velocity, torque) constraints of toppra's own kinds, built without their per-instance string
    formatting (a few ms per solve) and, for the torques, with the path's RNEA terms batched
    (:class:`BatchDynamics`) instead of three Python calls per gridpoint; the same coefficients."""
    if not _CONSTRAINT_CLASSES:
        from toppra.constraint.linear_constraint import canlinear_colloc_to_interpolate

        class Velocity(ta.constraint.JointVelocityConstraint):
            def __init__(self, vlim):  # vlim [n x 2] of (-limit, limit), finite and > 0 (_limit_vector)
                ta.constraint.LinearConstraint.__init__(self)
                self.vlim, self.dof, self._format_string = np.array(vlim, dtype=float), len(vlim), ""

            def compute_constraint_params(self, path, gridpoints):
                # x = sd^2 <= vlim^2 / q'(s)^2 with |q'| the largest on the intervals next to each gridpoint
                # (:func:`_interval_speed`), not only at it: ConstAccel's x is linear in s between two
                # gridpoints, so the velocity then holds on the whole interval, not only at its ends
                peak = _interval_speed(path._traj, np.asarray(gridpoints, dtype=float))
                with np.errstate(divide="ignore", over="ignore"):
                    x_max = np.min((self.vlim[:, 1] / peak) ** 2, axis=1)  # inf where no joint moves
                xbound = np.column_stack([np.zeros(len(x_max)), np.minimum(x_max, _X_CAP)])
                return None, None, None, None, None, None, xbound

        class Torque(ta.constraint.JointTorqueConstraint):
            def __init__(self, tau_lim, dynamics, scheme):
                ta.constraint.LinearConstraint.__init__(self)
                self.tau_lim, self.dynamics, self.dof = np.array(tau_lim, dtype=float), dynamics, len(tau_lim)
                self.fs_coef, self.identical, self._format_string = np.zeros(self.dof), True, ""
                self.set_discretization_type(scheme)

            def compute_constraint_params(self, path, gridpoints):
                # a(s) sdd + b(s) sd^2 + c(s) = tau (toppra's JointTorqueConstraint, no dry friction)
                p, ps, pss = path(gridpoints, 0), path(gridpoints, 1), path(gridpoints, 2)
                zero, n = np.zeros_like(p), self.dof
                tau = self.dynamics(np.vstack([p, p, p]), np.vstack([zero, zero, ps]), np.vstack([zero, ps, pss]))
                c, a, b = tau[: len(p)], tau[len(p) : 2 * len(p)], tau[2 * len(p) :]
                F, g = np.vstack([np.eye(n), -np.eye(n)]), np.concatenate([self.tau_lim[:, 1], -self.tau_lim[:, 0]])
                if self.discretization_type == ta.constraint.DiscretizationType.Collocation:
                    return a - c, b - c, c, F, g, None, None
                return canlinear_colloc_to_interpolate(a - c, b - c, c, F, g, None, None, gridpoints, identical=True)

        _CONSTRAINT_CLASSES.extend([Velocity, Torque])
    return _CONSTRAINT_CLASSES[0], _CONSTRAINT_CLASSES[1]


_X_CAP = 1e16  # toppra's own bound on sd^2 where no joint moves (its _create_velocity_constraint)


def _interval_speed(path: Trajectory, grid: np.ndarray) -> np.ndarray:
    """[N x n]: at each gridpoint s_i (sorted, the path's breakpoints among them) the largest |q'_j(s)|
    over [s_(i-1), s_(i+1)]: on each interval q' is one quadratic of a cubic path's piece, largest at
    an end or at its vertex (evaluated there when inside), exactly."""
    c, b = path.coeffs, path.breaks
    lo, hi = grid[:-1], grid[1:]
    k = np.clip(np.searchsorted(b, 0.5 * (lo + hi), side="right") - 1, 0, len(c) - 1)
    ends = np.abs(path.derivative(grid, 1))
    peak = np.maximum(ends[:-1], ends[1:])  # [N - 1 x n] per interval
    if c.shape[1] == 4:  # q' quadratic (a cubic piece): its vertex, tau* = -c2 / (3 c3) in the piece's time
        c1, c2, c3 = c[k, 1, :], c[k, 2, :], c[k, 3, :]
        with np.errstate(divide="ignore", invalid="ignore"):
            tau = np.where(c3 != 0, -c2 / (3.0 * c3), 0.0)
        t = np.clip(b[k][:, None] + tau, lo[:, None], hi[:, None]) - b[k][:, None]
        peak = np.maximum(peak, np.abs(c1 + 2.0 * c2 * t + 3.0 * c3 * t * t))
    else:  # another degree (not _as_path's): sampled at 8 more points of each interval
        for f in np.linspace(0.0, 1.0, 10)[1:-1]:
            peak = np.maximum(peak, np.abs(path.derivative(lo + f * (hi - lo), 1)))
    out = np.empty((len(grid), c.shape[2]))
    out[0], out[-1] = peak[0], peak[-1]
    out[1:-1] = np.maximum(peak[:-1], peak[1:])
    return out


_PATH_CLASS: list = []


def geometric_path(traj: Trajectory, ta):
    """A Trajectory seen by toppra as a geometric path q(s), s in [0, duration]."""
    if not _PATH_CLASS:
        _PATH_CLASS.append(type("TrajectoryPath", (_PathMethods, ta.interpolator.AbstractGeometricPath), {}))
    path = _PATH_CLASS[0].__new__(_PATH_CLASS[0])
    path._traj = traj
    return path


class _PathMethods:
    """The AbstractGeometricPath interface over a Trajectory (mixed into toppra's base class)."""

    _traj: Trajectory  # set by geometric_path

    @property
    def dof(self) -> int:
        return self._traj.n

    @property
    def path_interval(self):
        return np.array([0.0, self._traj.duration])

    @property
    def waypoints(self):
        return self._traj.breaks, self._traj(self._traj.breaks)[0]

    def __call__(self, ss, order=0):
        if order > 2:
            raise ArgumentError(argument="order", value=order, expected="a derivative order of 0, 1 or 2")
        q = self._traj.derivative(np.atleast_1d(np.asarray(ss, dtype=float)), order)
        return q[0] if np.ndim(ss) == 0 else q


def compose(path: Trajectory, ss: ArrayLike, vs: ArrayLike, ts: ArrayLike, us: ArrayLike) -> Trajectory:
    """q(s(t)) as a Trajectory, with s(t) = ss[i] + vs[i] tau + us[i] tau^2 / 2 on [ts[i], ts[i+1]]
    (toppra's ConstAccel output) and every [ss[i], ss[i+1]] inside one piece of the path."""
    ss, vs, ts, us = (np.asarray(x, dtype=float) for x in (ss, vs, ts, us))
    b, c = path.breaks, path.coeffs  # K x (d + 1) x n in local s
    mid = 0.5 * (ss[:-1] + ss[1:])
    k = np.clip(np.searchsorted(b, mid, side="right") - 1, 0, len(c) - 1)
    d = c.shape[1] - 1
    # sigma(tau) = (ss - b_k) + vs tau + us tau^2 / 2 : the local path coordinate, per interval
    sigma = np.stack([ss[:-1] - b[k], vs[:-1], 0.5 * us], axis=1)  # M x 3
    powers = np.zeros((len(sigma), d + 1, 2 * d + 1))  # powers[:, p] = coefficients of sigma^p
    powers[:, 0, 0] = 1.0
    for p in range(1, d + 1):
        prev = powers[:, p - 1]
        for j in range(3):
            powers[:, p, j:] += sigma[:, j : j + 1] * prev[:, : 2 * d + 1 - j]
    out = powers.transpose(0, 2, 1) @ c[k]  # sum_p c_p sigma^p, coefficient by coefficient
    return Trajectory(ts, out, name="time-optimal")


__all__ = ["compose"]
