"""Holes a review found in the certificates (manip.planning.certify), each against coal's own verdict:

* a pair with no clear sample that does not move over the motion was taken as covered, so a motion
  or a still trajectory whose start collides was certified (cover's uncovered stretches);
* certify_segment divided by a zero motion when no pair of the spheres moves relative to its partner;
* a Pinocchio mimic joint (nq = 0) made the links it drives look fixed to bound (1): refused by name.
"""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest

from manip import Robot
from manip.collision import Scene
from manip.errors import RobotError
from manip.planning.certify import certify, certify_path, sphere_bounds
from manip.planning.certify.segment import certify_segment
from manip.trajectory import cubic

WALL = ([0.2, 0.2, 0.3], [[1, 0, 0, 0.5], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])  # link1 inside it at q = 0


@pytest.fixture()
def planar():
    s = Scene(Robot.load("planar2"))
    s.add_box("wall", *WALL)
    return s


def test_a_still_colliding_start_is_not_certified(planar):
    qa = np.zeros(2)
    assert planar.in_collision(qa)  # coal: link1 in the wall
    sp = planar.sphere_checker()
    assert not certify_path(planar, np.stack([qa, qa]), sp).certified
    assert not certify_path(planar, np.stack([qa, qa])).certified
    assert not certify_segment(planar, qa, qa, sp).certified


def test_a_motion_that_leaves_the_colliding_pair_still_is_not_certified(planar):
    qa, qb = np.zeros(2), np.array([0.0, 0.5])  # joint 2 only: link1 stays in the wall
    sp = planar.sphere_checker()
    tr = cubic(qa, qb, 1.0)
    assert not certify(planar, tr).certified  # coal alone
    assert not certify(planar, tr, **sphere_bounds(sp)).certified
    assert not certify_segment(planar, qa, qb, sp).certified


def test_no_sphere_pair_moving_gives_a_certificate_not_an_error(planar):
    for link2 in [o.name for o in planar.geometry_model.geometryObjects if o.name.startswith("link2")]:
        planar.allow(link2, "wall")
    qa, qb = np.zeros(2), np.array([0.0, 0.5])
    sp = planar.sphere_checker()
    cert = certify_segment(planar, qa, qb, sp)  # joint 2 moves only link2, whose pairs are allowed
    assert not cert.certified and planar.in_collision(qa)
    qa2 = np.array([1.2, 0.0])  # link1 clear of the wall: the still pair is certified from its samples
    assert not planar.in_collision(qa2)
    assert certify_segment(planar, qa2, qa2 + [0.0, 0.5], sp).certified


MIMIC = """<robot name="m">
 <link name="base"/>
 <link name="a"><collision><geometry><box size="0.1 0.1 0.5"/></geometry></collision></link>
 <link name="b"><collision><origin xyz="0 0 0.5"/><geometry><box size="0.1 0.1 0.5"/></geometry></collision></link>
 <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
  <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
 <joint name="j2" type="revolute"><parent link="base"/><child link="b"/><origin xyz="1 0 0"/><axis xyz="1 0 0"/>
  <limit lower="-3" upper="3" effort="1" velocity="1"/><mimic joint="j1" multiplier="2"/></joint>
</robot>"""


def test_a_pinocchio_mimic_joint_is_refused_by_name(tmp_path):
    path = tmp_path / "m.urdf"
    path.write_text(MIMIC)
    model = pin.buildModelFromUrdf(str(path), mimic=True)
    assert len(model.mimicking_joints) == 1
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = Scene(Robot(model, urdf=MIMIC, urdf_dir=str(tmp_path)))
    s.add_box("wall", [0.05, 0.05, 0.05], [[1, 0, 0, 1], [0, 1, 0, -0.25], [0, 0, 1, 0.43], [0, 0, 0, 1]])
    assert any(s.in_collision(np.array([q])) for q in np.linspace(0.0, 0.8, 9))  # the motion does collide
    with pytest.raises(RobotError, match="j2.*mimic"):
        certify_path(s, np.array([[0.0], [0.8]]))
