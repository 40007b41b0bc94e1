"""A point cloud in the scene file: never held (attached), never written back by save_scene (its
points live in their own file), each refusal a SceneError naming the entry and nothing written."""

from __future__ import annotations

import numpy as np
import pytest

from manip import Robot
from manip.collision import Scene, save_scene, scenefile
from manip.errors import SceneError


def test_a_point_cloud_cannot_be_attached(tmp_path):
    np.save(tmp_path / "scan.npy", np.zeros((4, 3)))
    d = {"attached": [{"name": "held", "link": "link6", "point_cloud": "scan.npy"}]}
    with pytest.raises(SceneError, match="held.*point_cloud.*cannot be held"):
        scenefile.parse(d, tmp_path)


def test_a_scene_with_a_point_cloud_is_not_saved(tmp_path):
    scene = Scene(Robot.load("puma560"))
    scene.add_point_cloud("scan", np.array([[0.8, 0.0, 0.2], [0.8, 0.01, 0.2]]), radius=0.01)
    out = tmp_path / "scene.yaml"
    with pytest.raises(SceneError, match="scan.*2 points.*not written"):
        save_scene(scene, out)
    assert not out.exists()
