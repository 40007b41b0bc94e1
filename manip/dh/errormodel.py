"""The error model of a DH table for its calibration (:mod:`manip.dh.calibrate`): the chain
``base E(xi_base) A_1(q_1) ... A_n(q_n) tool E(xi_tool)`` as a product of elementary factors, one per
candidate parameter (a rotation about, or a translation along, one axis of the frame before it: each
row's theta, d, a, alpha and, on parallel axes, Hayati's beta; the base and tool errors
``E(xi) = Tx(x) Ty(y) Tz(z) Rx(rx) Ry(ry) Rz(rz)``), its batched FK (N configurations at once, the
table's own product), residuals and analytic identification Jacobian, and the rank pass that tells the
independent parameters apart (:func:`independent`)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from scipy.spatial.transform import Rotation

from .._util.linalg import independent_columns
from .table import DHTable

#: |sin alpha| below which two consecutive joint axes count as parallel (Hayati's beta replaces d)
PARALLEL = 1e-3
#: a normalised Jacobian column whose part outside the span of the columns kept before it is smaller
#: than this is a dependent (unidentifiable) parameter
RANK_TOL = 1e-6
POSE_FIELDS = ("x", "y", "z", "rx", "ry", "rz")
POSE_KINDS = ("tx", "ty", "tz", "rx", "ry", "rz")


class ErrorModel:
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
        f += [(k, 0.0, -1, f"base.{n}") for k, n in zip(POSE_KINDS, POSE_FIELDS)]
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
        f += [(k, 0.0, -1, f"tool.{n}") for k, n in zip(POSE_KINDS, POSE_FIELDS)]
        self.factors = tuple(f)
        named = [(k, fac[3]) for k, fac in enumerate(f) if fac[3] is not None]
        order = [k for k, n in named if not n.startswith(("base.", "tool."))]  # the rank pass's priority:
        order += [k for k, n in named if n.startswith("tool.")] + [k for k, n in named if n.startswith("base.")]
        self.slots = tuple(order)  # factor index of each parameter
        self.names = tuple(str(f[k][3]) for k in order)

    def transfer(self, x: np.ndarray, other: ErrorModel) -> np.ndarray:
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
            E = v if kind == "T" else elementary(kind, v + Q[:, joint] if joint >= 0 else np.full(len(Q), v))
            T = T @ E
        return T, before

    def fk(self, x: np.ndarray, Q: np.ndarray) -> np.ndarray:
        """T_base_tool [N, 4, 4] at every configuration of ``Q`` [N, n] (the table's product, batched)."""
        return self.chain(x, Q)[0]

    def residuals(self, x: np.ndarray, Q: np.ndarray, M: np.ndarray, w: float) -> np.ndarray:
        """The residuals at errors ``x`` [m or rad] of the configurations ``Q`` [N, n; rad or m] against
        the measurements ``M``: tool positions [N, 3; m] give [3 N] position errors (model - measured,
        m); tool poses [N, 4, 4] give [6 N], per pose the position error [m] then ``w`` [m/rad] times
        the rotation error log(R_measured^T R) [rad, a rotation vector in the measured tool frame's axes]."""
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
            right_jacobian_inverse(Rotation.from_matrix(np.swapaxes(M[:, :3, :3], 1, 2) @ T[:, :3, :3]).as_rotvec())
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
        error = {part: pose([value[f"{part}.{f}"] for f in POSE_FIELDS]) for part in ("base", "tool")}
        return replace(t, joints=joints, base=t.base @ error["base"], tool=t.tool @ error["tool"])


def independent(J: np.ndarray) -> list[int]:
    """The columns of ``J`` kept, in order, each when its norm is above :data:`RANK_TOL` times the
    largest and its normalised part outside the span of those kept before it exceeds :data:`RANK_TOL`
    (the columns are in m per m or per rad: comparable; :func:`manip._util.linalg.independent_columns`)."""
    return independent_columns(J, RANK_TOL).tolist()


def elementary(kind: str, v: np.ndarray) -> np.ndarray:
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


def pose(xi) -> np.ndarray:
    """Tx(x) Ty(y) Tz(z) Rx(rx) Ry(ry) Rz(rz) [4x4]: a base or tool error (X-Y-Z moving axes)."""
    T = np.eye(4)
    for kind, v in zip(POSE_KINDS, xi):
        T = T @ elementary(kind, np.array([v]))[0]
    return T


def right_jacobian_inverse(r: np.ndarray) -> np.ndarray:
    """J_r^-1(r) of SO(3) [N, 3, 3] for rotation vectors r [N, 3]: log(exp(r) exp(phi)) = r + J_r^-1 phi + O(phi^2)."""
    th = np.linalg.norm(r, axis=1)
    K = np.zeros((len(r), 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -r[:, 2], r[:, 1], -r[:, 0]
    K = K - np.swapaxes(K, 1, 2)
    small = th < 1e-4
    ts = np.where(small, 1.0, th)
    c = np.where(small, 1.0 / 12.0, 1.0 / ts**2 - (1.0 + np.cos(ts)) / (2.0 * ts * np.sin(ts)))
    return np.eye(3) + 0.5 * K + c[:, None, None] * (K @ K)


__all__ = [
    "ErrorModel",
    "independent",
    "elementary",
    "pose",
    "right_jacobian_inverse",
    "PARALLEL",
    "RANK_TOL",
    "POSE_FIELDS",
    "POSE_KINDS",
]
