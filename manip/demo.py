"""The main job behind ``manip demo`` (and ``make demo``).

For now a computed tour of the course's chapter 2 (spatial descriptions): every number printed is
computed by manip at run time, next to the value printed in the notes.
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
        "Example 2.2  {B} rotated 30 deg about Z, moved [10, 5, 0]: B P = [3, 7, 0]"
        "   (notes: [9.098, 12.562, 0.000])"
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
    out.append(
        f"             back to axis-angle: k = {np.round(k, 4).tolist()}, theta = {np.degrees(t):.3f} deg"
    )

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


def run(quick: bool = False) -> int:
    """Print the tour; returns the exit status."""
    print("\n".join(_chapter2()))
    return 0
