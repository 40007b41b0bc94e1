"""The MeshCat server of :class:`manip.viewer.Viewer`, run by path in a child process
(:class:`manip.viewer.server.Server` starts it): the standard library, tornado and meshcat, and
nothing of manip, so a viewer's server is up in meshcat's own start-up time (``python -m`` of a
module inside manip would import the whole package first: 2.4 s of CPU against meshcat's 0.8 s).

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

import ctypes
import os
import signal
import sys
import threading
import time
from pathlib import Path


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


def _not_from_this_folder() -> None:
    """Run by path, Python puts this file's folder (manip/viewer) first on ``sys.path``: its module
    names (``page``, ``plot``, ...) must not stand in for top-level ones while tornado and meshcat load."""
    here = Path(__file__).resolve().parent
    sys.path[:] = [p for p in sys.path if not p or Path(p).resolve() != here]


def main() -> None:
    """Serve until the parent ends (``MANIP_VIEWER_PARENT``, its process id) or SIGTERM."""
    parent = int(os.environ.get("MANIP_VIEWER_PARENT", os.getppid()))
    _die_with(parent)
    _not_from_this_folder()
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
