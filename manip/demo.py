"""The main job behind ``manip demo`` (and ``make demo``).

A computed tour of what manip does, on the bundled PUMA 560 by default: every number printed is
computed at run time (next to the value printed in the notes where there is one).
"""

from __future__ import annotations

import numpy as np

from . import _report as rp
from . import spatial as sp
from .frames import FrameGraph


def _chapter2() -> list[str]:
    out = [rp.section("Chapter 2: spatial descriptions")]
    d = np.radians
    R = sp.rotz(d(30))
    out.append("Example 2.1  R_z(30 deg) maps B P = [0, 2, 0] to A P   (notes: [-1.000, 1.732, 0.000])")
    out.append(rp.matrix(R @ [0.0, 2.0, 0.0]))
    T = sp.transform(R, [10.0, 5.0, 0.0])
    out.append(
        "Example 2.2  {B} rotated 30 deg about Z, moved [10, 5, 0]: B P = [3, 7, 0]   (notes: [9.098, 12.562, 0.000])"
    )
    out.append(rp.matrix(sp.apply(T, [3.0, 7.0, 0.0])))
    T_A_B = sp.transform(R, [4.0, 3.0, 0.0])
    out.append("Example 2.5  inverse of A T_B (R_z(30), p = [4, 3, 0]) in closed form [R^T, -R^T p]")
    out.append(rp.matrix(sp.inv(T_A_B)))
    out.append("Example 2.7  R_z(30) R_x(30)   (notes: [0.87 -0.43 0.25; 0.50 0.75 -0.43; 0.00 0.50 0.87])")
    out.append(rp.matrix(sp.rotz(d(30)) @ sp.rotx(d(30)), digits=2))
    out.append("             R_x(30) R_z(30)   (notes: [0.87 -0.50 0.00; 0.43 0.75 -0.50; 0.25 0.43 0.87])")
    out.append(rp.matrix(sp.rotx(d(30)) @ sp.rotz(d(30)), digits=2))
    out.append("Example 2.8  rotation by 30 deg about K = [0.707, 0.707, 0]   (notes: eq. 2.83)")
    out.append(rp.matrix(sp.axis_angle([0.707, 0.707, 0.0], d(30))))
    k, t = sp.to_axis_angle(sp.axis_angle([0.707, 0.707, 0.0], d(30)))
    out.append(f"             back to axis-angle: k = {np.round(k, 4).tolist()}, theta = {np.degrees(t):.3f} deg")

    rows = []
    for seq, label in (("xyz", "X-Y-Z fixed"), ("ZYX", "Z-Y-X Euler"), ("ZYZ", "Z-Y-Z Euler")):
        angles = sp.rot_to_euler(sp.axis_angle([0.707, 0.707, 0.0], d(30)), seq)
        rows.append([label, f"{seq!r}", *(f"{a:8.3f}" for a in np.degrees(angles))])
    out.append("Angle sets of the Example 2.8 rotation (angles in the order applied) [deg]")
    out.append(rp.table(["convention", "name", "1st", "2nd", "3rd"], rows))

    g = FrameGraph()
    g.add("B", "T", sp.transform(sp.rotz(d(90)), [0.5, 0.0, 0.4]))
    g.add("B", "S", sp.transform(p=[0.6, 0.1, 0.0]))
    g.add("S", "G", sp.transform(sp.rotx(d(180)), [0.05, 0.1, 0.2]))
    out.append(
        "Example 2.6  bolt {G} relative to hand {T}: T_T_G = (B_T_T)^-1 B_T_S S_T_G  "
        f"(path {' -> '.join(g.path('T', 'G'))})"
    )
    out.append(rp.matrix(g.transform("T", "G")))
    return out


def _chapter3(robot_name: str) -> list[str]:
    from .robot import Robot
    from .urdf import check_round_trip, to_dh

    robot = Robot.load(robot_name)
    out = [rp.section(f"Chapter 3: {robot.name}, DH table -> URDF -> Pinocchio")]
    table = robot.table
    if table is None:  # a URDF robot: extract its DH table first
        table = to_dh(robot.model, tip_link=robot.ee, name=robot.name)
        out.append(f"URDF -> standard DH table of the chain to {robot.ee!r} ({table.n} joints)")
    rows = [
        [
            j.name,
            j.type,
            rp.num(j.a),
            rp.num(np.degrees(j.alpha), 1),
            rp.num(j.d),
            rp.num(np.degrees(j.theta), 1),
        ]
        for j in table.joints
    ]
    out.append(f"{table.convention} DH table [m, deg]")
    out.append(rp.table(["joint", "type", "a", "alpha", "d", "theta"], rows))
    err = check_round_trip(table, n=100)
    out.append(f"URDF round trip: Pinocchio FK vs the DH product, 100 random q, {table.n + 2} frames each: "
               f"largest error {err:.1e}")  # fmt: skip
    poses = dict(table.poses) or {"zero": tuple(np.zeros(table.n))}
    dh_robot = robot if robot.table is not None else Robot.from_dh(table)
    rows = []
    for name, q in poses.items():
        T = dh_robot.fk(q)
        rpy = sp.rot_to_euler(T[:3, :3], "xyz", on_degenerate="ignore")
        rows.append([name, *(rp.num(x) for x in T[:3, 3]), *(rp.num(np.degrees(a), 1) for a in rpy)])
    out.append("FK of the tool at the named poses [m, deg; rpy = X-Y-Z fixed]")
    out.append(rp.table(["pose", "x", "y", "z", "roll", "pitch", "yaw"], rows))
    return out


def _chapter8(robot_name: str, quick: bool) -> list[str]:
    from . import control, sim
    from . import trajectory as tr
    from .robot import Robot

    robot = Robot.load(robot_name)
    out = [rp.section(f"Chapter 8: {robot.name}, closed-loop tracking (computed torque vs independent-joint PD)")]
    rng = np.random.default_rng(8)
    lo, hi = robot.lower, robot.upper
    mid = (lo + hi) / 2
    P = np.array([mid, mid + 0.25 * (hi - lo) * rng.uniform(-1, 1, robot.nq), mid])
    P = np.clip(P, lo, hi)
    duration = 2.0
    ref = tr.via_points(P, [0.0, duration / 2, duration], velocities="spline")
    ts = 0.3
    kp, kd = control.independent_joint_gains(robot, settling_time=ts, samples=200 if quick else 1000)
    wn = 4.0 / ts
    runs = {
        "computed torque": control.ComputedTorque(robot, wn**2, 2 * wn, ref),
        "PD (independent joints)": control.PD(kp, kd, ref),
        "PD + gravity compensation": control.GravityCompensatedPD(robot, kp, kd, ref),
    }
    rows = []
    for name, ctrl in runs.items():
        res = sim.simulate(robot, ctrl, duration + 1.0, 1e-3, P[0])
        err = np.abs(res.tracking_error)
        final = np.abs(res.q[-1] - P[-1]).max()
        rows.append([name, f"{np.degrees(err.max()):.4f}", f"{np.degrees(np.sqrt((err**2).mean())):.4f}",
                     f"{np.degrees(final):.5f}", f"{np.abs(res.tau).max():.1f}"])  # fmt: skip
    out.append(f"via-point trajectory, {duration:.0f} s, then 1 s holding; PD gains from m_ii max over the "
               f"workspace for ts = {ts} s; computed torque wn = {wn:.1f} rad/s, zeta = 1")  # fmt: skip
    out.append(
        rp.table(["controller", "peak error [deg]", "rms error [deg]", "final error [deg]", "peak |tau| [N m]"], rows)
    )
    if robot.has_friction:
        out.append("(the PD controllers' final errors are Coulomb friction's dead band, about |G| Tc / kp)")
    return out


def run(quick: bool = False, robot: str = "puma560") -> int:
    """Print the tour; returns the exit status."""
    print("\n".join(_chapter2()))
    print("\n".join(_chapter3(robot)))
    print("\n".join(_chapter8(robot, quick)))
    return 0
