"""Interrupted commands (issue 26, "interrupted commands leave half a result"): a command's outputs are
written as a set, and SIGTERM ends it with status 143 wherever it lands: early, while it computes, while
it writes its files, while it moves them into place, after it returned, at exit. Each run is a real
`manip` process; afterwards its output folder holds the whole set or nothing new, and no temporary."""

from __future__ import annotations

import os
import queue
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
WORKSPACE = ["workspace", "planar2", "--resolution", "0.3", "--orientations", "1", "--out", "o"]
WORKSPACE_SET = {"planar2_reachability.npz", "planar2_reachability_xy.png", "planar2_reachability.html"}

pytestmark = pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="reads /proc/PID/status")


class _Child:
    """`manip ARGS` (console mode: main() without argv) in ``cwd``, after ``patch`` (Python run first)."""

    def __init__(self, args: list[str], cwd: Path, patch: str = ""):
        code = (
            textwrap.dedent(patch)
            + f"\nimport sys\nsys.argv = ['manip', *{args!r}]\nfrom manip.cli import main\nmain()\n"
        )
        env = dict(os.environ, PYTHONPATH=str(ROOT))
        self.proc = subprocess.Popen(
            [sys.executable, "-c", code], cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
        )
        self.lines: queue.Queue = queue.Queue()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for line in self.proc.stdout:  # type: ignore[union-attr]
            self.lines.put(line.strip())

    def wait_for(self, text: str, timeout: float = 120.0) -> None:
        """Until the child prints a line starting with ``text``."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            try:
                if self.lines.get(timeout=0.2).startswith(text):
                    return
            except queue.Empty:
                assert self.proc.poll() is None, f"exited {self.proc.returncode} before {text!r}"
        raise AssertionError(f"no {text!r} within {timeout} s")

    def wait_for_handler(self, timeout: float = 60.0) -> None:
        """Until the child catches SIGTERM (its handler installed: bit 15 of SigCgt in /proc/PID/status)."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            status = Path(f"/proc/{self.proc.pid}/status").read_text()
            caught = int(next(x for x in status.splitlines() if x.startswith("SigCgt:")).split()[1], 16)
            if caught & (1 << (signal.SIGTERM - 1)):
                return
            time.sleep(0.02)
        raise AssertionError("the SIGTERM handler was never installed")

    def terminate(self, timeout: float = 60.0) -> int:
        self.proc.send_signal(signal.SIGTERM)
        try:
            self.proc.wait(timeout=timeout)
        finally:
            self.proc.kill()
        self.err = self.proc.stderr.read()  # type: ignore[union-attr]
        return self.proc.returncode


def _whole_or_nothing(out: Path, whole: set[str]) -> str:
    """'whole' or 'nothing' (no temporary either), else an AssertionError listing the folder."""
    there = {p.name for p in out.iterdir()} if out.exists() else set()
    assert there in (set(), whole), sorted(there)
    return "whole" if there else "nothing"


# stages of a run, each reached through a line the patched child prints (then it pauses 1 s there)
PAUSE = "import time\n"
# for the stage runs: the MeshCat page and the matplotlib slice written as small files at the paths the
# command gives (the unpatched runs below use the real ones)
STAND_INS = """
import manip.viewer.viewer as vw
from manip.viewer import plot
from manip._util.io import write_atomic
class PageOnly:
    def __init__(self, robot, **kw): pass
    def __enter__(self): return self
    def __exit__(self, *exc): return False
    def __getattr__(self, name): return lambda *a, **k: None
    def save_html(self, path, force=False): return write_atomic(path, "<html>page</html>", force=force)
vw.Viewer = PageOnly
import manip.viewer.voxels as vx
vx.save_page = lambda viewer, m, path, force=False, **kw: write_atomic(path, "<html>page</html>", force=force)
plot.reachability = lambda m, path, **kw: write_atomic(path, b"png", force=True)
"""
STAGES = {
    # the second file is being written into the set's temporary folder (the .npz is there, not the PNG)
    "writing": """
        import manip._util.io as io
        path = io.OutputSet.path
        def staged(self, name, n=[0]):
            n[0] += 1
            if n[0] == 2:
                print("stage writing", flush=True); time.sleep(1)
            return path(self, name)
        io.OutputSet.path = staged
    """,
    # the files are being moved into place (after the first move)
    "moving": """
        import os
        replace = os.replace
        def moving(a, b, n=[0]):
            replace(a, b)
            if ".manip-partial-" in str(a) and ".manip-partial-" not in str(b) and not n[0]:
                n[0] = 1; print("stage moving", flush=True); time.sleep(1)
        os.replace = moving
    """,
    # the command has returned 0, main() has not yet ended
    "returned": """
        import manip.cli.app as app
        run = app._run
        def returned(args):
            status = run(args)
            print("stage returned", flush=True); time.sleep(1)
            return status
        app._run = returned
    """,
    # the interpreter is exiting (atexit handlers run)
    "atexit": """
        import atexit
        atexit.register(lambda: (print("stage atexit", flush=True), time.sleep(1)))
    """,
}


@pytest.mark.parametrize("stage", list(STAGES))
def test_sigterm_at_each_stage_of_workspace_exits_143_with_the_whole_set_or_nothing(tmp_path, stage):
    child = _Child(WORKSPACE, tmp_path, PAUSE + STAND_INS + textwrap.dedent(STAGES[stage]))
    child.wait_for("stage")
    assert child.terminate() == 143, child.err[-2000:]
    got = _whole_or_nothing(tmp_path / "o", WORKSPACE_SET)
    assert got == ("nothing" if stage == "writing" else "whole"), stage
    assert [p.name for p in tmp_path.iterdir()] in ([], ["o"])


@pytest.mark.slow  # five real runs of manip workspace (up to 10 s each)
def test_sigterm_after_a_delay_exits_143_with_the_whole_set_or_nothing(tmp_path):
    """Unpatched `manip workspace`, SIGTERM 0, 0.5, 1, 2 and 4 s after its handler is installed (from
    the start to the writing of its files on an idle machine)."""
    stopped = 0
    for i, delay in enumerate((0.0, 0.5, 1.0, 2.0, 4.0)):
        cwd = tmp_path / f"run{i}"
        cwd.mkdir()
        child = _Child(WORKSPACE, cwd)
        child.wait_for_handler()
        time.sleep(delay)
        if child.proc.poll() is not None:  # done before the signal (a quiet machine): a whole, clean run
            assert child.proc.returncode == 0 and _whole_or_nothing(cwd / "o", WORKSPACE_SET) == "whole"
            continue
        assert child.terminate() == 143, (delay, child.err[-2000:])
        _whole_or_nothing(cwd / "o", WORKSPACE_SET)
        stopped += 1
    assert stopped >= 2  # the early signals always land while the command runs


@pytest.mark.slow  # manip demo --quick up to its 4th file (about 15 s)
def test_sigterm_while_the_demo_writes_leaves_nothing_new(tmp_path):
    """`manip demo --quick` on planar2 stopped while its 4th file is written (the issue's 4 of 6):
    exit 143, no file of the set in place, no temporary folder; an earlier run's file is kept as it was."""
    out = tmp_path / "o"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    patch = PAUSE + textwrap.dedent(STAGES["writing"]).replace("n[0] == 2", "n[0] == 4")
    child = _Child(["demo", "--quick", "--robot", "planar2", "--out", "o"], tmp_path, patch)
    child.wait_for("stage", timeout=300)
    assert child.terminate() == 143, child.err[-2000:]
    assert [p.name for p in out.iterdir()] == ["notes.txt"] and (out / "notes.txt").read_text() == "mine"
