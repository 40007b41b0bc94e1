"""Printing and reading a robot (issue 20): print(table) and print(robot) show the notes' DH table
in the file's units, the dynamics on request, and Robot / Viewer render in Jupyter."""

from __future__ import annotations

import html
import re

import numpy as np

from manip import DHTable, Robot, cli

FILE = """
name: mm_arm
units: {length: mm, angle: deg}
joints:
  - {type: revolute, a: 250, alpha: 90, d: 400, theta: 30, limits: [-170, 170]}
  - {type: prismatic, a: 0, alpha: 0, d: 120, theta: -90, limits: [0, 500], mass: 2.5, com: [0, 0, -60],
     inertia: {ixx: 0.02, iyy: 0.02, izz: 0.001}}
"""


def _row(text: str, k: int) -> list[str]:
    line = next(x for x in text.splitlines() if re.match(rf"\s+{k}\s", x))
    return re.split(r"\s{2,}", line.strip())


def test_a_table_prints_in_its_files_units_with_the_joint_variables(tmp_path):
    path = tmp_path / "arm.dh.yaml"
    path.write_text(FILE)
    table = DHTable.load(path)
    text = str(table)
    assert "standard (the notes, Spong)" in text and "lengths in mm, angles in deg" in text
    # the file's own numbers, the variable of each row as q_i plus its offset
    assert _row(text, 1) == ["1", "j1", "revolute", "250", "90", "400", "q1 + 30", "[-170, 170] deg"]
    assert _row(text, 2) == ["2", "j2", "prismatic", "0", "0", "q2 + 120", "-90", "[0, 500] mm"]
    assert table.joints[0].a == 0.25  # the values themselves are SI
    dyn = table.describe(dynamics=True)
    assert "2.5" in dyn and "0, 0, -0.06" in dyn and "0.02, 0.02, 0.001" in dyn
    assert str(DHTable.from_dict(table.to_dict())).count("lengths in m, angles in rad") == 1  # SI once saved


def test_a_robot_prints_its_joints_and_its_dh_table(capsys):
    puma = Robot.load("puma560")
    text = str(puma)
    assert "6 DOF" in text and "j2" in text and "-45 deg" in text and "q6" in text  # the file: j2 limits [-45, 225]
    panda = str(Robot.load("panda"))
    assert "panda_joint4" in panda and f"{np.degrees(-3.0718):.4g} deg" in panda and "q1" not in panda
    assert cli.main(["info", "planar2"]) == 0
    out = capsys.readouterr().out
    assert "theta [deg]" in out and "q2" in out and "poses: zero, elbow_up" in out


def test_robot_and_viewer_render_in_jupyter():
    from manip.viewer import Viewer

    robot = Robot.load("planar2")
    page = robot._repr_html_()
    assert page.startswith("<pre>") and html.unescape(page[5:-6]) == str(robot)
    with Viewer(robot, verbose=False) as viewer:
        frame = viewer._repr_html_()
        static = viewer.static_html()
    m = re.fullmatch(r'<iframe srcdoc="([^"]*)" style="[^"]*"></iframe>', frame, re.S)
    assert m and html.unescape(m.group(1)) == static  # the whole page, inline: offline
