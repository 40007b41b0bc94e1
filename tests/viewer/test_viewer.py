"""manip.viewer: the loopback-only server, its endurance and cleanup; the scene API; the page size."""

import asyncio
import socket
import threading
from urllib.parse import urlparse

import numpy as np
import psutil
import pytest

from manip import Robot, sim
from manip import trajectory as tr
from manip.errors import FrameNotFound, ManipError
from manip.viewer import Viewer


@pytest.fixture(scope="module")
def planar_viewer():
    viewer = Viewer(Robot.load("planar2"), verbose=False)
    yield viewer
    viewer.close()


def _listening(pid):
    proc = psutil.Process(pid)
    return [c for c in proc.net_connections(kind="inet") if c.status == psutil.CONN_LISTEN]


def test_server_listens_on_loopback_only(planar_viewer):
    listening = _listening(planar_viewer.server_pid)
    assert len(listening) >= 2  # the web port and the zmq port
    assert {c.laddr.ip for c in listening} == {"127.0.0.1"}
    assert planar_viewer.url.startswith("http://127.0.0.1:")


def test_server_serves_1000_page_loads_without_stalling(planar_viewer):
    """Each load fetches the page and opens a websocket (the server logs both: its output must be drained)."""
    import tornado.httpclient
    import tornado.websocket

    url = planar_viewer.url
    u = urlparse(url)
    ws_url = f"ws://{u.hostname}:{u.port}/"

    async def loads(n):
        client = tornado.httpclient.AsyncHTTPClient()
        for _ in range(n):
            page = await client.fetch(url, request_timeout=5)
            assert page.code == 200 and b"meshcat" in page.body.lower()
            ws = await tornado.websocket.websocket_connect(ws_url, connect_timeout=5)
            ws.close()

    # A hang guard: the stock launcher hung at ~500. Its own event loop on a thread of its own: the suite's
    # shared Playwright driver (tests/support/browser.shared) keeps a loop running on this one.
    _run_on_own_thread(asyncio.wait_for(loads(1000), timeout=300))


def _run_on_own_thread(coro):
    """``asyncio.run(coro)`` on a new thread (a running loop on this one refuses it); its error re-raised here."""
    box = {}

    def target():
        try:
            box["value"] = asyncio.run(coro)
        except BaseException as exc:  # re-raised on the test's thread below
            box["error"] = exc

    thread = threading.Thread(target=target, daemon=True)
    thread.start()
    thread.join(timeout=400)
    assert not thread.is_alive(), "the page loads did not finish in 400 s"
    if "error" in box:
        raise box["error"]
    return box.get("value")


def test_close_leaves_no_process_or_port():
    viewer = Viewer(Robot.load("planar2"), verbose=False)
    pid = viewer.server_pid
    ports = [c.laddr.port for c in _listening(pid)]
    viewer.close()
    assert not psutil.pid_exists(pid) or psutil.Process(pid).status() == psutil.STATUS_ZOMBIE
    for port in ports:
        with socket.socket() as s:
            assert s.connect_ex(("127.0.0.1", port)) != 0  # nothing listens any more
    with Viewer(Robot.load("planar2"), verbose=False) as v:
        pid = v.server_pid
    assert not psutil.pid_exists(pid)


def test_scene_api(planar_viewer, tmp_path):
    planar_viewer.display([0.3, -0.5])
    planar_viewer.show_frames()
    planar_viewer.trace(np.column_stack([np.linspace(0, 1, 20), np.linspace(1, 0, 20), np.zeros(20)]))
    traj = tr.quintic([0.0, 0.0], [1.0, -1.0], 1.0)
    planar_viewer.play(traj, fps=20)
    res = sim.simulate(planar_viewer.robot, None, 0.5, 1e-2, [0.5, 0.0])
    planar_viewer.play(res, fps=20)
    path = planar_viewer.save_html(tmp_path / "planar.html")
    html = path.read_text()
    assert "set_animation" in html or "animation" in html
    with pytest.raises(FrameNotFound):
        planar_viewer.show_frames(["link9"])
    with pytest.raises(ManipError, match="Trajectory or a SimResult"):
        planar_viewer.play(np.zeros((10, 2)))


def test_page_of_a_6_dof_dh_robot_with_a_5_s_animation_is_under_2_MB(tmp_path):
    puma = Robot.load("puma560")
    with Viewer(puma, verbose=False) as viewer:
        viewer.play(tr.quintic(puma.table.configurations["qz"], puma.table.configurations["qn"], 5.0), fps=30)
        size = viewer.save_html(tmp_path / "puma.html").stat().st_size
    assert size < 2e6, size


def test_labels_of_frames_sharing_an_origin_are_stacked():
    """The PUMA 560's frames {4}, {5}, {6} and {tool} sit at the wrist centre in every configuration
    (a4 = a5 = d5 = d6 = 0 and no tool offset, course ch. 3): their labels are raised one above the
    other, so that none hides another; the Stanford arm's {3}, {4}, {5} share one origin (a4 = d4 = d5 = 0), as
    do {6} and {tool}."""
    from manip.viewer import drawing as _shapes

    frames = [f"link{i}" for i in range(7)] + ["tool"]
    puma = _shapes.stacking(Robot.load("puma560"), frames)
    assert [puma[f] for f in frames] == [0, 0, 0, 0, 0, 1, 2, 3]
    stanford = _shapes.stacking(Robot.load("stanford"), frames)
    assert [stanford[f] for f in frames] == [0, 0, 0, 0, 1, 2, 0, 1]
