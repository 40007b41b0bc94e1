"""The saved page's scene, packed (private): meshcat-python writes each drawing command as its own
base64 ``data:`` URL fetch (about 50 ms each in headless Chromium, one after another); here they
travel as one gzip stream, decoded in the page (``DecompressionStream``) and handed to the viewer in
their order, each large payload (a mesh's vertices, a Collada text) stored once however many
objects use it (the Panda's two fingers share one mesh). ``window.manipLoaded`` becomes true once
every command has been handled (the teach panel and the tests wait for it).
"""

from __future__ import annotations

import base64
import gzip
import hashlib
import json
import re

import umsgpack

_COMMAND = re.compile(
    r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]*)"\)\s*'
    r"\.then\(res => res\.arrayBuffer\(\)\)\s*"
    r"\.then\(buffer => viewer\.handle_command_bytearray\(new Uint8Array\(buffer\)\)\);"
)
_SHARED = 512  # payloads this long or longer (bytes) are stored once

_LOADER = """<script type="application/octet-stream" id="manip-scene">%(data)s</script>
<script type="application/json" id="manip-scene-spans">%(spans)s</script>
<script>
(function () {
  // the scene: one gzip stream of every command, rebuilt from its spans [offset, length] in order
  const spans = JSON.parse(document.getElementById("manip-scene-spans").textContent);
  const text = document.getElementById("manip-scene").textContent;
  fetch("data:application/gzip;base64," + text)
    .then(r => new Response(r.body.pipeThrough(new DecompressionStream("gzip"))).arrayBuffer())
    .then(buffer => {
      const data = new Uint8Array(buffer);
      for (const command of spans) {
        const out = new Uint8Array(command.reduce((n, s) => n + s[1], 0));
        let at = 0;
        for (const [offset, length] of command) { out.set(data.subarray(offset, offset + length), at); at += length; }
        viewer.handle_command_bytearray(out);
      }
      window.manipLoaded = true;
      viewer.set_dirty();
    });
})();
</script>"""


def _payloads(value, out: list[bytes]) -> None:
    """The long strings and byte blocks inside an unpacked msgpack value (what the packed command
    holds verbatim: a str's UTF-8 bytes, a bin's or an ext's bytes)."""
    if isinstance(value, dict):
        for v in value.values():
            _payloads(v, out)
    elif isinstance(value, list):
        for v in value:
            _payloads(v, out)
    elif isinstance(value, umsgpack.Ext) and len(value.data) >= _SHARED:
        out.append(value.data)
    elif isinstance(value, bytes) and len(value) >= _SHARED:
        out.append(value)
    elif isinstance(value, str) and len(value) >= _SHARED:
        out.append(value.encode("utf-8"))


def pack(commands: list[bytes]) -> tuple[bytes, list[list[list[int]]]]:
    """(one buffer, per command its spans [offset, length] in the buffer): each command is the
    concatenation of its spans; a long payload found in several commands is in the buffer once."""
    buffer = bytearray()
    shared: dict[bytes, int] = {}  # digest -> offset
    table = []
    for c in commands:
        found: list[bytes] = []
        _payloads(umsgpack.unpackb(c), found)
        spans, at = [], 0
        for payload in sorted(set(found), key=lambda p: c.find(p)):
            start = c.find(payload, at)
            if start < 0:
                continue
            if start > at:
                spans.append([len(buffer), start - at])
                buffer += c[at:start]
            digest = hashlib.sha256(payload).digest()
            if digest not in shared:
                shared[digest] = len(buffer)
                buffer += payload
            spans.append([shared[digest], len(payload)])
            at = start + len(payload)
        if at < len(c):
            spans.append([len(buffer), len(c) - at])
            buffer += c[at:]
        table.append(spans)
    return bytes(buffer), table


def compact(page: str) -> str:
    """meshcat's static page with its per-command fetches replaced by one packed gzip stream."""
    found = list(_COMMAND.finditer(page))
    if not found:
        return page
    commands = [base64.b64decode(m.group(1)) for m in found]
    buffer, spans = pack(commands)
    data = base64.b64encode(gzip.compress(buffer, compresslevel=9, mtime=0)).decode("ascii")
    loader = _LOADER % {"data": data, "spans": json.dumps(spans, separators=(",", ":"))}
    start, end = found[0].start(), found[-1].end()
    # the viewer is created in the same script element: close it, add the loader, reopen it
    return page[:start] + "</script>" + loader + "<script>" + page[end:]


def commands(page: str) -> list[bytes]:
    """The drawing commands of a page written by :func:`compact`, in order (for tests and tools)."""
    data = re.search(r'id="manip-scene">([^<]*)<', page)
    spans = re.search(r'id="manip-scene-spans">([^<]*)<', page)
    if data is None or spans is None:
        return [base64.b64decode(m.group(1)) for m in _COMMAND.finditer(page)]
    buffer = gzip.decompress(base64.b64decode(data.group(1)))
    return [b"".join(buffer[o : o + n] for o, n in command) for command in json.loads(spans.group(1))]


__all__ = ["commands", "compact", "pack"]
