"""The teach page (issue 20) in headless Chromium: set the number boxes to 20 random configurations of
the Puma, the Stanford arm (a prismatic joint) and the Panda, read the page's pose readout, compare
it with Pinocchio's FK (robot.fk) to 1e-9; the page loads with every network request refused, and a
screenshot shows the robot."""

from __future__ import annotations

import json

import numpy as np
import pytest

from manip import Robot, cli
from manip.viewer import Viewer
from tests.support import browser as _browser

playwright = _browser.require_chromium()

_ARGS = _browser.PLAYWRIGHT_ARGS
_DRAG = "(e, v) => { e.value = v; e.dispatchEvent(new Event('input')); }"


def _manipulability(robot, q) -> float:
    """The product of the singular values of the Jacobian of the chain to the end effector."""
    return float(np.prod(np.linalg.svd(robot.jacobian(q)[:, robot.chain_joints()], compute_uv=False)))


@pytest.mark.parametrize("name", ["puma560", "stanford", "panda"])
def test_sliders_move_the_robot_and_the_readout_is_its_fk(name, tmp_path):
    robot = Robot.load(name)
    with Viewer(robot, verbose=False) as viewer:
        if robot.table is not None:
            viewer.show_frames()
        (tmp_path / "teach.html").write_text(viewer.teach())
    refused = []
    with playwright.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=_browser.find_chromium(), args=_ARGS)
        try:
            page = browser.new_page(viewport={"width": 1024, "height": 768})
            errors = []
            page.on("pageerror", lambda e: errors.append(str(e)))

            def offline(route):  # the page is self-contained: nothing may come from a network
                if route.request.url.startswith(("file:", "data:", "blob:")):
                    return route.continue_()
                refused.append(route.request.url)
                return route.abort()

            page.route("**/*", offline)
            page.goto((tmp_path / "teach.html").resolve().as_uri())
            page.wait_for_function("window.manipTeach !== undefined", timeout=60_000)
            K = page.evaluate("window.manipTeach.kinematics")
            assert [j["name"] for j in K["joints"]] == robot.joint_names
            rng = np.random.default_rng(11)
            for k in range(20):
                shown = []
                for i, j in enumerate(K["joints"]):
                    lo, hi = j["lower"] / j["unit"], j["upper"] / j["unit"]
                    x = round(float(rng.uniform(lo + 1e-3 * (hi - lo), hi - 1e-3 * (hi - lo))), 6)
                    shown.append(x)
                    if k % 2 == 0:  # a user dragging the joint's slider (it snaps to its step)
                        page.eval_on_selector(f"#s{i}", _DRAG, repr(x))
                    else:  # or typing into its number box
                        page.fill(f"#q{i}", repr(x))
                q = np.array(page.evaluate("window.manipTeach.values()"))
                step = np.array([0.1 * j["unit"] if j["kind"] == "R" else 0.001 for j in K["joints"]])
                assert (np.abs(q - np.array(shown) * [j["unit"] for j in K["joints"]]) <= step).all()
                T = np.array(json.loads(page.get_attribute("#pose", "data-pose"))).reshape(4, 4)
                assert np.abs(T - robot.fk(q)).max() < 1e-9
                w = float(page.inner_text("#manip"))
                assert w == pytest.approx(_manipulability(robot, q), rel=1e-3, abs=1e-9)
            if robot.table is not None:
                assert "q1" in page.text_content("#dh")  # the DH table, in the page
            if robot.table is not None and robot.table.configurations:  # a named pose's button
                first = next(iter(robot.table.configurations))
                page.click(f"#pose-{first}")
                T = np.array(json.loads(page.get_attribute("#pose", "data-pose"))).reshape(4, 4)
                assert np.abs(T - robot.fk(robot.table.configurations[first])).max() < 1e-9
            page.wait_for_timeout(500)
            page.screenshot(path=str(tmp_path / "teach.png"))
            assert not errors, errors
        finally:
            browser.close()
    assert not refused, refused
    import matplotlib.image

    img = (matplotlib.image.imread(str(tmp_path / "teach.png"))[..., :3] * 255).astype(int)
    scene = img[:, 420:]  # right of the panel: the robot's orange and grey against the blue background
    assert (np.abs(np.diff(scene.reshape(-1, 3), axis=0)).max(axis=1) > 60).mean() > 0.001


def test_the_teach_command_writes_one_offline_page(tmp_path, capsys):
    out = tmp_path / "p.html"
    assert cli.main(["teach", "planar2", "--out", str(out)]) == 0
    assert "offline" in capsys.readouterr().out
    text = out.read_text()
    assert "manipTeach" in text and "http://" not in text.split('<div id="teach">')[1]
    assert cli.main(["teach", "planar2", "--out", str(out)]) == 2  # exists: --force
