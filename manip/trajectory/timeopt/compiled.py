"""TOPP-RA compiled (:func:`solve_compiled`): toppra's problem of :func:`~manip.trajectory.timeopt.time_optimal`
(the same grid and constraints as :func:`~.solvers.solve_toppra` gives toppra) built and solved in a few
compiled calls: the path's derivatives and interval speeds on the grid and the rows of each stage
(:mod:`manip.trajectory._topp_kernel`), the torque constraint's coefficients by the compiled RNEA
(:meth:`~.dynamics.CompiledDynamics.path_terms`), both passes (:func:`~manip.trajectory._topp_kernel.topp`)
and the composition q(s(t)). What does not depend on the limits (:class:`Problem`) is computed once
for the loop that tightens them.
"""

from __future__ import annotations

import numpy as np

from ...errors import Infeasible
from ..core import Trajectory

_X_CAP = 1e16  # toppra's own bound on sd^2 where no joint moves (its _create_velocity_constraint)
SECOND_ORDER = ("acceleration", "torque")  #: the limits on a(s) sdd + b(s) sd^2 + c(s), in this order


def path_terms(dynamics, p, ps, pss) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(a, b, c) [N x n] of the torque constraint tau = a sdd + b sd^2 + c at the path points (q, q',
    q'' [N x n]; toppra's JointTorqueConstraint: a = M q', b = M q'' + C(q, q') q', c = g): the compiled
    passes (:meth:`~.dynamics.CompiledDynamics.path_terms`) where the dynamics have them and every term
    is finite, else three batched RNEAs of ``dynamics`` (Pinocchio's; a non-finite one named)."""
    compiled = getattr(dynamics, "compiled", None)
    if compiled is not None:
        a, b, c = compiled.path_terms(p, ps, pss)
        if np.isfinite(a).all() and np.isfinite(b).all() and np.isfinite(c).all():
            return a, b, c
    zero = np.zeros_like(p)
    tau = dynamics(np.vstack([p, p, p]), np.vstack([zero, zero, ps]), np.vstack([zero, ps, pss]))
    c, a, b = tau[: len(p)], tau[len(p) : 2 * len(p)], tau[2 * len(p) :]
    return a - c, b - c, c


class Problem:
    """The part of toppra's problem for ``path`` on ``grid`` that the limits do not change: the
    path's largest |q'| on the intervals next to each gridpoint (the velocity bound on x = sd^2 holds
    over each whole interval), and the coefficients a, b, c of each second-order limit among
    ``kinds`` (acceleration: q', q'', 0; torque: :func:`path_terms`)."""

    def __init__(self, path: Trajectory, grid: np.ndarray, kinds, dynamics=None):
        from .._topp_kernel import grid_terms

        self.breaks, self.coeffs, self.grid = path.breaks, path.coeffs, np.ascontiguousarray(grid, dtype=float)
        self.deltas = np.diff(self.grid)
        P, PS, PSS, self.peak = grid_terms(self.breaks, self.coeffs, self.grid)
        self.kinds = [k for k in SECOND_ORDER if k in kinds]
        terms = [
            (PS, PSS, np.zeros_like(P)) if k == "acceleration" else path_terms(dynamics, P, PS, PSS) for k in self.kinds
        ]
        self.terms = tuple(np.ascontiguousarray(np.stack([t[i] for t in terms])) for i in range(3)) if terms else None

    def rows(self, limits: dict) -> tuple[np.ndarray, ...]:
        """(A, B, G [N - 1 x m], XLO, XHI [N]) of :func:`~manip.trajectory._topp_kernel.topp` under
        ``limits`` ({"velocity": [n x 2], and each of :attr:`kinds`: [n x 2] of (lower, upper)})."""
        from .._topp_kernel import stage_rows

        with np.errstate(divide="ignore", over="ignore"):
            x_max = np.min((limits["velocity"][:, 1] / self.peak) ** 2, axis=1)  # inf where no joint moves
        XHI, XLO = np.minimum(x_max, _X_CAP), np.zeros(len(self.grid))
        if self.terms is None:
            empty = np.zeros((len(self.deltas), 0))
            return empty, empty, empty, XLO, XHI
        upper = np.ascontiguousarray([limits[k][:, 1] for k in self.kinds], dtype=float)
        lower = np.ascontiguousarray([limits[k][:, 0] for k in self.kinds], dtype=float)
        a, b, c = self.terms
        return (*stage_rows(self.deltas, a, b, c, upper, lower), XLO, XHI)


def solve_compiled(
    path: Trajectory, grid: np.ndarray, limits: dict, dynamics, problem: Problem | None = None
) -> Trajectory:
    """toppra's problem (:func:`~.solvers.solve_toppra`'s) solved by :func:`manip.trajectory._topp_kernel.topp`
    (its algorithm, the per-gridpoint loop compiled) and parametrized at constant path acceleration
    between gridpoints as toppra's ParametrizeConstAccel does; ``problem``: the :class:`Problem` of this
    path and grid, if built before. Infeasible where a controllable set is empty."""
    from .._topp_kernel import compose, topp

    problem = problem or Problem(path, grid, limits, dynamics)
    A, B, G, XLO, XHI = problem.rows(limits)
    xs, stuck = topp(problem.deltas, A, B, G, XLO, XHI)
    if stuck >= 0 or not np.isfinite(xs).all():
        k = max(int(stuck), 0)
        raise Infeasible(
            f"time_optimal: no parametrization under the limits (first uncontrollable gridpoint {k} of "
            f"{len(grid)}, s = {grid[k]:.4g})"
        )
    sd = np.sqrt(np.maximum(xs, 0.0))
    ds = problem.deltas
    us = 0.5 * np.diff(xs) / ds
    ts = np.concatenate([[0.0], np.cumsum(2.0 * ds / (sd[:-1] + sd[1:]))])
    return Trajectory(ts, compose(problem.breaks, problem.coeffs, problem.grid, sd, us), name="time-optimal")


__all__ = ["solve_compiled", "Problem", "path_terms"]
