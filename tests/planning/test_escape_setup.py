"""The escapes' first-use cost (every checked pair's convex hulls, the chain tables of bound (4)) is
paid in a plan's set-up (``setup_s``), once per scene, not in the search time of the first plan that
leaves a start or goal the spheres refuse; a new obstacle builds it again."""

from __future__ import annotations

import numpy as np

from manip import Robot
from manip.collision import Scene
from manip.planning import plan
from manip.planning.certify.bounds import scene_tables
from manip.planning.certify.segment import prepare

WALL = ([0.2, 0.6, 0.3], [[1, 0, 0, 1.4], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def test_the_first_plan_builds_the_escape_tables_in_its_setup():
    arm = Robot.load("planar2")
    s = Scene(arm)
    s.add_box("wall", *WALL)
    r = plan(arm, s, [-0.7, 0.0], [0.7, 0.0], seed=0)
    assert r.success and r.checker == "spheres"
    kept = scene_tables(s)["segment"]
    assert kept["prepared"] and all(k in kept for k in range(len(s.geometry_model.collisionPairs)))
    assert prepare(s) == 0.0  # built once per scene
    s.add_box("post", [0.1, 0.1, 0.3], np.array([[1, 0, 0, -1.4], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]))
    assert prepare(s) > 0.0  # a new geometry model: built again
