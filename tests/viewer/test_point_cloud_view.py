"""A point cloud obstacle in the viewer: its points drawn (meshcat Points, as wide as the inflation),
its label above the cloud, read back from the saved page's commands."""

from __future__ import annotations

import base64
import gzip
import json
import re

import numpy as np
import umsgpack

from manip import Robot
from manip.collision import Scene
from manip.viewer import Viewer


def _commands(html: str) -> list[dict]:
    raw = gzip.decompress(base64.b64decode(re.search(r'id="manip-scene">([^<]*)</script>', html).group(1)))
    spans = json.loads(re.search(r'id="manip-scene-spans">([^<]*)</script>', html).group(1))
    return [umsgpack.unpackb(b"".join(raw[o : o + n] for o, n in span)) for span in spans]


def test_the_viewer_draws_the_cloud_s_points(tmp_path):
    robot = Robot.load("planar2")
    scene = Scene(robot, samples=0)
    P = np.random.default_rng(0).uniform(-0.1, 0.1, (500, 3)) + [1.4, 0.2, 0.3]
    scene.add_point_cloud("scan", P, radius=0.02)
    with Viewer(robot, verbose=False) as viewer:
        viewer.show_scene(scene)
        viewer.save_html(tmp_path / "p.html")
    cmds = _commands((tmp_path / "p.html").read_text())
    drawn = [c for c in cmds if c["type"] == "set_object" and c["path"] == "/meshcat/obstacles/scan"]
    assert len(drawn) == 1
    obj = drawn[0]["object"]
    assert obj["object"]["type"] == "Points" and obj["materials"][0]["size"] == 0.04  # 2 x the radius
    position = obj["geometries"][0]["data"]["attributes"]["position"]
    got = np.frombuffer(position["array"].data, dtype=np.float32).reshape(-1, 3)
    assert np.allclose(got, P, atol=1e-6)
    label = [c for c in cmds if c["type"] == "set_transform" and c["path"] == "/meshcat/obstacles/labels/scan"]
    where = np.array(label[-1]["matrix"]).reshape(4, 4).T[:3, 3]
    assert np.allclose(where[:2], (P.min(0)[:2] + P.max(0)[:2]) / 2, atol=1e-3) and where[2] > P[:, 2].max()
