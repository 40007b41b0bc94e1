"""The MeshCat server process of :class:`manip.viewer.Viewer`: run as a module in a child process, and
:class:`Server`, the viewer's handle that starts and stops it.

meshcat-python's own server passes no address to tornado's ``listen``, so its web port is open on
every interface. In this child process alone, ``listen`` is given 127.0.0.1, every request whose Host
header is not 127.0.0.1:PORT or localhost:PORT is answered 403 (DNS rebinding: a foreign site's name
resolved to 127.0.0.1 must not reach the scene or its websocket), then the stock bridge runs. The
two URLs are printed on the first two lines of stdout; the parent drains the rest.

The server dies with its parent however that ends (SIGTERM, SIGHUP, SIGKILL, killed for memory): the
kernel sends it SIGTERM when the parent thread exits (Linux ``PR_SET_PDEATHSIG``), and a watcher
thread exits as soon as the parent process is gone (its parent id changes), on any system.
"""

from __future__ import annotations

import atexit
import ctypes
import os
import signal
import subprocess
import sys
import threading
import time

from ..errors import ToolError


class Server:
    """The parent's handle on the server: this module run as a child process on 127.0.0.1, its
    output drained by a thread (meshcat's stock launcher stops once nobody reads its pipes)."""

    def __init__(self):
        env = dict(os.environ, MANIP_VIEWER_PARENT=str(os.getpid()))
        self.proc = subprocess.Popen(
            [sys.executable, "-u", "-m", "manip.viewer.server"],
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            stdin=subprocess.DEVNULL,
            env=env,
            start_new_session=True,
        )
        urls = {}
        while len(urls) < 2:
            line = self.proc.stdout.readline().decode(errors="replace").strip()
            if not line:
                if self.proc.poll() is not None:
                    raise ToolError(f"the MeshCat server exited at start (status {self.proc.returncode})")
                continue
            key, _, value = line.partition("=")
            if key in ("zmq_url", "web_url"):
                urls[key] = value
        self.zmq_url, self.web_url = urls["zmq_url"], urls["web_url"]
        self._drain = threading.Thread(target=self._read_all, daemon=True)
        self._drain.start()
        atexit.register(self.stop)

    def _read_all(self):
        for _ in iter(self.proc.stdout.readline, b""):
            pass

    @property
    def pid(self) -> int:
        return self.proc.pid

    def stop(self):
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        if self.proc.stdout:
            self.proc.stdout.close()


def _die_with(parent: int) -> None:
    try:  # Linux: SIGTERM to this process when the parent dies
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):  # pragma: no cover - not Linux
        pass

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(0.5)
        os._exit(0)

    threading.Thread(target=watch, daemon=True).start()
    if os.getppid() != parent:  # the parent died before the watch began
        os._exit(0)


def main() -> None:
    parent = int(os.environ.get("MANIP_VIEWER_PARENT", os.getppid()))
    _die_with(parent)
    import tornado.web

    original = tornado.web.Application.listen
    hosts: set[str] = set()  # the Host headers answered: this server's own names, with its port

    def listen_on_loopback(self, port, address="127.0.0.1", **kwargs):
        server = original(self, port, address="127.0.0.1", **kwargs)
        hosts.update((f"127.0.0.1:{port}", f"localhost:{port}"))
        return server

    def prepare_checks_host(self) -> None:  # DNS rebinding: a foreign site's name resolved to 127.0.0.1
        if self.request.host.lower() not in hosts:
            raise tornado.web.HTTPError(403)

    tornado.web.Application.listen = listen_on_loopback  # type: ignore[method-assign]  # loopback only
    tornado.web.RequestHandler.prepare = prepare_checks_host  # type: ignore[method-assign]  # every handler

    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    bridge = ZMQWebSocketBridge(host="127.0.0.1")
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass


if __name__ == "__main__":
    main()
