"""A continuous joint's edge in (cos, sin) coordinates turns fastest near the chord's closest point to
the origin: bound (1) of manip.collision._sphere_kernel takes chord / rho as the angle's rate per
unit t, uncapped. Capped at pi (the angle swept, not its rate), a 175-degree edge was called free while
105 of 20,001 configurations along it collide on coal (the review of 2026-12-18). The reference here
is coal on the normalised configurations along the segment, finely sampled."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from manip import Robot
from manip.collision import Scene

URDF = """<robot name="wheel">
  <link name="base"/>
  <link name="a"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/>
    </inertial><collision><origin xyz="0.5 0 0"/><geometry><sphere radius="0.05"/></geometry></collision></link>
  <joint name="j1" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>
</robot>"""


@pytest.fixture(scope="module")
def wheel():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return Robot.from_urdf(URDF)


def _at(x, y):
    T = np.eye(4)
    T[:2, 3] = x, y
    return T


def _unit(deg):
    return np.array([np.cos(np.radians(deg)), np.sin(np.radians(deg))])


@pytest.mark.parametrize(
    "name, radius, centre, qa, qb",
    [
        ("pin", 0.01, (0.02180969, 0.49952411), _unit(0.0), _unit(175.0)),  # between two samples of the old grid
        ("ball", 0.1, (0.0, 0.5), np.array([-1.0, 0.01]), np.array([1.0, 0.01])),  # across the origin's side
        ("post", 0.02, (-0.35, 0.35), _unit(10.0), _unit(170.0)),
    ],
)
def test_an_edge_called_free_is_free_at_every_configuration_between(wheel, name, radius, centre, qa, qb):
    scene = Scene(wheel, samples=0)
    scene.add_sphere(name, radius, _at(*centre))
    checker = scene.sphere_checker()
    line = qa + np.linspace(0.0, 1.0, 20001)[:, None] * (qb - qa)
    along = line / np.linalg.norm(line, axis=1)[:, None]
    hits = int(scene.in_collision_batch(along).sum())
    assert checker.free(qa) and checker.free(qb)
    assert hits > 0  # the premise: the motion passes through the obstacle
    assert not checker.motion_free(qa, qb)
    assert checker.first_unsafe(np.array([qa, qb])) == 0


def test_a_free_half_turn_is_still_certified(wheel):
    scene = Scene(wheel, samples=0)
    scene.add_sphere("far", 0.05, _at(0.0, -0.5))  # on the other side of the axis
    checker = scene.sphere_checker()
    assert checker.motion_free(_unit(0.0), _unit(175.0))
