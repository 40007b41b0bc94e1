"""Base parameters: the linear combinations of the standard parameters that the torques determine.

Some standard parameters never move a torque (link1's mass on a fixed vertical axis), others only in
fixed combinations with others (link2.mx + 0.4318 link3.m: joint 3's mass seen at the end of link
2). The stacked regressor W [N nv x p] of random states has rank b < p. Its columns are taken in the
standard order (link by link, Pinocchio's m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz, then the
rotor inertias and friction): column j is a base column when the base columns before it do not span
it (Gram-Schmidt: the part of column j that they leave is at least :data:`RANK_TOL` of its norm).
The b base columns W1 write the others, W2 = W1 C, so W pi = W1 (pi1 + C pi2): the base parameters
are beta = pi1 + C pi2 = K pi [b], the base regressor Y_b is Y's base columns, and tau = Y_b beta.
A column that is zero on every state is "not identifiable" (no torque depends on it); any other
column that is not a base column appears only inside the formulas of the base parameters.

The choice is the same on any machine: QR with column pivoting (the largest remaining column first)
chose between columns of equal norm by their rounding, and OpenBLAS's kernels for an Intel and an
AMD processor picked different (equivalent) sets of the Puma's base parameters.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._util import checks
from .._util.linalg import independent_columns
from ..robot.robot import Robot
from .regress import Layout, check_chain, layout, stacked

#: column j is a base column when the part the earlier base columns leave is at least this fraction
#: of its norm (random states: 0.4 and more for the base columns of the Puma, the Panda and the UR5,
#: below 1e-15 for the others)
RANK_TOL = 1e-9
#: coefficients of a formula smaller than this are rounding (printed and kept as zero)
COEFF_TOL = 1e-8


@dataclass(frozen=True)
class BaseParameters:
    """The base parameters of a robot's regressor (see the module doc).

    Attributes:
        names: the standard parameters' names [p] (the regressor's columns).
        index: the base columns [b] (Y_b = Y[:, index]); base parameter k leads with names[index[k]].
        K: [b x p] with beta = K pi.
        unidentifiable: the names of the standard parameters no torque depends on.
    """

    names: tuple[str, ...]
    index: np.ndarray
    K: np.ndarray
    unidentifiable: tuple[str, ...]
    layout: Layout

    @property
    def b(self) -> int:
        """The number of base parameters."""
        return len(self.index)

    def of(self, pi) -> np.ndarray:
        """beta = K pi [b] of standard parameters ``pi`` [p]."""
        return self.K @ checks.array(pi, (len(self.names),), "pi")

    def formulas(self, digits: int = 4) -> list[str]:
        """Each base parameter as a formula of the named standard parameters, e.g.
        ``link2.mx + 0.4318 link3.m``."""
        out = []
        for k in range(self.b):
            terms: list[tuple[str, str]] = []
            for j in np.flatnonzero(np.abs(self.K[k]) > COEFF_TOL):
                c = self.K[k, j]
                if j == self.index[k]:
                    terms.insert(0, ("+", self.names[j]))
                    continue
                text = self.names[j] if abs(abs(c) - 1) < COEFF_TOL else f"{abs(c):.{digits}g} {self.names[j]}"
                terms.append(("-" if c < 0 else "+", text))
            out.append(" ".join(f"{s} {t}" if i else t for i, (s, t) in enumerate(terms)))
        return out

    def describe(self, digits: int = 4) -> str:
        """The formulas, one a line, and the parameters that cannot be identified."""
        lines = [f"{self.b} base parameters of {len(self.names)} standard ones:"]
        lines += [f"  b{k + 1:<3d} = {f}" for k, f in enumerate(self.formulas(digits))]
        lines.append("not identifiable (no torque depends on them): " + (", ".join(self.unidentifiable) or "none"))
        return "\n".join(lines)

    def regressor(self, Y: np.ndarray) -> np.ndarray:
        """The base regressor Y_b [rows x b] of a standard regressor Y [rows x p]."""
        return Y[:, self.index]


def random_states(robot: Robot, samples: int, seed=0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``samples`` random states (Q [samples x nq] within the limits [rad or m]; V, A [samples x nv]
    standard normal scaled by the velocity limits, V in rad/s or m/s and A by twice them, in rad/s^2
    or m/s^2)."""
    rng = checks.rng(seed)
    Q = robot.random_q(rng, samples)
    vmax = np.where(np.isfinite(robot.velocity_limit) & (robot.velocity_limit > 0), robot.velocity_limit, 1.0)
    V = rng.standard_normal((samples, robot.nv)) * vmax
    A = rng.standard_normal((samples, robot.nv)) * 2 * vmax
    return Q, V, A


def base_parameters(robot: Robot, motor: bool | None = None, samples: int | None = None, seed=0) -> BaseParameters:
    """The base parameters of ``robot``'s regressor, by the base columns (module doc) of the stacked
    regressor of ``samples`` random states (default: 4 p / nv + 20). See the module doc."""
    check_chain(robot)
    lay = layout(robot, motor)
    n = checks.integer(samples, "samples", lo=1) if samples is not None else 4 * lay.p // robot.nv + 20
    W = stacked(robot, lay, *random_states(robot, n, seed))
    return from_regressor(W, lay)


def from_regressor(W: np.ndarray, lay: Layout) -> BaseParameters:
    """The base parameters of a stacked regressor W [rows x p] (columns ``lay.names``)."""
    p = W.shape[1]
    scale = np.linalg.norm(W, axis=0)
    zero = scale <= RANK_TOL * max(scale.max(initial=0.0), 1e-300)
    index = independent_columns(W, RANK_TOL)  # the base columns, in the standard order
    b = len(index)
    rest = np.setdiff1d(np.arange(p), index)
    # W[:, rest] = W[:, index] C (least squares, exact to rounding): beta = pi_index + C pi_rest
    C = np.linalg.lstsq(W[:, index], W[:, rest], rcond=None)[0] if b else np.zeros((0, len(rest)))
    K = np.zeros((b, p))
    K[np.arange(b), index] = 1.0
    K[:, rest] = np.where(np.abs(C) > COEFF_TOL, C, 0.0)
    unid = tuple(lay.names[j] for j in np.flatnonzero(zero))
    return BaseParameters(tuple(lay.names), index, K, unid, lay)
