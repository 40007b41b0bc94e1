"""Unit traps in DH files (issue 27): numbers that read as written in other units than the file declares.

``velocity: 180`` in a radian file (deg/s), limits of +-3.1 in a degree file (radians), a 431.8 m link
(millimetres), a base ``rpy: [0, 0, 90]`` in a radian file, and named poses outside the joint limits
passed silently. Now: a UnitsWarning naming the row, the field and the fix, or a DHTableError where the
value cannot be meant (an rpy beyond a turn in a file without units, a pose outside the limits). The
course tables load without any warning.
"""

from __future__ import annotations

import glob
import warnings
from pathlib import Path

import pytest

from manip import Robot
from manip.dh import DHTable
from manip.dh.file import FAST_JOINT, LONG_LINK, parse_yaml
from manip.errors import DHTableError, UnitsWarning
from manip.urdf import load

ROOT = Path(__file__).parents[2]


def table(units: str = "", row: str = "", extra: str = "", row2: str = "") -> DHTable:
    text = (
        f"name: t\n{units}\n{extra}\njoints:\n"
        f"  - {{type: revolute, d: 0.1{'' if ' a:' in row else ', a: 0.3'}{row}}}\n"
        f"  - {{type: prismatic, limits: [0, 0.5]{'' if ' a:' in row2 else ', a: 0.2'}{row2}}}\n"
    )
    return DHTable.from_dict(parse_yaml(text))


def quiet(**kw) -> DHTable:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return table(**kw)


RAD, DEG, MM = "units: {length: m, angle: rad}", "units: {length: m, angle: deg}", "units: {length: mm, angle: deg}"


@pytest.mark.parametrize("units", ["", RAD])
def test_a_velocity_in_degrees_per_second_in_a_radian_file_warns(units):
    with pytest.warns(UnitsWarning, match=r"row 1, field 'velocity': 180 reads as 180 rad/s .*units: \{angle: deg\}"):
        table(units, ", velocity: 180")
    quiet(units=units, row=f", velocity: {FAST_JOINT}")  # the fastest arm joints are not flagged
    quiet(units=DEG, row=", velocity: 180")  # in a degree file it is 180 deg/s


def test_radians_in_a_degree_file_warn():
    with pytest.warns(UnitsWarning, match=r"row 1, field 'velocity'.*radians per second"):
        table(DEG, ", velocity: 2.0")
    with pytest.warns(UnitsWarning, match=r"row 1, field 'limits'.*radians\? the file's angles are degrees"):
        table(DEG, ", limits: [-3.1, 3.1]")
    quiet(units=DEG, row=", limits: [-170, 170], velocity: 120")


def test_limits_of_more_than_two_turns_in_a_declared_radian_file_warn():
    with pytest.warns(UnitsWarning, match=r"row 1, field 'limits'.*more than two turns: degrees"):
        table(RAD, ", limits: [-180, 180]")
    with pytest.raises(DHTableError, match=r"almost surely degrees"):  # undeclared: refused, as before
        table("", ", limits: [-180, 180]")


def test_lengths_in_the_other_unit_warn():
    with pytest.warns(
        UnitsWarning, match=r"row 1, field 'a/d/limits': 431.8 reads as a length of 431.8 m: millimetres"
    ):
        table(RAD, ", a: 431.8")
    with pytest.warns(UnitsWarning, match=r"field 'units.length'.*every length is below 1 mm.*metres"):
        DHTable.from_dict(parse_yaml(f"{MM}\njoints:\n  - {{type: revolute, a: 0.4318, d: 0.15}}\n"))
    quiet(units=RAD, row=f", a: {LONG_LINK}")
    quiet(units=MM, row=", a: 431.8", row2=", a: 150")


def test_a_base_rpy_in_degrees_in_a_radian_file_is_refused_naming_it():
    with pytest.raises(DHTableError, match=r"almost surely degrees.*units: \{angle: deg\}") as info:
        table("", extra="base: {rpy: [0, 0, 90]}")
    assert info.value.field == "base.rpy"
    with pytest.raises(DHTableError, match=r"two turns") as info:  # declared radians: beyond the bound
        table(RAD, extra="tool: {rpy: [0, 0, 90]}")
    assert info.value.field == "tool.rpy"
    t = quiet(units=DEG, extra="base: {rpy: [0, 0, 90]}")
    assert abs(t.base[0, 1] + 1) < 1e-12  # Rz(90 deg)


def test_poses_outside_the_limits_are_refused_naming_pose_and_joint():
    limits = ", limits: [-1, 1]"
    with pytest.raises(
        DHTableError, match=r"pose 'up': joint j1 at 1.5 rad \(85.94 deg\) is outside its limits"
    ) as info:
        table(RAD, limits, extra="poses: {up: [1.5, 0.1]}")
    assert (info.value.row, info.value.field) == (1, "poses.up")
    with pytest.raises(DHTableError, match=r"pose 'out': joint j2 at 0.7 m is outside") as info:
        table(RAD, limits, extra="poses: {out: [0, 0.7]}")
    assert info.value.row == 2
    with pytest.raises(DHTableError, match=r"joint j1: more than two turns in radians, almost surely degrees"):
        table("", extra="poses: {up: [90, 0.1]}")  # no limits on j1, no units: the degrees hint
    with pytest.raises(DHTableError, match=r"outside its limits .*degrees\? say units"):
        table(RAD, limits, extra="poses: {up: [90, 0.1]}")
    quiet(units=DEG, row=", limits: [-90, 90]", extra="poses: {up: [90, 0.5]}")  # at the limits: inside
    with pytest.raises(DHTableError, match=r"joint j1 at 4 rad .* outside its default limits \(the row gives none\)"):
        table(RAD, extra="poses: {up: [4, 0.1]}")  # the URDF gets +-pi: the pose would be outside the robot's
    robot = Robot.from_dh(quiet(units=RAD, extra="poses: {up: [3, 0.1]}"))
    assert robot.within_limits(robot.table.configurations["up"])  # independent: the built model's limits


def test_the_course_tables_and_their_urdfs_load_without_warnings():
    paths = sorted(glob.glob(str(ROOT / "urdf" / "*.dh.yaml")))
    assert len(paths) >= 9
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for path in paths:
            DHTable.load(path)
            load(path.replace(".dh.yaml", ".urdf"))
        Robot.load("puma560")
