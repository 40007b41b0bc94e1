"""The MeshCat server process started by :class:`manip.viewer.Viewer` (private; run as a module).

meshcat-python's own server passes no address to tornado's ``listen``, so its web port is open on
every interface. In this child process alone, ``listen`` is given 127.0.0.1, then the stock bridge
runs. The two URLs are printed on the first two lines of stdout; the parent drains the rest.

The server dies with its parent however that ends (SIGTERM, SIGHUP, SIGKILL, killed for memory): the
kernel sends it SIGTERM when the parent thread exits (Linux ``PR_SET_PDEATHSIG``), and a watcher
thread exits as soon as the parent process is gone (its parent id changes), on any system.
"""

from __future__ import annotations

import ctypes
import os
import signal
import threading
import time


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

    def listen_on_loopback(self, port, address="127.0.0.1", **kwargs):
        return original(self, port, address="127.0.0.1", **kwargs)

    tornado.web.Application.listen = listen_on_loopback  # type: ignore[method-assign]  # loopback only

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
