"""``manip teach --serve`` serves its page and nothing else (issue 26): real HTTP requests, with forged
Host headers (DNS rebinding), path traversal (``/../``, ``%2e%2e``, absolute URLs) and other methods;
no folder listing, no neighbouring file, and no request logged."""

from __future__ import annotations

import http.client
import os
import signal
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from manip.cli.teach import page_server

ROOT = Path(__file__).resolve().parents[2]
PAGE = b"<!DOCTYPE html><html><body>the teach page</body></html>"
NAME = "arm_teach.html"


def _request(port: int, method: str, target: str, host: str | None | list = "127.0.0.1", timeout=10.0):
    """(status, body) of one request; host: the Host header (None: none; a list: several)."""
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=timeout)
    try:
        conn.putrequest(method, target, skip_host=True, skip_accept_encoding=True)
        for h in [] if host is None else host if isinstance(host, list) else [host]:
            conn.putheader("Host", h.format(port=port))
        conn.endheaders()
        r = conn.getresponse()
        return r.status, r.read()
    finally:
        conn.close()


GOOD_HOSTS = ["127.0.0.1:{port}", "localhost:{port}", "LocalHost:{port}"]
BAD_HOSTS = [
    None,
    "",
    "evil.example",
    "evil.example:{port}",
    "127.0.0.1",  # a browser names the port of any server but one on port 80
    "localhost",
    "127.0.0.1:1",
    "127.0.0.1.evil.example:{port}",
    "localhost.evil.example:{port}",
    "localhost.:{port}",
    "[::1]:{port}",
    "0.0.0.0:{port}",
    "2130706433:{port}",
    "127.0.0.1:{port}@evil.example",
    ["127.0.0.1:{port}", "evil.example"],
    ["evil.example", "127.0.0.1:{port}"],
]
BAD_PATHS = [
    "/secret.txt",
    "/../secret.txt",
    "/%2e%2e/secret.txt",
    "/%2E%2E%2Fsecret.txt",
    "/..%2fsecret.txt",
    "/./" + NAME,
    "/" + NAME + "/",
    "/" + NAME + "/../secret.txt",
    "/" + NAME + "%00",
    "/" + NAME + "%2f..%2fsecret.txt",
    "/sub/../" + NAME,
    "/favicon.ico",
    "http://127.0.0.1:{port}/secret.txt",
    "http://127.0.0.1:{port}/" + NAME,
    "http://evil.example/" + NAME,
    "*",
    "secret.txt",
    "/etc/passwd",
    "/%2fetc%2fpasswd",
]


@pytest.fixture()
def server():
    srv = page_server(PAGE, NAME)
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    yield srv.server_address[1]
    srv.shutdown()
    srv.server_close()


def test_only_the_page_is_served_and_only_to_its_own_host(server, capfd):
    port = server
    for host in GOOD_HOSTS:
        for target in ("/", "/" + NAME, "/" + NAME + "?x=1", "/arm%5Fteach.html"):
            assert _request(port, "GET", target, host) == (200, PAGE), (host, target)
        assert _request(port, "HEAD", "/" + NAME, host) == (200, b"")
    for host in BAD_HOSTS:
        for target in ("/", "/" + NAME, "/secret.txt"):
            status, body = _request(port, "GET", target, host)
            assert status == 403 and PAGE not in body, (host, target, status)
    for target in BAD_PATHS:
        status, body = _request(port, "GET", target.format(port=port), "127.0.0.1:{port}")
        assert status in (400, 404) and PAGE not in body, (target, status)
    for method in ("POST", "PUT", "DELETE", "OPTIONS", "TRACE", "CONNECT", "PROPFIND"):
        status, body = _request(port, method, "/" + NAME, "127.0.0.1:{port}")
        assert status in (405, 501) and PAGE not in body, (method, status)
    out, err = capfd.readouterr()
    assert out == err == "", (out, err)  # quiet: no request is logged


def test_the_teach_command_serves_its_page_not_its_folder(tmp_path):
    (tmp_path / "secret.txt").write_text("the neighbour's secret")
    page = tmp_path / "p.html"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen(
        [sys.executable, "-m", "manip.cli", "teach", "planar2", "--out", str(page), "--serve"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        stdin=subprocess.DEVNULL,
        env=env,
        cwd=tmp_path,
    )
    try:
        line = proc.stderr.readline().decode()  # "serving http://127.0.0.1:PORT/p.html on 127.0.0.1 only; ..."
        assert line.startswith("serving http://127.0.0.1:"), line
        port = int(line.split(":")[2].split("/")[0])
        assert _request(port, "GET", "/p.html", "127.0.0.1:{port}") == (200, page.read_bytes())
        for target in ("/", "/secret.txt", "/../secret.txt", "/%2e%2e/" + tmp_path.name + "/secret.txt"):
            status, body = _request(port, "GET", target, "127.0.0.1:{port}")
            assert b"secret" not in body and (status == 200) == (target == "/"), (target, status)
        assert _request(port, "GET", "/p.html", "attacker.example:{port}")[0] == 403
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 0, err.decode()[-2000:]
    assert err == b"", err.decode()[-2000:]  # no request logged, no traceback at Ctrl-C
    assert b"wrote" in out
