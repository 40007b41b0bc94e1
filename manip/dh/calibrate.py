"""Kinematic calibration of a DH table: the DH parameter errors and the base and tool transforms
estimated from measured tool poses (4x4) or tool positions only (a laser tracker) at N configurations.

The model (the table's own product, :meth:`DHTable.fk`, evaluated for all N configurations at once)
is ``T_base_tool(q; p) = base E(xi_base) A_1(q_1) ... A_n(q_n) tool E(xi_tool)``, where each row's
``a, alpha, d, theta`` carry an error and ``E(xi) = Tx(x) Ty(y) Tz(z) Rx(rx) Ry(ry) Rz(rz)`` (moving
axes; [m] and [rad]). The errors ``p`` are fitted by Levenberg-Marquardt
(``scipy.optimize.least_squares(method="lm")``) on the identification Jacobian, computed analytically:
every parameter is one elementary factor of the product (a rotation about, or a translation along, an
axis of the frame before it), whose column is that axis's twist in the world applied to the tool
(tests/dh/test_calibrate.py checks it against central finite differences).

Residuals, per measurement: the position error [m] (3 rows) and, for full poses, the rotation error
``log(R_measured^T R_model)`` [rad] times ``rotation_weight`` [m/rad] (3 rows): set it to
sigma_position / sigma_rotation of the measuring system.

Identifiability. Two things make parameters unidentifiable, and both are fixed (kept at their nominal
value, reported) rather than left to drift:

* Parallel consecutive joint axes (|sin alpha| < :data:`PARALLEL`, e.g. the Puma's joints 2 and 3):
  the common normal, so the standard table's ``d`` of that row, is not defined, and an arbitrarily
  small tilt of one axis makes it jump. Such a row gets Hayati's parameter ``beta``, a rotation about
  the row's y axis (standard: ``A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha) Ry(beta)``, the row's ``d``
  dropped: Hayati and Mirmirani 1985; modified: ``A_i = Rx(alpha) Ry(beta) Tx(a) Rz(theta) Tz(d)``).
* Parameters whose Jacobian columns depend on others (the base's z translation and the first ``d``,
  the base's rotation about z and the first ``theta``; positions only: the tool's orientation; ...):
  found by a rank-revealing pass over the column-normalised identification Jacobian at the nominal
  table, in the order DH rows, tool, base, so that a dependent base or tool parameter is fixed before
  a table entry; a column whose component outside the earlier columns is below :data:`RANK_TOL` is fixed.

A DH file cannot hold ``beta``: when Hayati rows are present the fit is done twice, first with beta
(the complete model: its residual is reported, and beta), then in the table's own parameters, started
from the first (the table written; its residual is the one printed "after").
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from .._util import checks as _checks
from .._util.types import ArrayLike
from ..errors import ArgumentError, ShapeError
from ..limits import LIMIT_SLACK
from .table import DHTable
from .validate import DEFAULT_LIMITS

#: |sin alpha| below which two consecutive joint axes count as parallel (Hayati's beta replaces d)
PARALLEL = 1e-3
#: a normalised Jacobian column whose part outside the span of the columns kept before it is smaller
#: than this is a dependent (unidentifiable) parameter
RANK_TOL = 1e-6
#: the largest error a calibration estimates, (length [m], angle [rad]): beyond it the fit has run
#: away. An angle may take half a turn: the offset of a last joint that carries an unknown target.
MAX_ERROR = (1.0, math.pi)
#: random configurations of the rank pass that finds what a model can identify
GENERIC = 60
#: most measurements taken
MAX_MEASUREMENTS = 100_000
POSE_FIELDS = ("x", "y", "z", "rx", "ry", "rz")


@dataclass(frozen=True)
class Calibration:
    """The result of :func:`calibrate`.

    Attributes:
        table: the calibrated :class:`DHTable` (nominal rows with the fitted errors, base and tool).
        nominal: the table given.
        names: every candidate parameter of the table written (``j2.a``, ``tool.rz``, ...).
        delta: the fitted error of each [m or rad] (0 where fixed).
        std: its standard deviation [m or rad] (sigma^2 (J^T J)^-1, sigma from the residual; NaN where fixed).
        fixed: the unidentifiable parameters, kept at their nominal value.
        hayati: the joints whose row took Hayati's beta (parallel axes).
        beta: Hayati's beta of each of those rows in the complete fit [rad] (not in the table written).
        before, after: per measurement position error [N, m] of the nominal and the calibrated table.
        rotation_before, rotation_after: per measurement rotation error [N, rad] (None for positions only).
        complete: position RMS [m] of the fit with beta (the complete model), None without Hayati rows.
        condition: condition number of the column-normalised identification Jacobian of the fitted parameters.
        evaluations: residual evaluations of the fit.
    """

    table: DHTable
    nominal: DHTable
    names: tuple[str, ...]
    delta: np.ndarray
    std: np.ndarray
    fixed: tuple[str, ...]
    hayati: tuple[str, ...]
    beta: tuple[float, ...]
    before: np.ndarray
    after: np.ndarray
    rotation_before: np.ndarray | None
    rotation_after: np.ndarray | None
    complete: float | None
    condition: float
    evaluations: int

    @property
    def rms_before(self) -> float:
        return float(np.sqrt(np.mean(self.before**2)))

    @property
    def rms_after(self) -> float:
        return float(np.sqrt(np.mean(self.after**2)))

    def summary(self, threshold: float = 0.0) -> str:
        """Residuals before and after, the parameters changed (by more than ``threshold`` and more than
        their std dev, in mm and deg), the Hayati rows and the unidentified parameters."""
        lines = [
            f"position residual RMS: before {self.rms_before * 1e3:.4f} mm, after {self.rms_after * 1e3:.4f} mm "
            f"(max {self.before.max() * 1e3:.4f} -> {self.after.max() * 1e3:.4f} mm, {len(self.before)} measurements)"
        ]
        if self.rotation_before is not None and self.rotation_after is not None:
            rb, ra = (np.degrees(np.sqrt(np.mean(r**2))) for r in (self.rotation_before, self.rotation_after))
            lines.append(f"rotation residual RMS: before {rb:.5f} deg, after {ra:.5f} deg")
        if self.complete is not None:
            lines.append(f"  (with Hayati's beta, not writable in a DH file: {self.complete * 1e3:.4f} mm)")
        lines.append(f"parameters changed (condition number {self.condition:.3g}):")
        for name, x, s in zip(self.names, self.delta, self.std):
            if name not in self.fixed and abs(x) > max(threshold, s if np.isfinite(s) else 0.0):
                unit, k = ("mm", 1e3) if name.split(".")[1] in ("a", "d", "x", "y", "z") else ("deg", 180 / math.pi)
                lines.append(f"  {name:>12} {x * k:+.4f} {unit}  (std {s * k:.4f})")
        if self.hayati:
            shown = ", ".join(f"{j} (beta {np.degrees(b):+.4f} deg)" for j, b in zip(self.hayati, self.beta))
            lines.append(f"parallel axes, Hayati's beta instead of d: {shown}")
        lines.append(f"unidentifiable, kept nominal: {', '.join(self.fixed) or 'none'}")
        return "\n".join(lines)


def calibrate(
    table: DHTable,
    q: ArrayLike,
    measured: ArrayLike,
    *,
    rotation_weight: float = 1.0,
    progress: Callable[[int], None] | None = None,
) -> Calibration:
    """Estimate the DH errors, base and tool of ``table`` from measurements (module doc: the model,
    the fit, what is fixed).

    Args:
        table: the nominal table.
        q: the configurations [N, n; rad or m], within the joint limits.
        measured: the tool poses T_world_tool [N, 4, 4] or the tool positions [N, 3, m].
        rotation_weight: [m/rad] weight of a rotation residual (full poses only).
        progress: called with the number of residual evaluations so far, once per Jacobian.

    Raises:
        ShapeError: q or measured of the wrong shape, or not finite.
        ArgumentError: a configuration outside the joint limits; fewer residuals than parameters to fit.
    """
    Q, M, poses = _measurements(table, q, measured)
    w = _checks.positive(rotation_weight, "rotation_weight") if poses else 0.0
    nominal = _Model(table, hayati=True)
    counter = [0]
    x, keep, cond = _fit(nominal, Q, M, w, None, counter, progress)
    complete, beta = None, {}
    model = nominal
    if nominal.hayati:
        beta = {n: float(v) for n, v in zip(nominal.names, x) if n.endswith(".beta")}
        complete = float(np.sqrt(np.mean(_position_errors(nominal, x, Q, M) ** 2)))
        model = _Model(table, hayati=False)
        fitted = {nominal.names[k] for k in keep}  # the same parameters, beta apart: none starts to drift
        x, keep, cond = _fit(model, Q, M, w, nominal.transfer(x, model), counter, progress, fitted)
    J = model.jacobian(x, Q, M, w, keep)
    r = model.residuals(x, Q, M, w)
    dof = max(len(r) - len(keep), 1)
    cov = float(r @ r) / dof * np.linalg.pinv(J.T @ J)
    std = np.full(len(x), np.nan)
    std[keep] = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    zero = np.zeros(len(nominal.names))
    out = model.table(x)
    return Calibration(
        table=out,
        nominal=table,
        names=model.names,
        delta=x,
        std=std,
        fixed=tuple(n for i, n in enumerate(model.names) if i not in set(keep)),
        hayati=tuple(table.joint_names[i] for i in nominal.hayati),
        beta=tuple(beta.get(f"{table.joint_names[i]}.beta", 0.0) for i in nominal.hayati),
        before=_position_errors(nominal, zero, Q, M),
        after=_position_errors(model, x, Q, M),
        rotation_before=_rotation_errors(nominal, zero, Q, M) if poses else None,
        rotation_after=_rotation_errors(model, x, Q, M) if poses else None,
        complete=complete,
        condition=cond,
        evaluations=counter[0],
    )


def _measurements(table: DHTable, q, measured) -> tuple[np.ndarray, np.ndarray, bool]:
    """(Q [N, n], measured [N, 4, 4] or [N, 3], full poses?) checked: shapes, finite, within limits."""
    Q = _checks.array(q, (-1, table.n), "q")
    if len(Q) > MAX_MEASUREMENTS:
        raise ArgumentError(argument="q", value=f"{len(Q)} configurations", expected=f"at most {MAX_MEASUREMENTS}")
    M = np.asarray(measured, dtype=float) if not isinstance(measured, str) else measured
    if not isinstance(M, np.ndarray) or M.shape not in ((len(Q), 4, 4), (len(Q), 3)):
        got = getattr(M, "shape", type(M).__name__)
        raise ShapeError("measured", f"({len(Q)}, 4, 4) tool poses or ({len(Q)}, 3) tool positions", got)
    M = _checks.array(M, M.shape, "measured")
    for i, j in enumerate(table.joints):
        lo, hi = j.limits if j.limits is not None else DEFAULT_LIMITS[j.type]
        bad = np.flatnonzero((Q[:, i] < lo - LIMIT_SLACK) | (Q[:, i] > hi + LIMIT_SLACK))
        if bad.size:
            k = int(bad[0])
            raise ArgumentError(
                argument=f"q[{k}]",
                value=float(Q[k, i]),
                expected=f"{j.name} within its limits [{lo:.6g}, {hi:.6g}] (measurement {k + 1}; "
                f"{bad.size} configurations outside)",
            )
    return Q, M, M.ndim == 3


class _Model:
    """The parameterised chain of one table as a product of elementary factors (a rotation about, or a
    translation along, one axis of the frame before it), one per candidate parameter, with the base
    and tool matrices between: the batched FK and the analytic identification Jacobian."""

    def __init__(self, table: DHTable, hayati: bool):
        self.base_table = table
        std = table.convention == "standard"
        rows = range(table.n - 1) if std else range(1, table.n)  # rows whose two z axes are both joint axes
        self.hayati = tuple(i for i in rows if abs(math.sin(table.joints[i].alpha)) < PARALLEL) if hayati else ()
        # factors: (kind, nominal value, joint index whose variable adds to it or -1, parameter name or None)
        f: list[tuple] = [("T", table.base, -1, None)]
        f += [(k, 0.0, -1, f"base.{n}") for k, n in zip(_POSE_KINDS, POSE_FIELDS)]
        for i, j in enumerate(table.joints):
            name = j.name
            beta = i in self.hayati
            parts = {
                "theta": ("rz", j.theta, i if j.revolute else -1, f"{name}.theta"),
                "d": ("tz", j.d, -1 if j.revolute else i, None if std and beta else f"{name}.d"),
                "a": ("tx", j.a, -1, f"{name}.a"),
                "alpha": ("rx", j.alpha, -1, f"{name}.alpha"),
                "beta": ("ry", 0.0, -1, f"{name}.beta"),
            }
            fields = ("theta", "d", "a", "alpha", "beta") if std else ("alpha", "beta", "a", "theta", "d")
            f += [parts[k] for k in fields if k != "beta" or beta]
        f += [("T", table.tool, -1, None)]
        f += [(k, 0.0, -1, f"tool.{n}") for k, n in zip(_POSE_KINDS, POSE_FIELDS)]
        self.factors = tuple(f)
        named = [(k, fac[3]) for k, fac in enumerate(f) if fac[3] is not None]
        order = [k for k, n in named if not n.startswith(("base.", "tool."))]  # the rank pass's priority:
        order += [k for k, n in named if n.startswith("tool.")] + [k for k, n in named if n.startswith("base.")]
        self.slots = tuple(order)  # factor index of each parameter
        self.names = tuple(str(f[k][3]) for k in order)

    def transfer(self, x: np.ndarray, other: _Model) -> np.ndarray:
        """``x`` mapped onto ``other``'s parameters by name (a parameter it lacks starts at 0)."""
        value = dict(zip(self.names, x))
        return np.array([value.get(n, 0.0) for n in other.names])

    def _values(self, x: np.ndarray) -> list:
        values = [f[1] for f in self.factors]
        for k, v in zip(self.slots, x):
            values[k] = values[k] + v
        return values

    def chain(self, x: np.ndarray, Q: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
        """(T_base_tool [N, 4, 4], the world frame before each factor [N, 4, 4]) at errors ``x``."""
        T = np.broadcast_to(np.eye(4), (len(Q), 4, 4))
        before = []
        for (kind, _, joint, _name), v in zip(self.factors, self._values(x)):
            before.append(T)
            E = v if kind == "T" else _elementary(kind, v + Q[:, joint] if joint >= 0 else np.full(len(Q), v))
            T = T @ E
        return T, before

    def fk(self, x: np.ndarray, Q: np.ndarray) -> np.ndarray:
        """T_base_tool [N, 4, 4] at every configuration of ``Q`` [N, n] (the table's product, batched)."""
        return self.chain(x, Q)[0]

    def residuals(self, x: np.ndarray, Q: np.ndarray, M: np.ndarray, w: float) -> np.ndarray:
        T = self.fk(x, Q)
        if M.ndim == 2:
            return (T[:, :3, 3] - M).ravel()
        dr = Rotation.from_matrix(np.swapaxes(M[:, :3, :3], 1, 2) @ T[:, :3, :3]).as_rotvec()
        return np.hstack([T[:, :3, 3] - M[:, :3, 3], w * dr]).ravel()

    def jacobian(self, x: np.ndarray, Q: np.ndarray, M: np.ndarray, w: float, cols) -> np.ndarray:
        """d residuals / d x[cols], analytic: a factor's motion is the world twist of its axis in the
        frame before it; a rotation residual r = log(R_measured^T R) moves by J_r^-1(r) R^T omega."""
        T, before = self.chain(x, Q)
        p = T[:, :3, 3]
        Jinv = (
            _right_jacobian_inverse(Rotation.from_matrix(np.swapaxes(M[:, :3, :3], 1, 2) @ T[:, :3, :3]).as_rotvec())
            if M.ndim == 3
            else None
        )
        out = []
        for c in cols:
            k = self.slots[c]
            kind, F = self.factors[k][0], before[k]
            u = F[:, :3, "xyz".index(kind[1])]  # the axis in world coordinates [N, 3]
            if kind[0] == "r":
                dp, omega = np.cross(u, p - F[:, :3, 3]), u
            else:
                dp, omega = u, np.zeros_like(u)
            if Jinv is None:
                out.append(dp.ravel())
                continue
            dr = np.einsum("nij,nkj,nk->ni", Jinv, T[:, :3, :3], omega)  # J_r^-1 (R^T omega)
            out.append(np.hstack([dp, w * dr]).ravel())
        return np.array(out).T

    def table(self, x: np.ndarray) -> DHTable:
        """The DH table at errors ``x`` (a Hayati model's beta is not part of it)."""
        t = self.base_table
        value = dict(zip(self.names, x))
        joints = tuple(
            replace(j, **{f: getattr(j, f) + value.get(f"{j.name}.{f}", 0.0) for f in ("theta", "d", "a", "alpha")})
            for j in t.joints
        )
        pose = {part: _pose([value[f"{part}.{f}"] for f in POSE_FIELDS]) for part in ("base", "tool")}
        return replace(t, joints=joints, base=t.base @ pose["base"], tool=t.tool @ pose["tool"])


_POSE_KINDS = ("tx", "ty", "tz", "rx", "ry", "rz")


def _fit(model: _Model, Q, M, w, x0, counter, progress, fitted=None):
    """(errors x, indices of the fitted parameters, condition number): the parameters the model can
    identify (:func:`_identifiable`; the order of :attr:`_Model.names` is the priority), checked against
    what the measurements see, then Levenberg-Marquardt; again while the rank pass at the solution
    frees other parameters (a start where the tool point lies on an axis).
    ``fitted``: the names of the parameters to fit instead (no rank pass)."""
    n = len(model.names)
    x = np.zeros(n) if x0 is None else np.array(x0, dtype=float)
    if fitted is None:
        keep = _identifiable(model, x, M.ndim == 3, w)
    else:
        keep = [k for k, name in enumerate(model.names) if name in fitted]
    for attempt in range(3):
        _enough(model, x, Q, M, w, keep)

        def sub(p, keep=keep):
            y = x.copy()
            y[keep] = p
            counter[0] += 1
            return model.residuals(y, Q, M, w)

        def jac(p, keep=keep):
            y = x.copy()
            y[keep] = p
            if progress is not None:
                progress(counter[0])
            return model.jacobian(y, Q, M, w, keep)

        sol = least_squares(sub, x[keep], jac=jac, method="lm", xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=100 * n)
        x[keep] = sol.x
        again = keep if fitted is not None else _identifiable(model, x, M.ndim == 3, w)
        if again == keep or attempt == 2:
            break
        x[[k for k in range(n) if k not in again]] = 0.0  # a parameter fixed is fixed at its nominal value
        keep = again  # one independent set at the new point (a union of two would not be)
    _check_converged(model, x, keep)
    J = model.jacobian(x, Q, M, w, keep)
    sv = np.linalg.svd(J / np.maximum(np.linalg.norm(J, axis=0), 1e-300), compute_uv=False)
    return x, keep, float(sv[0] / sv[-1])


def _identifiable(model: _Model, x: np.ndarray, poses: bool, w: float) -> list[int]:
    """The parameters the model can identify at errors ``x`` from generic measurements (poses or
    positions): the rank pass over its Jacobian at :data:`GENERIC` random configurations within the
    limits (seed 0), so that what the model cannot see is told apart from what the data do not."""
    t = model.base_table
    lo, hi = np.array([j.limits if j.limits is not None else DEFAULT_LIMITS[j.type] for j in t.joints]).T
    Q = np.random.default_rng(0).uniform(lo, hi, (GENERIC, t.n))
    T = model.fk(x, Q)
    return _independent(model.jacobian(x, Q, T if poses else T[:, :3, 3], w if poses else 0.0, range(len(x))))


def _check_converged(model: _Model, x: np.ndarray, keep) -> None:
    """ArgumentError when a fitted error is beyond :data:`MAX_ERROR` (a length [m], an angle [rad]):
    the fit ran away (measurements of another robot, in other units, or far from the nominal table)."""
    for k in keep:
        angle = model.factors[model.slots[k]][0][0] == "r"
        bound = MAX_ERROR[1 if angle else 0]
        if not abs(x[k]) <= bound:
            raise ArgumentError(
                argument="measured",
                value=f"{model.names[k]} moved by {x[k]:.6g} {'rad' if angle else 'm'}",
                expected=f"errors below {bound:.4g} {'rad' if angle else 'm'}: the measurements are not of this "
                "table (another robot, other units or frames?), or too far from it for a calibration",
            )


def _enough(model: _Model, x: np.ndarray, Q, M, w: float, keep: list[int]) -> None:
    """ArgumentError unless the measurements give more residuals than there are parameters to fit and
    see every one of them (their Jacobian has full column rank: no repeated or too alike configurations)."""
    rows, params = len(Q) * (6 if M.ndim == 3 else 3), len(keep)
    per = 6 if M.ndim == 3 else 3
    if rows <= params:
        raise ArgumentError(
            argument="measured",
            value=f"{len(Q)} measurements ({rows} residuals)",
            expected=f"more residuals than the {params} identifiable parameters of "
            f"{model.base_table.name or 'the table'} (at least {params // per + 1} measurements)",
        )
    seen = len(_independent(model.jacobian(x, Q, M, w, keep)))
    if seen < params:
        raise ArgumentError(
            argument="measured",
            value=f"{len(Q)} measurements",
            expected=f"configurations that see all {params} identifiable parameters of "
            f"{model.base_table.name or 'the table'}; these see {seen} (too few distinct configurations, "
            "or too alike: spread them over the joint ranges)",
        )


def _independent(J: np.ndarray) -> list[int]:
    """The columns of ``J`` kept, in order, each when its norm is above :data:`RANK_TOL` times the
    largest and its normalised part outside the span of those kept before it exceeds :data:`RANK_TOL`
    (the columns are in m per m or per rad: comparable; a Gram-Schmidt pass: a rank-revealing QR with the
    priority of the column order instead of pivoting by size)."""
    basis: list[np.ndarray] = []
    keep = []
    norms = np.linalg.norm(J, axis=0)
    for k in range(J.shape[1]):
        c, norm = J[:, k], norms[k]
        if not norm > RANK_TOL * norms.max():  # no effect (a rotation about an axis through the point)
            continue
        c = c / norm
        for _ in range(2):  # twice is enough (Kahan)
            for b in basis:
                c = c - (b @ c) * b
        r = np.linalg.norm(c)
        if r > RANK_TOL:
            basis.append(c / r)
            keep.append(k)
    return keep


def _position_errors(model: _Model, x, Q, M) -> np.ndarray:
    P = model.fk(x, Q)[:, :3, 3]
    return np.linalg.norm(P - (M[:, :3, 3] if M.ndim == 3 else M), axis=1)


def _rotation_errors(model: _Model, x, Q, M) -> np.ndarray:
    T = model.fk(x, Q)
    return np.linalg.norm(Rotation.from_matrix(np.swapaxes(M[:, :3, :3], 1, 2) @ T[:, :3, :3]).as_rotvec(), axis=1)


def _elementary(kind: str, v: np.ndarray) -> np.ndarray:
    """Batched Rx, Ry, Rz (``r?``) or Tx, Ty, Tz (``t?``) of values ``v`` [N] as [N, 4, 4]."""
    E = np.zeros((len(v), 4, 4))
    E[:, 0, 0] = E[:, 1, 1] = E[:, 2, 2] = E[:, 3, 3] = 1.0
    axis = "xyz".index(kind[1])
    if kind[0] == "t":
        E[:, axis, 3] = v
        return E
    i, j = ((1, 2), (2, 0), (0, 1))[axis]
    c, s = np.cos(v), np.sin(v)
    E[:, i, i], E[:, i, j], E[:, j, i], E[:, j, j] = c, -s, s, c
    return E


def _pose(xi) -> np.ndarray:
    """Tx(x) Ty(y) Tz(z) Rx(rx) Ry(ry) Rz(rz) [4x4]: a base or tool error (X-Y-Z moving axes)."""
    T = np.eye(4)
    for kind, v in zip(_POSE_KINDS, xi):
        T = T @ _elementary(kind, np.array([v]))[0]
    return T


def _right_jacobian_inverse(r: np.ndarray) -> np.ndarray:
    """J_r^-1(r) of SO(3) [N, 3, 3] for rotation vectors r [N, 3]: log(exp(r) exp(phi)) = r + J_r^-1 phi + O(phi^2)."""
    th = np.linalg.norm(r, axis=1)
    K = np.zeros((len(r), 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -r[:, 2], r[:, 1], -r[:, 0]
    K = K - np.swapaxes(K, 1, 2)
    small = th < 1e-4
    ts = np.where(small, 1.0, th)
    c = np.where(small, 1.0 / 12.0, 1.0 / ts**2 - (1.0 + np.cos(ts)) / (2.0 * ts * np.sin(ts)))
    return np.eye(3) + 0.5 * K + c[:, None, None] * (K @ K)


__all__ = ["Calibration", "calibrate", "PARALLEL", "RANK_TOL", "MAX_MEASUREMENTS"]
