"""numba's on-disk cache of a kernel module is dropped when a kernel it calls changes
(manip._util.kernelcache.drop_stale, used by planning/_rrt_kernel.py and collision/_clearance_kernel.py).

numba keys a cached function by its own file only: after an edit of the called module alone, the caller
loads machine code with the old callee linked in. The reference is the callee's new source itself."""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

CALLEE = """
from numba import njit

@njit(cache=True)
def value():
    return {n}
"""

CALLER = """
from numba import njit

from manip._util.kernelcache import drop_stale
from kpkg.callee import value

@njit(cache=True)
def twice():
    return 2 * value()

drop_stale(twice, __file__, [value])
"""


def _run(tmp_path: Path) -> int:
    env = {**os.environ, "PYTHONPATH": f"{tmp_path}{os.pathsep}{ROOT}", "NUMBA_CACHE_DIR": ""}
    env.pop("NUMBA_CACHE_DIR")
    code = "from kpkg.caller import twice; print(twice())"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    return int(out.stdout.strip())


def test_a_changed_callee_recompiles_its_caller(tmp_path):
    pkg = tmp_path / "kpkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "callee.py").write_text(textwrap.dedent(CALLEE.format(n=1)))
    (pkg / "caller.py").write_text(textwrap.dedent(CALLER))
    assert _run(tmp_path) == 2
    assert list((pkg / "__pycache__").glob("caller.twice-*.nbi")), "the caller was cached"
    caller_stamp = (pkg / "caller.py").stat().st_mtime_ns
    (pkg / "callee.py").write_text(textwrap.dedent(CALLEE.format(n=5)))  # same size: only its body differs
    assert (pkg / "caller.py").stat().st_mtime_ns == caller_stamp
    assert _run(tmp_path) == 10  # numba alone printed 2 here: the old callee linked into the caller's cache
    assert _run(tmp_path) == 10  # and the fresh cache is used from then on
