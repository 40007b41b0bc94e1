"""The live viewer's MeshCat server answers only its own Host (issue 26, DNS rebinding): a page of a
foreign site whose name resolves to 127.0.0.1 gets 403 for the static files and the websocket."""

from __future__ import annotations

import http.client
from urllib.parse import urlsplit

from manip import Robot
from manip.viewer import Viewer


def _status(port: int, target: str, host: str, upgrade: bool = False) -> int:
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    try:
        conn.putrequest("GET", target, skip_host=True)
        conn.putheader("Host", host)
        if upgrade:  # a websocket handshake
            for k, v in (("Upgrade", "websocket"), ("Connection", "Upgrade"), ("Sec-WebSocket-Version", "13")):
                conn.putheader(k, v)
            conn.putheader("Sec-WebSocket-Key", "dGhlIHNhbXBsZSBub25jZQ==")
            conn.putheader("Origin", f"http://{host}")
        conn.endheaders()
        return conn.getresponse().status
    finally:
        conn.close()


def test_the_viewer_server_answers_only_its_own_host():
    with Viewer(Robot.load("planar2"), verbose=False) as viewer:
        url = urlsplit(viewer.url)
        port = url.port
        assert url.hostname == "127.0.0.1"
        for host in (f"127.0.0.1:{port}", f"localhost:{port}"):
            assert _status(port, "/static/", host) == 200
            assert _status(port, "/", host, upgrade=True) == 101
        for host in ("evil.example", f"evil.example:{port}", "127.0.0.1", f"127.0.0.1.evil.example:{port}", ""):
            assert _status(port, "/static/", host) == 403, host
            assert _status(port, "/", host, upgrade=True) == 403, host
