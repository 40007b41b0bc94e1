"""A DH table printed as the notes print it (:meth:`manip.dh.DHTable.describe`, ``print(table)``)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .._util import report as _report
from .validate import ANGLE_UNITS, LENGTH_UNITS

if TYPE_CHECKING:
    from .table import DHTable, Motor


def _num(x: float) -> str:
    """6 significant digits; below 1e-9 (of a m, mm, rad or deg) is 0."""
    return f"{x:.6g}" if abs(x) >= 1e-9 else "0"


def describe(table: DHTable, dynamics: bool = False) -> str:
    """The table as the notes print it: one aligned row per joint (a, alpha, d, theta, the joint
    variable shown as q_i plus its offset, and the limits), in the table's ``units``, the convention
    stated; the base and tool when they are not the identity; the names of the named configurations
    (under the DH file's key, ``poses``); with ``dynamics`` also each link's mass, centre of mass,
    inertia and motor."""
    L, A = table.units
    fl = LENGTH_UNITS[L]
    conv = (
        "standard (the notes, Spong): Rz(theta) Tz(d) Tx(a) Rx(alpha)"
        if table.convention == "standard"
        else "modified (Craig): Rx(alpha) Tx(a) Rz(theta) Tz(d)"
    )
    lines = [f"{table.name or 'DH table'}: {table.n} joints, {conv}; lengths in {L}, angles in {A}"]
    lines.append(_kinematics(table))
    if not np.allclose(table.base, np.eye(4)) or not np.allclose(table.tool, np.eye(4)):
        for key in ("base", "tool"):
            T = getattr(table, key)
            if not np.allclose(T, np.eye(4)):
                lines.append(
                    f"{key}: translation {[float(_num(x / fl)) for x in T[:3, 3]]} {L}, rotation "
                    f"{(np.round(T[:3, :3], 6) + 0.0).tolist()}"
                )
    if table.configurations:
        lines.append("poses: " + ", ".join(table.configurations))
    if dynamics:
        lines.append("dynamics (SI; inertia about the centre of mass, frame i axes):")
        lines.append(_dynamics(table))
    return "\n".join(lines)


def _kinematics(table: DHTable) -> str:
    """The DH rows, aligned, in the table's units."""
    L, A = table.units
    fl, fa = LENGTH_UNITS[L], ANGLE_UNITS[A]

    def var(k: int, offset: float) -> str:
        return f"q{k}" if abs(offset) < 1e-9 else f"q{k} {'+' if offset > 0 else '-'} {_num(abs(offset))}"

    head = ["", "joint", "type", f"a [{L}]", f"alpha [{A}]", f"d [{L}]", f"theta [{A}]", "limits"]
    rows = []
    for k, j in enumerate(table.joints, 1):
        if j.limits is None:
            limits = "none"
        else:
            f = fa if j.revolute else fl
            limits = f"[{_num(j.limits[0] / f)}, {_num(j.limits[1] / f)}] {A if j.revolute else L}"
        d = var(k, j.d / fl) if not j.revolute else _num(j.d / fl)
        theta = var(k, j.theta / fa) if j.revolute else _num(j.theta / fa)
        rows.append([str(k), str(j.name), j.type, _num(j.a / fl), _num(j.alpha / fa), d, theta, limits])
    return _report.table(head, rows)


def _dynamics(table: DHTable) -> str:
    """Each link's mass, centre of mass, inertia and motor (SI), aligned."""
    head = ["", "joint", "mass [kg]", "com [m]", "Ixx, Iyy, Izz [kg m^2]", "Ixy, Ixz, Iyz", "motor Jm, G, B, Tc"]
    rows = []
    for k, j in enumerate(table.joints, 1):
        I = np.array(j.inertia) if j.inertia is not None else None
        rows.append(
            [
                str(k),
                str(j.name),
                "-" if j.mass is None else _num(j.mass),
                "-" if j.com is None else ", ".join(_num(c) for c in j.com),
                "-" if I is None else ", ".join(_num(x) for x in np.diag(I)),
                "-" if I is None else ", ".join(_num(x) for x in (I[0, 1], I[0, 2], I[1, 2])),
                _motor(j.motor),
            ]
        )
    return _report.table(head, rows)


def _motor(m: Motor | None) -> str:
    if m is None:
        return "-"
    return f"{_num(m.inertia)}, {_num(m.gear)}, {_num(m.viscous)}, ({_num(m.coulomb[0])}, {_num(m.coulomb[1])})"


__all__ = ["describe"]
