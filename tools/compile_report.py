"""What numba's first use costs: the compile time of each kernel module, per function and signature.

Runs a workload (by default ``manip demo --quick``, what ``make demo`` and the suite's demo fixture
run) twice in child processes that share a fresh numba cache folder (``NUMBA_CACHE_DIR``): the first
compiles every kernel it calls (cold: a fresh clone, or a changed kernel file), the second loads them
from that cache (warm). For each kernel module it prints the CPU seconds spent compiling (each
function's own share: a callee compiled inside its caller's compilation is counted once, for itself)
and loading, the functions and the signatures each was compiled for (more than one signature per
function is a compile paid again), and anything the warm run had to compile again (a cache miss) or
numba could not cache. CPU time of the child process (``time.process_time``), so a loaded machine
changes it less than the wall clock.

    python tools/compile_report.py [--workload demo|import] [--code PYTHON] [--pytest ARGS ...]
                                   [--keep DIR] [--base DIR] [--only cold|warm] [--detail]

``--code`` runs a Python snippet instead (e.g. ``--code "import manip.sim.kernel"``); ``--pytest``
runs pytest with the given arguments (quote them: ``--pytest "tests/sim -q -x"``). ``--base DIR``
starts the cold run from a copy of the numba cache folder DIR (e.g. one a demo run filled, kept with
``--keep``): the report is then what the workload compiles beyond it, e.g. what one test file adds to
a fresh clone's suite after the demo's kernels. A signature with a read-only array argument (numba
compiles those apart from the writable ones: an array a frozen result or ``setflags(write=False)``
handed in) is marked ``[read-only]``: the compile it costs is saved by passing a writable array.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# The child: numba's compile events timed in CPU seconds (own share: minus the nested compilations of
# callees), the disk cache's loads timed per function, then a JSON line on stdout's last line.
_CHILD = r"""
import contextlib, io, json, os, sys, tempfile, time, warnings
t_start = time.process_time()
from numba.core import caching, event

records, loads, stack, cannot = [], [], [], []

def _name(disp):
    f = disp.py_func
    return f.__module__, f.__qualname__

class _Timer(event.Listener):
    def on_start(self, ev):
        stack.append([ev.data["dispatcher"], ev.data["args"], time.process_time(), 0.0])
    def on_end(self, ev):
        disp, args, t0, nested = stack.pop()
        total = time.process_time() - t0
        if stack:
            stack[-1][3] += total
        mod, qual = _name(disp)
        records.append({"module": mod, "function": qual, "signature": str(tuple(args)),
                        "own_s": total - nested, "total_s": total, "nested": bool(stack)})
event.register("numba:compile", _Timer())
_load = caching.Cache.load_overload
def load_overload(self, sig, target_context):
    t0 = time.process_time()
    out = _load(self, sig, target_context)
    mod, qual = self._py_func.__module__, self._py_func.__qualname__
    loads.append({"module": mod, "function": qual, "signature": str(sig),
                  "s": time.process_time() - t0, "hit": out is not None})
    return out
caching.Cache.load_overload = load_overload

warnings.simplefilter("always")
with warnings.catch_warnings(record=True) as caught:
    with contextlib.redirect_stdout(io.StringIO()):
        WORKLOAD
cannot = sorted({str(w.message).splitlines()[0] for w in caught if "cache" in str(w.message).lower()})
from numba.core.registry import CPUDispatcher
import gc
signatures = {}
for obj in gc.get_objects():
    if isinstance(obj, CPUDispatcher) and obj.signatures:
        mod, qual = _name(obj)
        signatures[mod + ":" + qual] = [str(s) for s in obj.signatures]
print(json.dumps({"records": records, "loads": loads, "cannot": cannot, "signatures": signatures,
                  "cpu_s": time.process_time() - t_start}))
"""

_WORKLOADS = {
    "demo": (
        "from manip import cli\n"
        "with tempfile.TemporaryDirectory() as out:\n"
        "    assert cli.main(['demo', '--quick', '--out', out]) == 0"
    ),
    "import": "import manip",
}


def _child(workload: str, cache_dir: str) -> dict:
    """Run ``workload`` (Python source) in a child with numba's cache in ``cache_dir``: its record."""
    body = "\n".join("        " + line for line in workload.splitlines())
    code = _CHILD.replace("        WORKLOAD", body)
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    env.setdefault("NUMBA_NUM_THREADS", "1")
    done = subprocess.run([sys.executable, "-c", code], env=env, cwd=ROOT, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"compile_report: the workload failed:\n{done.stderr[-4000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


_READ_ONLY = re.compile(r"Array\([^()]*, True, aligned")  # numba's Array(dtype, ndim, layout, readonly, ...)


def _mark(signature: str) -> str:
    """``signature`` with ``[read-only]`` in front when an array argument of it is read-only."""
    return ("[read-only] " if _READ_ONLY.search(signature) else "") + signature


def _kernel_module(module: str) -> bool:
    return module.startswith("manip.")


def _table(cold: dict, warm: dict | None, detail: bool) -> str:
    """The report: per kernel module the cold compile, the warm load, the signatures."""
    compiled: dict[str, float] = defaultdict(float)
    per_function: dict[tuple[str, str], list[tuple[str, float]]] = defaultdict(list)
    for r in cold["records"]:
        if _kernel_module(r["module"]):
            compiled[r["module"]] += r["own_s"]
            per_function[(r["module"], r["function"])].append((r["signature"], r["own_s"]))
    loaded: dict[str, float] = defaultdict(float)
    for r in (warm or {}).get("loads", []):
        if _kernel_module(r["module"]):
            loaded[r["module"]] += r["s"]
    modules = sorted(set(compiled) | set(loaded), key=lambda m: -compiled.get(m, 0.0))
    lines = [f"{'kernel module':42s} {'cold [s]':>9s} {'warm [s]':>9s} {'functions':>9s} {'signatures':>10s}"]
    for m in modules:
        funcs = [k for k in per_function if k[0] == m]
        sigs = sum(len(per_function[k]) for k in funcs)
        warm_s = f"{loaded.get(m, 0.0):9.2f}" if warm else f"{'-':>9s}"
        lines.append(f"{m:42s} {compiled.get(m, 0.0):9.2f} {warm_s} {len(funcs):9d} {sigs:10d}")
    lines.append(
        f"{'all kernels':42s} {sum(compiled.values()):9.2f} " + (f"{sum(loaded.values()):9.2f}" if warm else "")
    )
    helpers = sum(r["own_s"] for r in cold["records"] if not _kernel_module(r["module"]))
    lines.append(f"{'(numba helpers the kernels call)':42s} {helpers:9.2f}")
    lines.append(f"workload CPU: cold {cold['cpu_s']:.1f} s" + (f", warm {warm['cpu_s']:.1f} s" if warm else ""))
    many = {k: v for k, v in per_function.items() if len(v) > 1}
    if many:
        lines.append("\nfunctions compiled for more than one signature:")
        for (m, f), sigs in sorted(many.items()):
            lines += [f"  {m}:{f}"] + [f"      {s:8.2f} s  {_mark(sig)}" for sig, s in sigs]
    read_only = [(m, f, s) for (m, f), sigs in per_function.items() for sig, s in sigs if _READ_ONLY.search(sig)]
    if read_only:
        lines.append(f"\ncompiled for read-only array arguments: {sum(s for *_, s in read_only):.2f} s")
        lines += [f"  {s:8.2f} s  {m}:{f}" for m, f, s in sorted(read_only, key=lambda r: -r[2])]
    if detail:
        lines.append("\nper function (cold, own share):")
        for (m, f), sigs in sorted(per_function.items(), key=lambda kv: -sum(s for _, s in kv[1])):
            lines.append(f"  {sum(s for _, s in sigs):8.2f} s  {m}:{f}  ({len(sigs)} signature(s))")
    if warm:
        again = [r for r in warm["records"] if _kernel_module(r["module"])]
        if again:
            lines.append("\ncompiled again in the warm run (not cached, or a cache miss):")
            lines += [f"  {r['own_s']:8.2f} s  {r['module']}:{r['function']} {_mark(r['signature'])}" for r in again]
        else:
            lines.append("\nwarm run: every kernel loaded from the cache (no compile)")
    for run in (cold, warm or {}):
        for msg in run.get("cannot", []):
            lines.append(f"numba warning: {msg}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workload", choices=sorted(_WORKLOADS), default="demo")
    ap.add_argument("--code", help="a Python snippet to run instead of a named workload")
    ap.add_argument("--pytest", help="run pytest with these arguments instead (one quoted string)")
    ap.add_argument("--keep", help="use (and keep) this cache folder instead of a fresh temporary one")
    ap.add_argument("--base", help="start from a copy of this numba cache folder (report what the workload adds)")
    ap.add_argument("--only", choices=["cold", "warm"], help="one run only (warm: on the --keep folder)")
    ap.add_argument("--detail", action="store_true", help="list every function's compile time")
    ap.add_argument("--json", help="also write both runs' raw records to this file")
    args = ap.parse_args(argv)
    workload = _WORKLOADS[args.workload]
    if args.code:
        workload = args.code
    if args.pytest:
        workload = f"import pytest\nassert pytest.main({args.pytest.split()!r} + ['-p', 'no:cacheprovider']) == 0"
    with tempfile.TemporaryDirectory(prefix="numba-cache-") as tmp:
        cache = args.keep or tmp
        if args.base:
            shutil.copytree(args.base, cache, dirs_exist_ok=True)
        cold = _child(workload, cache) if args.only != "warm" else None
        warm = _child(workload, cache) if args.only != "cold" else None
        if args.json:
            Path(args.json).write_text(json.dumps({"cold": cold, "warm": warm}, indent=1))
        if cold is None:  # warm only: its loads and compiles reported as they are
            assert warm is not None
            cold, warm = warm, warm
        print(_table(cold, warm, args.detail))
    return 0


if __name__ == "__main__":
    sys.exit(main())
