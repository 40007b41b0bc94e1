"""Run hostile inputs in a child process under a memory limit and a timeout.

An input that once took gigabytes runs under RLIMIT_AS (2 GiB by default), so a regression fails the
test instead of taking the machine's memory; a hang fails at ``timeout`` (a hang guard, not a speed
assertion).
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = str(Path(__file__).resolve().parents[2])

PRELUDE = """
import resource, sys
resource.setrlimit(resource.RLIMIT_AS, ({limit}, {limit}))
sys.path.insert(0, {root!r})
"""


def limited(code: str, timeout: float = 60.0, memory: int = 2 << 30) -> str:
    """Run ``code`` in a child under a ``memory``-byte address-space limit; its stdout (it must exit 0)."""
    out = subprocess.run(
        [sys.executable, "-c", PRELUDE.format(limit=memory, root=ROOT) + textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    return out.stdout
