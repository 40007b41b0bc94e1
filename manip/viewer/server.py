"""The viewer's handle on its MeshCat server: :class:`Server` runs :mod:`manip.viewer.loopback` by path
in a child process (loopback only, its own Host only, dying with its parent: see that module) and
drains the child's output.

The child is started as a script, not as ``python -m manip.viewer.server``: ``-m`` imports the
whole of manip before the server's first line (2.4 s of CPU for each viewer), the script only the
standard library, tornado and meshcat.
"""

from __future__ import annotations

import atexit
import os
import subprocess
import sys
import threading
from pathlib import Path

from ..errors import ToolError

_CHILD = Path(__file__).with_name("loopback.py")  # the server itself: nothing of manip in it


class Server:
    """The parent's handle on the server: :mod:`manip.viewer.loopback` run as a child process on
    127.0.0.1, its output drained by a thread (meshcat's stock launcher stops once nobody reads its pipes)."""

    def __init__(self):
        env = dict(os.environ, MANIP_VIEWER_PARENT=str(os.getpid()))
        self.proc = subprocess.Popen(
            [sys.executable, "-u", str(_CHILD)],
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
