"""The DH tables that have a closed form here (private; used by :mod:`.analytic` and :mod:`.analytic_batch`)."""

from __future__ import annotations

import math

from ...dh.table import DHTable
from ...errors import ArgumentError, ArgumentTypeError

_TOL = 1e-9


def same_angle(x: float, y: float) -> bool:
    """Whether angles x and y [rad] are the same (equal modulo 2 pi, to 1e-9)."""
    return abs(math.remainder(x - y, 2 * math.pi)) < 1e-9


def arm_kind(t: DHTable) -> str:
    j = t.joints
    types = "".join("R" if x.revolute else "P" for x in j[:3])
    if types == "RRR" and abs(j[0].a) < _TOL and same_angle(j[1].alpha, 0) and abs(j[1].a) > _TOL:
        if abs(math.sin(j[0].alpha)) > 1e-6:
            return "RRR"
    if types == "RRP" and all(abs(x.a) < _TOL for x in j[:3]) and same_angle(abs(j[1].alpha), math.pi / 2):
        if same_angle(j[2].alpha, 0) and abs(math.sin(j[0].alpha)) > 1e-6:
            return "spherical"
    if types == "RRP" and same_angle(j[0].alpha, 0) and abs(math.sin(j[1].alpha)) < 1e-9 and abs(j[2].a) < _TOL:
        return "scara"
    raise ArgumentError(
        "ik.analytic: no closed form for this table (supported: RRR arms with a1 = 0 and joints 2, 3 "
        "parallel, like the PUMA 560; the spherical RRP / Stanford arm; the SCARA; each optionally with a "
        "spherical wrist); use ik.solve",
        argument="table",
    )


def has_spherical_wrist(t: DHTable) -> bool:
    j = t.joints
    return (
        t.n == 6
        and all(x.revolute for x in j[3:])
        and abs(j[3].a) < _TOL
        and abs(j[4].a) < _TOL
        and abs(j[4].d) < _TOL
        and same_angle(abs(j[3].alpha), math.pi / 2)
        and same_angle(abs(j[4].alpha), math.pi / 2)
    )


def check_table(table, batch: bool = False) -> tuple[DHTable, str]:
    """(table, kind) of a DHTable or a Robot built from one that has a closed form (``batch``: the
    PUMA family only, the vectorised one); ArgumentTypeError / ArgumentError naming the table otherwise."""
    if not isinstance(table, DHTable) and isinstance(getattr(table, "table", None), DHTable):
        table = table.table  # a Robot built from a DH table: its table
    if not isinstance(table, DHTable):
        hint = " without a DH table (a URDF robot: use ik.solve)" if hasattr(table, "model") else ""
        expected = "a DHTable or a Robot built from one"
        raise ArgumentTypeError("ik.analytic: table", expected, type(table).__name__ + hint, table)
    if table.convention != "standard":
        raise ArgumentError("ik.analytic: closed forms are written for standard DH tables", argument="table")
    if table.n not in (3, 6):
        raise ArgumentError(
            f"ik.analytic: no closed form for {table.n} joints (3 or 6 with a spherical wrist)", argument="table"
        )
    kind = arm_kind(table)
    if table.n == 6 and not has_spherical_wrist(table):
        raise ArgumentError(
            "ik.analytic: joints 4-6 are not a spherical wrist (a4 = a5 = d5 = 0, alpha4,5 = +-90)", argument="table"
        )
    if batch and kind != "RRR":
        raise ArgumentError(
            f"ik.analytic_batch: vectorised for the PUMA family (RRR arms), not {kind} arms: use "
            "ik.analytic per target",
            argument="table",
        )
    return table, kind
