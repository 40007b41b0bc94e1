"""Run every benchmark (benchmarks/bench_*.py), write benchmarks/results/NAME.json, print one table.

python benchmarks/run.py          # what `make bench` runs
"""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from _harness import toolbox, write  # noqa: E402


def main() -> int:
    names = sorted(p.stem for p in HERE.glob("bench_*.py"))
    if toolbox() is None:
        print(
            "roboticstoolbox-python is not importable: comparing against Pinocchio only "
            "(pip install -e '.[bench]' to add the Toolbox)"
        )
    everything = []
    for name in names:
        module = importlib.import_module(name)
        rows = module.run()
        print(f"{name}: {len(rows)} rows -> {write(name.removeprefix('bench_'), rows)}")
        everything += rows
    print(table(everything))
    return 0


def _us(entry) -> str:
    return f"{entry['median'] * 1e6:,.2f}" if isinstance(entry, dict) else ""


def table(rows: list[dict]) -> str:
    """One Markdown table: manip vs raw Pinocchio vs the Toolbox (medians), and the other figures."""
    header = (
        "| benchmark | manip [us] | raw Pinocchio/toppra [us] | manip / raw | Toolbox [us] | Toolbox / manip | other |"
    )
    lines = [header, "|---|---:|---:|---:|---:|---:|---|"]
    for r in rows:
        other = ", ".join(
            f"{k} {v}"
            for k, v in r.items()
            if k not in ("name", "manip", "raw", "toolbox", "ratio", "speedup_vs_toolbox")
        )
        lines.append(
            f"| {r['name']} | {_us(r.get('manip'))} | {_us(r.get('raw'))} | {r['ratio']:.2f} | "
            if "ratio" in r
            else f"| {r['name']} | {_us(r.get('manip'))} | {_us(r.get('raw'))} | | "
        )
        lines[-1] += f"{_us(r.get('toolbox'))} | " + (
            f"{r['speedup_vs_toolbox']:.1f} | " if "speedup_vs_toolbox" in r else " | "
        )
        lines[-1] += other + " |"
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
