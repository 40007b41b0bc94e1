"""A robot as text: what ``manip info`` and ``print(robot)`` show (its joints by kind, limits in deg
and m, and a DH robot's table)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from .._util.report import table
from ..urdf.joints import JointKind, joint_kind

if TYPE_CHECKING:
    from .robot import Robot


def robot_text(robot: Robot) -> str:
    """What ``manip info`` and ``print(robot)`` show (see :meth:`manip.robot.Robot.describe`)."""
    m, metres = robot.model, robot.prismatic
    head = (
        f"{robot.name}: {robot.nv} DOF (nq = {robot.nq}, nv = {robot.nv}), total mass {robot.mass:.4g} kg, "
        f"end effector {robot.ee!r}"
    )

    def limit(x, scale, unit):  # "-" for no limit (inf, or Pinocchio's +-1.8e308 default)
        return f"{x * scale + 0.0:.4g} {unit}" if abs(x) < 1e300 else "-"  # + 0.0: no "-0"

    rows = []
    for name in robot.joint_names:
        j = m.joints[m.getJointId(name)]
        kind = joint_kind(j)
        label = kind.label if kind is not JointKind.OTHER else j.shortname().removeprefix("JointModel")
        scale, unit = (1.0, "m") if metres[j.idx_v] else (180 / math.pi, "deg")
        vel, eff = limit(m.velocityLimit[j.idx_v], scale, unit + "/s"), limit(m.effortLimit[j.idx_v], 1, "")
        if j.nq == 1 and j.nv == 1:  # revolute or prismatic: one value of each, in deg or m
            lo, hi = (limit(x[j.idx_q], scale, unit) for x in (m.lowerPositionLimit, m.upperPositionLimit))
        else:  # several coordinates: the first velocity slot's limits, when it has them
            lo = hi = "-"
            more = " ..." if j.nv > 1 else ""  # the other slots' limits are in the model
            vel, eff = (x if x == "-" else x + more for x in (vel, eff))
        rows.append([name, label, lo, hi, vel, eff.strip()])
    text = head + "\n" + table(["joint", "type", "lower", "upper", "velocity", "effort [N m|N]"], rows)
    return text if robot.table is None else text + "\n" + robot.table.describe()


__all__ = ["robot_text"]
