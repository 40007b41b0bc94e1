"""Obstacle values that are non-finite or absurd are refused by name at add time (issue 26: an obstacle
at 1e308 m gave distance 0.0 with in_collision False; a mesh scaled by 1e-300 gave distance -0.055)."""

from __future__ import annotations

import numpy as np
import pytest

from manip import Robot
from manip.collision import Scene, load_scene
from manip.errors import SceneError


def _T(p):
    T = np.eye(4)
    T[:3, 3] = p
    return T


@pytest.fixture(scope="module")
def scene():
    return Scene(Robot.load("puma560"), samples=0)


@pytest.fixture()
def mesh(tmp_path):
    p = tmp_path / "tri.obj"
    p.write_text("v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n")
    return p


@pytest.mark.parametrize(
    "add, field",
    [
        (lambda s, m: s.add_sphere("x", 0.1, _T([1e308, 0, 0])), "T"),
        (lambda s, m: s.add_sphere("x", 0.1, _T([0, 0, -1001.0])), "T"),
        (lambda s, m: s.add_box("x", [0.1, 0.1, 0.1], _T([np.inf, 0, 0])), "T"),
        (lambda s, m: s.add_sphere("x", 1e-300), "sphere"),
        (lambda s, m: s.add_sphere("x", 1e308), "sphere"),
        (lambda s, m: s.add_box("x", [0.1, 1e-9, 0.1]), "box"),
        (lambda s, m: s.add_cylinder("x", 0.1, np.nan), "cylinder"),
        (lambda s, m: s.add_capsule("x", 0.0, 0.3), "capsule"),
        (lambda s, m: s.add_mesh("x", m, scale=1e-300), "scale"),
        (lambda s, m: s.add_mesh("x", m, scale=[1, 1, 1e308]), "scale"),
        (lambda s, m: s.add_mesh("x", m, scale=np.nan), "scale"),
        (lambda s, m: s.add_mesh("x", m, scale=True), "scale"),
        (lambda s, m: s.add_mesh("x", m, scale=[1, 1]), "scale"),
        (lambda s, m: s.add_mesh("x", m, scale=1e5), "mesh"),  # 10 km once scaled
        (lambda s, m: s.add_mesh("x", m, scale=2e-6), "mesh"),  # below a micrometre once scaled
        (lambda s, m: s.add_plane("x", [0, 0, 1], 1e308), "offset"),
    ],
)
def test_absurd_obstacle_values_are_refused_by_name(scene, mesh, add, field):
    before = dict(scene.obstacles)
    with pytest.raises(SceneError) as info:
        add(scene, mesh)
    assert info.value.obstacle == "x" and info.value.field == field
    assert dict(scene.obstacles) == before


def test_a_scene_file_far_away_or_tiny_is_refused(tmp_path, mesh):
    robot = Robot.load("planar2")
    for row in ("{name: b, sphere: 0.1, xyz: [1.0e+308, 0, 0]}", f"{{name: m, mesh: {mesh.name}, scale: 1.0e-300}}"):
        (tmp_path / "s.yaml").write_text(f"obstacles:\n  - {row}\n")
        with pytest.raises(SceneError):
            load_scene(robot, tmp_path / "s.yaml", samples=0)
