"""The MeshCat server process started by :class:`manip.viewer.Viewer` (private; run as a module).

meshcat-python's own server passes no address to tornado's ``listen``, so its web port is open on
every interface. In this child process alone, ``listen`` is given 127.0.0.1, then the stock bridge
runs. The two URLs are printed on the first two lines of stdout; the parent drains the rest.
"""

from __future__ import annotations

import sys


def main() -> None:
    import tornado.web

    original = tornado.web.Application.listen

    def listen_on_loopback(self, port, address="127.0.0.1", **kwargs):
        return original(self, port, address="127.0.0.1", **kwargs)

    tornado.web.Application.listen = listen_on_loopback

    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    bridge = ZMQWebSocketBridge(host="127.0.0.1")
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass


if __name__ == "__main__":
    sys.exit(main())
