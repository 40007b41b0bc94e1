"""Bound (1) of the sphere checker's edges bounds a revolute joint's lever by the travel of the
prismatic joints after it (|q| <= max(|lower|, |upper|)); a segment with an end beyond that travel is
not proven free and is refused (the review of 2026-12-18: the public ``motion_free`` took any q). Here
a slider of travel 0.1 m on a turntable, pulled out to 2 m, sweeps an arc through a ball that lies
between the samples a 0.1 m lever asks for; coal on the configurations along the arc is the reference."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from manip import Robot
from manip.collision import Scene
from manip.collision.fast import SphereChecker

_INERTIAL = '<inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>'
URDF = f"""<robot name="turntable">
  <link name="base"/>
  <link name="table">{_INERTIAL}</link>
  <link name="slider">{_INERTIAL}<collision><geometry><sphere radius="0.05"/></geometry></collision></link>
  <joint name="turn" type="revolute"><parent link="base"/><child link="table"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="slide" type="prismatic"><parent link="table"/><child link="slider"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.1" effort="10" velocity="1"/></joint>
</robot>"""


@pytest.fixture(scope="module")
def turntable():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        robot = Robot.from_urdf(URDF)
    scene = Scene(robot, samples=0)
    a = math.radians(39.375)  # midway between two of the samples i / n (11.25 degrees apart)
    T = np.eye(4)
    T[:2, 3] = 2.0 * math.cos(a), 2.0 * math.sin(a)
    scene.add_sphere("ball", 0.1, T)
    return scene, SphereChecker(scene, delta=0.01)


def test_an_end_beyond_a_prismatic_travel_is_not_certified(turntable):
    scene, c = turntable
    qa, qb = np.array([0.0, 2.0]), np.array([math.pi / 2, 2.0])  # the slider 1.9 m beyond its travel
    arc = np.column_stack([np.linspace(0.0, math.pi / 2, 2001), np.full(2001, 2.0)])
    assert scene.in_collision_batch(arc).any()  # the premise: the arc passes through the ball
    assert c.free(qa) and c.free(qb)
    assert not c.motion_free(qa, qb)
    assert c.first_unsafe(np.array([[0.0, 0.05], qa, qb])) == 0
    assert c.first_unsafe(np.array([[0.0, 0.05], [0.1, 0.05], qa, qb])) == 1
    inside_a, inside_b = np.array([0.0, 0.05]), np.array([math.pi / 2, 0.05])  # within the travel
    assert c.motion_free(inside_a, inside_b)
    assert c.first_unsafe(np.array([inside_a, inside_b])) is None
