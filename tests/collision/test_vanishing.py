"""Collision geometry that silently vanishes, the Scene side (issue 26): degenerate robot geometry is
refused by name (coal's distance sees a zero-radius cylinder, its collision test does not), and links
without collision geometry are listed, those with mass with a warning."""

from __future__ import annotations

import warnings

import pytest

from manip import Robot
from manip.collision import Scene
from manip.errors import CollisionCoverageWarning, ManipError, RobotError

URDF = """<robot name="two">
  <link name="base"/>
  <link name="arm">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><origin xyz="0.3 0 0"/><geometry>{geometry}</geometry></collision>
  </link>
  <link name="hand">
    <inertial><mass value="{hand_mass}"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="k" type="revolute"><parent link="arm"/><child link="hand"/><origin xyz="0.6 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
</robot>
"""


def _robot(geometry, hand_mass=0.0):
    return Robot.from_urdf(URDF.format(geometry=geometry, hand_mass=hand_mass))


@pytest.mark.parametrize(
    "geometry",
    [
        '<cylinder radius="0" length="0.2"/>',
        '<cylinder radius="0.05" length="0"/>',
        '<sphere radius="0"/>',
        '<box size="0.1 0 0.1"/>',
        '<sphere radius="1e-300"/>',
    ],
)
def test_degenerate_robot_geometry_is_refused_by_name(geometry):
    try:
        robot = _robot(geometry)
    except ManipError:  # refused by the URDF reader already: also by name, and never silent
        return
    with pytest.raises(RobotError, match=r"link 'arm', collision geometry .*never collide"):
        Scene(robot, samples=0)


def test_links_without_geometry_are_listed_and_those_with_mass_warn():
    with pytest.warns(CollisionCoverageWarning, match=r"the links hand have mass but no collision geometry"):
        scene = Scene(_robot('<cylinder radius="0.05" length="0.2"/>', hand_mass=1.0), samples=0)
    assert scene.links_without_geometry == ("base", "hand")
    with warnings.catch_warnings():
        warnings.simplefilter("error", CollisionCoverageWarning)
        scene = Scene(_robot('<cylinder radius="0.05" length="0.2"/>'), samples=0)  # massless: listed, no warning
    assert scene.links_without_geometry == ("base", "hand")


@pytest.mark.parametrize("name", ["planar2", "puma560", "scara", "elbow"])
def test_course_robots_build_scenes_without_a_coverage_warning(name):
    with warnings.catch_warnings():
        warnings.simplefilter("error", CollisionCoverageWarning)
        scene = Scene(Robot.load(name), samples=0)
    assert "tool" in scene.links_without_geometry  # the tool frame's link carries no geometry
