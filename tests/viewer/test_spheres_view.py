"""The sphere model in the viewer (Viewer.show_spheres, manip show --spheres), read back from the saved
page in headless Chromium: each sphere where Pinocchio's FK puts it, still and animated; the toggle."""

from __future__ import annotations

import numpy as np
import pytest

from manip import Robot
from manip import trajectory as tr
from manip.collision import sphere_model
from manip.errors import ArgumentError
from manip.viewer import Viewer
from tests.support import browser as _browser

_browser.require_chromium(playwright=True)


@pytest.fixture(scope="module")
def planar():
    robot = Robot.load("planar2")
    return robot, sphere_model(robot, tolerance=0.05, cache=False)


def test_each_sphere_is_drawn_where_its_joint_puts_it(planar, tmp_path):
    robot, model = planar
    q_a, q_b = np.array([0.3, -0.8]), np.array([-1.0, 1.2])
    motion = tr.quintic(q_a, q_b, 2.0)
    with Viewer(robot, verbose=False) as viewer:
        assert viewer.show_spheres(model) == len(model)
        viewer.display(q_a)
        viewer.save_html(tmp_path / "still.html")
        viewer.play(motion, fps=30)
        viewer.save_html(tmp_path / "anim.html")
    paths = [f"spheres/{robot.model.names[j]}/{k}" for k, j in enumerate(model.joint.tolist())]
    still = _browser.world_matrices(tmp_path / "still.html", paths, [None])[None]
    C, _ = model.world(robot, q_a)
    for k, path in enumerate(paths):
        assert np.abs(still[path][:3, 3] - C[k]).max() < 1e-5, path
    moving = _browser.world_matrices(tmp_path / "anim.html", paths, [0.5, 1.5])
    for t, poses in moving.items():
        C, _ = model.world(robot, motion(t)[0])
        for k, path in enumerate(paths):
            assert np.abs(poses[path][:3, 3] - C[k]).max() < 1e-5, (t, path)


def test_the_spheres_can_be_hidden_and_shown(planar, tmp_path):
    robot, model = planar

    def green(path):
        import matplotlib.image

        img = (matplotlib.image.imread(str(path))[..., :3] * 255).astype(int)
        return float(((img[..., 1] > img[..., 0] + 40) & (img[..., 1] > img[..., 2] - 10)).mean())

    shots = {}
    with Viewer(robot, verbose=False) as viewer:
        viewer.save_html(tmp_path / "none.html")
        viewer.show_spheres(model)
        viewer.save_html(tmp_path / "shown.html")
        viewer.show_spheres(visible=False)
        viewer.save_html(tmp_path / "hidden.html")
    for key in ("none", "shown", "hidden"):
        shots[key] = green(_browser.screenshot(tmp_path / f"{key}.html", tmp_path / f"{key}.png"))
    assert shots["shown"] > shots["none"] + 0.002, shots
    assert abs(shots["hidden"] - shots["none"]) < 0.001, shots


def test_the_sphere_model_of_another_robot_is_refused(planar):
    _, model = planar
    with Viewer(Robot.load("planar2"), verbose=False) as viewer:
        viewer.show_spheres(model)  # the same robot, another Robot object: fine
    puma = sphere_model(Robot.load("puma560"), tolerance=0.05, cache=False)
    with (
        Viewer(Robot.load("planar2"), verbose=False) as viewer,
        pytest.raises(ArgumentError, match="show_spheres: spheres"),
    ):
        viewer.show_spheres(puma)
