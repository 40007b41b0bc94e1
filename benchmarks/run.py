"""Run every benchmark (benchmarks/bench_*.py), write benchmarks/results/NAME.json, print one table.

python benchmarks/run.py          # what `make bench` runs
"""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from _harness import print_rows, toolbox, write  # noqa: E402


def main() -> int:
    names = sorted(p.stem for p in HERE.glob("bench_*.py"))
    if toolbox() is None:
        print("roboticstoolbox-python is not importable: comparing against Pinocchio only "
              "(pip install -e '.[bench]' to add the Toolbox)")  # fmt: skip
    for name in names:
        module = importlib.import_module(name)
        rows = module.run()
        print_rows(name.removeprefix("bench_"), rows)
        print(f"  -> {write(name.removeprefix('bench_'), rows)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
