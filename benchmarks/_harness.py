"""Shared benchmark helpers: timing with warm-up, medians and p90, machine facts, JSON results.

Benchmarks run on one core (the process is pinned to CPU 0 where the OS allows it) with
single-threaded BLAS, so figures compare like with like.
"""

from __future__ import annotations

import json
import os
import platform
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
if hasattr(os, "sched_setaffinity"):
    try:
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    except OSError:
        pass

ROOT = Path(__file__).resolve().parent
RESULTS = ROOT / "results"
sys.path.insert(0, str(ROOT.parent))


def timeit(fn, n: int = 10000, warmup: int = 200, batch: int = 1) -> dict:
    """Per-call times [s] of ``fn()``: median and p90 over ``n`` calls (in groups of ``batch``)."""
    for _ in range(warmup):
        fn()
    samples = []
    clock = time.perf_counter
    for _ in range(max(1, n // batch)):
        t0 = clock()
        for _ in range(batch):
            fn()
        samples.append((clock() - t0) / batch)
    return _stats(samples, n)


def _stats(samples: list[float], n: int) -> dict:
    samples = sorted(samples)
    return {"median": samples[len(samples) // 2], "p90": samples[int(0.9 * (len(samples) - 1))], "n": n}


def timeit_interleaved(fns: dict, n: dict, rounds: int = 7, warmup: int = 200, batch: int = 10) -> dict:
    """:func:`timeit` for several calls taken in turns: ``rounds`` rounds, each timing ``n[k] / rounds``
    calls of every ``fns[k]``, the samples pooled per call. A slow spell of the host then falls on all
    of them alike instead of on whichever ran during it, so their ratios hold."""
    for fn in fns.values():
        for _ in range(warmup):
            fn()
    clock = time.perf_counter
    samples = {k: [] for k in fns}
    for _ in range(rounds):
        for k, fn in fns.items():
            out = samples[k]
            for _ in range(max(1, n[k] // (batch * rounds))):
                t0 = clock()
                for _ in range(batch):
                    fn()
                out.append((clock() - t0) / batch)
    return {k: _stats(out, n[k]) for k, out in samples.items()}


def machine() -> dict:
    import numpy
    import pinocchio

    info = {
        "date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "processor": _cpu_name(),
        "cores": os.cpu_count(),
        "numpy": numpy.__version__,
        "pinocchio": pinocchio.__version__,
    }
    try:
        import manip

        info["manip"] = manip.__version__
    except ImportError:  # pragma: no cover
        pass
    rtb = toolbox()
    if rtb is not None:
        info["roboticstoolbox"] = getattr(rtb, "__version__", "?")
    return info


def _cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "?"


def toolbox():
    """The Robotics Toolbox for Python when importable (the `bench` extra), else None."""
    try:
        import roboticstoolbox

        return roboticstoolbox
    except Exception:  # noqa: BLE001 - any import failure means "not available"
        return None


def write(name: str, rows: list[dict], extra: dict | None = None) -> Path:
    """Write benchmarks/results/NAME.json atomically and return its path."""
    RESULTS.mkdir(exist_ok=True)
    path = RESULTS / f"{name}.json"
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps({"machine": machine(), "rows": rows, **(extra or {})}, indent=2) + "\n")
    os.replace(tmp, path)
    return path


def us(seconds: float) -> str:
    return f"{seconds * 1e6:9.2f} us"


def print_rows(title: str, rows: list[dict]) -> None:
    print(f"\n{title}")
    for r in rows:
        cells = [f"{r['name']:<36}"]
        for key in ("manip", "raw", "raw_views", "toolbox"):
            if key in r:
                cells.append(f"{key} {us(r[key]['median'])}")
        for key in ("ratio", "speedup_vs_toolbox"):
            if key in r:
                cells.append(f"{key} {r[key]:.2f}")
        for key, value in r.items():
            if key not in ("name", "manip", "raw", "raw_views", "toolbox", "ratio", "speedup_vs_toolbox"):
                cells.append(f"{key} {value}")
        print("  " + "  ".join(cells))
